"""The paper's GA (agents.ga) and the reference GA (agents.reference_ga)."""

from __future__ import annotations

import numpy as np
import pytest

import uavpath_env as ue
from agents.ga import (
    CROSSOVERS,
    MUTATION_ACTIONS,
    GAConfig,
    GAResult,
    auto_control_points,
    knowledge_crossover,
    knowledge_cut_points,
    one_point_crossover,
    run_ga,
)
from agents.reference_ga import ReferenceGAConfig, heuristic_crossover, run_reference_ga
from uavpath_env import CostModel, benchmark_scenarios
from uavpath_env.model.paths import initial_path
from uavpath_env.search.heuristics import HeuristicContext, apply_heuristic

RUNNERS = {"GA": run_ga, "REF-GA": run_reference_ga}
# small populations keep the tests fast (20 left the steady-state GA on seed 0 without a
# single improvement on A-smooth under the search margins: 30 is the smallest that moves)
SMALL = {"GA": {"population": 30}, "REF-GA": {"population": 20}}


@pytest.fixture(scope="module")
def scen():
    return benchmark_scenarios().get("A-smooth")


@pytest.fixture(scope="module")
def rough():
    return benchmark_scenarios().get("C-rough")


def _line(s, fractions):
    """Control points on the straight source→destination line at the given fractions."""
    f = np.concatenate([[0.0], fractions, [1.0]])
    return s.source + f[:, None] * (s.destination - s.source)


# ---------------------------------------------------------------- operators
def test_one_point_crossover_keeps_endpoints_and_swaps_tails(scen):
    rng = np.random.default_rng(1)
    a, b = initial_path(scen, 5, rng), initial_path(scen, 7, rng)
    for cut in range(1, 4):
        c1, c2 = one_point_crossover(a, b, cut)
        assert c1.shape == (7, 3) and c2.shape == (5, 3)
        for c in (c1, c2):
            np.testing.assert_array_equal(c[0], scen.source)
            np.testing.assert_array_equal(c[-1], scen.destination)
        np.testing.assert_array_equal(c1[: cut + 1], a[: cut + 1])
        np.testing.assert_array_equal(c1[cut + 1 :], b[cut + 1 :])
        np.testing.assert_array_equal(c2[: cut + 1], b[: cut + 1])


def test_knowledge_cut_points_advance_past_turn_back(scen):
    d = scen.destination
    p1 = _line(scen, [0.2, 0.4, 0.6])  # lags behind
    p2 = _line(scen, [0.7, 0.8, 0.9])  # ahead
    # the naive cut at 1 would give p2[:2] + p1[2:]: 0.7 -> 0.4, back toward the start
    c1, c2 = knowledge_cut_points(p1, p2, 1, 1, d)
    assert (c1, c2) == (3, 1)  # p1 advanced to its last interior point
    # the other way round the second parent advances: |p2[3] - d| <= |p1[1] - d|
    c1, c2 = knowledge_cut_points(p2, p1, 1, 1, d)
    assert (c1, c2) == (1, 3)
    # each point advances only as far as needed: p3 0.1 -> 0.5 (passes p4's 0.3),
    # then p4 0.3 -> 0.6 (passes 0.5) and stops
    p3 = _line(scen, [0.1, 0.5, 0.8, 0.95])
    p4 = _line(scen, [0.3, 0.6, 0.7])
    assert knowledge_cut_points(p3, p4, 1, 1, d) == (2, 2)
    assert knowledge_cut_points(p4, p3, 1, 1, d) == (1, 2)  # only p3: 0.1 -> 0.5
    # no advance when the naive cut is already sound
    assert knowledge_cut_points(p4, p4, 2, 2, d) == (2, 2)


def test_knowledge_crossover_offspring_never_turn_back(scen):
    d = scen.destination
    p1 = _line(scen, [0.2, 0.4, 0.6])
    p2 = _line(scen, [0.7, 0.8, 0.9])
    c1, c2 = knowledge_crossover(p1, p2, 1, d)
    naive = one_point_crossover(p1, p2, 1)
    for kids in ((c1, c2), naive):
        for c in kids:
            np.testing.assert_array_equal(c[0], scen.source)
            np.testing.assert_array_equal(c[-1], d)
    dist = [np.linalg.norm(c - d, axis=1) for c in (c1, c2)]
    assert all(np.all(np.diff(x) < 0) for x in dist)  # monotone progress
    naive_dist = np.linalg.norm(naive[1] - d, axis=1)
    assert np.any(np.diff(naive_dist) > 0)  # the naive one turns back
    assert c1.shape[0] + c2.shape[0] == p1.shape[0] + p2.shape[0]
    np.testing.assert_array_equal(c1, p1[:4].tolist() + p2[2:].tolist())
    np.testing.assert_array_equal(c2, p2[:2].tolist() + p1[4:].tolist())


@pytest.mark.parametrize("action", sorted(set(MUTATION_ACTIONS.values())))
def test_mutations_stay_in_bounds(scen, rough, action):
    rng = np.random.default_rng(action)
    for s in (scen, rough):
        ctx = HeuristicContext(s)
        t = s.terrain
        P = initial_path(s, 6, rng)
        for _ in range(40):
            sol = ctx.solution(P)
            P, _ = apply_heuristic(action, sol, ctx, rng)
            assert 2 <= P.shape[0] <= ctx.n_cap
            np.testing.assert_array_equal(P[0], s.source)
            np.testing.assert_array_equal(P[-1], s.destination)
            assert np.all((P[:, 0] >= 0) & (P[:, 0] <= t.x_max))
            assert np.all((P[:, 1] >= 0) & (P[:, 1] <= t.y_max))
            assert np.all(P[:, 2] <= s.ceiling)


def test_heuristic_crossover_eq24():
    x1 = np.array([[0.0, 0.0, 10.0]])
    x2 = np.array([[2.0, 4.0, 12.0]])
    np.testing.assert_allclose(heuristic_crossover(x1, x2, 0.5), [[3.0, 6.0, 13.0]])
    np.testing.assert_array_equal(heuristic_crossover(x1, x2, 0.0), x2)


@pytest.mark.parametrize("algo", ["GA", "REF-GA"])
def test_best_path_within_bounds(scen, rough, algo):
    for s in (scen, rough):
        r = RUNNERS[algo](s, 3, budget=600, **SMALL[algo])
        P, t = r.control_points, s.terrain
        np.testing.assert_array_equal(P[0], s.source)
        np.testing.assert_array_equal(P[-1], s.destination)
        assert np.all((P[:, :2] >= 0) & (P[:, :2] <= [t.x_max, t.y_max]))
        assert np.all(P[:, 2] <= s.ceiling)
        if algo == "REF-GA":
            assert P.shape[0] == auto_control_points(s)
            assert np.all(P[1:-1, 2] >= t.height(P[1:-1, 0], P[1:-1, 1]) + s.d_min - 1e-9)


def test_auto_control_points(scen, rough):
    assert auto_control_points(scen) == 5 and auto_control_points(rough) == 8


# ------------------------------------------------------------------ runs
@pytest.mark.parametrize("algo", ["GA", "REF-GA"])
@pytest.mark.parametrize("normalization", ["fixed", "population"])
def test_elitism_and_trace(scen, algo, normalization):
    r = RUNNERS[algo](scen, 0, budget=1500, normalization=normalization, **SMALL[algo])
    assert isinstance(r, GAResult) and r.algorithm == algo
    assert r.trace.dtype == np.float64 and r.trace.shape == (1500,)
    assert np.all(np.diff(r.trace) <= 0)  # trace non-increasing
    assert np.all(np.diff(r.population_best) <= 0)  # population's best too
    assert r.population_best.shape == (r.generations + 1,)
    assert r.trace[-1] <= r.population_best[-1]
    # the trace is the search's (with its margins); the reported cost the scenario's
    assert r.trace[-1] == r.best_total
    if normalization == "fixed":
        assert ue.search_model(scen).evaluate(r.control_points).total == r.trace[-1]
    again = CostModel(scen).evaluate(r.control_points)  # reported cost is the fixed total
    assert again.total == pytest.approx(r.cost.total, abs=1e-12) and r.cost.total <= r.trace[-1]
    assert r.trace[-1] < r.trace[19]  # it does optimise


def test_steady_state_generation_accounting(scen):
    # no mutation, hence no probe evaluations: exactly 2 offspring per generation
    r = run_ga(scen, 0, budget=20 + 2 * 50 + 1, population=20, mutation_rate=0.0)
    assert r.evaluations == 121 and r.generations == 51  # the last generation: 1 offspring


@pytest.mark.parametrize("algo", ["GA", "REF-GA"])
@pytest.mark.parametrize("budget", [1, 7, 20, 333])
def test_budget_exact(scen, algo, budget):
    r = RUNNERS[algo](scen, 5, budget=budget, **SMALL[algo])
    assert r.evaluations == budget and r.trace.shape == (budget,)
    if budget <= 20:
        assert r.generations == 0


@pytest.mark.parametrize("algo", ["GA", "REF-GA"])
def test_determinism_by_seed(scen, algo):
    a = RUNNERS[algo](scen, 11, budget=500, **SMALL[algo])
    b = RUNNERS[algo](scen, 11, budget=500, **SMALL[algo])
    c = RUNNERS[algo](scen, 12, budget=500, **SMALL[algo])
    np.testing.assert_array_equal(a.trace, b.trace)
    np.testing.assert_array_equal(a.control_points, b.control_points)
    assert not np.array_equal(a.trace, c.trace)
    ss = RUNNERS[algo](scen, np.random.SeedSequence(11), budget=500, **SMALL[algo])
    np.testing.assert_array_equal(ss.trace, a.trace)  # default_rng(SeedSequence(11))


def test_batch_and_loop_evaluation_agree(scen):
    a = run_ga(scen, 2, budget=300, population=20)
    b = run_ga(scen, 2, budget=300, population=20, batch_evaluation=False)
    np.testing.assert_array_equal(a.trace, b.trace)


@pytest.mark.parametrize("crossover", CROSSOVERS)
@pytest.mark.parametrize("mutation,point", sorted(MUTATION_ACTIONS))
def test_every_operator_combination_runs(rough, crossover, mutation, point):
    r = run_ga(
        rough,
        1,
        budget=150,
        population=10,
        crossover=crossover,
        mutation=mutation,
        mutation_point=point,
        mutation_rate=0.5,
    )
    assert r.evaluations == 150
    assert np.all(np.diff(r.trace) <= 0)
    n = r.control_points.shape[0]
    assert 2 <= n <= max(rough.n_samples, rough.n_max)
    if mutation == "threshold":
        assert n <= rough.n_max


def test_variable_length_parents(scen, rough):
    d = scen.destination
    p3 = _line(scen, [0.1, 0.5, 0.8, 0.95])
    p4 = _line(scen, [0.3, 0.6, 0.7])
    c1, c2 = knowledge_crossover(p3, p4, 1, d)  # cuts (2, 2)
    assert (c1.shape[0], c2.shape[0]) == (5, 6)
    # insert/delete mutation at every offspring mixes lengths in the population
    r = run_ga(
        rough,
        4,
        budget=400,
        population=10,
        mutation_rate=1.0,
        mutation="insert-delete",
        crossover="knowledge-based",
    )
    assert r.evaluations == 400


def test_knowledge_probe_counts(scen):
    # every offspring mutated by a knowledge-based operator: 2 probes + 2 offspring
    r = run_ga(scen, 0, budget=20 + 4 * 10, population=20, mutation_rate=1.0)
    assert r.generations == 10 and r.evaluations == 60
    # random-point mutation needs no probe
    r = run_ga(
        scen, 0, budget=20 + 2 * 10, population=20, mutation_rate=1.0, mutation_point="random"
    )
    assert r.generations == 10


# ------------------------------------------------------------- validation
@pytest.mark.parametrize(
    "kwargs,field",
    [
        ({"population": 1}, "population"),
        ({"crossover_rate": 1.5}, "crossover_rate"),
        ({"mutation_rate": -0.1}, "mutation_rate"),
        ({"crossover": "two-point"}, "crossover"),
        ({"mutation": "swap"}, "mutation"),
        ({"mutation_point": "worst"}, "mutation_point"),
        ({"normalization": "minmax"}, "normalization"),
        ({"n_control_points": 1}, "n_control_points"),
        ({"tournament": 0}, "tournament"),
    ],
)
def test_ga_config_validation(kwargs, field):
    with pytest.raises(ValueError, match=field):
        GAConfig(**kwargs)


def test_unknown_operator_lists_valid_ones():
    with pytest.raises(ValueError, match="knowledge-based"):
        GAConfig(crossover="bogus")
    with pytest.raises(ValueError, match="insert-delete-update"):
        GAConfig(mutation="bogus")


@pytest.mark.parametrize(
    "kwargs,field",
    [
        ({"population": 0}, "population"),
        ({"truncation": 0.0}, "truncation"),
        ({"heuristic_crossover": 2.0}, "heuristic_crossover"),
        ({"classical_crossover": 0.5}, "classical_crossover"),  # 0.75 + 0.5 > 1
        ({"nonuniform_mutation": -1}, "nonuniform_mutation"),
        ({"uniform_mutation": 1.1}, "uniform_mutation"),
        ({"roulette": "rank"}, "roulette"),
        ({"normalization": "x"}, "normalization"),
        ({"n_control_points": 2}, "n_control_points"),
    ],
)
def test_reference_config_validation(kwargs, field):
    with pytest.raises(ValueError, match=field):
        ReferenceGAConfig(**kwargs)


@pytest.mark.parametrize("algo", ["GA", "REF-GA"])
def test_run_validation(scen, algo):
    run = RUNNERS[algo]
    for bad in (0, -5, 1.5, True):
        with pytest.raises(ValueError, match="budget"):
            run(scen, 0, budget=bad)
    with pytest.raises(ValueError, match="seed"):
        run(scen, -1, budget=10)
    with pytest.raises(ValueError, match="populaton"):
        run(scen, 0, budget=10, populaton=5)
    with pytest.raises(ValueError, match="population"):
        run(scen, 0, budget=10, population=1)


# ------------------------------------------------------------ generations budget
@pytest.mark.parametrize("pop", [10, 30])
def test_generations_budget_random_points_is_exact(scen, pop):
    """Random mutation points: no probes, so population + 2 x generations evaluations."""
    r = run_ga(scen, 3, generations=40, population=pop, mutation_point="random")
    assert r.generations == 40
    assert r.evaluations == pop + 2 * 40 == r.trace.shape[0]
    assert r.trace[-1] == r.best_total


def test_generations_budget_counts_the_probes(scen, monkeypatch):
    """Knowledge-based mutation: population + 2 x generations + one counted probe each."""
    calls = []
    real = HeuristicContext.solution

    def counting(self, points):
        calls.append(1)
        return real(self, points)

    monkeypatch.setattr(HeuristicContext, "solution", counting)
    r = run_ga(scen, 5, generations=60, population=12, mutation_rate=0.5)
    assert len(calls) > 0
    assert r.evaluations == 12 + 2 * 60 + len(calls) == r.trace.shape[0]
    assert np.all(np.diff(r.trace) <= 0)


def test_generations_budget_reference_ga(scen):
    r = run_reference_ga(scen, 0, generations=4, population=20)
    assert r.generations == 4 and r.evaluations == r.trace.shape[0]
    assert 20 <= r.evaluations <= 20 + 4 * 20


def test_generations_budget_validation(scen):
    for run in (run_ga, run_reference_ga):
        with pytest.raises(ValueError, match="generations"):
            run(scen, 0, generations=0)
        with pytest.raises(ValueError, match="not both"):
            run(scen, 0, budget=100, generations=5)
        with pytest.raises(ValueError, match="budget"):
            run(scen, 0)


def test_evaluation_budget_unchanged_by_generations_option(scen):
    """The evaluations mode spends its budget exactly, as before."""
    r = run_ga(scen, 1, budget=300, population=20)
    assert r.evaluations == 300


def test_solver_generations_mode(scen):
    from agents.registry import make_agent

    r = make_agent("GA", population=16).solve(scen, 2, budget=25, budget_mode="generations")
    assert r.steps == 25 and r.evaluations >= 16 + 50
    with pytest.raises(ValueError, match="budget_mode"):
        make_agent("GA").solve(scen, 2, budget=25, budget_mode="gens")
