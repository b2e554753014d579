"""Issue 11: train.py never spoils a run directory, validates everything first, says what it does.

Each test fails on the code before the fix for the reason in its docstring.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
import yaml
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback, CallbackList

import experiments.runs.training as training
from agents.ppo import PPOSelector
from experiments.runs import cli
from experiments.runs.config import load_config, to_mapping
from experiments.runs.training import PPOConfig, TrainConfig, train
from uavpath_env import ScenarioSet, random_scenario

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def sets(tmp_path_factory) -> tuple[Path, Path]:
    d = tmp_path_factory.mktemp("sets")
    ScenarioSet(
        [random_scenario(np.random.default_rng(k), size=33, name=f"train-{k}") for k in range(2)],
        name="tiny-train",
    ).to_file(d / "train.yaml")
    ScenarioSet(
        [random_scenario(np.random.default_rng(9), size=33, name="val-9")], name="tiny-val"
    ).to_file(d / "val.yaml")
    return d / "train.yaml", d / "val.yaml"


def tiny(sets, run_dir: Path | str = "", **kw) -> TrainConfig:
    base = dict(
        total_timesteps=256,
        n_envs=2,
        budget=64,
        eval_freq=128,
        eval_episodes=2,
        checkpoint_freq=128,
        progress=False,
        scenarios=str(sets[0]),
        validation=str(sets[1]),
        run_dir=str(run_dir),
        ppo=PPOConfig(n_steps=128, batch_size=64, n_epochs=2, net_arch=[16]),
    )
    base.update(kw)
    return TrainConfig(**base)


def snapshot(folder: Path) -> dict[str, bytes]:
    return {
        str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()
    }


def one_error_line(err: str, *words: str) -> str:
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    assert "Traceback" not in err and "tensor(" not in err
    for w in words:
        assert w in lines[0], (w, lines[0])
    return lines[0]


def strict_json(path: Path) -> dict:
    def bad(name: str) -> None:
        raise AssertionError(f"{path} holds {name}, which is not JSON")

    return json.loads(path.read_text(), parse_constant=bad)


@pytest.fixture
def finished(sets, tmp_path) -> Path:
    run = tmp_path / "run"
    train(tiny(sets, run), command=["train.py", "first"])
    return run


# ------------------------------------------------------------------ 1. refused resume
@pytest.mark.parametrize(
    "override, field",
    [
        ("masks=true", "masks"),
        ("ppo.net_arch=[8]", "ppo.net_arch"),
        ("n_envs=4", "n_envs"),
        ("ppo.learning_rate=1e-3", "ppo.learning_rate"),
        ("ppo.lr_schedule=linear", "ppo.lr_schedule"),
        ("train_budgets=[64,128]", "train_budgets"),
        ("acceptance=AM", "acceptance"),
        ("validation=none", "validation"),
    ],
)
def test_refused_resume_leaves_run_dir_untouched(finished, override, field, capsys):
    """Before: config.yaml was rewritten before the check (masks=true then made the run
    unloadable), and net_arch / n_envs overrides were accepted silently."""
    before = snapshot(finished)
    rc = cli.train_main(["--resume", str(finished), override, "total_timesteps=512"])
    assert rc == 2
    one_error_line(capsys.readouterr().err, field, "resume")
    assert snapshot(finished) == before
    # the run still loads and resumes
    assert PPOSelector(finished / "model.zip").model.num_timesteps == 256
    PPOSelector(finished)  # best/
    res = train(tiny(sets_of(finished), finished, total_timesteps=512), resume=finished)
    assert res.timesteps == 512


def sets_of(run: Path) -> tuple[Path, Path]:
    cfg = load_config(TrainConfig, run / "config.yaml")
    return Path(cfg.scenarios), Path(cfg.validation)


def test_refused_resume_subprocess(finished):
    before = snapshot(finished)
    p = subprocess.run(
        [sys.executable, "train.py", "--resume", str(finished), "masks=true"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert p.returncode == 2
    one_error_line(p.stderr, "masks")
    assert snapshot(finished) == before


@pytest.mark.slow  # the costliest end-to-end training check: resumes with SubprocVecEnv workers
def test_allowed_resume_overrides(finished):
    res = train(
        tiny(
            sets_of(finished),
            finished,
            total_timesteps=512,
            eval_freq=0,
            checkpoint_freq=64,
            progress=False,
            subprocess=True,
        ),
        resume=finished,
    )
    assert res.timesteps == 512
    assert load_config(TrainConfig, finished / "config.yaml").subprocess is True


# ------------------------------------------------------------------ 2. hyperparameters, NaN
@pytest.mark.parametrize(
    "kw, field",
    [
        ({"gamma": 5.0}, "ppo.gamma"),
        ({"gamma": 0.0}, "ppo.gamma"),
        ({"gamma": float("nan")}, "ppo.gamma"),
        ({"n_epochs": 0}, "ppo.n_epochs"),
        ({"net_arch": [-5]}, "ppo.net_arch"),
        ({"net_arch": [0, 8]}, "ppo.net_arch"),
        ({"learning_rate": 0.0}, "ppo.learning_rate"),
        ({"learning_rate": -1e-3}, "ppo.learning_rate"),
        ({"batch_size": 1}, "ppo.batch_size"),
        ({"n_steps": 0}, "ppo.n_steps"),
        ({"clip_range": 0.0}, "ppo.clip_range"),
        ({"gae_lambda": 1.5}, "ppo.gae_lambda"),
        ({"ent_coef": -0.1}, "ppo.ent_coef"),
        ({"vf_coef": float("inf")}, "ppo.vf_coef"),
        ({"max_grad_norm": 0.0}, "ppo.max_grad_norm"),
        ({"lr_schedule": "cosine"}, "ppo.lr_schedule"),
        ({"lr_schedule": 1}, "ppo.lr_schedule"),
    ],
)
def test_ppo_hyperparameters_validated(kw, field):
    """Before: gamma=5 trained into NaN; n_epochs=0 / net_arch=[-5] crashed inside SB3."""
    with pytest.raises(ValueError, match=field.replace(".", r"\.")):
        PPOConfig(**kw)


@pytest.mark.parametrize(
    "override, field",
    [
        ("ppo.gamma=5", "ppo.gamma"),
        ("ppo.n_epochs=0", "ppo.n_epochs"),
        ("ppo.net_arch=[-5]", "ppo.net_arch"),
        ("ppo.lr_schedule=cosine", "ppo.lr_schedule"),
        ("train_budgets=[1000,0]", "train_budgets[1]"),
        ("train_budgets=[1,2,3,4,5]", "train_budgets"),
        ("train_budgets=1000", "train_budgets"),
        ("real_share=2", "real_share"),
        ("real_share=0.75", "real_share applies to scenarios: mixed_stream"),
    ],
)
def test_ppo_hyperparameters_cli(override, field, tmp_path, capsys):
    assert cli.train_main([override, f"run_dir={tmp_path / 'r'}", "progress=false"]) == 2
    one_error_line(capsys.readouterr().err, field)
    assert not (tmp_path / "r").exists()


class PoisonAt(BaseCallback):
    """Sets every policy weight to NaN once ``at`` steps are reached (a diverged update)."""

    def __init__(self, at: int) -> None:
        super().__init__()
        self.at = at

    def _on_step(self) -> bool:
        if self.model.num_timesteps >= self.at:
            with torch.no_grad():
                for p in self.model.policy.parameters():
                    p.fill_(float("nan"))
        return True


def poison_learn(mp: pytest.MonkeyPatch, at: int) -> None:
    orig = PPO.learn

    def learn(model, *args, callback=None, **kw):
        return orig(model, *args, callback=CallbackList([callback, PoisonAt(at)]), **kw)

    mp.setattr(PPO, "learn", learn)


def test_diverged_run_keeps_checkpoint_and_best(finished, monkeypatch):
    """Before: the exit path saved a checkpoint with NaN weights over the good one."""
    ck_before = snapshot(finished / "checkpoints")
    best_before = snapshot(finished / "best")
    poison_learn(monkeypatch, 300)
    with pytest.raises(ValueError, match="diverged") as err:
        train(tiny(sets_of(finished), finished, total_timesteps=768), resume=finished)
    assert "\n" not in str(err.value)
    assert snapshot(finished / "checkpoints") == ck_before
    assert snapshot(finished / "best") == best_before
    for path in (finished / "checkpoints" / "model.zip", finished / "best" / "model.zip"):
        sd = PPO.load(path, device="cpu").policy.state_dict()
        assert all(torch.isfinite(t).all() for t in sd.values())


def test_diverged_run_cli_one_line(finished, monkeypatch, capsys):
    """Before: exit 2 with a 68-line tensor dump."""
    poison_learn(monkeypatch, 300)
    assert cli.train_main(["--resume", str(finished), "total_timesteps=768"]) == 2
    one_error_line(capsys.readouterr().err, "diverged")


def test_guarded_collapses_multiline_messages(capsys):
    def boom(argv):
        raise ValueError(
            "Expected parameter probs to satisfy Simplex(), found:\n"
            + "tensor([[nan, nan]])\n" * 60
        )

    def oserr(argv):
        raise PermissionError(13, "Permission denied", "/x")

    def bug(argv):
        raise KeyError("oops")

    for fn in (boom, oserr, bug):
        assert cli.guarded(fn)([]) == 2
        one_error_line(capsys.readouterr().err.replace("tensor(", "t("))


# ------------------------------------------------------------------ 3. validation path
@pytest.mark.parametrize("field", ["validation", "scenarios"])
def test_bad_scenario_paths_checked_before_training(sets, tmp_path, field, monkeypatch):
    """Before: with eval_freq > total_timesteps the whole training ran, then it failed
    leaving neither model.zip nor best/."""
    learned = []
    monkeypatch.setattr(PPO, "learn", lambda *a, **k: learned.append(1))
    run = tmp_path / "run"
    with pytest.raises(ValueError, match=field):
        train(tiny(sets, run, eval_freq=100_000, **{field: str(tmp_path / "nope.yaml")}))
    assert not learned and not run.exists()


def test_run_dir_that_is_a_file(sets, tmp_path, capsys):
    f = tmp_path / "afile"
    f.write_text("keep")
    assert cli.train_main([f"run_dir={f}", f"scenarios={sets[0]}", "progress=false"]) == 2
    one_error_line(capsys.readouterr().err, "run_dir", str(f))
    assert f.read_text() == "keep"
    assert (
        cli.train_main(
            [
                "run_dir=/proc/uavpath-no/run",
                f"scenarios={sets[0]}",
                "total_timesteps=256",
                "n_envs=2",
                "ppo.n_steps=128",
                "ppo.batch_size=64",
                "progress=false",
                "validation=none",
            ]
        )
        == 2
    )
    one_error_line(capsys.readouterr().err, "run_dir")


def test_corrupt_checkpoint_on_resume(finished, capsys):
    (finished / "checkpoints" / "vecnormalize.pkl").write_bytes(b"garbage")
    assert cli.train_main(["--resume", str(finished), "total_timesteps=512"]) == 2
    one_error_line(capsys.readouterr().err, "checkpoint")
    (finished / "config.yaml").write_text("ppo: [unclosed\n")
    assert cli.train_main(["--resume", str(finished)]) == 2
    one_error_line(capsys.readouterr().err, "config")


# ------------------------------------------------------------------ 8. bookkeeping
def scripted_validation(monkeypatch, scores: list[float]) -> list[int]:
    calls: list[int] = []

    def fake(model, cfg, val):
        calls.append(int(model.num_timesteps))
        return scores[len(calls) - 1]

    monkeypatch.setattr(training, "validate", fake)
    return calls


def test_state_json_best_follows_best_dir(sets, tmp_path, monkeypatch):
    """Before: the final validation's better score went to best/ but state.json kept the
    periodic one, so a later resume could overwrite best/ with a worse model."""
    run = tmp_path / "run"
    scripted_validation(monkeypatch, [0.5, 0.4, 0.3])  # 128, 256, final
    train(tiny(sets, run))
    assert strict_json(run / "checkpoints" / "state.json")["best_validation"] == 0.3
    assert strict_json(run / "best" / "validation.json")["mean_best_cost"] == 0.3
    best = snapshot(run / "best")
    # a resumed run whose validations are worse than 0.3 leaves best/ alone
    scripted_validation(monkeypatch, [0.35, 0.35, 0.35, 0.35])
    train(tiny(sets, run, total_timesteps=512), resume=run)
    assert snapshot(run / "best") == best
    assert strict_json(run / "checkpoints" / "state.json")["best_validation"] == 0.3
    # and a better one replaces it, both files in step
    scripted_validation(monkeypatch, [0.2, 0.25, 0.25, 0.25])
    train(tiny(sets, run, total_timesteps=768), resume=run)
    assert snapshot(run / "best") != best
    assert strict_json(run / "checkpoints" / "state.json")["best_validation"] == 0.2
    assert strict_json(run / "best" / "validation.json")["mean_best_cost"] == 0.2


def test_state_json_is_json_without_validation(sets, tmp_path):
    """Before: best_validation was written as Infinity."""
    run = tmp_path / "run"
    train(tiny(sets, run, eval_freq=0))
    state = strict_json(run / "checkpoints" / "state.json")
    assert state["best_validation"] is None and state["timesteps"] == 256
    assert "Infinity" not in (run / "checkpoints" / "state.json").read_text()


def test_run_json_keeps_the_original_command(finished):
    """Before: a resume replaced the command in run.json."""
    s = sets_of(finished)
    train(tiny(s, finished, total_timesteps=512), resume=finished, command=["train.py", "r1"])
    train(tiny(s, finished, total_timesteps=768), resume=finished, command=["train.py", "r2"])
    meta = strict_json(finished / "run.json")
    assert meta["command"] == ["train.py", "first"] and meta["resumed"] is True
    assert [r["command"] for r in meta["resumes"]] == [["train.py", "r1"], ["train.py", "r2"]]
    assert [r["from_timesteps"] for r in meta["resumes"]] == [256, 512]
    assert meta["timesteps"] == 768 and "finished" in meta


def test_killed_before_first_checkpoint_says_so(sets, tmp_path, capsys):
    """Before: --resume silently started again from step 0."""
    run = tmp_path / "run"
    run.mkdir()
    cfg = tiny(sets, run)
    # what a run SIGKILLed before its first checkpoint leaves: its config and run.json
    (run / "config.yaml").write_text(yaml.safe_dump(to_mapping(cfg), sort_keys=False))
    (run / "run.json").write_text(json.dumps({"command": ["train.py", "x"], "seed": 0}))
    assert cli.train_main(["--resume", str(run)]) == 0
    err = capsys.readouterr().err
    notes = [ln for ln in err.splitlines() if "no checkpoint" in ln]
    assert len(notes) == 1 and "step 0" in notes[0]
    assert json.loads((run / "checkpoints" / "state.json").read_text())["timesteps"] == 256
    # a fresh start in that folder (not --resume) is refused rather than mixed in
    with pytest.raises(ValueError, match="--resume"):
        train(tiny(sets, run))


class StopAt(BaseCallback):
    def __init__(self, at: int) -> None:
        super().__init__()
        self.at = at

    def _on_step(self) -> bool:
        if self.model.num_timesteps >= self.at:
            raise KeyboardInterrupt
        return True


def test_resumed_run_ends_where_an_uninterrupted_one_does(sets, tmp_path, monkeypatch):
    """Before: a checkpoint counted the steps of the unfinished rollout, so the resumed run
    ended one rollout later (812 here instead of 768)."""
    whole = train(tiny(sets, tmp_path / "whole", total_timesteps=600, eval_freq=0))
    assert whole.timesteps == 768  # 3 rollouts of 256
    orig = PPO.learn
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(
            PPO,
            "learn",
            lambda model, *a, callback=None, **k: orig(
                model, *a, callback=CallbackList([callback, StopAt(300)]), **k
            ),
        )
        cut = train(
            tiny(sets, tmp_path / "cut", total_timesteps=600, eval_freq=0, checkpoint_freq=256)
        )
    assert cut.interrupted and cut.timesteps == 256
    res = train(
        tiny(sets, tmp_path / "cut", total_timesteps=600, eval_freq=0, checkpoint_freq=256),
        resume=tmp_path / "cut",
    )
    assert res.timesteps == whole.timesteps == 768


def test_sigint_during_validation_keeps_its_result(sets, tmp_path, monkeypatch):
    """Before: Ctrl-C during a validation lost its result (no row, no best/)."""
    # the deferral takes over only from Python's default handler, as in a fresh
    # train.py process; conftest's fixture makes every earlier test leave it so
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    real = training.validate
    calls = []

    def interrupted_validation(model, cfg, val):
        calls.append(1)
        os.kill(os.getpid(), signal.SIGINT)  # Ctrl-C while it runs
        return real(model, cfg, val)

    monkeypatch.setattr(training, "validate", interrupted_validation)
    run = tmp_path / "run"
    res = train(tiny(sets, run, total_timesteps=512))
    assert res.interrupted and len(calls) == 1
    rows = (run / "evaluations.csv").read_text().strip().splitlines()
    assert len(rows) == 2 and rows[1].startswith("128,")
    score = float(rows[1].split(",")[1])
    assert math.isfinite(score)
    assert strict_json(run / "best" / "validation.json")["mean_best_cost"] == score
    assert strict_json(run / "checkpoints" / "state.json")["best_validation"] == score
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
