"""The search model (CostModel margins): a search's own margins, and the n_max rule."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_constraint_samples import _certified_case, ff_case

import uavpath_env as ue
from agents import make_agent
from uavpath_env.model import rules
from uavpath_env.model.cost import SearchMargins

PROP = settings(max_examples=40, deadline=None)
NS = [2, 3, 4, 5, 7, 10]


# ----------------------------------------------------------------------------
# the search model against the scenario's cost
# ----------------------------------------------------------------------------


@PROP
@given(seed=st.integers(0, 2**32 - 1), n=st.sampled_from(NS), res=st.sampled_from([0.5, 1.0, 3]))
def test_search_feasible_is_feasible_and_never_cheaper(seed, n, res):
    """Margins only add constraints: the search total bounds the scenario's from above."""
    sc, _, _, P = ff_case(seed, n, res_factor=res)
    plain = ue.CostModel(sc).evaluate(P)
    search = ue.search_model(sc).evaluate(P)
    if search.feasible:
        assert plain.feasible and search.total == plain.total  # J is the same
    assert search.total >= plain.total - 1e-15
    assert search.violation >= plain.violation - 1e-15
    assert search.constraint_samples == plain.constraint_samples
    np.testing.assert_array_equal(search.raw[[2, 4, 5]], plain.raw[[2, 4, 5]])


def test_margins_of_nothing_are_the_scenario_cost():
    sc, _, _, P = ff_case(5, 6)
    zero = SearchMargins(share=0.0)
    a = ue.CostModel(sc, margins=zero).evaluate(P)
    b = ue.CostModel(sc).evaluate(P)
    assert a.total == b.total and np.array_equal(a.raw, b.raw)


def test_weighted_scenarios_take_no_margins():
    sc, _, _, P = ff_case(6, 6)
    w = sc.with_(constraints="weighted")
    assert not ue.search_model(w).margins and ue.search_model(w).search_margin == 0.0
    assert ue.search_model(w).evaluate(P).total == ue.CostModel(w).evaluate(P).total


def test_search_margin_is_half_a_spacing_plus_half_the_flown_spacing():
    s = ue.default_scenario().with_(resolution=2.0)
    m = ue.search_model(s)
    assert m.margins and m.search_margin == pytest.approx(2.0 * (0.5 + 0.5 / 8))


def test_a_threat_grazed_by_the_scenario_is_violated_by_the_search():
    """A straight path 0.3 m off a cylinder: feasible, and not search-feasible."""
    H = np.zeros((41, 101))
    t = ue.Terrain(H, cell_size=1.0)
    threat = ue.Threat(centre=(50.0, 30.3, 0.0), radius=10.0, shape="cylinder")
    s = ue.Scenario(
        terrain=t, source=(5.0, 20.0, 20.0), destination=(95.0, 20.0, 20.0), threats=[threat]
    )
    P = np.array([(5.0, 20.0, 20.0), (50.0, 20.0, 20.0), (95.0, 20.0, 20.0)])
    assert ue.CostModel(s).evaluate(P).feasible
    assert not ue.search_model(s).evaluate(P).feasible
    f = ue.CostModel(s).flown_check(P)
    assert f.certified == (f.min_threat_margin >= f.resolution / 2)
    Q = P.copy()
    Q[1, 1] = 19.0  # a metre further off: the search calls it feasible, and it is certified
    assert ue.search_model(s).evaluate(Q).feasible
    assert ue.CostModel(s).flown_check(Q).certified


@pytest.mark.parametrize("agent", ["GR-AM", "CMA-ES", "GA"])
def test_what_the_search_calls_feasible_is_certified(agent):
    """The agents search with margins: their feasible paths keep every constraint as flown."""
    good = feas = 0
    for seed in range(6):
        s, _ = _certified_case(2 * seed)  # gentle terrain, two threats
        r = make_agent(agent).solve(s, seed, budget=600)
        if ue.search_model(s).evaluate(r.best_points).feasible:
            feas += 1
            good += ue.CostModel(s).flown_check(r.best_points).certified
    assert feas >= 4 and good == feas


def test_the_env_can_search_without_margins():
    from uavpath_env.envs.env import UAVPathEnv

    plain = UAVPathEnv(budget=50, search_margins=False)
    plain.reset(seed=0)
    assert not plain.context.model.margins
    assert plain.current_cost == ue.CostModel(plain.scenario).evaluate(plain.current.points).total
    withm = UAVPathEnv(budget=50)
    withm.reset(seed=0)
    assert withm.context.model.margins
    with pytest.raises(ValueError, match="search_margins"):
        UAVPathEnv(search_margins="yes")


# ----------------------------------------------------------------------------
# n_max: "auto"
# ----------------------------------------------------------------------------


def _naive_demand(s: ue.Scenario) -> int:
    """Douglas–Peucker written recursively, straight from the rule's text."""
    t = s.terrain
    a, b = s.source, s.destination
    L = math.hypot(b[0] - a[0], b[1] - a[1])
    N = max(2, math.ceil(L / t.cell_size) + 1)
    pts = []
    for i in range(N):
        u = i / (N - 1)
        x, y = a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1])
        c = float(t.height(x, y)) + 0.5 * (s.d_min + s.d_max)
        pts.append((u * L, c))
    pts[0] = (0.0, float(a[2]))
    pts[-1] = (L, float(b[2]))
    tol = 0.25 * (s.d_max - s.d_min)

    def dp(lo: int, hi: int) -> int:
        if hi <= lo + 1:
            return 0
        (s0, c0), (s1, c1) = pts[lo], pts[hi]
        worst, at = -1.0, -1
        for i in range(lo + 1, hi):
            si, ci = pts[i]
            e = abs(ci - (c0 + (si - s0) / (s1 - s0) * (c1 - c0)))
            if e > worst:
                worst, at = e, i
        if worst <= tol:
            return 0
        return 1 + dp(lo, at) + dp(at, hi)

    return 2 + dp(0, N - 1)


@pytest.mark.parametrize("name", ["A-smooth", "C-rough"])
def test_route_demand_against_a_naive_douglas_peucker(name):
    s = ue.benchmark_scenarios().get(name)
    V = rules.route_demand(s.terrain, s.source, s.destination, s.d_min, s.d_max)
    assert V == _naive_demand(s)
    narrow = s.with_(d_max=s.d_min + 6.0)
    assert rules.route_demand(
        narrow.terrain, narrow.source, narrow.destination, narrow.d_min, narrow.d_max
    ) == _naive_demand(narrow)


def test_auto_n_max_grows_with_relief_against_the_band():
    base = ue.benchmark_scenarios().get("C-rough")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        wide = base.with_(n_max="auto")
        narrow = base.with_(n_max="auto", d_max=base.d_min + 4.0)
    assert wide.n_max_auto and isinstance(wide.n_max, int) and wide.n_max >= 15
    assert narrow.n_max > wide.n_max
    assert narrow.n_samples >= 3 * narrow.n_max  # the model samples keep up
    flat = ue.Terrain(np.zeros((50, 400)), cell_size=10.0)
    s = ue.Scenario(
        terrain=flat, source=(10.0, 10.0, 30.0), destination=(3900.0, 480.0, 30.0), n_max="auto"
    )
    assert s.n_max == 15  # a flat route needs 2 points: the floor
    high = flat.heights.copy()
    high[:, ::8] = 300.0  # ridges far above the band every 80 m
    r = ue.Scenario(
        terrain=ue.Terrain(high, cell_size=10.0),
        source=(10.0, 10.0, 340.0),
        destination=(3900.0, 480.0, 340.0),
        n_max="auto",
        d_min=5.0,
        d_max=60.0,
    )
    assert r.n_max > 50 and r.n_samples >= 3 * r.n_max


def test_auto_n_max_round_trips_and_follows_changes(tmp_path):
    s = ue.benchmark_scenarios().get("D-rough").with_(n_max="auto")
    d = s.to_dict()
    assert d["n_max"] == "auto"
    back = ue.Scenario.from_dict(d)
    assert back.n_max == s.n_max and back.n_max_auto
    p = tmp_path / "s.yaml"
    s.to_file(p)
    assert ue.Scenario.from_file(p).n_max == s.n_max
    # an explicit value replaces the rule; the rule follows a narrower band
    assert not s.with_(n_max=20).n_max_auto and s.with_(n_max=20).n_max == 20
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        assert s.with_(d_max=s.d_min + 3.0).n_max >= s.n_max
    # the initial control points scale with an auto n_max (at least n_max / 3)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        big = s.with_(d_max=s.d_min + 2.0)
    assert big.n_max > 21 and rules.hyper_heuristic_control_points(big) >= math.ceil(big.n_max / 3)
    assert rules.ga_control_points(ue.benchmark_scenarios().get("D-rough")) == 8  # the paper's


@pytest.mark.parametrize("bad", ["automatic", "", 2.5, -3, 10**6])
def test_bad_n_max_names_the_field(bad):
    with pytest.raises(ValueError, match="n_max"):
        ue.default_scenario().with_(n_max=bad)


def test_the_planner_loads_scenarios_with_auto_n_max(tmp_path):
    p = tmp_path / "s.yaml"
    ue.default_scenario().with_(name="x").to_file(p)
    text = p.read_text().replace("n_max: 15\n", "")
    p.write_text(text)
    assert ue.Scenario.from_file(p).n_max == 15  # the SPEC default
    s = ue.Scenario.from_file(p, defaults={"n_max": "auto"})
    assert s.n_max_auto
    p.write_text(text + "n_max: 9\n")
    assert ue.Scenario.from_file(p, defaults={"n_max": "auto"}).n_max == 9  # the file wins
