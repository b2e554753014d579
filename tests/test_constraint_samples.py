"""Constraint samples and the flown check (SPEC §4) against the naive reference, and properties.

The reference (tests/reference.py) decides the speed bound on exact rationals
and evaluates the curve with the Cox–de Boor recursion, sample by sample; the
library uses integer overlap tests and per-span polynomials in compiled code.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import reference as ref
import tifffile
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.interpolate import BSpline
from test_cost import TOL, assert_cost_matches, make_pair, random_case

import uavpath_env as ue
from uavpath_env.model.paths import degree, knot_vector
from uavpath_env.search.heuristics import HeuristicContext

PROP = settings(max_examples=40, deadline=None)
NS = [2, 3, 4, 5, 7, 10]


def ff_case(seed: int, n: int, *, res_factor: float = 1.0, m: int | None = None, border=False):
    """A random case of test_cost in feasibility_first, at ``res_factor`` cells."""
    params, P = random_case(seed, n, border=border, m=m)
    params["constraints"] = "feasibility_first"
    sc, rs = make_pair(params)
    res = res_factor * params["cell"]
    return sc.with_(resolution=res), _ref_with(rs, res), params, P


def _ref_with(rs: ref.RefScenario, res: float) -> ref.RefScenario:
    rs.resolution = res
    return rs


def _near_tie(sc: ue.Scenario, pts: np.ndarray) -> bool:
    """Whether a sample sits within 1e-9 of a rounding tie of SPEC §4's f2 neighbourhood.

    There ``round(x / cell)`` depends on the last bit of ``x``, which two
    correct evaluations of the same B-spline need not share.
    """
    f = np.asarray(pts)[:, :2] / sc.terrain.cell_size
    return bool(np.any(np.abs(np.abs(f - np.floor(f)) - 0.5) < 1e-9))


# ----------------------------------------------------------------------------
# the reference, sample by sample
# ----------------------------------------------------------------------------


@pytest.mark.parametrize("res_factor", [1.0, 0.37, 2.5])
@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("n", NS)
def test_cost_matches_reference(n, seed, res_factor):
    sc, rs, _, P = ff_case(60_000 + 100 * n + seed, n, res_factor=res_factor)
    r = ref.evaluate(rs, P)
    c = ue.CostModel(sc).evaluate(P)
    assert c.constraint_samples == len(r.samples)
    assert_cost_matches(c, r)


@PROP
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.sampled_from(NS),
    border=st.booleans(),
    res_factor=st.sampled_from([0.5, 1.0, 3.0]),
)
def test_cost_matches_reference_property(seed, n, border, res_factor):
    sc, rs, params, P = ff_case(seed, n, res_factor=res_factor, border=border)
    r = ref.evaluate(rs, P)
    assume(not _near_tie(sc, r.samples))
    assert_cost_matches(ue.CostModel(sc).evaluate(P), r)


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("n", NS)
def test_detail_matches_reference(n, seed):
    sc, rs, params, P = ff_case(61_000 + 100 * n + seed, n, res_factor=0.8)
    cm = ue.CostModel(sc)
    d = cm.evaluate_detailed(P)
    r = ref.evaluate(rs, P)
    M = d.cost.constraint_samples
    assert d.samples.shape == (M, 3) and len(r.samples) == M
    np.testing.assert_allclose(d.samples, r.samples, **TOL)
    np.testing.assert_allclose(d.clearance, r.clearance, **TOL)
    np.testing.assert_allclose(d.sample_terms, r.sample_terms, **TOL)
    np.testing.assert_allclose(d.sample_penalty, r.sample_penalty, **TOL)
    np.testing.assert_allclose(d.segment_cost, r.segment_cost, **TOL)
    np.testing.assert_allclose(d.point_cost, r.point_cost, **TOL)
    # the per-sample shares add up to the normalized terms 1, 2, 3, 4, 6
    cols = [0, 1, 2, 3, 5]
    np.testing.assert_allclose(d.sample_terms.sum(axis=0)[cols], d.cost.normalized[cols], **TOL)
    # the Solution the heuristics see holds the same segment costs
    sol = HeuristicContext(sc, cm).solution(P)
    np.testing.assert_array_equal(sol.segment_cost, d.segment_cost)


def test_caps_bind_as_spec_says():
    """A resolution far below the curve's speed: every interval reaches K; M = 1 + (m - 1) K."""
    for m in (2, 5, 5001):
        params, P = random_case(62_000 + m, 4, m=m)
        params["constraints"] = "feasibility_first"
        sc, rs = make_pair(params)
        sc = sc.with_(resolution=1e-6)
        K = ref.cap(m)
        assert K == (1024 if m < 200 else 40)
        c = ue.CostModel(sc).evaluate(P)
        ks = ref.steps(P, m, 1e-6, K)
        assert all(k == K for k in ks)
        assert c.constraint_samples == 1 + (m - 1) * K
        if m <= 5:
            assert_cost_matches(c, ref.evaluate(_ref_with(rs, 1e-6), P))
        assert not ue.CostModel(sc).flown_check(P).certified  # a capped check never certifies


def test_bulging_interval_short_chord_long_arc():
    """Source and destination 2 m apart, the curve out 60 m and back: samples follow the arc."""
    H = np.zeros((81, 81))
    t = ue.Terrain(H, cell_size=1.0)
    s = ue.Scenario(
        terrain=t, source=(10.0, 40.0, 20.0), destination=(12.0, 40.0, 20.0), n_samples=5
    )
    P = np.array([(10, 40, 20), (70, 10, 20), (70, 70, 20), (12, 40, 20)], float)
    cm = ue.CostModel(s)
    d = cm.evaluate_detailed(P)
    assert s.m0 == 5  # the straight route is 2 m: M0 = max(m, 1 + 2)
    assert d.cost.constraint_samples > 100  # the arc is about 150 m
    arcs = _arc_lengths(P, d.u)
    assert arcs.max() <= s.resolution * (1 + 1e-9)
    # the model's 5 samples are up to 60 m apart; the length is that of the arc
    gaps = np.linalg.norm(np.diff(d.model_samples, axis=0), axis=1)
    assert gaps.max() > 30
    assert d.cost.raw[4] == pytest.approx(arcs.sum(), rel=1e-3)
    rs = ref.RefScenario(
        heights=H,
        cell=1.0,
        source=np.array(s.source),
        destination=np.array(s.destination),
        m=5,
    )
    assert_cost_matches(d.cost, ref.evaluate(rs, P))


def _arc_lengths(P: np.ndarray, u: np.ndarray, sub: int = 64) -> np.ndarray:
    """Arc length of the curve between consecutive parameters ``u`` (dense polyline, scipy)."""
    n = P.shape[0]
    spl = BSpline(np.asarray(knot_vector(n)), P, degree(n))
    out = np.empty(len(u) - 1)
    for i in range(len(u) - 1):
        c = spl(np.linspace(u[i], u[i + 1], sub + 1))
        out[i] = np.linalg.norm(np.diff(c, axis=0), axis=1).sum()
    return out


# ----------------------------------------------------------------------------
# properties
# ----------------------------------------------------------------------------


@PROP
@given(seed=st.integers(0, 2**32 - 1), n=st.sampled_from(NS), res=st.floats(0.05, 20.0))
def test_constraint_samples_contain_the_model_samples(seed, n, res):
    sc, _, params, P = ff_case(seed, n)
    sc = sc.with_(resolution=res)
    d = ue.CostModel(sc).evaluate_detailed(P)
    m = sc.n_samples
    assert d.model_index.shape == (m,) and d.model_index[0] == 0
    assert d.model_index[-1] == d.cost.constraint_samples - 1
    assert np.all(np.diff(d.model_index) >= 1)
    np.testing.assert_array_equal(d.u[d.model_index], np.arange(m) / (m - 1))
    np.testing.assert_allclose(d.model_samples, ue.curve(P, m), rtol=1e-12, atol=1e-9)
    assert np.all(np.diff(d.u) > 0)


@PROP
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.sampled_from(NS),
    res=st.floats(0.05, 20.0),
    shrink=st.floats(0.01, 1.0),
)
def test_M_never_decreases_as_the_resolution_shrinks(seed, n, res, shrink):
    sc, _, _, P = ff_case(seed, n)
    a = ue.CostModel(sc.with_(resolution=res)).evaluate(P).constraint_samples
    b = ue.CostModel(sc.with_(resolution=res * shrink)).evaluate(P).constraint_samples
    assert b >= a >= sc.n_samples


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n=st.sampled_from(NS), res=st.floats(0.2, 10.0))
def test_no_arc_between_constraint_samples_exceeds_the_resolution(seed, n, res):
    sc, _, _, P = ff_case(seed, n)
    sc = sc.with_(resolution=res)
    d = ue.CostModel(sc).evaluate_detailed(P)
    K = ref.cap(sc.n_samples)
    capped = any(k >= K for k in ref.steps(P, sc.n_samples, res, K))
    assume(not capped)
    assert _arc_lengths(P, d.u, sub=16).max() <= res * (1 + 1e-9)


def _model_violations(sc: ue.Scenario, P: np.ndarray) -> np.ndarray:
    """(m, 3) bool: C1, C2 (3 x 3 or d_max), C4 at each model sample (the weighted model's)."""
    d = ue.CostModel(sc.with_(constraints="weighted")).evaluate_detailed(P)
    pen = d.sample_terms
    return np.column_stack([pen[:, 0] > 0, pen[:, 1] > 0, pen[:, 3] > 0])


@PROP
@given(seed=st.integers(0, 2**32 - 1), n=st.sampled_from(NS), res=st.floats(0.05, 30.0))
def test_a_violation_at_a_model_sample_stays_at_every_resolution(seed, n, res):
    sc, _, _, P = ff_case(seed, n)
    sc = sc.with_(resolution=res)
    bad = _model_violations(sc, P)
    d = ue.CostModel(sc).evaluate_detailed(P)
    rows = d.sample_terms[d.model_index]
    got = np.column_stack([rows[:, 0] > 0, rows[:, 1] > 0, rows[:, 3] > 0])
    assert np.all(got[bad])
    if bad.any():
        assert not d.cost.feasible and d.cost.violation > 0


@PROP
@given(seed=st.integers(0, 2**32 - 1), n=st.sampled_from(NS), res=st.floats(0.1, 10.0))
def test_M0_depends_on_the_scenario_only(seed, n, res):
    sc, _, params, P = ff_case(seed, n)
    sc = sc.with_(resolution=res)
    L0 = float(np.linalg.norm(sc.destination - sc.source))
    assert sc.m0 == max(sc.n_samples, 1 + math.ceil(L0 / res - 1e-9))
    cm = ue.CostModel(sc)
    other = random_case(seed + 1, 7)[1]
    other[0], other[-1] = P[0], P[-1]
    for Q in (P, other):
        c = cm.evaluate(Q)
        # n1 = f1 / M0 whatever the path's own M
        assert c.normalized[0] * sc.m0 == pytest.approx(c.raw[0], rel=1e-12, abs=1e-12)
    assert sc.with_(constraints="weighted").m0 == sc.n_samples


@PROP
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.sampled_from(NS),
    grow=st.floats(1.0, 3.0),
    cyl=st.booleans(),
)
def test_V_never_decreases_when_a_sample_violation_grows(seed, n, grow, cyl):
    """A threat's radius grows: every sample's f4 summand grows, and so does V."""
    sc, _, params, P = ff_case(seed, n)
    mid = 0.5 * (sc.source + sc.destination)
    r = 0.3 * float(np.linalg.norm(sc.destination - sc.source)) + 0.5
    shape = "cylinder" if cyl else "sphere"
    th = ue.Threat(centre=tuple(mid), radius=r, shape=shape)
    big = ue.Threat(centre=tuple(mid), radius=r * grow, shape=shape)
    a = ue.CostModel(sc.with_(threats=[*sc.threats, th])).evaluate(P)
    b = ue.CostModel(sc.with_(threats=[*sc.threats, big])).evaluate(P)
    assert b.raw[3] >= a.raw[3] - 1e-12
    assert b.violation >= a.violation - 1e-12
    assert b.total >= a.total - 1e-12


# ----------------------------------------------------------------------------
# planted cases
# ----------------------------------------------------------------------------


def _ridge_scenario(constraints: str) -> tuple[ue.Scenario, np.ndarray]:
    """Flat ground with a ridge one node wide, 30 m high, at x = 50; a straight path at 20 m."""
    H = np.zeros((21, 101))
    H[:, 50] = 30.0
    t = ue.Terrain(H, cell_size=1.0)
    s = ue.Scenario(
        terrain=t,
        source=(2.0, 10.0, 20.0),
        destination=(98.0, 10.0, 20.0),
        n_samples=8,  # model samples 13.7 m apart: none within 1.5 m of the ridge
        d_min=5.0,
        d_max=40.0,
        constraints=constraints,
    )
    P = np.array([(2.0, 10.0, 20.0), (50.0, 10.0, 20.0), (98.0, 10.0, 20.0)])
    return s, P


def test_a_chord_over_a_thin_ridge_between_model_samples_is_infeasible():
    w, P = _ridge_scenario("weighted")
    model = ue.curve(P, w.n_samples)
    assert np.all(np.abs(model[:, 0] - 50.0) > 1.5)  # the model samples miss the ridge
    assert ue.CostModel(w).evaluate(P).feasible  # the paper's model calls it feasible
    ff, _ = _ridge_scenario("feasibility_first")
    c = ue.CostModel(ff).evaluate(P)
    assert not c.feasible and c.raw[0] > 0  # the constraint samples fly into the ridge
    f = ue.CostModel(w).flown_check(P)
    assert not f.certified and f.min_height < 0 and f.min_node_gap < 0
    assert f.where["min_height"][0] == pytest.approx(50.0, abs=1.0)


# ----------------------------------------------------------------------------
# the flown check
# ----------------------------------------------------------------------------


FLOWN_FIELDS = (
    "min_clearance_margin",
    "min_node_gap",
    "min_floor_margin",
    "min_band_margin",
    "min_threat_margin",
    "min_height",
    "length",
    "resolution",
    "slope",
)


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("n", [2, 3, 5, 7])
def test_flown_check_matches_reference(n, seed):
    sc, rs, params, P = ff_case(63_000 + 10 * n + seed, n, res_factor=2.0)
    f = ue.CostModel(sc).flown_check(P)
    r = ref.flown_check(rs, P)
    for k in FLOWN_FIELDS:
        got, want = getattr(f, k), r[k]
        if math.isinf(want):
            assert got == want, k
        else:
            assert got == pytest.approx(want, rel=1e-9, abs=1e-9), k
    assert f.samples == r["samples"] and f.certified == r["certified"]


def _certified_case(seed: int) -> tuple[ue.Scenario, np.ndarray]:
    """Gentle random terrain, a path mid-band around a threat: mostly certified."""
    rng = np.random.default_rng(seed)
    ny, nx = 24, 30
    cell = float(rng.choice([1.0, 2.0, 5.0]))
    yy, xx = np.mgrid[0:ny, 0:nx]
    H = 3.0 * np.sin(xx / 4.0 + rng.uniform(0, 6)) * np.cos(yy / 5.0) + rng.uniform(0, 1, (ny, nx))
    t = ue.Terrain(H, cell_size=cell)
    src = np.array([2.0 * cell, 3.0 * cell])
    dst = np.array([(nx - 3) * cell, (ny - 4) * cell])
    threats = [
        ue.Threat(centre=(15 * cell, 2 * cell, 0.0), radius=2.5 * cell, shape="cylinder"),
        ue.Threat(centre=(8 * cell, 18 * cell, 20.0), radius=3 * cell),
    ]
    d_min, d_max = 2.0 * cell, 12.0 * cell
    mid = 0.5 * (d_min + d_max)

    def p(xy):
        return (*xy, float(t.height(*xy)) + mid)

    s = ue.Scenario(
        terrain=t,
        source=p(src),
        destination=p(dst),
        threats=threats,
        d_min=d_min,
        d_max=d_max,
        theta_min=30.0,
        n_samples=int(rng.choice([10, 30, 50])),
        resolution=float(rng.choice([0.5, 1.0, 3.0])) * cell,
    )
    n = int(rng.integers(3, 7))
    line = np.linspace(src, dst, n)
    line[1:-1] += rng.uniform(-1.5, 1.5, (n - 2, 2)) * cell
    P = np.array([p(xy) for xy in line])
    P[1:-1, 2] += rng.uniform(-0.3, 0.3, n - 2) * (d_max - d_min)
    if seed % 2:  # every other case grazes the floor of the band: some certify, some do not
        P[1:-1, 2] -= (mid - d_min) * rng.uniform(1.0, 1.4)
    return s, P


def _dense(P: np.ndarray, r: float) -> np.ndarray:
    """The curve at a spacing far below ``r`` (uniform in u, by the bound on its speed)."""
    n = P.shape[0]
    k = degree(n)
    t = np.asarray(knot_vector(n))
    q = max(
        k * float(np.linalg.norm(P[j + 1] - P[j])) / (t[j + k + 1] - t[j + 1]) for j in range(n - 1)
    )
    N = int(math.ceil(q / (r / 20.0))) + 1
    return BSpline(t, P, k)(np.linspace(0.0, 1.0, N))


def _brute(s: ue.Scenario, C: np.ndarray) -> dict[str, float]:
    """True least margins over dense points ``C``: the 3 x 3 test, ground, band, threats."""
    H, cell = s.terrain.heights, s.terrain.cell_size
    ny, nx = H.shape
    x, y, z = C.T
    d = z - s.terrain.height(x, y)
    a0, b0 = np.rint(x / cell).astype(int), np.rint(y / cell).astype(int)
    clear = np.full(len(C), np.inf)
    for db in (-1, 0, 1):
        for da in (-1, 0, 1):
            a, b = a0 + da, b0 + db
            ok = (a >= 0) & (a < nx) & (b >= 0) & (b < ny)
            hq = H[np.clip(b, 0, ny - 1), np.clip(a, 0, nx - 1)]
            dist = np.sqrt((x - a * cell) ** 2 + (y - b * cell) ** 2 + (z - hq) ** 2)
            sd = np.where(z >= hq, dist, -dist)
            clear = np.where(ok, np.minimum(clear, sd), clear)
    thr = np.inf
    for th in s.threats:
        cx, cy, cz = th.centre
        if th.shape == "cylinder":
            dist = np.hypot(x - cx, y - cy)
        else:
            dist = np.sqrt((x - cx) ** 2 + (y - cy) ** 2 + (z - cz) ** 2)
        thr = min(thr, float((dist - th.radius).min()))
    return {
        "clear": float((clear - s.d_min).min()),
        "floor": float((d - s.d_min).min()),
        "band": float((s.d_max - d).min()),
        "height": float(d.min()),
        "threat": thr,
    }


@pytest.mark.parametrize("seed", range(12))
def test_certificate_against_brute_force_at_a_much_finer_spacing(seed):
    s, P = _certified_case(seed)
    f = ue.CostModel(s).flown_check(P)
    b = _brute(s, _dense(P, f.resolution))
    half, band = 0.5 * f.resolution, (1 + f.slope) * 0.5 * f.resolution
    # the bounds the certificate rests on hold for every path, certified or not
    assert b["clear"] >= f.min_clearance_margin - half - 1e-9
    assert b["floor"] >= f.min_floor_margin - band - 1e-9
    assert b["band"] >= f.min_band_margin - band - 1e-9
    assert b["height"] >= f.min_height - band - 1e-9
    assert b["threat"] >= f.min_threat_margin - half - 1e-9
    if f.certified:  # then every constraint holds everywhere along the curve
        assert min(b["clear"], b["floor"], b["band"], b["threat"]) >= 0.0
        assert b["height"] > 0.0


def test_some_certified_cases_are_certified():
    flags = [ue.CostModel(s).flown_check(P).certified for s, P in map(_certified_case, range(12))]
    assert 3 <= sum(flags) <= 9, flags  # both outcomes are exercised by the test above


def test_flown_check_record_and_its_text():
    s, P = _certified_case(0)
    cm = ue.CostModel(s)
    before = cm.n_evaluations
    f = cm.flown_check(P)
    assert cm.n_evaluations == before  # a certificate, not a search step
    d = f.to_dict()
    json.dumps(d, allow_nan=False)  # JSON-safe
    assert d["certified"] == f.certified and d["samples"] == f.samples
    assert set(d["required"]) == set(FLOWN_FIELDS[:6])
    assert f.required("min_floor_margin") == pytest.approx((1 + f.slope) * f.resolution / 2)
    with pytest.raises(ValueError, match="unknown margin"):
        f.required("height")
    text = f.describe()
    assert text.startswith(("certified at", "NOT certified at"))
    assert "lowest clearance" in text and "nearest threat" in text
    # no threats: an infinite margin, written as null
    g = ue.CostModel(s.with_(threats=[])).flown_check(P)
    assert g.min_threat_margin == math.inf and g.to_dict()["min_threat_margin"] is None
    assert "no threats" in g.describe()
    # an infeasible path: the worst failure first, with where it is
    low = P.copy()
    low[1:-1, 2] -= 100.0
    bad = cm.flown_check(low)
    fails = bad.failures()
    assert not bad.certified and fails
    assert fails[0]["shortfall"] == max(e["shortfall"] for e in fails)
    assert "fails" in bad.describe() and fails[0]["at"] is not None


def test_flown_check_is_the_same_in_both_modes():
    s, P = _certified_case(3)
    a = ue.CostModel(s).flown_check(P)
    b = ue.CostModel(s.with_(constraints="weighted")).flown_check(P)
    assert a == b


# ----------------------------------------------------------------------------
# weighted mode: the paper's model, bit for bit
# ----------------------------------------------------------------------------


@pytest.mark.parametrize("seed", range(4))
def test_weighted_mode_tests_the_model_samples_only(seed):
    params, P = random_case(64_000 + seed, 6)
    params["constraints"] = "weighted"
    sc, rs = make_pair(params)
    for res in (None, 0.01):
        s = sc if res is None else sc.with_(resolution=res)
        d = ue.CostModel(s).evaluate_detailed(P)
        assert d.cost.constraint_samples == s.n_samples == s.m0
        np.testing.assert_array_equal(d.model_index, np.arange(s.n_samples))
        assert_cost_matches(d.cost, ref.evaluate(rs, P))


# ----------------------------------------------------------------------------
# the resolution field and the grid of SPEC §1
# ----------------------------------------------------------------------------


@pytest.mark.parametrize("bad", [0, -1.0, float("nan"), float("inf"), "fine", [1.0], True])
def test_resolution_must_be_a_positive_finite_number(bad):
    s = ue.default_scenario()
    with pytest.raises(ValueError, match="resolution"):
        s.with_(resolution=bad)


def test_resolution_defaults_to_the_cell_and_round_trips(tmp_path):
    s = ue.default_scenario()
    assert s.resolution == s.terrain.cell_size and not s.resolution_given
    assert "resolution" not in s.to_dict()
    fine = s.with_(resolution=0.25)
    assert fine.resolution == 0.25 and fine.resolution_given
    back = ue.Scenario.from_dict(fine.to_dict())
    assert back.resolution == 0.25 and back == fine
    p = tmp_path / "s.yaml"
    fine.to_file(p)
    assert ue.Scenario.from_file(p).resolution == 0.25
    # the default follows a new terrain's cell size; an explicit one stays
    t2 = ue.Terrain(s.terrain.heights, cell_size=2.0)
    assert s.with_(terrain=t2).resolution == 2.0
    assert fine.with_(terrain=t2).resolution == 0.25
    assert s.with_(resolution=0.5).m0 > s.m0


def _geotiff(path, keys, scale=(30.0, 30.0, 0.0), trans=None):
    d = [1, 1, 0, len(keys)]
    for k in sorted(keys):
        d += list(k)
    tags = [(34735, "H", len(d), tuple(d), False)]
    if trans is not None:
        tags.append((34264, "d", 16, tuple(trans), False))
    else:
        tags += [
            (33550, "d", 3, tuple(scale), False),
            (33922, "d", 6, (0, 0, 0, 500000.0, 6000000.0, 0), False),
        ]
    tifffile.imwrite(path, np.arange(12, dtype=np.float32).reshape(3, 4), extratags=tags)
    return path


def test_geographic_or_non_square_geotiff_is_rejected(tmp_path):
    geographic = _geotiff(
        tmp_path / "deg.tif", [(1024, 0, 1, 2), (2048, 0, 1, 4326)], scale=(1 / 3600, 1 / 3600, 0)
    )
    with pytest.raises(ValueError, match="geographic.*EPSG:4326.*reproject"):
        ue.Terrain.load(geographic)
    with pytest.raises(ValueError, match="geographic"):  # a cell size does not make degrees metres
        ue.Terrain.load(geographic, cell_size=30.0)
    utm = [(1024, 0, 1, 1), (3072, 0, 1, 32633)]
    with pytest.raises(ValueError, match="not square.*30 x 20"):
        ue.Terrain.load(_geotiff(tmp_path / "ns.tif", utm, scale=(30.0, 20.0, 0.0)))
    feet = [(1024, 0, 1, 1), (3072, 0, 1, 32767), (3076, 0, 1, 9002)]
    with pytest.raises(ValueError, match="not the metre"):
        ue.Terrain.load(_geotiff(tmp_path / "ft.tif", feet))
    rot = [30.0, 1.0, 0, 500000.0, 1.0, -30.0, 0, 6e6, 0, 0, 0, 0, 0, 0, 0, 1.0]
    with pytest.raises(ValueError, match="rotated"):
        ue.Terrain.load(_geotiff(tmp_path / "rot.tif", utm, trans=rot))
    # a square metric grid loads, its cell from the pixel scale or the transformation
    assert ue.Terrain.load(_geotiff(tmp_path / "ok.tif", utm)).cell_size == 30.0
    flat = [10.0, 0, 0, 500000.0, 0, -10.0, 0, 6e6, 0, 0, 0, 0, 0, 0, 0, 1.0]
    assert ue.Terrain.load(_geotiff(tmp_path / "tr.tif", utm, trans=flat)).cell_size == 10.0


def test_scenario_file_with_a_geographic_dem_names_the_file(tmp_path):
    _geotiff(tmp_path / "deg.tif", [(1024, 0, 1, 2), (2048, 0, 1, 4269)])
    (tmp_path / "s.yaml").write_text(
        "terrain: {file: deg.tif}\nsource: [0, 0, 50]\ndestination: [30, 20, 50]\n"
    )
    with pytest.raises(ValueError, match=r"deg\.tif.*geographic"):
        ue.Scenario.from_file(tmp_path / "s.yaml")
