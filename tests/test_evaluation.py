"""experiments.runs.evaluation: equal-work evaluation runs, their files, agent names, PPO agents."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from agents.ppo import PPOSelector
from agents.registry import CLASSIC_AGENTS, FIXED_AGENTS, agent_label, expand_agents
from agents.runner import run_agent
from experiments.runs.config import load_config
from experiments.runs.evaluation import (
    GA_AGENTS,
    RESULT_COLUMNS,
    EvalConfig,
    evaluate,
)
from experiments.runs.training import PPOConfig, TrainConfig, train
from uavpath_env import ScenarioSet, random_scenario
from uavpath_env.model.scenario_io import load_scenario_set

SCEN = "s3"


@pytest.fixture(scope="module")
def one(tmp_path_factory) -> Path:
    """A scenario-set file with one small scenario."""
    f = tmp_path_factory.mktemp("sets") / "one.yaml"
    ScenarioSet(
        [random_scenario(np.random.default_rng(3), size=33, name=SCEN)], name="one"
    ).to_file(f)
    return f


def cfg(one: Path, out: Path, **kw) -> EvalConfig:
    base = dict(
        agents=["SR-IE", "GR-IE"],
        scenarios=str(one),
        seeds=2,
        budget=60,
        n_jobs=1,
        out=str(out),
        progress=False,
    )
    base.update(kw)
    return EvalConfig(**base)


@pytest.fixture(scope="module")
def ev(one, tmp_path_factory):
    out = tmp_path_factory.mktemp("eval") / "out"
    c = cfg(one, out)
    return evaluate(c, command=["eval.py", "seeds=2"]), c


# ------------------------------------------------------------------ a full evaluation
def test_results_csv(ev, one):
    res, c = ev
    df = pd.read_csv(res.results_csv)
    assert list(df.columns) == list(RESULT_COLUMNS)
    assert len(df) == 4
    assert sorted(zip(df["agent"], df["seed"])) == [
        ("GR-IE", 0),
        ("GR-IE", 1),
        ("SR-IE", 0),
        ("SR-IE", 1),
    ]
    assert set(df["scenario"]) == {SCEN}
    assert (df["evaluations"] == 60).all()  # equal work: exactly the budget
    assert (df["total"] > 0).all() and df["total"].notna().all()
    assert set(df["feasible"]) <= {True, False}
    assert (df["n_control_points"] >= 2).all() and (df["wall_seconds"] >= 0).all()
    # GR looks ahead at every heuristic, so it takes far fewer steps for the same budget
    sr, gr = df[df["agent"] == "SR-IE"], df[df["agent"] == "GR-IE"]
    assert (gr["steps"].to_numpy() < sr["steps"].to_numpy()).all()
    # the in-memory frame equals the file
    pd.testing.assert_frame_equal(res.results.reset_index(drop=True), df, check_dtype=False)
    assert not (res.out_dir / "results.partial.csv").exists()


def test_totals_match_an_independent_run(ev, one):
    res, _ = ev
    df = pd.read_csv(res.results_csv)
    scen = load_scenario_set(one).get(SCEN)
    for row in df.itertuples(index=False):
        r = run_agent(
            row.agent, scen, int(row.seed), budget=60, max_steps=1200, record_actions=False
        )
        assert row.total == pytest.approx(r.best_cost.total, rel=1e-12, abs=1e-15)
        assert row.evaluations == r.evaluations and row.steps == r.steps
        assert row.n1 == pytest.approx(float(r.best_cost.normalized[0]), abs=1e-12)
        assert row.f6 == pytest.approx(float(r.best_cost.raw[5]), rel=1e-9, abs=1e-12)


def test_traces_npz(ev):
    res, _ = ev
    df = pd.read_csv(res.results_csv)
    with np.load(res.out_dir / "traces.npz") as z:
        keys = set(z.files)
        assert keys == {f"{a}|{SCEN}|{s}" for a in ("SR-IE", "GR-IE") for s in (0, 1)}
        for row in df.itertuples(index=False):
            t = z[f"{row.agent}|{row.scenario}|{row.seed}"]
            assert t.dtype == np.float64 and t.shape == (row.evaluations,)
            assert np.all(np.diff(t) <= 0)  # best so far
            # the trace holds the search's totals (with its margins): never below the row's
            assert t[-1] >= row.total * (1 - 1e-12)
            if row.feasible and t[-1] <= 0.2 + 1e-12:  # feasible for the search too: same J
                assert t[-1] == pytest.approx(row.total, rel=1e-12)
            assert t[-1] == pytest.approx(t.min(), rel=0, abs=0)


def test_report_files(ev):
    res, _ = ev
    d = res.out_dir
    assert res.report_md == d / "report.md" and res.report_html == d / "report.html"
    for name in ("report.md", "report.html", "summary.csv", "config.yaml", "run.json"):
        assert (d / name).is_file() and (d / name).stat().st_size > 0, name
    md = (d / "report.md").read_text()
    assert "SR-IE" in md and "GR-IE" in md and SCEN in md
    assert "<html" in (d / "report.html").read_text().lower()
    summ = pd.read_csv(d / "summary.csv")
    assert {"SR-IE", "GR-IE"} <= set(summ["agent"])
    assert list((d / "plots").glob("*.png"))


def test_config_yaml_and_run_json(ev, one):
    res, c = ev
    d = res.out_dir
    saved = load_config(EvalConfig, d / "config.yaml")
    assert saved == c and saved.out == str(d) and saved.agents == ["SR-IE", "GR-IE"]
    meta = json.loads((d / "run.json").read_text())
    assert meta["command"] == ["eval.py", "seeds=2"]
    assert meta["agents"] == ["SR-IE", "GR-IE"] and meta["scenarios"] == [SCEN]
    assert meta["scenario_file"] == str(one) and meta["runs"] == 4
    assert meta["wall_seconds"] > 0 and meta["versions"]["numpy"] == np.__version__


def test_parallel_equals_serial(ev, one, tmp_path):
    res, _ = ev
    par = evaluate(cfg(one, tmp_path / "par", n_jobs=2, report=False))
    a = pd.read_csv(res.results_csv).drop(columns="wall_seconds")
    b = pd.read_csv(par.results_csv).drop(columns="wall_seconds")
    pd.testing.assert_frame_equal(a, b)
    assert par.report_md is None and not (tmp_path / "par" / "report.md").exists()
    with np.load(res.out_dir / "traces.npz") as z1, np.load(par.out_dir / "traces.npz") as z2:
        assert set(z1.files) == set(z2.files)
        for k in z1.files:
            assert np.array_equal(z1[k], z2[k])


def test_iterations_budget_mode(one, tmp_path):
    out = evaluate(
        cfg(one, tmp_path / "it", budget=10, budget_mode="iterations", seeds=1, report=False)
    )
    df = out.results.set_index("agent")
    assert (df["steps"] == 10).all()  # equal iterations, not equal evaluations
    assert df.loc["SR-IE", "evaluations"] == 10 + 1  # the initial path, then one per step
    # GR evaluates every heuristic that can act at each iteration (up to 12)
    assert 10 + 1 < df.loc["GR-IE", "evaluations"] <= 12 * 10 + 1
    with np.load(out.out_dir / "traces.npz") as z:
        assert z[f"GR-IE|{SCEN}|0"].shape == (df.loc["GR-IE", "evaluations"],)


def test_seed_offset(one, tmp_path, ev):
    res, _ = ev
    out = evaluate(
        cfg(one, tmp_path / "off", agents=["SR-IE"], seeds=1, seed_offset=1, report=False)
    )
    assert list(out.results["seed"]) == [1]
    full = pd.read_csv(res.results_csv)
    want = full[(full["agent"] == "SR-IE") & (full["seed"] == 1)]["total"].iloc[0]
    assert out.results["total"].iloc[0] == pytest.approx(want, rel=1e-12)


def test_default_out_folder(one, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    out = evaluate(cfg(one, "", agents=["SR-IE"], seeds=1, budget=20, report=False))
    assert out.out_dir.parent == Path("reports") and out.out_dir.name.startswith("eval-")
    assert (tmp_path / out.results_csv).is_file()


# ------------------------------------------------------------------ agent names
def test_expand_groups():
    assert expand_agents(["classic"]) == list(CLASSIC_AGENTS) and len(CLASSIC_AGENTS) == 21
    assert expand_agents(["fixed"]) == list(FIXED_AGENTS) and len(FIXED_AGENTS) == 12
    assert expand_agents(["ga"]) == ["GA", "REF-GA"] == list(GA_AGENTS)
    # "GA" (any case but all lower) is the paper's GA alone; only "ga" is the group
    assert expand_agents(["Classic", "FIXED", "GA"]) == [*CLASSIC_AGENTS, *FIXED_AGENTS, "GA"]
    assert expand_agents(["GA"]) == ["GA"] and expand_agents(["Ga"]) == ["GA"]
    assert expand_agents(["ref-ga"]) == ["REF-GA"]


def test_expand_normalizes_and_deduplicates():
    assert expand_agents(["sr-ie", " SR-IE ", "ref-ga", "classic"])[:2] == ["SR-IE", "REF-GA"]
    assert len(expand_agents(["sr-ie", "classic"])) == 21
    assert expand_agents(["fixed-k1", "FIXED-K1"]) == ["FIXED-K1"]


@pytest.mark.parametrize(
    "name, match",
    [
        ("XX-IE", "valid selectors"),
        ("SR-XX", "valid acceptances"),
        ("FIXED-Z9", "valid"),
        ("", "valid"),
    ],
)
def test_unknown_agent_lists_valid_names(name, match):
    with pytest.raises(ValueError, match=match) as err:
        expand_agents(["SR-IE", name])
    assert "SCF" in str(err.value)


def test_missing_ppo_model(tmp_path):
    with pytest.raises(ValueError, match="no PPO model"):
        expand_agents([f"PPO:{tmp_path / 'nonexistent'}"])


def test_agent_label():
    assert agent_label("PPO:runs/x") == "PPO[x]"
    assert agent_label("PPO:runs/x/model.zip") == "PPO[x]"
    # a run's best model and its final model must not share a label
    assert agent_label("PPO:runs/x/best") == "PPO[x/best]"
    assert agent_label("PPO:runs/x/best/model.zip") == "PPO[x/best]"
    assert agent_label("PPO:runs/x/m2.zip") == "PPO[m2]"
    assert agent_label("SR-IE") == "SR-IE"


# ------------------------------------------------------------------ bad input
def test_empty_scenario_set(tmp_path):
    f = tmp_path / "empty.yaml"
    f.write_text(yaml.safe_dump({"name": "empty", "scenarios": []}))
    with pytest.raises(ValueError, match="empty"):
        evaluate(cfg(f, tmp_path / "out"))
    (tmp_path / "list.yaml").write_text("[]\n")
    with pytest.raises(ValueError, match="empty"):
        evaluate(cfg(tmp_path / "list.yaml", tmp_path / "out"))


def test_missing_scenario_file(tmp_path):
    with pytest.raises(ValueError, match="not found"):
        evaluate(cfg(tmp_path / "nope.yaml", tmp_path / "out"))


@pytest.mark.parametrize(
    "kw, match",
    [
        ({"seeds": 0}, "seeds"),
        ({"budget": 0}, "budget"),
        ({"seed_offset": -1}, "seed_offset"),
        ({"budget_mode": "steps"}, "budget_mode"),
        ({"n_jobs": -1}, "n_jobs"),
        ({"agents": []}, "agents"),
    ],
)
def test_invalid_eval_config(kw, match):
    with pytest.raises(ValueError, match=match):
        EvalConfig(**kw)


# ------------------------------------------------------------------ PPO agents
@pytest.fixture(scope="module")
def ppo_run(one, tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("ppo")
    tset = d / "train.yaml"
    ScenarioSet(
        [random_scenario(np.random.default_rng(k), size=33, name=f"t{k}") for k in range(2)],
        name="t",
    ).to_file(tset)
    run = d / "tinyrun"
    train(
        TrainConfig(
            total_timesteps=256,
            n_envs=2,
            budget=64,
            eval_freq=128,
            eval_episodes=2,
            checkpoint_freq=128,
            progress=False,
            scenarios=str(tset),
            validation=str(one),
            run_dir=str(run),
            ppo=PPOConfig(n_steps=128, batch_size=64, n_epochs=2, net_arch=[16]),
        )
    )
    return run


def test_ppo_agent_from_run_dir(ppo_run, one, tmp_path):
    out = evaluate(
        cfg(one, tmp_path / "ppo", agents=[f"PPO:{ppo_run}", "SR-IE"], seeds=2, budget=40)
    )
    df = pd.read_csv(out.results_csv)
    assert list(dict.fromkeys(df["agent"])) == ["PPO[tinyrun]", "SR-IE"]
    assert (df["evaluations"] == 40).all() and (df["total"] > 0).all()
    assert "PPO[tinyrun]" in out.report_md.read_text()  # the focus agent of the report
    with np.load(out.out_dir / "traces.npz") as z:
        assert f"PPO[tinyrun]|{SCEN}|0" in z.files
    # the same episodes as running the selector directly
    scen = load_scenario_set(one).get(SCEN)
    sel = PPOSelector(ppo_run)
    for seed in (0, 1):
        r = run_agent(sel, scen, seed, budget=40, max_steps=800)
        got = df[(df["agent"] == "PPO[tinyrun]") & (df["seed"] == seed)]["total"].iloc[0]
        assert got == pytest.approx(r.best_cost.total, rel=1e-12)


def test_incompatible_ppo_model(one, tmp_path):
    import gymnasium as gym
    from stable_baselines3 import PPO

    env = gym.make("CartPole-v1")
    (tmp_path / "cart").mkdir()
    PPO(
        "MlpPolicy", env, n_steps=32, batch_size=32, policy_kwargs={"net_arch": [8]}, device="cpu"
    ).save(tmp_path / "cart" / "model.zip")
    env.close()
    with pytest.raises(ValueError, match="observation space"):
        evaluate(
            cfg(
                one,
                tmp_path / "out",
                agents=[f"PPO:{tmp_path / 'cart'}", "SR-IE"],
                seeds=1,
                report=False,
            )
        )


def test_ppo_model_zip_with_another_name(ppo_run, tmp_path):
    import shutil

    shutil.copy2(ppo_run / "model.zip", tmp_path / "renamed.zip")
    # its statistics must be beside it (not silently unnormalized)
    with pytest.raises(ValueError, match="vecnormalize.pkl"):
        PPOSelector(tmp_path / "renamed.zip")
    shutil.copy2(ppo_run / "vecnormalize.pkl", tmp_path / "vecnormalize.pkl")
    sel = PPOSelector(tmp_path / "renamed.zip")
    assert sel.model.num_timesteps == 256 and sel.obs_rms is not None


def test_generations_budget_mode_is_for_gas(one, tmp_path):
    with pytest.raises(ValueError, match="budget_mode"):
        EvalConfig(budget_mode="gens")
    with pytest.raises(ValueError, match="generations"):
        evaluate(cfg(one, tmp_path / "g", agents=["SR-IE", "GA"], budget_mode="generations"))
    out = evaluate(
        cfg(
            one,
            tmp_path / "g2",
            agents=["GA"],
            budget=5,
            budget_mode="generations",
            seeds=1,
            report=False,
            agent_params={"GA": {"population": 8, "mutation_point": "random"}},
        )
    )
    row = out.results.iloc[0]
    assert row["steps"] == 5 and row["evaluations"] == 8 + 2 * 5


def test_agent_params_checked_before_running(one, tmp_path):
    with pytest.raises(ValueError, match="agent_params"):
        EvalConfig(agent_params={"SR-IE": {"alpha": 1.0}})  # SR takes no alpha
    with pytest.raises(ValueError, match="agent_params.*NO-SUCH"):
        EvalConfig(agent_params={"NO-SUCH": {}})
    with pytest.raises(ValueError, match="agent_params"):
        EvalConfig(agent_params={"GA": [("population", 8)]})
    with pytest.raises(ValueError, match="sa_accept0"):
        EvalConfig(agent_params={"GR-SA": {"env_options": {"sa_accept0": 2.0}}})
    with pytest.raises(ValueError, match="need an -SA agent"):
        EvalConfig(agent_params={"GR-IE": {"env_options": {"sa_accept0": 0.2}}})
    with pytest.raises(ValueError, match="populaton"):
        evaluate(cfg(one, tmp_path / "p", agents=["GA"], agent_params={"GA": {"populaton": 3}}))
