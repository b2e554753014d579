"""Feasibility first (SPEC §2, §4, §5): constraints mode, endpoints, feasible placement,
the env's feasibility fields, and the regression pin of the paper's weighted mode."""

from __future__ import annotations

import functools
import math
import warnings

import numpy as np
import pytest
import reference as ref
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import stats

import uavpath_env as ue
from agents.ga import run_ga
from agents.runner import run_agent
from uavpath_env.envs.env import OBS_NAMES, UAVPathEnv
from uavpath_env.model import _kernels
from uavpath_env.model.cost import population_totals
from uavpath_env.model.placement import (
    band_floor,
    lift_to_band,
    place_threats,
    random_endpoints,
)
from uavpath_env.search.heuristics import HeuristicContext, apply_heuristic

PROP = settings(max_examples=60, deadline=None)


def flat(size: int = 21, cell: float = 5.0, height: float = 10.0) -> ue.Terrain:
    return ue.Terrain(np.full((size, size), height), cell_size=cell)


def scenario(**kw) -> ue.Scenario:
    base = {"terrain": flat(), "source": (10.0, 10.0, 30.0), "destination": (90.0, 90.0, 30.0)}
    base.update(kw)
    return ue.Scenario(**base)


def point_fails(s: ue.Scenario, p) -> list[str]:
    """Naive per-point tests of SPEC §4 through the independent reference."""
    rs = ref.RefScenario(
        heights=s.terrain.heights,
        cell=s.terrain.cell_size,
        source=s.source,
        destination=s.destination,
        threats=[ref.RefThreat(t.centre, t.radius, t.shape) for t in s.threats],
        d_min=s.d_min,
        d_max=s.d_max,
    )
    x, y, z = (float(v) for v in p)
    d = z - rs.h(x, y)
    out = []
    if d <= 0:
        out.append("collision")
    if ref.f2_neighbourhood_penalty(rs, x, y, z) > 0:
        out.append("3x3")
    if d > s.d_max:
        out.append("d_max")
    if any(ref.threat_penalty(t, x, y, z) > 0 for t in rs.threats):
        out.append("threat")
    return out


# ----------------------------------------------------------------------------
# the constraints field
# ----------------------------------------------------------------------------


def test_constraints_default_round_trip_and_bad_value(tmp_path):
    s = scenario(terrain=ue.Terrain.hills(21, n_hills=5, max_height=5.0, seed=1, cell_size=5.0))
    assert s.constraints == "feasibility_first"
    w = s.with_(constraints="weighted")
    for obj in (s, w):
        d = obj.to_dict()
        assert d["constraints"] == obj.constraints
        assert ue.Scenario.from_dict(d) == obj
        obj.to_file(tmp_path / "s.yaml")
        back = ue.Scenario.from_file(tmp_path / "s.yaml")
        assert back == obj and back.constraints == obj.constraints
    with pytest.raises(ValueError, match="constraints"):
        scenario(constraints="hard")
    d = s.to_dict()
    d["constraints"] = "hard"
    with pytest.raises(ValueError, match="constraints"):
        ue.Scenario.from_dict(d)


def test_total_by_mode_against_reference():
    s = scenario(threats=[ue.Threat((50.0, 50.0, 30.0), 10.0)])
    P = np.array([[10, 10, 30], [50, 50, 30], [90, 90, 30]], float)
    for mode in ("feasibility_first", "weighted"):
        sc = s.with_(constraints=mode)
        c = ue.CostModel(sc).evaluate(P)
        w = sc.weights
        assert not c.feasible and c.raw[3] > 0
        V = float(w[:4] @ c.normalized[:4])
        J = float(w[4:] @ c.normalized[4:])
        assert c.violation == pytest.approx(V, rel=1e-12) and c.objective == pytest.approx(J)
        want = float(w @ c.normalized) if mode == "weighted" else w[4] + w[5] + 1 + V
        assert c.total == pytest.approx(want, rel=1e-12)


def test_feasible_needs_the_3x3_test_not_only_the_band():
    # a single tall node beside the route: every sample is inside [d_min, d_max] above the
    # bilinear ground, but one passes within d_min of the tall node (old rule: feasible)
    H = np.full((21, 21), 10.0)
    H[11, 11] = 30.0  # at (55, 55): the route at y = 50 passes 5.1 m from its top
    t = ue.Terrain(H, cell_size=5.0)
    s = ue.Scenario(
        terrain=t, source=(5.0, 50.0, 31.0), destination=(95.0, 50.0, 31.0), n_samples=91, d_min=6.0
    )
    P = np.array([s.source, s.destination])
    det = ue.CostModel(s).evaluate_detailed(P)
    d = det.clearance
    assert np.all((d >= s.d_min) & (d <= s.d_max))  # the old definition's test
    assert det.cost.raw[1] > 0 and not det.cost.feasible  # the 3 x 3 test fails
    rs_fail = [point_fails(s, q) for q in det.samples]
    assert any("3x3" in f for f in rs_fail)


def test_batch_carries_violation_objective_feasible():
    s = scenario(threats=[ue.Threat((50.0, 50.0, 30.0), 10.0)])
    rng = np.random.default_rng(0)
    paths = [ue.initial_path(s, 5, rng) for _ in range(20)]
    paths.append(np.array([s.source, s.destination]))
    m = ue.CostModel(s)
    b = m.evaluate_batch(paths)
    for i, p in enumerate(paths):
        c = m.evaluate(p)
        assert b[i].violation == c.violation and b[i].objective == c.objective
        assert b[i].feasible == c.feasible and b[i].total == c.total
        assert c.as_dict()["violation"] == c.violation
    assert b.feasible.any() and not b.feasible.all()


def test_population_totals_against_naive():
    rng = np.random.default_rng(1)
    raw = rng.uniform(0, 5, (30, 6))
    raw[rng.random((30, 6)) < 0.3] = 0.0
    feas = rng.random(30) < 0.4
    w = rng.uniform(0, 1, 6)
    pn = ref.population_normalized(raw)
    want_w = [sum(w[q] * pn[i, q] for q in range(6)) for i in range(30)]
    want_ff = [
        w[4] * pn[i, 4] + w[5] * pn[i, 5]
        if feas[i]
        else w[4] + w[5] + 1 + sum(w[q] * pn[i, q] for q in range(4))
        for i in range(30)
    ]
    np.testing.assert_allclose(population_totals(raw, feas, w, "weighted"), want_w, rtol=1e-12)
    np.testing.assert_allclose(
        population_totals(raw, feas, w, "feasibility_first"), want_ff, rtol=1e-12
    )
    with pytest.raises(ValueError, match="constraints"):
        population_totals(raw, feas, w, "hard")


# ----------------------------------------------------------------------------
# endpoints and weights
# ----------------------------------------------------------------------------


def test_endpoint_below_ground_is_an_error():
    with pytest.raises(ValueError, match="source is below the ground"):
        scenario(source=(10.0, 10.0, 9.0))
    with pytest.raises(ValueError, match="destination is below the ground"):
        scenario(destination=(90.0, 90.0, 0.0))


@pytest.mark.parametrize(
    "kw, which, test",
    [
        ({"source": (10.0, 10.0, 12.0)}, "source", "3 x 3"),
        ({"destination": (90.0, 90.0, 60.0)}, "destination", "above d_max"),
        ({"threats": [ue.Threat((10.0, 12.0, 0.0), 5.0, shape="cylinder")]}, "source", "threat"),
    ],
)
def test_endpoint_failing_its_sample_tests_warns(kw, which, test):
    with pytest.warns(UserWarning, match=f"{which} fails.*{test}"):
        s = scenario(**kw)
    assert any(test in f for f in s.endpoint_tests()[which])


def test_passing_endpoints_build_quietly():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        s = scenario()
    assert s.endpoint_tests() == {"source": [], "destination": []}


@pytest.mark.parametrize(
    "weights, text",
    [
        ((0.2, 0.2, 0.2, 0.2, 0.0, 0.0), "w5 = w6 = 0"),
        ((0.2, 0.0, 0.2, 0.2, 0.2, 0.0), "w2 = 0"),
        ((0.0, 0.0, 0.0, 0.0, 1.0, 0.0), "every constraint weight"),
    ],
)
def test_weights_warn_in_feasibility_first_only(weights, text):
    with pytest.warns(UserWarning, match=text):
        scenario(weights=weights)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        scenario(weights=weights, constraints="weighted")


def test_source_equal_destination_and_sample_limit():
    with pytest.raises(ValueError, match="source and destination must differ"):
        scenario(destination=(10.0, 10.0, 30.0))
    with pytest.raises(ValueError, match="n_samples must be <= 10,000"):
        scenario(n_samples=10_001)


@PROP
@given(
    seed=st.integers(0, 2**32 - 1),
    kind=st.sampled_from(["smooth", "rough"]),
    d_min=st.floats(1.0, 20.0),
    span=st.floats(2.0, 60.0),
)
def test_random_endpoints_pass_their_tests(seed, kind, d_min, span):
    rng = np.random.default_rng(seed)
    t = (
        ue.Terrain.hills(40, n_hills=20, max_height=60.0, seed=seed % 1000)
        if kind == "smooth"
        else ue.Terrain.diamond_square(33, 0.9, 80.0, seed=seed % 1000)
    )
    src, dst = random_endpoints(t, rng, d_min, d_min + span)
    s = ue.Scenario(terrain=t, source=src, destination=dst, d_min=d_min, d_max=d_min + span)
    for p in (src, dst):
        fails = point_fails(s, p)
        # only on a slope steeper than the band allows may the 3 x 3 test still fail
        steep = band_floor(t, d_min, p[0], p[1]) > float(t.height(p[0], p[1])) + d_min + span
        assert not fails or (steep and fails == ["3x3"]), fails
    # threats placed across the route never cover an endpoint
    for th in place_threats(s, 3, rng, shape="sphere" if seed % 2 else "cylinder"):
        s2 = s.with_(threats=[th])
        assert "threat" not in point_fails(s2, src) + point_fails(s2, dst)


def test_xy_clearance_endpoint_is_lifted_to_pass_the_3x3_test():
    H = np.zeros((11, 11))
    H[5, 6] = 8.0  # a spike one node east of the endpoint
    t = ue.Terrain(H, cell_size=2.0)
    d = {"terrain": {"file": "unused"}, "name": "x"}
    z = lift_to_band(t, 5.0, 40.0, 10.0, 10.0, 5.0)
    assert z > 5.0 and not point_fails(
        ue.Scenario(terrain=t, source=(10.0, 10.0, z), destination=(0.0, 0.0, 20.0)), (10, 10, z)
    )
    from uavpath_env.model.scenario_io import endpoint_from_spec

    p = endpoint_from_spec({"xy": [10.0, 10.0], "clearance": 5.0}, t, "source", "here", 5.0)
    assert p[2] == pytest.approx(z) and d


@pytest.mark.parametrize("name", ["benchmark", "christmas", "train", "validation", "test"])
def test_shipped_endpoints_pass(name):
    with warnings.catch_warnings():
        warnings.simplefilter("error", UserWarning)
        sset = ue.load_scenario_set(ue.data_path("scenarios", f"{name}.yaml"))
    for s in sset:
        assert s.endpoint_tests() == {"source": [], "destination": []}, s.name
        for p in (s.source, s.destination):
            assert point_fails(s, p) == [], (s.name, p)


# ----------------------------------------------------------------------------
# placement "in a feasible region" (§5.1.3) under feasibility_first
# ----------------------------------------------------------------------------


@functools.cache
def _threat_scenario(mode: str) -> ue.Scenario:
    t = ue.Terrain.diamond_square(48, 0.7, 50.0, seed=5)
    s = ue.random_scenario(
        np.random.default_rng(3), size=48, kind="rough", n_threats=2, threat_shape="cylinder"
    )
    s = s.with_(terrain=t, threats=list(s.threats) + [ue.Threat((20.0, 25.0, 40.0), 8.0)])
    return s.with_(constraints=mode)


@PROP
@given(seed=st.integers(0, 2**32 - 1), action=st.integers(0, 11), n=st.integers(3, 12))
def test_new_points_avoid_threats_and_pass_the_clearance_test(seed, action, n):
    s = _threat_scenario("feasibility_first")
    ctx = HeuristicContext(s)
    sol = ctx.solution(ue.initial_path(s, n, np.random.default_rng(seed)))
    pts, move = apply_heuristic(action, sol, ctx, np.random.default_rng(seed + 1))
    if move.op in ("update", "insert"):
        q = pts[move.index]
        fails = point_fails(s, q)
        # the extent's border may stop a push out of a threat; a slope steeper than the
        # band may leave the 3 x 3 test failing (the band's top is kept, SPEC §6)
        x, y = q[0], q[1]
        steep = band_floor(s.terrain, s.d_min, x, y) > float(s.terrain.height(x, y)) + s.d_max
        border = x in (0.0, s.terrain.x_max) or y in (0.0, s.terrain.y_max)
        assert (
            not fails
            or (steep and set(fails) <= {"3x3"})
            or (border and set(fails) <= {"threat", "3x3"})
        ), (q, fails)


@PROP
@given(seed=st.integers(0, 2**32 - 1), action=st.integers(0, 11), n=st.integers(3, 12))
def test_placement_draws_the_same_numbers_in_both_modes(seed, action, n):
    states = []
    for mode in ("feasibility_first", "weighted"):
        s = _threat_scenario(mode)
        ctx = HeuristicContext(s)
        # a feasible-looking penalty is never all zero here: the path is random
        sol = ctx.solution(
            ue.initial_path(s.with_(constraints="weighted"), n, np.random.default_rng(seed))
        )
        if mode == "feasibility_first" and not sol.segment_cost.any():
            return
        rng = np.random.default_rng(seed + 1)
        apply_heuristic(action, sol, ctx, rng)
        states.append(rng.bit_generator.state["state"]["state"])
    assert states[0] == states[1]


def test_knowledge_based_point_is_drawn_uniformly_when_every_point_costs_zero():
    # a feasible path with w6 = 0: every §5 cost is 0 in feasibility_first
    s = scenario(n_samples=60)
    P = np.array([[10, 10, 30], [30, 30, 30], [50, 50, 30], [70, 70, 30], [90, 90, 30]], float)
    ctx = HeuristicContext(s)
    sol = ctx.solution(P)
    assert sol.cost.feasible and not sol.segment_cost.any()
    counts = np.zeros(5, int)
    for seed in range(600):
        rng = np.random.default_rng(seed)
        _, move = apply_heuristic(2, sol, ctx, rng)  # K3: knowledge-based delete
        counts[move.index] += 1
        # exactly one integer draw: the same position a random delete's stream gives
        pos = int(np.random.default_rng(seed).integers(1, 4))
        assert move.index == pos
    assert counts[0] == counts[4] == 0
    assert stats.chisquare(counts[1:4]).pvalue > 1e-3
    # the paper's rule in weighted mode: the first point on ties, no draw
    w = HeuristicContext(s.with_(constraints="weighted"))
    wsol = w.solution(P)
    rng = np.random.default_rng(0)
    before = rng.bit_generator.state
    _, move = apply_heuristic(2, wsol, w, rng)
    assert move.index == 1 and rng.bit_generator.state == before


def test_penalty_is_violation_first_then_line_of_sight():
    s = scenario(
        weights=(0.3, 0.1, 0.3, 0.15, 0.1, 0.05),
        observer=(50.0, 50.0, 11.0),
        threats=[ue.Threat((50.0, 20.0, 30.0), 20.0)],
    )
    m = ue.CostModel(s)
    bad = m.evaluate_detailed(np.array([s.source, (50, 20, 30), s.destination]))
    assert not bad.cost.feasible
    np.testing.assert_allclose(
        bad.sample_penalty, bad.sample_terms[:, :4] @ s.weights[:4], rtol=1e-12, atol=1e-15
    )
    good = m.evaluate_detailed(np.array([s.source, s.destination]))
    assert good.cost.feasible
    np.testing.assert_allclose(
        good.sample_penalty, good.sample_terms[:, 5] * s.weights[5], rtol=1e-12, atol=1e-15
    )


def test_initial_path_is_sorted_and_repaired_only_in_feasibility_first():
    s = _threat_scenario("feasibility_first")
    plain = s.with_(threats=[])  # nothing to push the points off: the order shows
    for seed in range(20):
        P = ue.initial_path(plain, 9, np.random.default_rng(seed))
        d = s.destination[:2] - s.source[:2]
        proj = (P[1:-1, :2] - s.source[:2]) @ d
        assert np.all(np.diff(proj) >= -1e-9)
        for q in P[1:-1]:
            assert point_fails(plain, q) in ([], ["3x3"])  # only a steep slope can fail
        P = ue.initial_path(s, 9, np.random.default_rng(seed))
        for q in P[1:-1]:
            x, y = q[0], q[1]
            border = x in (0.0, s.terrain.x_max) or y in (0.0, s.terrain.y_max)
            assert "threat" not in point_fails(s, q) or border
        # the same draws as the paper's rule: the generator ends in the same state
        a, b = np.random.default_rng(seed), np.random.default_rng(seed)
        ue.initial_path(s, 9, a)
        W = ue.initial_path(s.with_(constraints="weighted"), 9, b)
        assert a.bit_generator.state == b.bit_generator.state
        np.testing.assert_array_equal(
            W, ue.initial_path(s, 9, np.random.default_rng(seed), repair=False)
        )


# ----------------------------------------------------------------------------
# env, runs and the GA
# ----------------------------------------------------------------------------


def test_env_observation_and_info_carry_feasibility():
    env = UAVPathEnv("C-rough", budget=400)
    obs, info = env.reset(seed=2)
    for k in ("violation", "objective", "feasible", "best_feasible", "evals_to_feasible"):
        assert k in info
    i_v, i_bv, i_bf = (
        OBS_NAMES.index(n) for n in ("current_violation", "best_violation", "best_feasible")
    )
    scale = float(np.sum(env.scenario.weights[:4]))
    jmax = env.scenario.objective_bound
    total_reward = 0.0
    trunc = False
    while not trunc:
        obs, r, _, trunc, info = env.step(int(env.np_random.integers(12)))
        total_reward += r
        assert obs[i_v] == np.float32(min(info["violation"] / scale, 1.0))
        assert obs[i_bv] == np.float32(min(env.best.cost.violation / scale, 1.0))
        assert obs[i_bf] == float(env.best.cost.feasible)
        assert info["best_feasible"] == env.best.cost.feasible
    # evals_to_feasible: the first evaluation whose best total is <= J_max (SPEC §4 ranges)
    trace = np.asarray(env.trace)
    hit = np.flatnonzero(trace <= jmax)
    assert info["evals_to_feasible"] == (int(hit[0]) + 1 if hit.size else None)
    assert hit.size and np.all(trace[hit[0] :] <= jmax)
    # the reward tracks the best total
    assert total_reward == pytest.approx((env.initial_cost - env.best_cost) / env.initial_cost)


def test_lookahead_counts_evals_to_feasible_at_the_candidate():
    for seed in range(4):
        r = run_agent("GR-AM", "D-rough", seed, budget=600)
        jmax = ue.benchmark_scenarios().get("D-rough").objective_bound
        hit = np.flatnonzero(r.trace <= jmax)
        assert r.evals_to_feasible == int(hit[0]) + 1


def test_ga_evals_to_feasible_matches_its_trace():
    for seed in range(3):
        r = run_ga("C-rough", seed, budget=800)
        jmax = ue.benchmark_scenarios().get("C-rough").objective_bound
        hit = np.flatnonzero(r.trace <= jmax)
        assert r.evals_to_feasible == (int(hit[0]) + 1 if hit.size else None)


def test_ablation_switches_change_only_what_they_name():
    s = _threat_scenario("feasibility_first")
    a = UAVPathEnv(s, budget=200, feasible_moves=False, feasible_start=False)
    b = UAVPathEnv(s.with_(constraints="weighted"), budget=200)
    a.reset(seed=4)
    b.reset(seed=4)
    np.testing.assert_array_equal(a.current.points, b.current.points)  # the paper's start
    for t in range(150):
        act = (t * 5) % 12
        _, _, _, _, ia = a.step(act)
        _, _, _, _, ib = b.step(act)
        if ia["op"] in ("update", "insert") and ia["accepted"] and ib["accepted"]:
            break
    with pytest.raises(ValueError, match="feasible_moves"):
        UAVPathEnv(s, feasible_moves="yes")


# ----------------------------------------------------------------------------
# the regression pin: the paper's weighted mode is what it was before feasibility first
# ----------------------------------------------------------------------------

#: Verified before the feasibility-first change (commit b8b8a2a) and against the
#: independent reference cost model below: SR-IE on A-smooth, seed 0, 200 evaluations.
PIN_SR_IE = 0.008149295611949204
PIN_POINTS = [
    [8.0, 10.0, 43.375712869263225],
    [38.83806783423527, 63.81348791409963, 56.262758228326774],
    [42.82453706169266, 64.5590308454868, 44.604216675879044],
    [55.41430623116534, 74.75973969495236, 64.40297079695266],
    [118.0, 120.0, 45.632366645907275],
]


@pytest.mark.slow  # heavy end-to-end; kept out of make test's 10-minute budget
def test_regression_pin_weighted_mode():
    s = ue.benchmark_scenarios().get("A-smooth").with_(constraints="weighted")
    r = run_agent("SR-IE", s, seed=0, budget=200)
    assert r.best_total == PIN_SR_IE
    np.testing.assert_array_equal(r.best_points, np.array(PIN_POINTS))
    rs = ref.RefScenario(
        heights=s.terrain.heights,
        cell=s.terrain.cell_size,
        source=s.source,
        destination=s.destination,
        threats=[ref.RefThreat(t.centre, t.radius, t.shape) for t in s.threats],
        d_min=s.d_min,
        d_max=s.d_max,
        theta_min=s.theta_min,
        m=s.n_samples,
        weights=np.asarray(s.weights),
        constraints="weighted",
    )
    assert ref.evaluate(rs, np.array(PIN_POINTS)).total == pytest.approx(PIN_SR_IE, rel=1e-9)
    assert math.isfinite(PIN_SR_IE)


def test_kernel_modes_are_the_documented_codes():
    assert (_kernels.MODE_WEIGHTED, _kernels.MODE_FEASIBILITY_FIRST) == (0, 1)
    assert ue.CostModel(scenario()).mode == _kernels.MODE_FEASIBILITY_FIRST
