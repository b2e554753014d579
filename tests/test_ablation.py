"""experiments.studies.ablation: the table against a naive computation, configs, end to end."""

import dataclasses
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from tool_loader import load_tool

from agents.tuned import TUNED_PARAMS
from experiments.runs.config import to_mapping
from experiments.studies.ablation import (
    DESIGNS_24,
    JOINT_24,
    LONG_STEPS,
    LR_SCHEDULES_24,
    PPO_PROBE_24,
    VARIANTS,
    XLONG_STEPS,
    AblationConfig,
    ablation_table,
    train_config,
)
from uavpath_env.envs.wide_env import UAVPathWideEnv


def _naive_mean_rank(df, agents):
    """Ranks by hand: for each block sort the totals, average ties."""
    ranks = {a: [] for a in set(df.agent)}
    for _, g in df.groupby(["scenario", "seed"]):
        t = g.total.to_numpy()
        for a, x in zip(g.agent, t, strict=True):
            ranks[a].append(float(np.sum(t < x) + (np.sum(t == x) + 1) / 2))
    return {k: float(np.mean(sum((ranks[a] for a in v), []))) for k, v in agents.items()}


def test_table_matches_a_naive_ranking():
    rng = np.random.default_rng(0)
    agents = ["PPO[a-s0]", "PPO[a-s1]", "PPO[b-s0]", "GR-AM"]
    rows = []
    for sc in ("x", "y"):
        for seed in range(4):
            for a in agents:
                tot = float(rng.choice([0.01, 0.02, 1.5]) + rng.random() * 1e-3)
                rows.append((a, sc, seed, tot, tot < 1.0, tot % 1.0))
    df = pd.DataFrame(rows, columns=["agent", "scenario", "seed", "total", "feasible", "objective"])
    df.loc[3, "total"] = df.loc[2, "total"]  # a tie
    labels = {"PPO[a-s0]": ("a", 0), "PPO[a-s1]": ("a", 1), "PPO[b-s0]": ("b", 0)}
    t = ablation_table(df, labels, {"a-s0": 60.0, "a-s1": 120.0, "b-s0": 30.0}).set_index("variant")
    want = _naive_mean_rank(df, {"a": agents[:2], "b": [agents[2]], "GR-AM": [agents[3]]})
    for v, r in want.items():
        assert t.loc[v, "mean_rank"] == pytest.approx(r)
    assert t.loc["a", "seeds"] == 2 and t.loc["GR-AM", "seeds"] == 0
    assert t.loc["a", "train_minutes"] == pytest.approx(1.5)
    fa = df[df.agent.isin(agents[:2])]
    assert t.loc["a", "feasible"] == pytest.approx(fa.feasible.mean())
    assert t.loc["a", "mean_J"] == pytest.approx(fa[fa.feasible].objective.mean())
    assert list(t.mean_rank) == sorted(t.mean_rank)


def test_variant_configs_change_one_lever():
    cfg = AblationConfig(steps=1000, eval_freq=500)
    full = train_config(cfg, "full", 0)
    assert full.env == "UAVPathWide-v0" and full.scenarios == "stream"
    assert full.total_timesteps == 1000 and full.run_dir.endswith("runs/full-s0")
    assert not train_config(cfg, "no-refine", 1).wide.refine
    assert full.wide.start == "line" and train_config(cfg, "start-random", 0).wide.start == "random"
    assert train_config(cfg, "no-stream", 0).scenarios == ""
    assert train_config(cfg, "UAVPath-v0", 0).env == "UAVPath-v0"
    assert train_config(cfg, "reward-new_best", 0).reward == "new_best"
    assert set(VARIANTS) >= {"full", "no-acceptance", "no-intensity", "no-extra-obs"}


@pytest.mark.parametrize(
    "bad,field",
    [
        ({"variants": ["nope"]}, "variants"),
        ({"seeds": [-1]}, "seeds"),
        ({"steps": 0}, "steps"),
        ({"more_seeds": {"nope": [1]}}, "more_seeds"),
    ],
)
def test_bad_config_names_the_field(bad, field):
    with pytest.raises(ValueError, match=field):
        AblationConfig(**bad)


def test_cli_bad_input_exits_2(capsys):
    mod = load_tool("ablation")
    assert mod.main(["variants=[bogus]"]) == 2
    err = capsys.readouterr().err
    assert "variants" in err and "Traceback" not in err


def test_eval_budget_names_its_files_and_is_checked():
    base = dict(steps=1000, eval_freq=500, budget=1000)
    assert AblationConfig(**base).suffix() == ""
    assert AblationConfig(**base, eval_budget=1000).suffix() == ""
    assert AblationConfig(**base, eval_budget=5000).suffix() == "-b5000"
    for bad in (-1, 2.5, True):
        with pytest.raises(ValueError, match="eval_budget"):
            AblationConfig(**base, eval_budget=bad)


def test_markdown_states_each_variants_own_training_length():
    """Before: the line said "trainings of <steps> steps" for variants that train longer."""
    import numpy as np

    from experiments.studies.ablation import LONG_STEPS, XLONG_STEPS, ablation_markdown

    cfg = AblationConfig(
        steps=60_000, eval_freq=20_000, variants=["mixed", "mixed-tuned-long", "mixed-tuned-xlong"]
    )
    table = pd.DataFrame(
        {
            "variant": ["mixed", "REFINE"],
            "seeds": [3, 0],
            "mean_rank": [1.5, 1.5],
            "rank_sd_seeds": [0.5, np.nan],
            "feasible": [1.0, 0.5],
            "mean_J": [0.01, 0.02],
            "train_minutes": [3.0, np.nan],
        }
    )
    md = ablation_markdown(table, cfg)
    head = md.splitlines()[0]
    assert "mixed 60,000" in head and f"mixed-tuned-long {LONG_STEPS:,}" in head
    assert f"mixed-tuned-xlong {XLONG_STEPS:,}" in head and LONG_STEPS != 60_000
    assert "| mixed | 3 | 1.50 | 0.50 | 100 % | 0.01000 | 3.0 |" in md
    assert "| REFINE | (reference) | 1.50 |  | 50 % | 0.02000 |  |" in md


@pytest.mark.slow
def test_tiny_ablation_end_to_end_and_resume(tmp_path):
    from experiments.studies.ablation import run_ablation

    cfg = AblationConfig(
        variants=["full", "UAVPath-v0"],
        seeds=[0],
        steps=256,
        eval_freq=256,
        budget=60,
        eval_seeds=1,
        references=["SR-IE"],
        workers=1,
        out=str(tmp_path / "abl"),
        train={"n_envs": 1, "eval_episodes": 1, "ppo": {"n_steps": 128, "batch_size": 64}},
    )
    md = run_ablation(cfg)
    table = pd.read_csv(tmp_path / "abl" / "ablation.csv")
    assert set(table.variant) == {"full", "UAVPath-v0", "SR-IE"}
    assert "| full |" in md.read_text()
    stamp = (tmp_path / "abl" / "runs" / "full-s0" / "model.zip").stat().st_mtime_ns
    run_ablation(cfg)  # finished trainings are kept
    assert (tmp_path / "abl" / "runs" / "full-s0" / "model.zip").stat().st_mtime_ns == stamp
    # the same models compared at another budget: nothing retrained, files with a suffix
    before = (tmp_path / "abl" / "eval" / "results.csv").read_bytes()
    md2 = run_ablation(dataclasses.replace(cfg, eval_budget=90))
    assert md2.name == "ablation-b90.md" and "90 evaluations" in md2.read_text()
    assert (tmp_path / "abl" / "runs" / "full-s0" / "model.zip").stat().st_mtime_ns == stamp
    got = pd.read_csv(tmp_path / "abl" / "eval-b90" / "results.csv")
    first = pd.read_csv(tmp_path / "abl" / "eval" / "results.csv")
    assert got["evaluations"].max() == 90 and first["evaluations"].max() == 60
    assert (tmp_path / "abl" / "eval" / "results.csv").read_bytes() == before
    assert set(pd.read_csv(tmp_path / "abl" / "ablation-b90.csv").variant) == set(table.variant)
    from experiments.studies.ablation_union import union_table

    assert set(union_table([tmp_path / "abl"], eval_dir="eval-b90").variant) == set(table.variant)


def test_issue24_designs_train_on_the_mixed_stream_with_their_moves():
    cfg = AblationConfig(steps=1000, eval_freq=500, variants=list(DESIGNS_24))
    for v in DESIGNS_24:
        tc = train_config(cfg, v, 0)
        assert tc.scenarios == "mixed_stream" and tc.wide.start == "line"
        assert tc.wide.scale_free_obs == (v != "mixed-no-scale-free")
    c = train_config(cfg, "compose", 0).wide
    assert c.refine_carry == "recentre" and c.aimed_refine and not c.sigma_control
    d = train_config(cfg, "dac", 0).wide
    assert d.sigma_control and not d.aimed_refine and not d.acceptance_control
    cd = train_config(cfg, "compose-dac", 0).wide
    assert cd.sigma_control and cd.aimed_refine and cd.acceptance_control
    assert train_config(cfg, "mixed", 0).wide.refine_carry == "restart"
    assert train_config(cfg, "full", 0).wide.refine_carry == "restart"  # issue 12 stays
    t = train_config(cfg, "mixed-tuned", 0)
    assert t.wide.refine_sigma0 == 0.05 and t.total_timesteps == 1000
    assert train_config(cfg, "mixed", 0).wide.refine_sigma0 == 0.075
    long = train_config(cfg, "mixed-tuned-long", 1)
    assert long.total_timesteps == 180_000 and long.wide.refine_sigma0 == 0.05
    ml = train_config(cfg, "mixed-long", 0)
    assert ml.total_timesteps == 180_000 and ml.wide.refine_sigma0 == 0.075
    assert long.eval_freq == 500 and long.run_dir.endswith("runs/mixed-tuned-long-s1")
    xl = train_config(cfg, "mixed-tuned-xlong", 2)
    assert xl.total_timesteps == 360_000 and xl.wide.refine_sigma0 == 0.05
    assert xl.wide == long.wide and xl.scenarios == long.scenarios
    for name in ("compose", "dac"):
        base, tl = train_config(cfg, name, 0), train_config(cfg, f"{name}-tuned-long", 0)
        assert tl.total_timesteps == 180_000 and tl.wide.refine_sigma0 == 0.05
        assert dataclasses.replace(tl.wide, refine_sigma0=0.075) == base.wide


def test_the_ppo_probe_changes_one_ppo_field_of_mixed_tuned_long():
    """Each probe variant is ``mixed-tuned-long`` with exactly its PPO field changed."""
    cfg = AblationConfig(steps=1000, eval_freq=500, variants=list(PPO_PROBE_24))
    ref = train_config(cfg, "mixed-tuned-long", 0)
    default = dataclasses.asdict(ref.ppo)
    assert len(PPO_PROBE_24) >= 3
    for name, change in PPO_PROBE_24.items():
        tc = train_config(cfg, name, 0)
        got = dataclasses.asdict(tc.ppo)
        assert {k for k in got if got[k] != default[k]} == set(change)
        assert all(got[k] == v for k, v in change.items())
        assert tc.wide == ref.wide and tc.scenarios == ref.scenarios
        assert tc.total_timesteps == LONG_STEPS and tc.run_dir.endswith(f"runs/{name}-s0")
    # the study's ``train`` fields apply to every variant, the probe's own field wins
    both = AblationConfig(steps=1000, eval_freq=500, train={"ppo": {"learning_rate": 5e-4}})
    assert train_config(both, "mixed-tuned-long-lr1e-4", 1).ppo.learning_rate == 1e-4
    assert train_config(both, "mixed-tuned-long-net256", 1).ppo.learning_rate == 5e-4


def test_the_long_entropy_free_design_is_xlong_without_the_entropy_bonus():
    """``mixed-tuned-xlong-ent0`` differs from ``mixed-tuned-xlong`` in ``ent_coef`` only."""
    cfg = AblationConfig(steps=1000, eval_freq=500, variants=["mixed-tuned-xlong-ent0"])
    ref = train_config(cfg, "mixed-tuned-xlong", 0)
    tc = train_config(cfg, "mixed-tuned-xlong-ent0", 0)
    assert tc.total_timesteps == XLONG_STEPS == 2 * LONG_STEPS
    got, default = dataclasses.asdict(tc.ppo), dataclasses.asdict(ref.ppo)
    assert {k for k in got if got[k] != default[k]} == {"ent_coef"}
    assert tc.ppo.ent_coef == 0.0 and ref.ppo.ent_coef > 0
    assert tc.wide == ref.wide and tc.scenarios == ref.scenarios
    assert tc.run_dir.endswith("runs/mixed-tuned-xlong-ent0-s0")


def test_the_lr_schedule_designs_change_only_the_rate_of_mixed_tuned_long():
    """Each schedule variant is ``mixed-tuned-long`` with a linear rate (and its start)."""
    cfg = AblationConfig(steps=1000, eval_freq=500, variants=list(LR_SCHEDULES_24))
    ref = train_config(cfg, "mixed-tuned-long", 0)
    default = dataclasses.asdict(ref.ppo)
    assert ref.ppo.lr_schedule == "constant" and len(LR_SCHEDULES_24) == 2
    for name, change in LR_SCHEDULES_24.items():
        tc = train_config(cfg, name, 2)
        got = dataclasses.asdict(tc.ppo)
        assert {k for k in got if got[k] != default[k]} == set(change)
        assert tc.ppo.lr_schedule == "linear"
        assert tc.wide == ref.wide and tc.scenarios == ref.scenarios
        assert tc.total_timesteps == LONG_STEPS and tc.run_dir.endswith(f"runs/{name}-s2")
    assert train_config(cfg, "mixed-tuned-long-lr1e-3lin", 0).ppo.learning_rate == 1e-3
    assert train_config(cfg, "mixed-tuned-long-lrlin", 0).ppo.learning_rate == 3e-4


def test_the_long_schedule_design_is_xlong_with_the_linear_rate_from_1e_3():
    """``mixed-tuned-xlong-lr1e-3lin`` differs from ``mixed-tuned-xlong`` in the rate only."""
    cfg = AblationConfig(steps=1000, eval_freq=500, variants=["mixed-tuned-xlong-lr1e-3lin"])
    ref = train_config(cfg, "mixed-tuned-xlong", 1)
    tc = train_config(cfg, "mixed-tuned-xlong-lr1e-3lin", 1)
    assert tc.total_timesteps == XLONG_STEPS
    got, default = dataclasses.asdict(tc.ppo), dataclasses.asdict(ref.ppo)
    assert {k for k in got if got[k] != default[k]} == {"lr_schedule", "learning_rate"}
    assert (tc.ppo.lr_schedule, tc.ppo.learning_rate) == ("linear", 1e-3)
    assert tc.wide == ref.wide and tc.scenarios == ref.scenarios
    assert tc.run_dir.endswith("runs/mixed-tuned-xlong-lr1e-3lin-s1")


def test_the_joint_designs_change_one_thing_of_the_best_long_recipe():
    """``JOINT_24`` and ``-restart``: ``mixed-tuned-long-lr1e-3lin`` with masks, no
    entropy bonus or IPOP restarts in the refine move, nothing else."""
    names = [*JOINT_24, "mixed-tuned-long-lr1e-3lin-restart"]
    cfg = AblationConfig(steps=1000, eval_freq=500, variants=names)
    ref = dataclasses.asdict(train_config(cfg, "mixed-tuned-long-lr1e-3lin", 0))
    changed = {}
    for name in names:
        got = dataclasses.asdict(train_config(cfg, name, 0))
        assert got["run_dir"].endswith(f"runs/{name}-s0")
        changed[name] = {
            (part, k) for part in ("ppo", "wide") for k in got[part] if got[part][k] != ref[part][k]
        } | {k for k in got if k not in ("ppo", "wide", "run_dir") and got[k] != ref[k]}
    assert changed == {
        "mixed-tuned-long-lr1e-3lin-masked": {"masks"},
        "mixed-tuned-long-lr1e-3lin-ent0": {("ppo", "ent_coef")},
        "mixed-tuned-long-lr1e-3lin-restart": {("wide", "restart_move")},
    }
    assert ref["ppo"]["lr_schedule"] == "linear" and ref["total_timesteps"] == LONG_STEPS


def _design_and_base(name, base, seed):
    """TrainConfig fields (dicts) of design ``base`` and of design ``name``, which changes it."""
    cfg = AblationConfig(steps=1000, eval_freq=500, variants=[name])
    base_fields = dataclasses.asdict(train_config(cfg, base, seed))
    return base_fields, dataclasses.asdict(train_config(cfg, name, seed))


def test_the_carry_design_is_the_shipped_recipe_with_the_strategy_carried():
    """``-ent0-carry`` changes ``wide.refine_carry`` of the shipped recipe, nothing else."""
    ref, got = _design_and_base(
        "mixed-tuned-long-lr1e-3lin-ent0-carry", "mixed-tuned-long-lr1e-3lin-ent0", 2
    )
    assert {k for k in got if got[k] != ref[k]} == {"wide", "run_dir"}
    assert {k for k in got["wide"] if got["wide"][k] != ref["wide"][k]} == {"refine_carry"}
    assert (ref["wide"]["refine_carry"], got["wide"]["refine_carry"]) == ("restart", "recentre")
    # ppo-ent0 (ppo-default when this design was trained) was trained with the base
    # recipe (its saved config; a field added after it was saved takes its default, off)
    shipped = yaml.safe_load(
        (Path(__file__).resolve().parents[1] / "agents/policies/ppo-ent0/config.yaml").read_text()
    )
    for part in ("ppo", "wide"):
        assert {k: v for k, v in ref[part].items() if k in shipped[part]} == shipped[part]
    later = {"restart_move": False, "heuristic_moves": True}  # the options' "off"
    assert {k: ref["wide"][k] for k in ref["wide"] if k not in shipped["wide"]} == later
    assert shipped["total_timesteps"] == got["total_timesteps"] == LONG_STEPS


def test_the_budgets_design_is_the_shipped_recipe_at_both_budgets():
    """``-ent0-budgets`` changes ``train_budgets`` of the shipped recipe, nothing else."""
    name = "mixed-tuned-long-lr1e-3lin-ent0-budgets"
    ref, got = _design_and_base(name, "mixed-tuned-long-lr1e-3lin-ent0", 1)
    assert {k for k in got if got[k] != ref[k]} == {"train_budgets", "run_dir"}
    assert (ref["train_budgets"], got["train_budgets"]) == ([], [1000, 5000])
    assert got["budget"] == 1000 and got["n_envs"] == 4
    # the shipped ppo-default is this design's seed 0: its saved config is the design's
    shipped = yaml.safe_load(
        (
            Path(__file__).resolve().parents[1] / "agents/policies/ppo-default/config.yaml"
        ).read_text()
    )
    study = AblationConfig(steps=60_000, eval_freq=20_000, variants=[name])  # its command's
    s0 = dataclasses.asdict(train_config(study, name, 0))
    # wide.heuristic_moves was added after it was saved: its default offers the heuristics
    assert set(s0["wide"]) - set(shipped["wide"]) == {"heuristic_moves"}
    assert s0["wide"].pop("heuristic_moves") is True
    assert {k: v for k, v in s0.items() if k != "run_dir" and k in shipped} == {
        k: v for k, v in shipped.items() if k != "run_dir"
    }
    # real_share was added after it was saved: its default is the even mix it trained on
    assert set(s0) - set(shipped) == {"real_share"} and s0["real_share"] == 0.5


@pytest.mark.parametrize("share", [75, 25])
def test_the_real_share_designs_are_the_budgets_design_with_another_mix(share):
    """``-budgets-real75`` and ``-real25`` change ``real_share`` of the shipped recipe only."""
    ref, got = _design_and_base(
        f"mixed-tuned-long-lr1e-3lin-ent0-budgets-real{share}",
        "mixed-tuned-long-lr1e-3lin-ent0-budgets",
        2,
    )
    assert {k for k in got if got[k] != ref[k]} == {"real_share", "run_dir"}
    assert (ref["real_share"], got["real_share"]) == (0.5, share / 100)
    assert got["scenarios"] == "mixed_stream" and got["total_timesteps"] == LONG_STEPS


def test_the_sigma_design_is_the_budgets_design_with_step_size_control():
    """``-budgets-sigma`` adds ``wide.sigma_control`` to the shipped recipe, nothing else."""
    ref, got = _design_and_base(
        "mixed-tuned-long-lr1e-3lin-ent0-budgets-sigma",
        "mixed-tuned-long-lr1e-3lin-ent0-budgets",
        2,
    )
    assert {k for k in got if got[k] != ref[k]} == {"wide", "run_dir"}
    assert got["wide"] == {**ref["wide"], "sigma_control": True}
    assert ref["wide"]["sigma_control"] is False
    assert got["total_timesteps"] == LONG_STEPS and got["train_budgets"] == [1000, 5000]


def test_a_finished_training_stays_finished_when_a_config_field_is_added(tmp_path):
    """A run saved before a field existed is kept: the new field takes its default."""
    from experiments.studies.ablation import _finished

    cfg = AblationConfig(steps=1000, eval_freq=500, out=str(tmp_path))
    tc = train_config(cfg, "compose", 0)
    run = Path(tc.run_dir)
    run.mkdir(parents=True)
    (run / "model.zip").write_bytes(b"x")
    saved = to_mapping(tc)
    del saved["wide"]["greedy_move"]  # as saved before the field was added
    (run / "config.yaml").write_text(yaml.safe_dump(saved))
    assert _finished(tc)
    saved["wide"]["aimed_refine"] = False  # a real difference still counts
    (run / "config.yaml").write_text(yaml.safe_dump(saved))
    assert not _finished(tc)


def test_the_refine_dac_designs_are_the_budgets_design_with_refine_only_moves():
    """``-refine-dac``: no heuristics, step-size control on; ``-restart`` adds IPOP restarts,
    ``-aimed`` aimed refinement with the whole-path strategy carried across it."""
    ref, got = _design_and_base(
        "mixed-tuned-long-lr1e-3lin-ent0-budgets-refine-dac",
        "mixed-tuned-long-lr1e-3lin-ent0-budgets",
        1,
    )
    assert {k for k in got if got[k] != ref[k]} == {"wide", "run_dir"}
    assert got["wide"] == {**ref["wide"], "heuristic_moves": False, "sigma_control": True}
    assert ref["wide"]["heuristic_moves"] is True and ref["wide"]["sigma_control"] is False
    dac, restart = _design_and_base(
        "mixed-tuned-long-lr1e-3lin-ent0-budgets-refine-dac-restart",
        "mixed-tuned-long-lr1e-3lin-ent0-budgets-refine-dac",
        1,
    )
    assert {k for k in restart if restart[k] != dac[k]} == {"wide", "run_dir"}
    assert restart["wide"] == {**dac["wide"], "restart_move": True}
    dac, aimed = _design_and_base(
        "mixed-tuned-long-lr1e-3lin-ent0-budgets-refine-dac-aimed",
        "mixed-tuned-long-lr1e-3lin-ent0-budgets-refine-dac",
        1,
    )
    assert {k for k in aimed if aimed[k] != dac[k]} == {"wide", "run_dir"}
    assert aimed["wide"] == {**dac["wide"], "aimed_refine": True, "refine_carry": "recentre"}
    assert dac["wide"]["refine_carry"] == "restart" and dac["wide"]["aimed_refine"] is False
    dac, cma = _design_and_base(
        "mixed-tuned-long-lr1e-3lin-ent0-budgets-refine-dac-cma",
        "mixed-tuned-long-lr1e-3lin-ent0-budgets-refine-dac",
        1,
    )
    assert {k for k in cma if cma[k] != dac[k]} == {"wide", "total_timesteps", "run_dir"}
    assert cma["wide"] == {**dac["wide"], "refine_sigma0": 0.03, "refine_popsize": 16}
    assert (dac["total_timesteps"], cma["total_timesteps"]) == (LONG_STEPS, LONG_STEPS // 2)
    assert (cma["wide"]["refine_sigma0"], cma["wide"]["refine_popsize"]) == (
        TUNED_PARAMS["CMA-ES"]["sigma0"],
        TUNED_PARAMS["CMA-ES"]["popsize"],
    )
    # the design's envs build: refine (and restart or aimed) x acceptance x intensity x factor
    for fields, nvec in (
        (got, [1, 4, 4, 3]),
        (restart, [2, 4, 4, 3]),
        (aimed, [2, 4, 4, 3]),
        (cma, [1, 4, 4, 3]),
    ):
        env = UAVPathWideEnv("C-rough", budget=100, **fields["wide"])
        assert env.action_space.nvec.tolist() == nvec
    # a one-generation refine of the -cma design costs one population of 16 (8 before)
    for fields, pop in ((got, 8), (cma, 16)):
        env = UAVPathWideEnv("C-rough", budget=1000, **fields["wide"])
        env.reset(seed=3)
        _, _, _, _, info = env.step(np.array([0, 0, 0, 1]))
        assert info["op"] == "refine" and info["step_evaluations"] == pop
