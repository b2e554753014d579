"""agents.runner: seeded episodes, budgets, acceptance wiring, parallel runs."""

from __future__ import annotations

import numpy as np
import pytest

import agents.episode as episode
from agents import RunResult, make_agent, run_agent
from experiments.runs.pool import run_many
from uavpath_env import Cost, CostModel, benchmark_scenarios
from uavpath_env.envs.env import UAVPathEnv


def same(r1: RunResult, r2: RunResult) -> bool:
    return (
        r1.agent == r2.agent
        and r1.scenario == r2.scenario
        and r1.seed == r2.seed
        and r1.trace.tobytes() == r2.trace.tobytes()
        and np.array_equal(r1.actions, r2.actions)
        and r1.best_points.tobytes() == r2.best_points.tobytes()
        and r1.steps == r2.steps
        and r1.evaluations == r2.evaluations
    )


@pytest.mark.parametrize(
    "name", ["SR-IE", "RD-OI", "RPD-AM", "GR-IE", "SCF-IE", "RCF-OI", "OCF-IE", "FIXED-R1"]
)
def test_same_seed_same_episode(name):
    r1 = run_agent(name, "A-smooth", 7, max_steps=60)
    r2 = run_agent(make_agent(name), "A-smooth", 7, max_steps=60)
    assert same(r1, r2)
    r3 = run_agent(name, "A-smooth", 8, max_steps=60)
    assert r3.trace.tobytes() != r1.trace.tobytes()


def test_result_fields():
    scen = benchmark_scenarios().get("C-rough")
    r = run_agent("SCF-IE", scen, 0, max_steps=80)
    assert r.agent == "SCF-IE" and r.scenario == "C-rough" and r.seed == 0
    assert r.steps == 80 and r.actions.shape == (80,) and r.actions.dtype == np.int64
    assert r.trace.dtype == np.float64 and r.trace.shape == (r.evaluations,)
    assert np.all(np.diff(r.trace) <= 0)
    assert isinstance(r.best_cost, Cost)
    assert r.best_cost.total == pytest.approx(r.trace[-1], abs=1e-12)
    assert r.best_cost.total == CostModel(scen).evaluate(r.best_points).total
    assert r.best_total == r.trace[-1] and r.wall_seconds > 0
    assert run_agent("SCF-IE", scen, 0, max_steps=5, record_actions=False).actions.size == 0


def test_same_initial_path_across_agents():
    t0 = {run_agent(n, "B-smooth", 4, max_steps=3).trace[0] for n in ("SR-IE", "GR-AM", "RCF-OI")}
    assert len(t0) == 1


def test_budget_counts_evaluations():
    gr = run_agent("GR-IE", "A-smooth", 1, budget=50, max_steps=1000)
    assert gr.evaluations == 50 and gr.trace.size == 50
    assert gr.steps == 5  # 1 initial + 4 * 12, then one lookahead evaluation left
    sr = run_agent("SR-IE", "A-smooth", 1, budget=50, max_steps=1000)
    assert sr.evaluations == 50 and sr.steps >= 49
    rcf = run_agent("RCF-IE", "A-smooth", 1, budget=61, max_steps=1000)
    assert rcf.evaluations == 61 and rcf.steps == 20


@pytest.mark.parametrize("budget", [0, -5, 2.5])
def test_bad_budget(budget):
    with pytest.raises(ValueError, match="budget"):
        run_agent("SR-IE", "A-smooth", 0, budget=budget)
    with pytest.raises(ValueError, match="budget"):
        run_many([("SR-IE", "A-smooth", 0)], n_jobs=1, progress=False, budget=budget)


def test_bad_inputs():
    with pytest.raises(ValueError, match="scenario"):
        run_agent("SR-IE", "no-such-scenario", 0)
    with pytest.raises(ValueError, match="seed"):
        run_agent("SR-IE", "A-smooth", -1)
    with pytest.raises(ValueError, match="valid"):
        run_agent("XX-IE", "A-smooth", 0)


@pytest.mark.parametrize("acceptance", ["AM", "OI", "IE"])
def test_acceptance_wiring(monkeypatch, acceptance):
    infos: list[dict] = []

    class Recording(UAVPathEnv):
        def step(self, action):
            out = super().step(action)
            infos.append(out[-1])
            return out

    monkeypatch.setattr(episode, "UAVPathEnv", Recording)
    run_agent(f"SR-{acceptance}", "D-rough", 2, max_steps=150)
    acted = [i for i in infos if i["acted"]]
    assert len(infos) == 150 and len(acted) > 100
    for i in infos:
        if not i["acted"]:
            assert not i["accepted"]
        elif acceptance == "AM":
            assert i["accepted"]
        elif acceptance == "OI":
            assert i["accepted"] == (i["delta"] < 0)
        else:
            assert i["accepted"] == (i["delta"] <= 0)
    if acceptance != "AM":
        assert not all(i["accepted"] for i in acted)


def test_run_many_parallel_equals_serial():
    jobs = [
        ("SR-IE", "A-smooth", 0),
        ("GR-OI", "C-rough", 1),
        ("OCF-AM", "B-smooth", 2),
        ("FIXED-K2", "D-rough", 3),
    ]
    serial = run_many(jobs, n_jobs=1, progress=False, max_steps=40)
    parallel = run_many(jobs, n_jobs=2, progress=False, max_steps=40)
    assert [(r.agent, r.scenario, r.seed) for r in parallel] == [
        ("SR-IE", "A-smooth", 0),
        ("GR-OI", "C-rough", 1),
        ("OCF-AM", "B-smooth", 2),
        ("FIXED-K2", "D-rough", 3),
    ]
    assert all(same(a, b) for a, b in zip(serial, parallel))


def test_run_many_instances_in_process_only():
    agent = make_agent("RD-IE")
    (r,) = run_many([(agent, "A-smooth", 5)], n_jobs=1, progress=False, max_steps=20)
    assert same(r, run_agent("RD-IE", "A-smooth", 5, max_steps=20))
    with pytest.raises(ValueError, match="in-process"):
        run_many([(agent, "A-smooth", 5), ("SR-IE", "A-smooth", 5)], n_jobs=2, progress=False)
