"""The black-box optimizer agents CMA-ES and DE (issue 12, item 1b)."""

from __future__ import annotations

import numpy as np
import pytest

import uavpath_env as ue
from agents import BLACKBOX_AGENTS, BlackBoxSolver, make_agent
from agents import blackbox as bb
from agents.registry import expand_agents
from experiments.runs.jobs import RESULT_COLUMNS, run_job
from uavpath_env.model.rules import ga_control_points

BENCH = ue.benchmark_scenarios()


class _Recorder(ue.CostModel):
    """A cost model that keeps every path it evaluates (and the instance list)."""

    instances: list[_Recorder] = []

    def __init__(self, scenario, *, margins=False):
        super().__init__(scenario, margins=margins)
        self.paths: list[np.ndarray] = []
        _Recorder.instances.append(self)

    def _evaluate(self, P):
        self.paths.append(np.array(P))
        return super()._evaluate(P)

    def evaluate_batch(self, paths):
        self.paths.extend(np.array(p) for p in paths)
        return super().evaluate_batch(paths)


@pytest.fixture
def recorder(monkeypatch):
    _Recorder.instances = []
    # the search's model (with its margins): the one whose every evaluation counts
    monkeypatch.setattr(bb, "search_model", lambda s: _Recorder(s, margins=True))
    return _Recorder


@pytest.mark.parametrize("name", BLACKBOX_AGENTS)
@pytest.mark.parametrize("scen,budget", [("A-smooth", 337), ("C-rough", 500)])
def test_exact_budget_trace_and_bounds(recorder, name, scen, budget):
    s = BENCH.get(scen)
    r = make_agent(name).solve(s, 1, budget=budget)
    (model,) = recorder.instances
    assert model.n_evaluations == budget == r.evaluations == len(model.paths)
    assert r.trace.shape == (budget,)
    assert np.all(np.diff(r.trace) <= 0)
    # the trace is the search's (with its margins); the result is the scenario's cost
    assert r.trace[-1] == r.best_total == ue.search_model(s).evaluate(r.best_points).total
    assert ue.CostModel(s).evaluate(r.best_points).total == r.best_cost.total <= r.best_total
    n = ga_control_points(s)
    box = bb.PathBox(s, n)
    P = np.stack(model.paths)
    assert P.shape == (budget, n, 3)
    assert np.all(P[:, 1:-1] >= box.lo) and np.all(P[:, 1:-1] <= box.hi)
    np.testing.assert_array_equal(P[:, 0], np.broadcast_to(s.source, (budget, 3)))
    np.testing.assert_array_equal(P[:, -1], np.broadcast_to(s.destination, (budget, 3)))
    # the trace is the running minimum of what was evaluated
    tot = np.array([ue.search_model(s).evaluate(p).total for p in P[:50]])
    np.testing.assert_array_equal(r.trace[:50], np.minimum.accumulate(tot))
    if r.evals_to_feasible is not None:
        k = r.evals_to_feasible
        assert k == 1 + int(np.argmax(r.trace <= s.objective_bound))


@pytest.mark.parametrize("name", BLACKBOX_AGENTS)
def test_same_seed_same_result(name):
    s = BENCH.get("B-smooth")
    a = make_agent(name).solve(s, 3, budget=300)
    b = make_agent(name).solve(s, 3, budget=300)
    c = make_agent(name).solve(s, 4, budget=300)
    np.testing.assert_array_equal(a.trace, b.trace)
    np.testing.assert_array_equal(a.best_points, b.best_points)
    assert a.evals_to_feasible == b.evals_to_feasible
    assert not np.array_equal(a.trace, c.trace)


def test_cma_leaves_numpy_global_state_alone():
    np.random.seed(123)  # noqa: NPY002 (the legacy global state is what cma touches)
    before = np.random.get_state()[1].copy()  # noqa: NPY002
    make_agent("CMA-ES").solve(BENCH.get("A-smooth"), 0, budget=50)
    np.testing.assert_array_equal(np.random.get_state()[1], before)  # noqa: NPY002


def test_cma_restarts_spend_the_budget_exactly(recorder):
    # a tiny step size stops each CMA-ES run early: IPOP restarts fill the budget
    r = BlackBoxSolver("CMA-ES", sigma0=1e-5, popsize=4).solve(BENCH.get("A-smooth"), 0, budget=900)
    assert recorder.instances[0].n_evaluations == 900 == r.evaluations
    assert np.all(np.diff(r.trace) <= 0)


@pytest.mark.parametrize("name,least", [("CMA-ES", 7), ("DE", 6)])
def test_feasible_rate_on_the_benchmarks(name, least):
    feas = [
        make_agent(name).solve(BENCH.get(sc), seed, budget=1000).best_cost.feasible
        for sc in BENCH.names
        for seed in (0, 1)
    ]
    assert sum(feas) >= least, feas


def test_iterations_mode_gets_the_ga_count():
    r = make_agent("DE").solve(BENCH.get("A-smooth"), 0, budget=20, budget_mode="iterations")
    assert r.evaluations == 200 + 2 * 20 == len(r.trace)


def test_n_control_points_and_start():
    s = BENCH.get("D-rough")
    r = make_agent("CMA-ES").solve(s, 0, budget=60, n_control_points=6)
    assert r.best_points.shape == (6, 3)
    box = bb.PathBox(s, 6)
    P = box.start("terrain")
    np.testing.assert_allclose(P[:, :2], np.linspace(s.source, s.destination, 6)[:, :2])
    assert np.all(P[1:-1, 2] >= box.lo[2]) and np.all(P[1:-1, 2] <= box.hi[2])
    u = box.encode(P)
    np.testing.assert_allclose(box.decode(u)[1:-1], P[1:-1])
    with pytest.raises(ValueError, match="n_control_points"):
        make_agent("DE").solve(s, 0, budget=60, n_control_points=2)


def test_names_groups_and_bad_settings():
    assert make_agent("cma-es").name == "CMA-ES"
    assert make_agent("de").name == "DE"
    assert expand_agents(["blackbox"]) == ["CMA-ES", "DE"]
    assert expand_agents(["CMA-ES", "de"]) == ["CMA-ES", "DE"]
    with pytest.raises(ValueError, match="sigma0"):
        make_agent("CMA-ES", sigma0=-1.0)
    with pytest.raises(ValueError, match="nonsense"):
        make_agent("DE", nonsense=1)
    with pytest.raises(ValueError, match="budget_mode"):
        make_agent("DE").solve(BENCH.get("A-smooth"), 0, budget=10, budget_mode="x")


@pytest.mark.parametrize("name", BLACKBOX_AGENTS)
def test_run_job_row(name):
    s = BENCH.get("A-smooth")
    opts = {"budget": 120, "budget_mode": "evaluations"}
    row, trace, pts = run_job((name, "", "A-smooth", 0, opts), scenario=s)
    assert set(RESULT_COLUMNS) <= set(row)
    assert row["agent"] == name and row["evaluations"] == 120 and len(trace) == 120
    # the row is the scenario's cost, the trace the search's (an upper bound of it)
    assert row["total"] == ue.CostModel(s).evaluate(pts).total <= trace[-1]
    assert trace[-1] == ue.search_model(s).evaluate(pts).total
    assert pts.shape == (ga_control_points(s), 3)
