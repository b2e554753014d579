"""The lazy line-of-sight raster (issue 22): the values of SPEC §4 bit for bit, traced on demand."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import uavpath_env as ue
from uavpath_env.model import visibility as vis

LOS_WEIGHTS = (0.2, 0.1, 0.2, 0.15, 0.2, 0.15)


def _scenario(n: int, seed: int, obs_xy=(0.5, 0.45)) -> ue.Scenario:
    span = (n - 1) * 10.0
    d = {
        "name": f"los-{n}-{seed}",
        "terrain": {
            "generator": "diamond_square",
            "size": n,
            "roughness": 0.6,
            "max_height": 200.0,
            "seed": seed,
            "cell_size": 10.0,
        },
        "source": {"xy": [0.1 * span, 0.1 * span], "clearance": 40.0},
        "destination": {"xy": [0.9 * span, 0.9 * span], "clearance": 40.0},
        "observer": {"xy": [obs_xy[0] * span, obs_xy[1] * span], "clearance": 5.0},
        "d_min": 10.0,
        "d_max": 100.0,
        "weights": list(LOS_WEIGHTS),
    }
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return ue.Scenario.from_dict(d)


def _trace_naive(H, cell, o, b, a):
    """SPEC §4 f6 for one node, in plain Python (an independent reference)."""
    ny, nx = H.shape

    def h(x, y):
        fx = min(max(x / cell, 0.0), nx - 1)
        fy = min(max(y / cell, 0.0), ny - 1)
        i0 = min(int(np.floor(fx)), nx - 2)
        j0 = min(int(np.floor(fy)), ny - 2)
        tx, ty = fx - i0, fy - j0
        return (
            (1 - tx) * (1 - ty) * H[j0, i0]
            + tx * (1 - ty) * H[j0, i0 + 1]
            + (1 - tx) * ty * H[j0 + 1, i0]
            + tx * ty * H[j0 + 1, i0 + 1]
        )

    dx, dy = a * cell - o[0], b * cell - o[1]
    K = max(2, int(np.ceil(np.hypot(dx, dy) / (0.5 * cell))))
    best = H[b, a]
    for j in range(1, K):
        t = j / K
        best = max(best, o[2] + (h(o[0] + t * dx, o[1] + t * dy) - o[2]) * K / j)
    return best


@pytest.fixture(autouse=True)
def _fresh(tmp_path, monkeypatch):
    monkeypatch.setenv("UAVPATH_CACHE", str(tmp_path / "cache"))
    vis.clear_memo()
    yield
    vis.clear_memo()


def test_lazy_raster_traces_only_what_the_search_reads_and_matches_the_full_one():
    s = _scenario(129, 3)
    cm = ue.CostModel(s)
    rng = np.random.default_rng(0)
    paths = [ue.initial_path(s, 6, rng) for _ in range(20)]
    lazy_totals = [cm.evaluate(p).total for p in paths]
    frac = vis.traced_fraction(s.terrain, s.observer_point)
    assert 0.0 < frac < 0.5  # lazy: far from the whole raster
    L = s.lazy_visibility.copy()
    full = vis.compute_visibility(s.terrain, s.observer_point)
    seen = ~np.isnan(L)
    assert np.array_equal(L[seen], full[seen])  # bit for bit
    # the full raster (filled from the lazy one) gives the same costs, one by one and in a batch
    V = s.visibility
    assert np.array_equal(V, full) and not V.flags.writeable
    cm2 = ue.CostModel(s)
    assert [cm2.evaluate(p).total for p in paths] == lazy_totals
    assert list(cm2.evaluate_batch(paths).total) == lazy_totals


def test_batch_first_equals_one_by_one():
    """The parallel batch kernel traces nodes too; the costs are those of the serial one."""
    s = _scenario(97, 5)
    rng = np.random.default_rng(1)
    paths = [ue.initial_path(s, int(k), rng) for k in rng.integers(3, 9, 24)]
    batch = ue.CostModel(s).evaluate_batch(paths).total
    vis.clear_memo()
    one = [ue.CostModel(s).evaluate(p).total for p in paths]
    assert list(batch) == one


@settings(max_examples=12, deadline=None)
@given(
    seed=st.integers(0, 50),
    ox=st.floats(0.0, 1.0),
    oy=st.floats(0.0, 1.0),
    nodes=st.lists(st.tuples(st.integers(0, 32), st.integers(0, 32)), min_size=1, max_size=6),
)
def test_traced_nodes_match_a_naive_reference(seed, ox, oy, nodes):
    vis.clear_memo()
    s = _scenario(33, seed, (ox, oy))
    cm = ue.CostModel(s)
    cm.evaluate(ue.initial_path(s, 5, np.random.default_rng(seed)))
    L = s.lazy_visibility
    H, cell, o = s.terrain.heights, s.terrain.cell_size, s.observer_point
    for b, a in nodes + [tuple(np.argwhere(~np.isnan(L))[0])]:
        if not np.isnan(L[b, a]):
            assert L[b, a] == pytest.approx(_trace_naive(H, cell, o, b, a), rel=1e-12, abs=1e-9)


def test_partial_raster_is_saved_and_extended(tmp_path):
    s = _scenario(257, 9)  # over DISK_MIN_NODES: the disk cache is used
    assert s.terrain.heights.size > vis.DISK_MIN_NODES
    ue.CostModel(s).evaluate(ue.initial_path(s, 6, np.random.default_rng(2)))
    before = s.lazy_visibility.copy()
    path = vis.save_partial(s.terrain, s.observer_point)
    assert path is not None and path.is_file() and path.name.endswith(".partial.npy")
    vis.clear_memo()  # a new process, as far as the memo goes
    again = s.lazy_visibility
    assert np.array_equal(np.isnan(again), np.isnan(before))
    assert np.array_equal(again[~np.isnan(again)], before[~np.isnan(before)])
    full = s.visibility  # extends the partial raster, writes the full one, drops the partial
    assert np.array_equal(full, vis.compute_visibility(s.terrain, s.observer_point))
    assert not path.exists()
    vis.clear_memo()
    assert vis.traced_fraction(s.terrain, s.observer_point) == 0.0
    assert not np.isnan(s.lazy_visibility).any()  # the full raster, from disk


@pytest.mark.slow
def test_whole_plan_on_a_large_tile_is_the_same_path_lazily_and_fully_traced(tmp_path):
    """A 1025^2 line-of-sight plan (the planner's default agent): lazily, then with the full
    raster traced first; the same path, bit for bit (bench_plan_dem.py does 3601^2)."""
    from agents import make_agent
    from experiments.runs.planner import plan_certified

    n, cell = 1025, 30.0
    span = (n - 1) * cell
    d = {
        "name": "tile",
        "terrain": {
            "generator": "diamond_square",
            "size": n,
            "roughness": 0.55,
            "max_height": 900.0,
            "seed": 11,
            "cell_size": cell,
        },
        "source": {"xy": [0.05 * span, 0.05 * span], "clearance": 150.0},
        "destination": {"xy": [0.95 * span, 0.95 * span], "clearance": 150.0},
        "observer": {"xy": [0.05 * span, 0.05 * span], "clearance": 150.0},
        "d_min": 100.0,
        "d_max": 400.0,
        "weights": [0.2, 0.2, 0.2, 0.2, 0.15, 0.05],
        "n_max": "auto",
    }
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        s = ue.Scenario.from_dict(d)
        lazy = plan_certified(make_agent("GR-AM"), s, 0, 5000)
        frac = vis.traced_fraction(s.terrain, s.observer_point)
        vis.clear_memo()
        s.visibility  # noqa: B018 - the whole raster, traced before the plan
        full = plan_certified(make_agent("GR-AM"), s, 0, 5000)
    assert frac < 0.2
    assert np.array_equal(lazy.result.best_points, full.result.best_points)
    assert np.array_equal(lazy.result.trace, full.result.trace)
