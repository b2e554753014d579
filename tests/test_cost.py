"""CostModel against SPEC §4–§5 and the independent naive reference (tests/reference.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import reference as ref  # tests/ is on pytest's pythonpath (pyproject.toml)
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import uavpath_env as ue
from uavpath_env.model.cost import population_normalized

TOL = {"rtol": 1e-9, "atol": 1e-9}
NS = [2, 3, 4, 5, 7, 10]
PRESET_LOS = (0.30, 0.10, 0.30, 0.15, 0.10, 0.05)
PROP = settings(max_examples=50, deadline=None)


# ----------------------------------------------------------------------------
# building scenarios for the library and the reference from the same numbers
# ----------------------------------------------------------------------------


def make_pair(p: dict):
    """(library Scenario, reference RefScenario) from one parameter dict."""
    terrain = ue.Terrain(np.array(p["heights"], dtype=float), cell_size=p["cell"])
    threats = [
        ue.Threat(centre=tuple(float(v) for v in c), radius=float(r), shape=s)
        for c, r, s in p.get("threats", ())
    ]
    obs = p.get("observer")
    sc = ue.Scenario(
        terrain=terrain,
        source=tuple(float(v) for v in p["source"]),
        destination=tuple(float(v) for v in p["destination"]),
        threats=threats,
        observer=None if obs is None else tuple(float(v) for v in obs),
        d_min=p.get("d_min", 5.0),
        d_max=p.get("d_max", 40.0),
        theta_min=p.get("theta_min", 50.0),
        n_samples=p.get("m", 50),
        weights=tuple(p.get("weights", (0.2, 0.2, 0.2, 0.2, 0.2, 0.0))),
        constraints=p.get("constraints", "feasibility_first"),
    )
    rs = ref.RefScenario(
        heights=np.array(p["heights"], dtype=float),
        cell=float(p["cell"]),
        source=np.array(p["source"], dtype=float),
        destination=np.array(p["destination"], dtype=float),
        threats=[ref.RefThreat(tuple(c), float(r), s) for c, r, s in p.get("threats", ())],
        observer=None if obs is None else np.array(obs, dtype=float),
        d_min=p.get("d_min", 5.0),
        d_max=p.get("d_max", 40.0),
        theta_min=p.get("theta_min", 50.0),
        m=p.get("m", 50),
        weights=np.array(p.get("weights", (0.2, 0.2, 0.2, 0.2, 0.2, 0.0)), dtype=float),
        constraints=p.get("constraints", "feasibility_first"),
    )
    return sc, rs


def random_case(
    seed: int, n: int, *, border: bool = False, m: int | None = None, straight: bool = False
):
    """A random small terrain, scenario parameters and an n-point path."""
    rng = np.random.default_rng(seed)
    ny, nx = (int(v) for v in rng.integers(2, 15, size=2))
    cell = float(rng.choice([0.5, 1.0, 2.5, 7.3, 13.0]))
    base = rng.uniform(-5.0, 25.0, size=(ny, nx))
    if rng.random() < 0.5:  # a smoother relief now and then
        yy, xx = np.mgrid[0:ny, 0:nx]
        base = base * 0.3 + 20.0 * np.sin(xx / 2.0) * np.cos(yy / 3.0)
    heights = base
    x_max, y_max = (nx - 1) * cell, (ny - 1) * cell
    d_min = float(rng.uniform(1.0, 6.0))
    d_max = d_min + float(rng.uniform(3.0, 30.0))

    def h(x, y):
        return ref.bilinear(heights, cell, x, y)

    def inside():
        return float(rng.uniform(0.0, x_max)), float(rng.uniform(0.0, y_max))

    sx, sy = inside()
    dx, dy = inside()
    if border:  # endpoints on the border / at a corner
        sx = float(rng.choice([0.0, x_max, sx]))
        sy = float(rng.choice([0.0, y_max]))
        dx = float(rng.choice([0.0, x_max]))
        dy = float(rng.choice([0.0, y_max, dy]))
    source = np.array([sx, sy, h(sx, sy) + rng.uniform(d_min, d_max)])
    dest = np.array([dx, dy, h(dx, dy) + rng.uniform(d_min, d_max)])

    P = np.zeros((n, 3))
    P[0], P[-1] = source, dest
    margin = cell * float(rng.uniform(0.0, 0.99)) if border else 0.0
    for j in range(1, n - 1):
        if straight:
            P[j] = source + (j / (n - 1)) * (dest - source)
            continue
        x = float(rng.uniform(-margin, x_max + margin))
        y = float(rng.uniform(-margin, y_max + margin))
        P[j] = [x, y, h(x, y) + rng.uniform(-10.0, d_max + 15.0)]

    threats = []
    for _ in range(int(rng.integers(0, 4))):
        shape = "cylinder" if rng.random() < 0.4 else "sphere"
        cx, cy = inside()
        cz = float(rng.uniform(heights.min(), heights.max() + 30.0))
        radius = float(rng.uniform(0.5, 0.6 * max(x_max, y_max) + 1.0))
        threats.append(((cx, cy, cz), radius, shape))

    kind = int(rng.integers(0, 5))
    if kind == 0:
        observer = None
    elif kind == 1:  # somewhere above the terrain
        ox, oy = inside()
        observer = (ox, oy, h(ox, oy) + float(rng.uniform(0.0, 30.0)))
    elif kind == 2:  # on the ground
        ox, oy = inside()
        observer = (ox, oy, h(ox, oy))
    elif kind == 3:  # at a corner, low
        ox, oy = float(rng.choice([0.0, x_max])), float(rng.choice([0.0, y_max]))
        observer = (ox, oy, h(ox, oy) + 2.0)
    else:  # high above the middle
        observer = (x_max / 2, y_max / 2, heights.max() + 50.0)

    weights = rng.uniform(0.0, 1.0, size=6)
    if rng.random() < 0.2:
        weights[5] = 0.0
    else:
        weights[5] = rng.uniform(0.1, 1.0)

    params = {
        "heights": heights,
        "cell": cell,
        "source": source,
        "destination": dest,
        "threats": threats,
        "observer": observer,
        "d_min": d_min,
        "d_max": d_max,
        "theta_min": float(rng.uniform(20.0, 150.0)),
        "m": int(m if m is not None else rng.choice([3, 5, 20, 50, 50, 50])),
        "weights": weights,
        "constraints": "weighted" if rng.random() < 0.5 else "feasibility_first",
    }
    return params, P


def assert_cost_matches(c, r: ref.RefResult):
    raw = np.asarray(c.raw)
    assert raw.shape == (6,)
    np.testing.assert_allclose(raw, r.raw, **TOL, err_msg="raw")
    np.testing.assert_allclose(np.asarray(c.normalized), r.normalized, **TOL, err_msg="normalized")
    assert float(c.total) == pytest.approx(r.total, rel=1e-9, abs=1e-9)
    assert bool(c.feasible) == r.feasible
    assert float(c.violation) == pytest.approx(r.violation, rel=1e-9, abs=1e-9)
    assert float(c.objective) == pytest.approx(r.objective, rel=1e-9, abs=1e-9)


# ----------------------------------------------------------------------------
# evaluate vs the reference
# ----------------------------------------------------------------------------


@pytest.mark.parametrize("seed", range(8))
@pytest.mark.parametrize("n", NS)
def test_evaluate_matches_reference(n, seed):
    params, P = random_case(10_000 + 100 * n + seed, n)
    sc, rs = make_pair(params)
    assert_cost_matches(ue.CostModel(sc).evaluate(P), ref.evaluate(rs, P))


@pytest.mark.parametrize("seed", range(5))
@pytest.mark.parametrize("n", NS)
def test_evaluate_matches_reference_near_and_over_border(n, seed):
    params, P = random_case(20_000 + 100 * n + seed, n, border=True)
    sc, rs = make_pair(params)
    assert_cost_matches(ue.CostModel(sc).evaluate(P), ref.evaluate(rs, P))


@pytest.mark.parametrize("seed", range(6))
def test_visibility_raster_matches_reference(seed):
    params, _ = random_case(30_000 + seed, 3)
    sc, rs = make_pair(params)
    V = np.asarray(sc.visibility)
    assert V.shape == np.asarray(params["heights"]).shape
    np.testing.assert_allclose(V, rs.V, **TOL)
    assert np.all(V >= np.asarray(params["heights"]))


@PROP
@given(seed=st.integers(0, 2**32 - 1), n=st.sampled_from(NS), border=st.booleans())
def test_evaluate_matches_reference_property(seed, n, border):
    params, P = random_case(seed, n, border=border)
    sc, rs = make_pair(params)
    r = ref.evaluate(rs, P)
    # a sample on a rounding tie of the f2 neighbourhood (x / cell = k + 1/2, which a path
    # along the border hits) takes its node row from the last bit of x: two correct
    # evaluations of one B-spline need not share it
    f = np.asarray(r.samples)[:, :2] / params["cell"]
    assume(not np.any(np.abs(np.abs(f - np.floor(f)) - 0.5) < 1e-9))
    assert_cost_matches(ue.CostModel(sc).evaluate(P), r)


def test_threat_mix_and_w6_against_reference():
    # explicit spheres and cylinders, observer off to the side, w6 > 0, cell != 1
    rng = np.random.default_rng(7)
    heights = rng.uniform(0.0, 30.0, size=(12, 14))
    cell = 3.0
    params = {
        "heights": heights,
        "cell": cell,
        "source": (1.0, 2.0, 45.0),
        "destination": (38.0, 31.0, 50.0),
        "threats": [
            ((15.0, 12.0, 30.0), 8.0, "sphere"),
            ((20.0, 20.0, 0.0), 5.0, "cylinder"),
            ((30.0, 10.0, 40.0), 12.0, "sphere"),
            ((10.0, 28.0, 500.0), 6.0, "cylinder"),
        ],
        "observer": (39.0, 0.0, 35.0),
        "d_min": 4.0,
        "d_max": 25.0,
        "weights": PRESET_LOS,
    }
    sc, rs = make_pair(params)
    cm = ue.CostModel(sc)
    for n in NS:
        for _ in range(3):
            P = np.zeros((n, 3))
            P[0], P[-1] = params["source"], params["destination"]
            if n > 2:
                P[1:-1, 0] = rng.uniform(0, 39, n - 2)
                P[1:-1, 1] = rng.uniform(0, 33, n - 2)
                P[1:-1, 2] = rng.uniform(0, 70, n - 2)
            r = ref.evaluate(rs, P)
            assert_cost_matches(cm.evaluate(P), r)
    assert r.raw[3] >= 0


# ----------------------------------------------------------------------------
# evaluate_detailed and evaluate_batch
# ----------------------------------------------------------------------------


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("n", NS)
def test_evaluate_detailed_matches_reference(n, seed):
    params, P = random_case(40_000 + 100 * n + seed, n, border=seed % 2 == 1)
    sc, rs = make_pair(params)
    cm = ue.CostModel(sc)
    det = cm.evaluate_detailed(P)
    r = ref.evaluate(rs, P)
    m = params["m"]
    M = det.cost.constraint_samples
    assert M == (m if sc.constraints == "weighted" else len(r.samples))
    assert_cost_matches(det.cost, r)
    np.testing.assert_allclose(np.asarray(det.samples), r.samples, **TOL)
    np.testing.assert_allclose(np.asarray(det.clearance), r.clearance, **TOL)
    np.testing.assert_allclose(det.model_samples, ue.curve(P, m), rtol=1e-12, atol=1e-9)
    terms = np.asarray(det.sample_terms)
    assert terms.shape == (M, 6)
    np.testing.assert_allclose(terms, r.sample_terms, **TOL)
    assert np.all(terms[:, 4] == 0)
    np.testing.assert_allclose(np.asarray(det.sample_penalty), r.sample_penalty, **TOL)
    np.testing.assert_allclose(np.asarray(det.segment_cost), r.segment_cost, **TOL)
    pc = np.asarray(det.point_cost)
    assert pc.shape == (n,)
    np.testing.assert_allclose(pc, r.point_cost, **TOL)
    assert pc[0] == 0 and pc[-1] == 0
    # the per-sample shares add up to the normalized terms 1, 2, 3, 4, 6
    cols = [0, 1, 2, 3, 5]
    np.testing.assert_allclose(
        terms.sum(axis=0)[cols], np.asarray(det.cost.normalized)[cols], **TOL
    )
    # and evaluate_detailed agrees with evaluate
    c = cm.evaluate(P)
    np.testing.assert_allclose(np.asarray(c.raw), np.asarray(det.cost.raw), rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("n", NS)
def test_evaluate_batch_equals_evaluate_same_n(n):
    params, _ = random_case(50_000 + n, n)
    sc, _ = make_pair(params)
    cm = ue.CostModel(sc)
    P0 = random_case(50_000 + n, n)[1]
    paths = np.stack([P0] + [_perturbed(P0, s, params) for s in range(6)])
    batch = cm.evaluate_batch(paths)
    assert np.asarray(batch.raw).shape == (len(paths), 6)
    assert np.asarray(batch.normalized).shape == (len(paths), 6)
    assert np.asarray(batch.total).shape == (len(paths),)
    assert np.asarray(batch.feasible).shape == (len(paths),)
    for q, P in enumerate(paths):
        c = cm.evaluate(P)
        np.testing.assert_allclose(np.asarray(batch.raw)[q], c.raw, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(
            np.asarray(batch.normalized)[q], c.normalized, rtol=1e-12, atol=1e-12
        )
        assert float(batch.total[q]) == pytest.approx(c.total, rel=1e-12, abs=1e-12)
        assert bool(batch.feasible[q]) == bool(c.feasible)


def _perturbed(P, s, params):
    rng = np.random.default_rng(s)
    Q = P.copy()
    if len(Q) > 2:
        Q[1:-1] += rng.normal(0.0, 2.0 * params["cell"], size=Q[1:-1].shape)
    return Q


def test_evaluate_batch_mixed_n():
    params, _ = random_case(60_000, 4)
    sc, rs = make_pair(params)
    cm = ue.CostModel(sc)
    src, dst = params["source"], params["destination"]
    rng = np.random.default_rng(3)
    x_max = (params["heights"].shape[1] - 1) * params["cell"]
    y_max = (params["heights"].shape[0] - 1) * params["cell"]
    paths = []
    for n in [2, 5, 3, 10, 4, 7, 2]:
        P = np.zeros((n, 3))
        P[0], P[-1] = src, dst
        if n > 2:
            P[1:-1, 0] = rng.uniform(0, x_max, n - 2)
            P[1:-1, 1] = rng.uniform(0, y_max, n - 2)
            P[1:-1, 2] = rng.uniform(-10, 60, n - 2)
        paths.append(P)
    batch = cm.evaluate_batch(paths)
    assert np.asarray(batch.raw).shape == (len(paths), 6)
    for q, P in enumerate(paths):
        c = cm.evaluate(P)
        np.testing.assert_allclose(np.asarray(batch.raw)[q], c.raw, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(
            np.asarray(batch.normalized)[q], c.normalized, rtol=1e-12, atol=1e-12
        )
        assert float(batch.total[q]) == pytest.approx(c.total, rel=1e-12, abs=1e-12)
        assert bool(batch.feasible[q]) == bool(c.feasible)
        r = ref.evaluate(rs, P)
        np.testing.assert_allclose(np.asarray(batch.raw)[q], r.raw, **TOL)
        np.testing.assert_allclose(np.asarray(batch.normalized)[q], r.normalized, **TOL)


# ----------------------------------------------------------------------------
# hand-computed cases
# ----------------------------------------------------------------------------


@pytest.mark.parametrize("n", NS)
def test_straight_flight_over_flat_terrain_costs_only_its_length(n):
    params = {
        "heights": np.full((6, 9), 3.0),
        "cell": 2.0,
        "source": (1.0, 3.0, 23.0),
        "destination": (15.0, 8.0, 23.0),
        "threats": [((15.0, 1.0, 0.0), 2.0, "sphere"), ((1.0, 10.0, 0.0), 1.0, "cylinder")],
        "d_min": 5.0,
        "d_max": 40.0,
    }
    sc, rs = make_pair(params)
    src, dst = np.array(params["source"]), np.array(params["destination"])
    P = np.array([src + (j / (n - 1)) * (dst - src) for j in range(n)])
    c = ue.CostModel(sc).evaluate(P)
    L = math.dist(src, dst)
    assert list(np.asarray(c.raw)[:4]) == [0.0, 0.0, 0.0, 0.0]
    assert c.raw[5] == 0.0
    assert c.raw[4] == pytest.approx(L, rel=1e-12)
    assert c.normalized[4] == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_allclose(np.asarray(c.normalized), np.zeros(6), rtol=0, atol=1e-12)
    assert c.total == pytest.approx(0.0, abs=1e-12)
    assert c.feasible
    assert_cost_matches(c, ref.evaluate(rs, P))


def _ridge(height=30.0):
    H = np.zeros((11, 21))
    H[:, 9:12] = height
    return H


def test_path_through_a_ridge_collides():
    params = {
        "heights": _ridge(),
        "cell": 1.0,
        "source": (2.0, 5.0, 10.0),
        "destination": (18.0, 5.0, 10.0),
    }
    sc, rs = make_pair(params)
    P = np.array([params["source"], params["destination"]])
    c = ue.CostModel(sc).evaluate(P)
    # h = 10 at x = 8 + 1/3 and x = 11 + 2/3 (bilinear ramps 0 -> 30 over one cell)
    xs = 2.0 + 16.0 * np.arange(50) / 49
    expected_f1 = int(np.sum((xs >= 8 + 1 / 3) & (xs <= 11 + 2 / 3)))
    assert expected_f1 > 0
    assert c.raw[0] == expected_f1
    assert c.normalized[0] == pytest.approx(expected_f1 / 50, abs=1e-15)
    assert not c.feasible
    assert_cost_matches(c, ref.evaluate(rs, P))


def test_ridge_hides_points_behind_it_flat_ground_hides_nothing():
    behind = np.array([(16.0, 1.0, 10.0), (17.0, 5.0, 10.0), (16.0, 9.0, 10.0)])
    front = np.array([(5.0, 1.0, 10.0), (6.0, 5.0, 10.0), (5.0, 9.0, 10.0)])
    for P, heights, hidden in [
        (behind, _ridge(), True),
        (behind, np.zeros((11, 21)), False),
        (front, _ridge(), False),
    ]:
        params = {
            "heights": heights,
            "cell": 1.0,
            "source": tuple(P[0]),
            "destination": tuple(P[-1]),
            "observer": (2.0, 5.0, 10.0),
            "weights": PRESET_LOS,
        }
        sc, rs = make_pair(params)
        c = ue.CostModel(sc).evaluate(P)
        if hidden:
            assert c.raw[5] == 50
            assert c.normalized[5] == 1.0
        else:
            assert c.raw[5] == 0
            assert c.normalized[5] == 0.0
        assert_cost_matches(c, ref.evaluate(rs, P))


def test_raw_f6_is_counted_even_when_w6_is_zero():
    # SPEC §4/§9: raw[5] is f6 = #hidden whatever the weights (w6 only weighs it in the total)
    behind = np.array([(16.0, 1.0, 10.0), (17.0, 5.0, 10.0), (16.0, 9.0, 10.0)])
    params = {
        "heights": _ridge(),
        "cell": 1.0,
        "source": tuple(behind[0]),
        "destination": tuple(behind[-1]),
        "observer": (2.0, 5.0, 10.0),
        "weights": (0.2, 0.2, 0.2, 0.2, 0.2, 0.0),
    }
    sc, rs = make_pair(params)
    c = ue.CostModel(sc).evaluate(behind)
    assert c.raw[5] == 50
    assert c.normalized[5] == 1.0
    assert c.total == pytest.approx(float(np.asarray(sc.weights) @ np.asarray(c.normalized)))
    assert_cost_matches(c, ref.evaluate(rs, behind))


def test_flat_ground_hides_nothing_from_ground_observer():
    params = {
        "heights": np.full((8, 8), 4.0),
        "cell": 2.5,
        "source": (1.0, 1.0, 12.0),
        "destination": (16.0, 15.0, 12.0),
        "observer": (17.5, 0.0, 4.0),
        "weights": PRESET_LOS,
    }
    sc, rs = make_pair(params)
    np.testing.assert_allclose(np.asarray(sc.visibility), np.full((8, 8), 4.0), rtol=0, atol=1e-12)
    P = np.array([params["source"], (3.0, 14.0, 30.0), (10.0, 2.0, 5.0), params["destination"]])
    c = ue.CostModel(sc).evaluate(P)
    assert c.raw[5] == 0
    assert_cost_matches(c, ref.evaluate(rs, P))


def test_cylinder_catches_a_point_at_any_altitude_sphere_does_not():
    src, dst = (1.0, 5.0, 1000.0), (9.0, 5.0, 1000.0)
    P = np.array([src, dst])
    xs = 1.0 + 8.0 * np.arange(50) / 49
    expected = float(np.sum(np.maximum(0.0, (2.0 - np.abs(xs - 5.0)) / 2.0)))
    expected_norm = float(np.mean(np.minimum(1.0, np.maximum(0.0, (2.0 - np.abs(xs - 5.0)) / 2.0))))
    for shape, f4, f4n in [("cylinder", expected, expected_norm), ("sphere", 0.0, 0.0)]:
        params = {
            "heights": np.zeros((11, 11)),
            "cell": 1.0,
            "source": src,
            "destination": dst,
            "threats": [((5.0, 5.0, 0.0), 2.0, shape)],
        }
        sc, rs = make_pair(params)
        c = ue.CostModel(sc).evaluate(P)
        assert c.raw[3] == pytest.approx(f4, rel=1e-12, abs=1e-15)
        assert c.normalized[3] == pytest.approx(f4n, rel=1e-12, abs=1e-15)
        assert not c.feasible  # 1000 m up is above d_max anyway
        assert_cost_matches(c, ref.evaluate(rs, P))
    assert expected > 0


def test_sphere_catches_a_point_inside_it():
    params = {
        "heights": np.zeros((11, 11)),
        "cell": 1.0,
        "source": (1.0, 5.0, 20.0),
        "destination": (9.0, 5.0, 20.0),
        "threats": [((5.0, 5.0, 21.0), 3.0, "sphere")],
    }
    sc, rs = make_pair(params)
    P = np.array([params["source"], params["destination"]])
    c = ue.CostModel(sc).evaluate(P)
    xs = 1.0 + 8.0 * np.arange(50) / 49
    dist = np.sqrt((xs - 5.0) ** 2 + 1.0)
    assert c.raw[3] == pytest.approx(float(np.sum(np.maximum(0.0, (3.0 - dist) / 3.0))), rel=1e-12)
    assert c.raw[3] > 0 and not c.feasible
    assert_cost_matches(c, ref.evaluate(rs, P))


def _corner_terrain():
    """5 x 5: node (0,0) at 10, its three grid neighbours at 0, everything else 50.

    Wrapping an index -1 to the last row/column hits a 50 node; clamping an
    index -1 to 0 invents a farther node at height 10; both change f2,1.
    """
    H = np.full((5, 5), 50.0)
    H[0, 0] = 10.0
    H[0, 1] = H[1, 0] = H[1, 1] = 0.0
    return H


def _corner_f21(samples, nodes, d_min):
    total = 0.0
    for x, y, z in samples:
        best = 0.0
        for qx, qy, qz in nodes:
            dist = math.sqrt((x - qx) ** 2 + (y - qy) ** 2 + (z - qz) ** 2)
            s = dist if z >= qz else -dist
            best = max(best, (d_min - s) / d_min)
        total += best
    return total


@pytest.mark.parametrize("corner", ["low", "high"])
def test_border_neighbourhood_at_a_corner_has_four_nodes(corner):
    H = _corner_terrain()
    m = 6
    if corner == "low":
        src, dst = (0.0, 0.0, 2.0), (0.3, 0.2, 2.0)
        true_nodes = [(0, 0, 10.0), (1, 0, 0.0), (0, 1, 0.0), (1, 1, 0.0)]
        ghost_nodes = [(a, b, 10.0) for a in (-1, 0) for b in (-1, 0) if (a, b) != (0, 0)]
        wrap_nodes = [(a, b, 50.0) for a in (-1, 0, 1) for b in (-1, 0, 1) if -1 in (a, b)]
    else:  # the same terrain flipped: the corner node is (4, 4)
        H = H[::-1, ::-1].copy()
        src, dst = (4.0, 4.0, 2.0), (3.7, 3.8, 2.0)
        true_nodes = [(4, 4, 10.0), (3, 4, 0.0), (4, 3, 0.0), (3, 3, 0.0)]
        ghost_nodes = [(a, b, 10.0) for a in (4, 5) for b in (4, 5) if (a, b) != (4, 4)]
        wrap_nodes = [(a, b, 50.0) for a in (3, 4, 5) for b in (3, 4, 5) if 5 in (a, b)]
    # the path under test dips under the ground at the corner; the scenario's own
    # endpoints (which only enter L0, the length term) must be above it (SPEC §4)
    params = {
        "heights": H,
        "cell": 1.0,
        "source": (2.0, 2.0, 60.0),
        "destination": (2.1, 2.0, 60.0),
        "m": m,
    }
    sc, rs = make_pair(params)
    P = np.array([src, dst])
    samples = [np.array(src) + (i / (m - 1)) * (np.array(dst) - np.array(src)) for i in range(m)]
    f21 = _corner_f21(samples, true_nodes, 5.0)
    # the test discriminates: 9 nodes by clamping or wrapping give other numbers
    assert _corner_f21(samples, true_nodes + ghost_nodes, 5.0) > f21 + 1e-3
    assert _corner_f21(samples, true_nodes + wrap_nodes, 5.0) > f21 + 1e-3
    c = ue.CostModel(sc).evaluate(P)
    assert c.raw[1] == pytest.approx(f21, rel=1e-12)  # f2,2 = 0: every d_i < 0 < d_max
    assert c.raw[0] == m  # under ground at the corner
    assert_cost_matches(c, ref.evaluate(rs, P))


def test_border_neighbourhood_on_an_edge_has_six_nodes():
    H = np.full((6, 6), 50.0)
    H[0, 2] = 10.0
    H[0, 1] = H[0, 3] = H[1, 1] = H[1, 2] = H[1, 3] = 0.0
    src, dst = (2.0, 0.0, 2.0), (2.2, 0.3, 2.0)
    m = 5
    params = {
        "heights": H,
        "cell": 1.0,
        "source": (2.0, 3.0, 60.0),
        "destination": (2.1, 3.0, 60.0),
        "m": m,
    }
    sc, rs = make_pair(params)
    samples = [np.array(src) + (i / (m - 1)) * (np.array(dst) - np.array(src)) for i in range(m)]
    nodes = [(a, b, H[b, a]) for a in (1, 2, 3) for b in (0, 1)]
    c = ue.CostModel(sc).evaluate(np.array([src, dst]))
    assert c.raw[1] == pytest.approx(_corner_f21(samples, nodes, 5.0), rel=1e-12)
    assert_cost_matches(c, ref.evaluate(rs, np.array([src, dst])))


def _f21(samples, nodes_of, d_min):
    """sum_i max_{q in nodes_of(x_i, y_i)} max(0, (d_min - s_iq) / d_min)."""
    return sum(_corner_f21([(x, y, z)], nodes_of(x, y), d_min) for x, y, z in samples)


def test_f2_neighbourhood_uses_round_half_to_even():
    # x/cell = 2.5 rounds to 2 (numpy.rint), so node column 4 is *not* in N(i) while
    # column 1 is; a tall node at column 4 would dominate under round-half-up.
    H = np.zeros((5, 6))
    H[:, 4] = 40.0
    H[:, 1] = 1.0
    m = 3
    src, dst = (2.5, 1.0, 20.0), (2.5, 3.0, 20.0)
    params = {
        "heights": H,
        "cell": 1.0,
        "source": src,
        "destination": dst,
        "m": m,
        "d_min": 30.0,
        "d_max": 60.0,
    }
    sc, rs = make_pair(params)
    P = np.array([src, dst])
    samples = [(2.5, 1.0, 20.0), (2.5, 2.0, 20.0), (2.5, 3.0, 20.0)]

    def nodes(rounding):
        def nodes_of(x, y):
            ia, ib = rounding(x), rounding(y)
            return [
                (a, b, H[b, a])
                for a in range(ia - 1, ia + 2)
                for b in range(ib - 1, ib + 2)
                if 0 <= a < H.shape[1] and 0 <= b < H.shape[0]
            ]

        return nodes_of

    expected = _f21(samples, nodes(lambda v: int(np.rint(v))), 30.0)
    half_up = _f21(samples, nodes(lambda v: int(math.floor(v + 0.5))), 30.0)
    assert abs(expected - half_up) > 1e-3
    c = ue.CostModel(sc).evaluate(P)
    assert c.raw[1] == pytest.approx(expected, rel=1e-12)
    assert_cost_matches(c, ref.evaluate(rs, P))


def test_zero_length_path():
    # every sample at the same point: zero-length vectors count as straight (180 degrees),
    # f5 = 0 and its normalized term is 0.
    params = {
        "heights": np.zeros((5, 6)),
        "cell": 1.0,
        "source": (2.0, 2.0, 20.0),
        "destination": (2.0, 2.0, 20.0),
        "m": 5,
    }
    try:
        sc, rs = make_pair(params)
    except ValueError:
        pytest.skip("the scenario rejects source == destination")
    P = np.array([params["source"]] * 3)
    c = ue.CostModel(sc).evaluate(P)
    assert c.raw[2] == 0.0
    assert c.raw[4] == 0.0 and c.normalized[4] == 0.0
    assert_cost_matches(c, ref.evaluate(rs, P))


def test_clearance_band_terms():
    # flat ground at 0: a sample 50 m up with d_max = 40 pays (50-40)/40 in f2,2
    params = {
        "heights": np.zeros((4, 4)),
        "cell": 1.0,
        "source": (0.5, 0.5, 50.0),
        "destination": (2.5, 2.5, 50.0),
        "m": 7,
    }
    sc, rs = make_pair(params)
    P = np.array([params["source"], params["destination"]])
    c = ue.CostModel(sc).evaluate(P)
    assert c.raw[1] == pytest.approx(7 * 10.0 / 40.0, rel=1e-12)
    assert c.normalized[1] == pytest.approx(0.25, rel=1e-12)
    assert not c.feasible and c.raw[0] == 0 and c.raw[3] == 0
    assert_cost_matches(c, ref.evaluate(rs, P))


def test_curvature_hand_case():
    # n = 3 degree 2 with a right-angle corner; check f3 against the reference and that
    # a straight line costs nothing.
    params = {
        "heights": np.zeros((11, 11)),
        "cell": 1.0,
        "source": (0.0, 0.0, 10.0),
        "destination": (10.0, 10.0, 10.0),
        "theta_min": 170.0,
        "m": 9,
    }
    sc, rs = make_pair(params)
    cm = ue.CostModel(sc)
    bent = np.array([(0.0, 0.0, 10.0), (10.0, 0.0, 10.0), (10.0, 10.0, 10.0)])
    straight = np.array([(0.0, 0.0, 10.0), (5.0, 5.0, 10.0), (10.0, 10.0, 10.0)])
    cb, cs = cm.evaluate(bent), cm.evaluate(straight)
    assert cb.raw[2] > 0 and cs.raw[2] == pytest.approx(0.0, abs=1e-12)
    # the middle sample of the quadratic is (7.5, 2.5); its neighbours are at u = 3/8 and 5/8
    det = cm.evaluate_detailed(bent)
    samples = det.model_samples
    a, b = samples[3] - samples[4], samples[5] - samples[4]
    theta = math.degrees(math.acos(a @ b / (np.linalg.norm(a) * np.linalg.norm(b))))
    assert np.asarray(det.sample_terms)[det.model_index[4], 2] == pytest.approx(
        max(0.0, (170.0 - theta) / 170.0) / 7, rel=1e-9
    )
    assert_cost_matches(cb, ref.evaluate(rs, bent))


@pytest.mark.parametrize("n, m", [(2, 50), (2, 7), (3, 50), (3, 9)])
def test_low_degree_samples(n, m):
    params = {
        "heights": np.zeros((11, 11)),
        "cell": 1.0,
        "source": (1.0, 1.0, 10.0),
        "destination": (9.0, 8.0, 20.0),
        "m": m,
    }
    sc, rs = make_pair(params)
    P = np.array([(1.0, 1.0, 10.0), (8.0, 2.0, 15.0), (9.0, 8.0, 20.0)])
    if n == 2:
        P = P[[0, 2]]
    u = (np.arange(m) / (m - 1))[:, None]
    if n == 2:
        expected = P[0] + u * (P[1] - P[0])
    else:
        expected = (1 - u) ** 2 * P[0] + 2 * u * (1 - u) * P[1] + u**2 * P[2]
    det = ue.CostModel(sc).evaluate_detailed(P)
    np.testing.assert_allclose(det.model_samples, expected, rtol=0, atol=1e-12)
    assert np.asarray(det.segment_cost).shape == (n - 1,)
    assert_cost_matches(det.cost, ref.evaluate(rs, P))
    if n == 2:  # degree 1: a straight segment has no curvature and length L0
        assert det.cost.raw[2] == pytest.approx(0.0, abs=1e-12)
        assert det.cost.raw[4] == pytest.approx(math.dist(P[0], P[1]), rel=1e-12)


def test_segments_and_point_costs_hand_case():
    # n = 4, m = 10: xi = (0, 1/3, 2/3, 1); samples 0-2 -> seg 0, 3-5 -> seg 1, 6-9 -> seg 2
    params = {
        "heights": _ridge(),
        "cell": 1.0,
        "source": (2.0, 5.0, 10.0),
        "destination": (18.0, 5.0, 10.0),
        "m": 10,
        "weights": PRESET_LOS,
        "threats": [((15.0, 5.0, 10.0), 3.0, "sphere")],
        "constraints": "weighted",  # the paper's §5 penalty: every share of terms 1-4 and 6
    }
    sc, rs = make_pair(params)
    P = np.array([(2.0, 5.0, 10.0), (7.0, 2.0, 12.0), (13.0, 8.0, 12.0), (18.0, 5.0, 10.0)])
    det = ue.CostModel(sc).evaluate_detailed(P)
    pen = np.asarray(det.sample_penalty)
    seg = np.array([pen[0:3].sum(), pen[3:6].sum(), pen[6:10].sum()])
    np.testing.assert_allclose(np.asarray(det.segment_cost), seg, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(
        np.asarray(det.point_cost),
        [0.0, seg[0] + seg[1], seg[1] + seg[2], 0.0],
        rtol=1e-12,
        atol=1e-15,
    )
    np.testing.assert_allclose(
        pen, np.asarray(det.sample_terms) @ np.array(PRESET_LOS), rtol=1e-12, atol=1e-15
    )
    assert seg[1] > 0  # passes through the ridge
    r = ref.evaluate(rs, P)
    np.testing.assert_allclose(np.asarray(det.segment_cost), r.segment_cost, **TOL)
    np.testing.assert_allclose(np.asarray(det.point_cost), r.point_cost, **TOL)


# ----------------------------------------------------------------------------
# hypothesis properties
# ----------------------------------------------------------------------------


@PROP
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.sampled_from(NS),
    border=st.booleans(),
    straight=st.booleans(),
)
def test_normalized_in_unit_interval_and_total_is_weighted_sum(seed, n, border, straight):
    params, P = random_case(seed, n, border=border, straight=straight)
    sc, _ = make_pair(params)
    c = ue.CostModel(sc).evaluate(P)
    nz = np.asarray(c.normalized)
    assert nz.shape == (6,)
    # terms 1, 2, 4 count constraint samples over the scenario's M0 (SPEC §4): at most M / M0
    top = np.ones(6)
    top[[0, 1, 3]] = c.constraint_samples / sc.m0
    assert np.all(nz >= 0.0) and np.all(nz <= top * (1 + 1e-12)), (nz, top)
    assert np.all(np.asarray(c.raw) >= 0.0)
    w = np.asarray(params["weights"])
    V, J = float(w[:4] @ nz[:4]), float(w[4:] @ nz[4:])
    assert c.violation == pytest.approx(V, rel=1e-12, abs=1e-12)
    assert c.objective == pytest.approx(J, rel=1e-12, abs=1e-12)
    assert c.feasible == bool(np.all(np.asarray(c.raw)[:4] == 0.0))
    if sc.constraints == "weighted":
        assert float(c.total) == pytest.approx(float(w @ nz), rel=1e-12, abs=1e-12)
    elif c.feasible:
        assert c.total == pytest.approx(J, rel=1e-12, abs=1e-12)
        assert c.total <= w[4] + w[5] + 1e-12
    else:
        assert c.total == pytest.approx(w[4] + w[5] + 1.0 + V, rel=1e-12, abs=1e-12)
        assert c.total >= w[4] + w[5] + 1.0


def _scaled(params, P, lam):
    q = dict(params)
    q["heights"] = np.asarray(params["heights"]) * lam
    q["cell"] = params["cell"] * lam
    q["source"] = np.asarray(params["source"]) * lam
    q["destination"] = np.asarray(params["destination"]) * lam
    q["d_min"] = params["d_min"] * lam
    q["d_max"] = params["d_max"] * lam
    q["threats"] = [(tuple(np.asarray(c) * lam), r * lam, s) for c, r, s in params["threats"]]
    if params["observer"] is not None:
        q["observer"] = tuple(np.asarray(params["observer"]) * lam)
    return q, np.asarray(P) * lam


@PROP
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.sampled_from(NS),
    lam=st.sampled_from([0.25, 0.5, 2.0, 8.0, 0.1, 3.7, 1000.0]),
)
def test_scaling_all_lengths_leaves_normalized_terms_unchanged(seed, n, lam):
    params, P = random_case(seed, n)
    sc, _ = make_pair(params)
    q, Q = _scaled(params, P, lam)
    sq, _ = make_pair(q)
    c1 = ue.CostModel(sc).evaluate(P)
    c2 = ue.CostModel(sq).evaluate(Q)
    # SPEC §4's ray count K = ceil(|g - O| / (0.5 cell)) is scale-invariant only in exact
    # arithmetic: where |g - O| / (0.5 cell) is an integer (an observer on a grid line), the
    # scaled raster may take another K at that node and hide or show a sample differently
    o, cell = sc.observer_point, sc.terrain.cell_size
    ny, nx = sc.terrain.shape
    gy, gx = np.mgrid[0:ny, 0:nx] * cell
    r = np.hypot(gx - o[0], gy - o[1]) / (0.5 * cell)
    ties = sc.n_samples if np.any(np.abs(r - np.rint(r)) <= 1e-9 * (1.0 + r)) else 0
    n1, n2 = np.asarray(c1.normalized), np.asarray(c2.normalized)
    np.testing.assert_allclose(n2[:5], n1[:5], **TOL)
    assert abs(n2[5] - n1[5]) <= ties / sc.n_samples + 1e-12
    if ties == 0:
        assert float(c2.total) == pytest.approx(float(c1.total), rel=1e-9, abs=1e-9)
    assert bool(c2.feasible) == bool(c1.feasible)
    raw1, raw2 = np.asarray(c1.raw), np.asarray(c2.raw)
    # dimensionless raw terms are unchanged, the length scales
    np.testing.assert_allclose(raw2[[0, 1, 2, 3]], raw1[[0, 1, 2, 3]], **TOL)
    assert abs(raw2[5] - raw1[5]) <= ties
    assert raw2[4] == pytest.approx(lam * raw1[4], rel=1e-9)


# ----------------------------------------------------------------------------
# population normalization, counters, input validation
# ----------------------------------------------------------------------------


def test_population_normalized_against_direct_computation():
    rng = np.random.default_rng(11)
    raw = rng.uniform(0.0, 20.0, size=(9, 6))
    raw[:, 2] = 0.0  # an all-zero column stays 0
    raw[3, 0] = 0.0
    out = np.asarray(population_normalized(raw))
    assert out.shape == raw.shape
    np.testing.assert_allclose(out, ref.population_normalized(raw), rtol=1e-15, atol=0)
    direct = np.zeros_like(raw)
    for q in range(6):
        mx = raw[:, q].max()
        if mx > 0:
            direct[:, q] = raw[:, q] / mx
    np.testing.assert_allclose(out, direct, rtol=1e-15, atol=0)
    assert np.all(out[:, 2] == 0)
    assert np.all(out.max(axis=0)[[0, 1, 3, 4, 5]] == 1.0)


def test_population_normalized_on_real_costs():
    params, _ = random_case(70_000, 5)
    sc, _ = make_pair(params)
    cm = ue.CostModel(sc)
    paths = np.stack([random_case(70_000 + s, 5)[1] for s in range(8)])
    paths[:, 0], paths[:, -1] = params["source"], params["destination"]
    raw = np.asarray(cm.evaluate_batch(paths).raw)
    out = np.asarray(population_normalized(raw))
    np.testing.assert_allclose(out, ref.population_normalized(raw), rtol=1e-15, atol=0)
    assert np.all((out >= 0) & (out <= 1))


def test_n_evaluations_counts():
    params, P = random_case(80_000, 4)
    sc, _ = make_pair(params)
    cm = ue.CostModel(sc)
    assert cm.n_evaluations == 0
    cm.evaluate(P)
    assert cm.n_evaluations == 1
    cm.evaluate(P)
    assert cm.n_evaluations == 2
    cm.evaluate_batch(np.stack([P] * 5))
    assert cm.n_evaluations == 7
    cm.evaluate_batch([P, P[[0, -1]], np.vstack([P[:2], P[1:]])])
    assert cm.n_evaluations == 10
    # a fresh model starts again from zero
    assert ue.CostModel(sc).n_evaluations == 0


def test_cost_types():
    params, P = random_case(90_000, 5)
    sc, _ = make_pair(params)
    c = ue.CostModel(sc).evaluate(P)
    assert isinstance(c, ue.Cost)
    assert np.asarray(c.raw).dtype == np.float64 and np.asarray(c.normalized).dtype == np.float64
    assert isinstance(c.total, float)
    assert isinstance(c.feasible, bool | np.bool_)


def _bad_paths():
    good = np.array([(1.0, 1.0, 10.0), (3.0, 3.0, 12.0), (5.0, 5.0, 10.0)])
    nan = good.copy()
    nan[1, 2] = np.nan
    inf = good.copy()
    inf[1, 0] = np.inf
    ninf = good.copy()
    ninf[2, 1] = -np.inf
    return {
        "nan": nan,
        "inf": inf,
        "-inf": ninf,
        "shape (n,2)": good[:, :2],
        "shape (n,4)": np.hstack([good, good[:, :1]]),
        "1-D": good[0],
        "n=1": good[:1],
        "n=0": np.zeros((0, 3)),
        "3-D": good[None],
    }


@pytest.mark.parametrize("name", list(_bad_paths()))
def test_invalid_control_points_raise_value_error(name):
    params = {
        "heights": np.zeros((8, 8)),
        "cell": 1.0,
        "source": (1.0, 1.0, 10.0),
        "destination": (5.0, 5.0, 10.0),
    }
    sc, _ = make_pair(params)
    cm = ue.CostModel(sc)
    bad = _bad_paths()[name]
    with pytest.raises(ValueError, match="control_points"):
        cm.evaluate(bad)
    with pytest.raises(ValueError, match="control_points"):
        cm.evaluate_detailed(bad)


def _f3_all_angles(S: np.ndarray, theta_min: float) -> float:
    """f3 computed for every interior sample with acos, in the kernel's order of operations."""
    f3 = 0.0
    for i in range(1, S.shape[0] - 1):
        a, b = S[i - 1] - S[i], S[i + 1] - S[i]
        na = math.sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2])
        nb = math.sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2])
        if na == 0.0 or nb == 0.0:
            theta = 180.0
        else:
            cs = min(max((a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (na * nb), -1.0), 1.0)
            theta = math.degrees(math.acos(cs))
        p3 = (theta_min - theta) / theta_min
        if p3 > 0.0:
            f3 += p3
    return f3


@settings(max_examples=120, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    theta_min=st.sampled_from([1.0, 30.0, 50.0, 90.0, 150.0, 179.9, 179.999]),
    n=st.integers(3, 12),
    zigzag=st.floats(0.0, 30.0),
)
def test_curvature_skips_no_angle_that_counts(seed, theta_min, n, zigzag):
    """The kernel skips acos for clearly wide angles; f3 is bit-for-bit the full computation."""
    rng = np.random.default_rng(seed)
    t = ue.Terrain.hills(32, n_hills=5, max_height=20.0, seed=int(seed % 1000))
    s = ue.Scenario(
        terrain=t, source=(1.0, 1.0, 30.0), destination=(30.0, 29.0, 30.0), theta_min=theta_min
    )
    P = np.linspace(s.source, s.destination, n)
    P[1:-1, :2] += rng.uniform(-zigzag, zigzag, (n - 2, 2))
    P[1:-1, 2] += rng.uniform(0.0, 10.0, n - 2)
    P[:, :2] = np.clip(P[:, :2], 0.0, 31.0)
    d = ue.CostModel(s).evaluate_detailed(P)
    assert d.cost.raw[2] == _f3_all_angles(d.model_samples, theta_min)
