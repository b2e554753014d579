"""uavpath_env.model.terrain against SPEC §1 (terrain, generators, loading).

Expected values come from naive references (scalar bilinear interpolation
from ``tests/reference.py``, a loop ruggedness statistic written here), from
analytic cases (planes, a single paraboloid hill) or from the files the tests
write themselves.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import reference as ref  # tests/ is on pytest's pythonpath (pyproject.toml)
import tifffile
from hypothesis import given, settings
from hypothesis import strategies as st

import uavpath_env
from uavpath_env import Terrain

DATA = Path(uavpath_env.__file__).parent / "data"
CHRISTMAS_TIF = DATA / "terrains" / "christmas.tif"

GENERATORS = {
    "diamond_square": Terrain.diamond_square,
    "hills": Terrain.hills,
}
SIZES = [2, 3, 5, 17, 100, 128, 129, (5, 9), (9, 5), (30, 17), (2, 7)]


# --------------------------------------------------------------------------- references
def ref_roughness(H: np.ndarray) -> float:
    """The documented statistic, with loops: mean |5-point Laplacian| over the
    interior / mean |central-difference gradient| (one-sided at the border)."""
    ny, nx = H.shape
    grad = 0.0
    for j in range(ny):
        for i in range(nx):
            if i == 0:
                gx = H[j, 1] - H[j, 0]
            elif i == nx - 1:
                gx = H[j, nx - 1] - H[j, nx - 2]
            else:
                gx = (H[j, i + 1] - H[j, i - 1]) / 2.0
            if j == 0:
                gy = H[1, i] - H[0, i]
            elif j == ny - 1:
                gy = H[ny - 1, i] - H[ny - 2, i]
            else:
                gy = (H[j + 1, i] - H[j - 1, i]) / 2.0
            grad += math.hypot(gx, gy)
    grad /= nx * ny
    lap = 0.0
    for j in range(1, ny - 1):
        for i in range(1, nx - 1):
            lap += abs(H[j, i - 1] + H[j, i + 1] + H[j - 1, i] + H[j + 1, i] - 4.0 * H[j, i])
    lap /= (nx - 2) * (ny - 2)
    return lap / grad


def random_heights(seed: int, shape=(6, 8), scale=40.0) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-scale / 4, scale, shape)


# --------------------------------------------------------------------------- validation
@pytest.mark.parametrize(
    "heights",
    [
        pytest.param(np.array([[0.0, 1.0], [np.nan, 2.0]]), id="nan"),
        pytest.param(np.array([[0.0, np.inf], [1.0, 2.0]]), id="inf"),
        pytest.param(np.array([[0.0, -np.inf], [1.0, 2.0]]), id="-inf"),
        pytest.param(np.empty((0, 0)), id="empty-2d"),
        pytest.param(np.array([]), id="empty-1d"),
        pytest.param(np.array([1.0, 2.0, 3.0]), id="1-D"),
        pytest.param(np.zeros((1, 5)), id="1xN"),
        pytest.param(np.zeros((5, 1)), id="Nx1"),
        pytest.param(np.zeros((2, 2, 2)), id="3-D"),
        pytest.param(5.0, id="scalar"),
        pytest.param([["a", "b"], ["c", "d"]], id="strings"),
    ],
)
def test_invalid_heights_rejected_naming_field(heights):
    with pytest.raises(ValueError, match="heights"):
        Terrain(heights)


@pytest.mark.parametrize("cell", [0.0, -1.0, -1e-9, float("nan"), float("inf"), "abc", None])
def test_invalid_cell_size_rejected_naming_field(cell):
    with pytest.raises(ValueError, match="cell_size"):
        Terrain(np.zeros((3, 3)), cell_size=cell)


def test_negative_heights_allowed():
    H = np.array([[-5.0, -1.0, 0.5], [-3.0, -10.0, -2.0]])
    t = Terrain(H, cell_size=2.0)
    assert t.min_height == -10.0
    assert t.max_height == 0.5
    np.testing.assert_array_equal(t.heights, H)
    assert float(t.height(2.0, 2.0)) == -10.0


def test_shape_properties():
    H = random_heights(0, (4, 7))
    t = Terrain(H, cell_size=2.5)
    assert (t.ny, t.nx) == (4, 7)
    assert t.shape == (4, 7)
    assert t.x_max == 6 * 2.5
    assert t.y_max == 3 * 2.5
    assert t.cell_size == 2.5
    assert t.min_height == H.min()
    assert t.max_height == H.max()
    assert t.heights.dtype == np.float64
    assert t.heights.flags.c_contiguous


def test_default_cell_size_is_one():
    assert Terrain(np.zeros((2, 2))).cell_size == 1.0


def test_heights_read_only_and_copied():
    H = random_heights(1)
    t = Terrain(H)
    assert not t.heights.flags.writeable
    with pytest.raises(ValueError):
        t.heights[0, 0] = 123.0
    H[0, 0] = 999.0  # the caller's array is not shared
    assert t.heights[0, 0] != 999.0


def test_integer_heights_become_float64():
    t = Terrain(np.arange(6, dtype=np.int32).reshape(2, 3))
    assert t.heights.dtype == np.float64
    np.testing.assert_array_equal(t.heights, [[0, 1, 2], [3, 4, 5]])


def test_equality():
    H = random_heights(2)
    assert Terrain(H, 2.0) == Terrain(H.copy(), 2.0)
    assert Terrain(H, 2.0) != Terrain(H, 3.0)
    H2 = H.copy()
    H2[1, 1] += 1.0
    assert Terrain(H, 2.0) != Terrain(H2, 2.0)


# --------------------------------------------------------------------------- height(x, y)
def _special_points(t: Terrain, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    c, xm, ym = t.cell_size, t.x_max, t.y_max
    xs, ys = [], []
    # every node
    for j in range(t.ny):
        for i in range(t.nx):
            xs.append(i * c)
            ys.append(j * c)
    # the four edges, at random positions along them, and the corners
    for v in rng.uniform(0, 1, 5):
        xs += [0.0, xm, v * xm, v * xm]
        ys += [v * ym, v * ym, 0.0, ym]
    # outside on every side and diagonally (clamped)
    for dx, dy in [(-1, 0.5), (2, 0.5), (0.5, -1), (0.5, 2), (-1, -1), (2, 2), (-3, 5), (7, -2)]:
        xs.append(dx * xm)
        ys.append(dy * ym)
    xs += [-1e-12, xm + 1e-9, 1e300, -1e300]
    ys += [0.3 * ym, ym + 1e-9, 0.0, ym]
    # random interior points, and points just off grid lines
    n = 60
    xs += list(rng.uniform(0, xm, n))
    ys += list(rng.uniform(0, ym, n))
    xs += [c * k + 1e-13 for k in range(t.nx - 1)]
    ys += [ym / 3.0] * (t.nx - 1)
    return np.array(xs), np.array(ys)


@pytest.mark.parametrize("seed", range(5))
@pytest.mark.parametrize("cell", [1.0, 0.37, 5.0])
def test_height_matches_naive_bilinear(seed, cell):
    rng = np.random.default_rng(seed)
    shape = (int(rng.integers(2, 9)), int(rng.integers(2, 9)))
    t = Terrain(random_heights(seed, shape), cell_size=cell)
    xs, ys = _special_points(t, rng)
    got = t.height(xs, ys)
    want = np.array([ref.bilinear(t.heights, cell, x, y) for x, y in zip(xs, ys)])
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)


@settings(max_examples=30, deadline=None)
@given(
    ny=st.integers(2, 10),
    nx=st.integers(2, 10),
    cell=st.floats(0.05, 20.0),
    seed=st.integers(0, 2**32 - 1),
    xf=st.lists(st.floats(-1.5, 2.5), min_size=1, max_size=20),
    yf=st.lists(st.floats(-1.5, 2.5), min_size=1, max_size=20),
)
def test_height_matches_naive_bilinear_hypothesis(ny, nx, cell, seed, xf, yf):
    t = Terrain(random_heights(seed % 1000, (ny, nx)), cell_size=cell)
    k = min(len(xf), len(yf))
    xs = np.array(xf[:k]) * t.x_max
    ys = np.array(yf[:k]) * t.y_max
    got = t.height(xs, ys)
    want = np.array([ref.bilinear(t.heights, cell, x, y) for x, y in zip(xs, ys)])
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)


def test_height_exact_at_nodes():
    t = Terrain(random_heights(3, (5, 6)), cell_size=1.5)
    jj, ii = np.mgrid[0 : t.ny, 0 : t.nx]
    np.testing.assert_allclose(t.height(ii * 1.5, jj * 1.5), t.heights, rtol=0, atol=1e-12)


def test_height_row_and_axis_orientation():
    # heights[j, i] is at x = i * cell, y = j * cell: a terrain rising only
    # northward (with j) must not vary with x.
    H = np.repeat(np.arange(4.0)[:, None] * 10.0, 3, axis=1)  # (4, 3)
    t = Terrain(H, cell_size=2.0)
    assert t.x_max == 4.0 and t.y_max == 6.0
    np.testing.assert_allclose(t.height([0.0, 2.0, 4.0], 3.0), [15.0, 15.0, 15.0])
    np.testing.assert_allclose(t.height(1.0, [0.0, 2.0, 5.0, 6.0]), [0.0, 10.0, 25.0, 30.0])


def test_bilinear_reproduces_bilinear_functions_exactly():
    # a + b x + c y + d x y is reproduced exactly by bilinear interpolation
    cell = 0.5
    jj, ii = np.mgrid[0:7, 0:9].astype(float)
    X, Y = ii * cell, jj * cell

    def f(x, y):
        return 3.0 - 2.0 * x + 0.75 * y + 0.4 * x * y

    t = Terrain(f(X, Y), cell_size=cell)
    rng = np.random.default_rng(7)
    xs, ys = rng.uniform(0, t.x_max, 200), rng.uniform(0, t.y_max, 200)
    np.testing.assert_allclose(t.height(xs, ys), f(xs, ys), rtol=0, atol=1e-12)
    # outside: equals f at the clamped point
    xo, yo = np.array([-3.0, 10.0, 2.0]), np.array([1.0, -5.0, 99.0])
    np.testing.assert_allclose(
        t.height(xo, yo), f(np.clip(xo, 0, t.x_max), np.clip(yo, 0, t.y_max)), atol=1e-12
    )


def test_height_broadcasting_shapes():
    t = Terrain(random_heights(4, (5, 5)), cell_size=1.0)
    x = np.linspace(0, 4, 3)[:, None]  # (3, 1)
    y = np.linspace(0, 4, 4)  # (4,)
    out = t.height(x, y)
    assert out.shape == (3, 4)
    assert out.dtype == np.float64
    for a in range(3):
        for b in range(4):
            want = ref.bilinear(t.heights, 1.0, x[a, 0], y[b])
            assert out[a, b] == pytest.approx(want, abs=1e-12)
    assert t.height(1.5, 2.5).shape == ()
    assert t.height([1.0, 2.0], 0.5).shape == (2,)
    assert t.height(np.zeros((2, 3, 4)), 1.0).shape == (2, 3, 4)
    assert t.height(np.zeros((0,)), np.zeros((0,))).shape == (0,)
    # non-contiguous inputs
    xx = np.linspace(0, 4, 20)[::3]
    np.testing.assert_allclose(t.height(xx, xx), [ref.bilinear(t.heights, 1.0, v, v) for v in xx])
    with pytest.raises(ValueError):
        t.height(np.zeros(3), np.zeros(4))


def test_contains():
    t = Terrain(np.zeros((4, 6)), cell_size=2.0)  # [0, 10] x [0, 6]
    xs = np.array([0.0, 10.0, 5.0, -1e-9, 10.0 + 1e-9, 5.0, 5.0, 0.0, 10.0])
    ys = np.array([0.0, 6.0, 3.0, 3.0, 3.0, -0.1, 6.1, 6.0, 0.0])
    want = [True, True, True, False, False, False, False, True, True]
    got = t.contains(xs, ys)
    assert got.dtype == bool
    np.testing.assert_array_equal(got, want)
    assert t.contains(np.zeros((2, 1)), np.array([0.0, 7.0, 3.0])).shape == (2, 3)
    assert bool(t.contains(10.0, 6.0))
    assert not bool(t.contains(np.nan, 1.0))


# --------------------------------------------------------------------------- generators
@pytest.mark.parametrize("gen", list(GENERATORS))
@pytest.mark.parametrize("size", SIZES, ids=str)
def test_generator_shape_and_range(gen, size):
    mh = 37.5
    t = GENERATORS[gen](size, max_height=mh, seed=11)
    shape = (size, size) if isinstance(size, int) else tuple(size)
    assert t.shape == shape
    H = t.heights
    assert H.dtype == np.float64
    assert np.isfinite(H).all()
    assert H.min() == 0.0
    assert H.max() == pytest.approx(mh, rel=1e-12)
    assert (H >= 0.0).all()
    assert (H <= mh * (1 + 1e-12)).all()
    assert len(np.unique(H)) > 1


@pytest.mark.parametrize("gen", list(GENERATORS))
def test_generator_max_is_exactly_max_height(gen):
    bad = []
    for size in (2, 3, 17, 128):
        for mh in (50.0, 60.0, 1.0, 123.456, 0.3):
            for seed in range(6):
                H = GENERATORS[gen](size, max_height=mh, seed=seed).heights
                if H.max() != mh:
                    bad.append((size, mh, seed, float(H.max())))
    assert not bad, bad[:5]


@pytest.mark.parametrize("gen", list(GENERATORS))
@pytest.mark.parametrize("size", [2, 3, 17, (6, 11)], ids=str)
def test_generator_seeds(gen, size):
    f = GENERATORS[gen]
    a = f(size, seed=5)
    b = f(size, seed=5)
    c = f(size, seed=6)
    np.testing.assert_array_equal(a.heights, b.heights)
    assert not np.array_equal(a.heights, c.heights)
    # a numpy Generator works as a seed, deterministically, and is consumed
    g1, g2 = np.random.default_rng(99), np.random.default_rng(99)
    t1, t2 = f(size, seed=g1), f(size, seed=g2)
    np.testing.assert_array_equal(t1.heights, t2.heights)
    t3 = f(size, seed=g1)  # same generator again: it has advanced
    assert not np.array_equal(t1.heights, t3.heights)
    assert not np.array_equal(f(size, seed=np.random.default_rng(100)).heights, t1.heights)


@pytest.mark.parametrize("gen", list(GENERATORS))
def test_generator_cell_size(gen):
    t = GENERATORS[gen](9, seed=1, cell_size=4.0)
    assert t.cell_size == 4.0
    assert t.x_max == 32.0
    np.testing.assert_array_equal(t.heights, GENERATORS[gen](9, seed=1).heights)


@pytest.mark.parametrize("gen", list(GENERATORS))
@pytest.mark.parametrize("size", [1, 0, -3, (1, 5), (5, 1), (3,), (2, 3, 4), None], ids=str)
def test_generator_invalid_size(gen, size):
    with pytest.raises(ValueError, match="size"):
        GENERATORS[gen](size, seed=0)


@pytest.mark.parametrize("gen", list(GENERATORS))
def test_generator_non_numeric_size_names_field(gen):
    for size in ("big", ("a", 3)):
        with pytest.raises(ValueError, match="size"):
            GENERATORS[gen](size, seed=0)


@pytest.mark.parametrize("gen", list(GENERATORS))
@pytest.mark.parametrize("mh", [0.0, -1.0, float("nan"), float("inf")])
def test_generator_invalid_max_height(gen, mh):
    with pytest.raises(ValueError, match="max_height"):
        GENERATORS[gen](5, max_height=mh, seed=0)


@pytest.mark.parametrize("gen", list(GENERATORS))
@pytest.mark.parametrize("seed", [-1, 1.5, "x", True])
def test_generator_invalid_seed(gen, seed):
    with pytest.raises(ValueError, match="seed"):
        GENERATORS[gen](5, seed=seed)


@pytest.mark.parametrize("r", [0.0, -0.5, 1.5, 2.0, float("nan"), float("inf"), -float("inf")])
def test_diamond_square_invalid_roughness(r):
    with pytest.raises(ValueError, match="roughness"):
        Terrain.diamond_square(17, roughness=r, seed=0)


def test_diamond_square_roughness_one_is_valid():
    t = Terrain.diamond_square(17, roughness=1.0, seed=0)
    assert t.shape == (17, 17)


@pytest.mark.parametrize("n", [0, -2, 1.5, True])
def test_hills_invalid_n_hills(n):
    with pytest.raises(ValueError, match="n_hills"):
        Terrain.hills(17, n_hills=n, seed=0)


@pytest.mark.parametrize("rr", [(0.0, 3.0), (5.0, 2.0), (-1.0, 2.0), (1.0,), "ab"])
def test_hills_invalid_radius_range(rr):
    with pytest.raises(ValueError, match="radius_range"):
        Terrain.hills(17, radius_range=rr, seed=0)


@pytest.mark.parametrize("seed", range(4))
def test_single_hill_is_clipped_paraboloid(seed):
    # Eq. 13 with one hill: heights = s * max(0, r^2 - ((x-cx)^2 + (y-cy)^2)),
    # grid units.  On the raised nodes h is exactly quadratic with equal
    # x^2 / y^2 coefficients; the fitted radius is the drawn one.
    r = 7.0
    t = Terrain.hills((30, 34), n_hills=1, radius_range=(r, r), max_height=20.0, seed=seed)
    H = t.heights
    jj, ii = np.mgrid[0 : t.ny, 0 : t.nx].astype(float)
    up = H > 0
    assert up.sum() >= 10
    A = np.column_stack([np.ones(up.sum()), ii[up], jj[up], ii[up] ** 2 + jj[up] ** 2])
    coef, *_ = np.linalg.lstsq(A, H[up], rcond=None)
    np.testing.assert_allclose(A @ coef, H[up], rtol=0, atol=1e-9)
    s = -coef[3]
    assert s > 0
    cx, cy = coef[1] / (2 * s), coef[2] / (2 * s)
    r2 = coef[0] / s + cx**2 + cy**2
    assert math.sqrt(r2) == pytest.approx(r, rel=1e-9)
    assert 0.0 <= cx <= t.nx - 1 and 0.0 <= cy <= t.ny - 1
    # every node outside the disc is at 0 (flat start)
    d2 = (ii - cx) ** 2 + (jj - cy) ** 2
    assert (H[d2 >= r2 * (1 + 1e-9)] == 0.0).all()
    assert (H[d2 < r2 * (1 - 1e-9)] > 0.0).all()


def test_hills_are_a_sum_of_paraboloids_within_radius_range():
    # with radii in a small range no hill reaches beyond r_hi of its centre:
    # the raised area cannot exceed n_hills discs of radius r_hi
    t = Terrain.hills(64, n_hills=3, radius_range=(3.0, 4.0), seed=2)
    assert (t.heights > 0).sum() <= 3 * math.pi * 4.0**2 + 1


# --------------------------------------------------------------------------- roughness
def test_roughness_matches_naive_reference():
    for seed in range(3):
        H = random_heights(seed, (7, 9))
        assert Terrain(H).ruggedness() == pytest.approx(ref_roughness(H), rel=1e-12)
    H = Terrain.diamond_square(17, seed=1).heights
    assert Terrain(H).ruggedness() == pytest.approx(ref_roughness(H), rel=1e-12)


@pytest.mark.parametrize("seed", range(5))
def test_roughness_hills_below_diamond_square(seed):
    h = Terrain.hills(64, seed=seed).ruggedness()
    d = Terrain.diamond_square(64, seed=seed).ruggedness()
    assert 0.0 < h < d


def test_roughness_plane_and_constant_are_zero():
    jj, ii = np.mgrid[0:20, 0:30].astype(float)
    for a, b, c in [(1.0, 0.0, 0.0), (0.3, -2.0, 50.0), (0.0, 0.7, -10.0)]:
        assert Terrain(a * ii + b * jj + c).ruggedness() == pytest.approx(0.0, abs=1e-9)
    assert Terrain(np.full((5, 5), 3.0)).ruggedness() == 0.0
    assert Terrain(np.zeros((2, 2))).ruggedness() == 0.0


@pytest.mark.parametrize("k", [1e-3, 0.5, 3.7, 1e4])
def test_roughness_invariant_to_height_scale_and_offset(k):
    H = Terrain.diamond_square(33, seed=4).heights
    r0 = Terrain(H).ruggedness()
    assert Terrain(k * H).ruggedness() == pytest.approx(r0, rel=1e-9)
    assert Terrain(k * H - 17.0).ruggedness() == pytest.approx(r0, rel=1e-9)
    # per-cell units: the cell size does not change it either
    assert Terrain(H, cell_size=7.5).ruggedness() == pytest.approx(r0, rel=1e-12)


def test_roughness_increases_with_roughness_argument():
    rs = [0.2, 0.35, 0.5, 0.65, 0.8, 0.95]
    means = [
        np.mean([Terrain.diamond_square(65, roughness=r, seed=s).ruggedness() for s in range(6)])
        for r in rs
    ]
    assert all(b > a for a, b in zip(means, means[1:])), means


def test_roughness_is_a_float_and_cached():
    t = Terrain.hills(17, seed=0)
    r = t.ruggedness()
    assert isinstance(r, float)
    assert t.ruggedness() == r


# --------------------------------------------------------------------------- Terrain.load
def test_load_npy(tmp_path):
    H = random_heights(5, (4, 6))
    p = tmp_path / "h.npy"
    np.save(p, H)
    t = Terrain.load(p)
    np.testing.assert_array_equal(t.heights, H)
    assert t.cell_size == 1.0
    assert Terrain.load(str(p), cell_size=2.5).cell_size == 2.5
    assert t.origin is not None and Path(t.origin["file"]).resolve() == p.resolve()


def test_load_npy_integer_and_negative(tmp_path):
    H = np.array([[-3, 0, 4], [7, -120, 5]], dtype=np.int16)
    p = tmp_path / "h.npy"
    np.save(p, H)
    t = Terrain.load(p)
    assert t.heights.dtype == np.float64
    np.testing.assert_array_equal(t.heights, H.astype(float))


@pytest.mark.parametrize("key", ["heights", "elevation"])
def test_load_npz_keys(tmp_path, key):
    H = random_heights(6, (3, 5))
    p = tmp_path / "h.npz"
    np.savez(p, **{key: H})
    t = Terrain.load(p)
    np.testing.assert_array_equal(t.heights, H)
    assert t.cell_size == 1.0


def test_load_npz_cell_size_and_override(tmp_path):
    H = random_heights(7, (3, 5))
    p = tmp_path / "h.npz"
    np.savez_compressed(p, elevation=H, cell_size=3.0)
    t = Terrain.load(p)
    assert t.cell_size == 3.0
    np.testing.assert_array_equal(t.heights, H)
    assert Terrain.load(p, cell_size=7.0).cell_size == 7.0


def test_load_npz_prefers_heights_over_elevation(tmp_path):
    p = tmp_path / "h.npz"
    np.savez(p, heights=np.ones((2, 2)), elevation=np.zeros((2, 2)))
    np.testing.assert_array_equal(Terrain.load(p).heights, np.ones((2, 2)))


def test_load_uppercase_suffix(tmp_path):
    p = tmp_path / "H.NPY"
    np.save(tmp_path / "tmp.npy", np.ones((2, 3)))
    (tmp_path / "tmp.npy").rename(p)
    assert Terrain.load(p).shape == (2, 3)


def test_load_missing_file(tmp_path):
    p = tmp_path / "nope.npy"
    with pytest.raises(ValueError, match="not found") as ei:
        Terrain.load(p)
    assert "nope.npy" in str(ei.value)


def test_load_directory_is_not_a_file(tmp_path):
    d = tmp_path / "dir.npy"
    d.mkdir()
    with pytest.raises(ValueError, match="dir.npy"):
        Terrain.load(d)


def test_load_unknown_suffix(tmp_path):
    p = tmp_path / "h.csv"
    p.write_text("1,2\n3,4\n")
    with pytest.raises(ValueError, match="suffix") as ei:
        Terrain.load(p)
    assert ".csv" in str(ei.value)


def test_load_npz_without_heights(tmp_path):
    p = tmp_path / "h.npz"
    np.savez(p, dem=np.ones((3, 3)))
    with pytest.raises(ValueError, match="heights") as ei:
        Terrain.load(p)
    assert "elevation" in str(ei.value)


def test_load_npy_with_nan(tmp_path):
    H = np.ones((3, 3))
    H[1, 2] = np.nan
    p = tmp_path / "h.npy"
    np.save(p, H)
    with pytest.raises(ValueError, match="finite"):
        Terrain.load(p)


def test_load_npy_one_dimensional(tmp_path):
    p = tmp_path / "h.npy"
    np.save(p, np.arange(5.0))
    with pytest.raises(ValueError, match="2-D"):
        Terrain.load(p)


def test_load_npy_object_array(tmp_path):
    p = tmp_path / "h.npy"
    np.save(p, np.array([[1, None], [2, 3]], dtype=object), allow_pickle=True)
    with pytest.raises(ValueError):
        Terrain.load(p)


def test_load_npz_negative_cell_size(tmp_path):
    p = tmp_path / "h.npz"
    np.savez(p, heights=np.ones((3, 3)), cell_size=-2.0)
    with pytest.raises(ValueError, match="cell_size"):
        Terrain.load(p)


def test_load_npz_zero_cell_size(tmp_path):
    p = tmp_path / "h.npz"
    np.savez(p, heights=np.ones((3, 3)), cell_size=0.0)
    with pytest.raises(ValueError, match="cell_size"):
        Terrain.load(p)


@pytest.mark.parametrize("suffix", [".npy", ".npz", ".tif"])
def test_load_corrupt_file_raises_value_error(tmp_path, suffix):
    p = tmp_path / f"corrupt{suffix}"
    p.write_bytes(b"this is not a terrain file at all" * 4)
    with pytest.raises(ValueError):
        Terrain.load(p)


def test_load_truncated_npy(tmp_path):
    p = tmp_path / "trunc.npy"
    np.save(p, np.ones((50, 50)))
    p.write_bytes(p.read_bytes()[:300])
    with pytest.raises(ValueError):
        Terrain.load(p)


@pytest.mark.parametrize("suffix", [".npy", ".npz", ".tif"])
def test_load_corrupt_file_message_names_file(tmp_path, suffix):
    p = tmp_path / f"corrupt{suffix}"
    p.write_bytes(b"this is not a terrain file at all" * 4)
    with pytest.raises(ValueError) as ei:
        Terrain.load(p)
    assert p.name in str(ei.value)


# --------------------------------------------------------------------------- GeoTIFF
def test_load_shipped_christmas_geotiff():
    t = Terrain.load(CHRISTMAS_TIF)
    assert t.shape == (879, 1045)
    assert t.cell_size == 5.0
    assert np.isfinite(t.heights).all()
    assert 45.0 < t.min_height < 55.0
    assert 290.0 < t.max_height < 300.0
    assert t.x_max == 1044 * 5.0 and t.y_max == 878 * 5.0


def _tif_array() -> np.ndarray:
    # distinct rows and columns so a flip or transpose shows
    jj, ii = np.mgrid[0:5, 0:7]
    return (100.0 * jj + ii + 0.25).astype(np.float32)


@pytest.mark.parametrize("suffix", [".tif", ".tiff"])
def test_geotiff_round_trip_without_pixel_scale(tmp_path, suffix):
    A = _tif_array()
    p = tmp_path / f"dem{suffix}"
    tifffile.imwrite(p, A)
    t = Terrain.load(p)
    assert t.shape == (5, 7)
    assert t.cell_size == 1.0
    np.testing.assert_array_equal(t.heights, A.astype(np.float64))
    assert Terrain.load(p, cell_size=3.0).cell_size == 3.0


def test_geotiff_round_trip_with_pixel_scale_and_row_order(tmp_path):
    A = _tif_array()
    p = tmp_path / "dem.tif"
    tifffile.imwrite(p, A, extratags=[(33550, "d", 3, (2.0, 2.0, 0.0), False)])
    t = Terrain.load(p)
    assert t.cell_size == 2.0
    np.testing.assert_array_equal(t.heights, A.astype(np.float64))
    # row j of the file at y = j * cell, column i at x = i * cell
    for j in range(A.shape[0]):
        for i in range(A.shape[1]):
            assert float(t.height(i * 2.0, j * 2.0)) == pytest.approx(float(A[j, i]), abs=1e-9)
    # explicit cell_size overrides the tag
    assert Terrain.load(p, cell_size=0.5).cell_size == 0.5


def test_geotiff_integer_dem(tmp_path):
    A = np.array([[-12, 0, 3], [400, 5, -1]], dtype=np.int16)
    p = tmp_path / "dem.tif"
    tifffile.imwrite(p, A)
    t = Terrain.load(p)
    assert t.heights.dtype == np.float64
    np.testing.assert_array_equal(t.heights, A.astype(float))


def test_geotiff_nodata_pixels_rejected(tmp_path):
    A = _tif_array()
    A[2, 3] = -9999.0
    p = tmp_path / "dem.tif"
    tifffile.imwrite(p, A, extratags=[(42113, "s", 0, "-9999", False)])
    with pytest.raises(ValueError, match="finite"):
        Terrain.load(p)


# ------------------------------------------------------------------ resource limit (issue 11)
def test_huge_generated_terrain_refused_before_allocation(monkeypatch):
    """A 10^10-cell terrain is refused at once, naming the field, not after a 128 GiB malloc."""
    import time

    from uavpath_env.model.terrain import MAX_TERRAIN_CELLS

    assert MAX_TERRAIN_CELLS == 10**8
    calls = []
    real_zeros = np.zeros
    monkeypatch.setattr(np, "zeros", lambda *a, **k: calls.append(a) or real_zeros(*a, **k))
    t0 = time.perf_counter()
    for make in (Terrain.diamond_square, Terrain.hills):
        with pytest.raises(ValueError, match=r"size.*cells.*UAVPATH_MAX_TERRAIN_CELLS"):
            make(size=[100000, 100000])
    # diamond-square's working grid (side 2^k + 1) counts: 9000^2 needs 16385^2
    with pytest.raises(ValueError, match=r"size.*16385 x 16385"):
        Terrain.diamond_square(size=9000)
    assert time.perf_counter() - t0 < 1.0
    assert all(np.prod(a[0]) < 10**6 for a in calls)  # nothing terrain-sized allocated


def test_terrain_cell_limit_env_var(monkeypatch, tmp_path):
    monkeypatch.setenv("UAVPATH_MAX_TERRAIN_CELLS", "100")
    Terrain.hills(size=10, n_hills=2)  # 100 cells: at the limit
    with pytest.raises(ValueError, match="size"):
        Terrain.hills(size=11, n_hills=2)
    with pytest.raises(ValueError, match="size"):
        Terrain.diamond_square(size=10)  # its 17 x 17 working grid
    with pytest.raises(ValueError, match="heights"):
        Terrain(np.zeros((11, 11)))
    np.save(tmp_path / "big.npy", np.zeros((11, 11)))
    np.savez(tmp_path / "big.npz", heights=np.zeros((11, 11)))
    for name in ("big.npy", "big.npz"):
        with pytest.raises(ValueError, match="cells"):
            Terrain.load(tmp_path / name)
    monkeypatch.setenv("UAVPATH_MAX_TERRAIN_CELLS", "lots")
    with pytest.raises(ValueError, match="UAVPATH_MAX_TERRAIN_CELLS"):
        Terrain.hills(size=4, n_hills=1)
    monkeypatch.setenv("UAVPATH_MAX_TERRAIN_CELLS", "200")
    assert Terrain.hills(size=11, n_hills=2).shape == (11, 11)
