"""experiments.runs.config: typed configs from YAML and key=value overrides (safe YAML, no eval)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
import yaml

from experiments.runs.config import from_mapping, load_config, parse_overrides, to_mapping
from experiments.runs.evaluation import EvalConfig
from experiments.runs.training import PPOConfig, TrainConfig


def write(path: Path, text: str) -> Path:
    path.write_text(text, encoding="utf-8")
    return path


# ------------------------------------------------------------------ defaults and files
def test_defaults():
    assert load_config(TrainConfig) == TrainConfig()
    assert load_config(EvalConfig) == EvalConfig()
    cfg = load_config(TrainConfig)
    assert isinstance(cfg.ppo, PPOConfig) and cfg.ppo.net_arch == [64, 64]


def test_yaml_file(tmp_path):
    f = write(
        tmp_path / "c.yaml",
        "total_timesteps: 2048\nseed: 3\nmasks: true\n"
        "acceptance: OI\nppo:\n  learning_rate: 0.001\n"
        "  net_arch: [8, 8, 8]\n",
    )
    cfg = load_config(TrainConfig, f)
    assert cfg.total_timesteps == 2048 and cfg.seed == 3 and cfg.masks is True
    assert cfg.acceptance == "OI"
    assert cfg.ppo.learning_rate == 0.001 and cfg.ppo.net_arch == [8, 8, 8]
    # untouched nested fields keep their defaults
    assert cfg.ppo.n_steps == PPOConfig().n_steps and cfg.ppo.gamma == PPOConfig().gamma
    assert cfg.n_envs == TrainConfig().n_envs


def test_empty_file_gives_defaults(tmp_path):
    assert load_config(TrainConfig, write(tmp_path / "e.yaml", "")) == TrainConfig()


def test_overrides_beat_file(tmp_path):
    f = write(tmp_path / "c.yaml", "seed: 3\nppo:\n  n_epochs: 4\n")
    cfg = load_config(TrainConfig, f, ["seed=5", "ppo.gamma=0.9"])
    assert cfg.seed == 5 and cfg.ppo.gamma == 0.9 and cfg.ppo.n_epochs == 4


@pytest.mark.parametrize("text", ["- 1\n- 2\n", "just a string\n", "42\n"])
def test_file_not_a_mapping(tmp_path, text):
    with pytest.raises(ValueError, match="mapping"):
        load_config(TrainConfig, write(tmp_path / "c.yaml", text))


def test_missing_file(tmp_path):
    with pytest.raises(ValueError, match="not found"):
        load_config(TrainConfig, tmp_path / "nope.yaml")


def test_invalid_yaml_file(tmp_path):
    with pytest.raises(ValueError, match="cannot read config"):
        load_config(TrainConfig, write(tmp_path / "c.yaml", "seed: [1, 2\n"))


# ------------------------------------------------------------------ overrides
def test_override_int():
    cfg = load_config(TrainConfig, overrides=["seed=1", "total_timesteps=1000"])
    assert cfg.seed == 1 and type(cfg.seed) is int and cfg.total_timesteps == 1000


def test_override_nested_float_exponent():
    # YAML 1.1 reads 1e-4 as a string; it must still arrive as the float 1e-4
    cfg = load_config(TrainConfig, overrides=["ppo.learning_rate=1e-4"])
    assert type(cfg.ppo.learning_rate) is float and cfg.ppo.learning_rate == 1e-4
    cfg = load_config(TrainConfig, overrides=["ppo.learning_rate=3"])
    assert type(cfg.ppo.learning_rate) is float and cfg.ppo.learning_rate == 3.0


def test_override_integer_written_as_float():
    cfg = load_config(TrainConfig, overrides=["total_timesteps=1e4", "n_envs=2.0"])
    assert cfg.total_timesteps == 10_000 and type(cfg.total_timesteps) is int
    assert cfg.n_envs == 2 and type(cfg.n_envs) is int


def test_override_list():
    cfg = load_config(TrainConfig, overrides=["ppo.net_arch=[32,32]"])
    assert cfg.ppo.net_arch == [32, 32] and all(type(x) is int for x in cfg.ppo.net_arch)
    ecfg = load_config(EvalConfig, overrides=["agents=[SR-IE, GR-OI, PPO:runs/x]"])
    assert ecfg.agents == ["SR-IE", "GR-OI", "PPO:runs/x"]


@pytest.mark.parametrize(
    "raw, value", [("true", True), ("false", False), ("True", True), ("no", False)]
)
def test_override_bool(raw, value):
    cfg = load_config(TrainConfig, overrides=[f"masks={raw}"])
    assert cfg.masks is value


def test_override_union_int_or_str():
    assert load_config(TrainConfig, overrides=["n_control_points=7"]).n_control_points == 7
    assert load_config(TrainConfig, overrides=["n_control_points=auto"]).n_control_points == "auto"


def test_override_string_and_empty():
    cfg = load_config(EvalConfig, overrides=["out=reports/x y", "scenarios="])
    assert cfg.out == "reports/x y" and cfg.scenarios == ""


def test_override_nested_mapping_merges():
    cfg = load_config(TrainConfig, overrides=["ppo={n_steps: 64, batch_size: 32}"])
    assert cfg.ppo.n_steps == 64 and cfg.ppo.batch_size == 32
    assert cfg.ppo.n_epochs == PPOConfig().n_epochs


def test_parse_overrides():
    assert parse_overrides(["a=1", "ppo.lr=1e-4", "b.c.d=x", "e=[1, 2]"]) == {
        "a": 1,
        "ppo": {"lr": 1e-4},
        "b": {"c": {"d": "x"}},
        "e": [1, 2],
    }
    assert parse_overrides(["a=b=c"]) == {"a": "b=c"}


@pytest.mark.parametrize("item", ["seed", "=3", " =3"])
def test_malformed_override(item):
    with pytest.raises(ValueError, match="override"):
        parse_overrides([item])


def test_override_into_a_scalar():
    with pytest.raises(ValueError, match="not a mapping"):
        parse_overrides(["a=1", "a.b=2"])


def test_unparsable_override_value():
    with pytest.raises(ValueError, match="seed"):
        load_config(TrainConfig, overrides=["seed=[1, 2"])


# ------------------------------------------------------------------ unknown keys
def test_unknown_key_override():
    with pytest.raises(ValueError, match="bogus"):
        load_config(TrainConfig, overrides=["bogus=1"])


def test_unknown_nested_key_override():
    with pytest.raises(ValueError, match=r"ppo\.bogus"):
        load_config(TrainConfig, overrides=["ppo.bogus=1"])


def test_unknown_key_file(tmp_path):
    with pytest.raises(ValueError, match="bogus"):
        load_config(TrainConfig, write(tmp_path / "c.yaml", "seed: 1\nbogus: 2\n"))


def test_unknown_nested_key_file(tmp_path):
    with pytest.raises(ValueError, match=r"ppo\.lr"):
        load_config(TrainConfig, write(tmp_path / "c.yaml", "ppo:\n  lr: 0.1\n"))


def test_unknown_key_lists_valid_ones():
    with pytest.raises(ValueError) as err:
        load_config(EvalConfig, overrides=["seedz=3"])
    assert "seedz" in str(err.value) and "seeds" in str(err.value)


# ------------------------------------------------------------------ wrong types
@pytest.mark.parametrize(
    "item, key",
    [
        ("total_timesteps=abc", "total_timesteps"),
        ("total_timesteps=1.5", "total_timesteps"),
        ("total_timesteps=true", "total_timesteps"),
        ("seed=[1, 2]", "seed"),
        ("masks=1", "masks"),
        ("masks=maybe", "masks"),
        ("ppo.learning_rate=fast", "ppo.learning_rate"),
        ("ppo.learning_rate=true", "ppo.learning_rate"),
        ("ppo.net_arch=5", "ppo.net_arch"),
        ("ppo.net_arch=abc", "ppo.net_arch"),
        ("ppo.net_arch=[a, 8]", "ppo.net_arch[0]"),
        ("ppo=3", "ppo"),
        ("scenarios=[a, b]", "scenarios"),
        ("n_control_points=[5]", "n_control_points"),
    ],
)
def test_wrong_type_names_key(item, key):
    with pytest.raises(ValueError) as err:
        load_config(TrainConfig, overrides=[item])
    assert key in str(err.value)


def test_wrong_type_in_file(tmp_path):
    with pytest.raises(ValueError, match=r"ppo\.n_steps"):
        load_config(TrainConfig, write(tmp_path / "c.yaml", "ppo:\n  n_steps: many\n"))
    with pytest.raises(ValueError, match="ppo"):
        load_config(TrainConfig, write(tmp_path / "d.yaml", "ppo: null\n"))


def test_eval_config_types():
    with pytest.raises(ValueError, match="agents"):
        load_config(EvalConfig, overrides=["agents=SR-IE"])
    with pytest.raises(ValueError, match="seeds"):
        load_config(EvalConfig, overrides=["seeds=0"])  # __post_init__ check


# ------------------------------------------------------------------ no eval, safe YAML
def test_no_eval_in_overrides():
    code = "__import__('os').getpid()"
    cfg = load_config(TrainConfig, overrides=[f"run_dir={code}"])
    assert cfg.run_dir == code  # a plain string, never evaluated
    with pytest.raises(ValueError, match="seed"):
        load_config(TrainConfig, overrides=[f"seed={code}"])
    with pytest.raises(ValueError, match="seed"):
        load_config(TrainConfig, overrides=["seed=__import__('os')"])


def test_python_tags_rejected_in_overrides(tmp_path):
    marker = tmp_path / "pwned"
    with pytest.raises(ValueError, match="run_dir"):
        load_config(
            TrainConfig, overrides=[f"run_dir=!!python/object/apply:os.system ['touch {marker}']"]
        )
    assert not marker.exists()


@pytest.mark.parametrize(
    "tag",
    [
        "!!python/object/apply:os.getcwd []",
        "!!python/object:experiments.runs.training.PPOConfig {}",
        "!!python/name:os.system",
    ],
)
def test_python_tags_rejected_in_file(tmp_path, tag):
    marker = tmp_path / "pwned"
    f = write(tmp_path / "c.yaml", f"seed: 1\nrun_dir: {tag}\n")
    with pytest.raises(ValueError, match="cannot read config"):
        load_config(TrainConfig, f)
    f = write(tmp_path / "d.yaml", f"run_dir: !!python/object/apply:os.system ['touch {marker}']\n")
    with pytest.raises(ValueError):
        load_config(TrainConfig, f)
    assert not marker.exists()


# ------------------------------------------------------------------ to_mapping
def test_to_mapping_round_trip(tmp_path):
    cfg = TrainConfig(
        total_timesteps=512,
        seed=7,
        masks=True,
        n_control_points=6,
        ppo=PPOConfig(learning_rate=1e-4, net_arch=[32, 16]),
    )
    data = to_mapping(cfg)
    assert isinstance(data, dict) and isinstance(data["ppo"], dict)
    assert data["ppo"]["net_arch"] == [32, 16] and data["n_control_points"] == 6
    assert from_mapping(TrainConfig, data) == cfg
    # through a YAML file, as the run directory's config.yaml
    f = write(tmp_path / "c.yaml", yaml.safe_dump(data, sort_keys=False))
    assert load_config(TrainConfig, f) == cfg
    ecfg = EvalConfig(agents=["SR-IE", "classic"], seeds=3, budget=50, out="x")
    assert (
        load_config(EvalConfig, write(tmp_path / "e.yaml", yaml.safe_dump(to_mapping(ecfg))))
        == ecfg
    )


def test_to_mapping_plain_types():
    @dataclasses.dataclass
    class C:
        p: Path = Path("a/b")
        t: tuple = (1, (2, 3))
        m: dict = dataclasses.field(default_factory=lambda: {1: Path("x")})

    assert to_mapping(C()) == {"p": "a/b", "t": [1, [2, 3]], "m": {"1": "x"}}
    yaml.safe_dump(to_mapping(C()))  # YAML-safe


def test_from_mapping_not_a_mapping():
    with pytest.raises(ValueError, match="mapping"):
        from_mapping(TrainConfig, [1, 2])  # type: ignore[arg-type]


def test_string_field_keeps_raw_text():
    cfg = load_config(EvalConfig, overrides=["out=2024.10", "title=1e3"])
    assert cfg.out == "2024.10" and cfg.title == "1e3"
