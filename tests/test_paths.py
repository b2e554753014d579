"""uavpath_env.model.paths against SPEC §3 and §5 and the naive reference."""

from __future__ import annotations

import numpy as np
import pytest
import reference as ref  # tests/ is on pytest's pythonpath (pyproject.toml)

from uavpath_env.model import paths

NS = list(range(2, 13))
MS = [2, 3, 50]


@pytest.mark.parametrize("n", NS)
def test_degree(n):
    assert paths.degree(n) == min(3, n - 1)


@pytest.mark.parametrize("n", NS)
def test_knot_vector_matches_spec(n):
    k = min(3, n - 1)
    expected = [0.0] * (k + 1) + [j / (n - k) for j in range(1, n - k)] + [1.0] * (k + 1)
    t = np.asarray(paths.knot_vector(n))
    assert t.shape == (n + k + 1,)
    np.testing.assert_allclose(t, expected, rtol=0, atol=1e-15)
    np.testing.assert_allclose(t, ref.knot_vector(n), rtol=0, atol=1e-15)


@pytest.mark.parametrize("m", MS)
@pytest.mark.parametrize("n", NS)
def test_design_matrix_matches_cox_de_boor(n, m):
    B = paths.design_matrix(n, m)
    assert B.shape == (m, n)
    assert B.dtype == np.float64
    np.testing.assert_allclose(B, ref.design_matrix(n, m), rtol=0, atol=1e-12)
    np.testing.assert_allclose(B.sum(axis=1), np.ones(m), rtol=0, atol=1e-12)
    assert np.all(B >= -1e-15)
    # clamped: the first sample is P[0], the last P[-1]
    np.testing.assert_allclose(B[0], np.eye(n)[0], atol=1e-15)
    np.testing.assert_allclose(B[-1], np.eye(n)[-1], atol=1e-15)


def test_design_matrix_cached_and_read_only():
    B1 = paths.design_matrix(6, 50)
    B2 = paths.design_matrix(6, 50)
    assert B1 is B2
    assert not B1.flags.writeable
    with pytest.raises(ValueError):
        B1[0, 0] = 5.0
    assert B1[0, 0] == 1.0


@pytest.mark.parametrize("m", [2, 3, 17, 50])
@pytest.mark.parametrize("n", NS)
def test_curve_matches_reference_and_endpoints(n, m):
    rng = np.random.default_rng(1000 * n + m)
    P = rng.uniform(-50.0, 150.0, size=(n, 3))
    c = np.asarray(paths.curve(P, m))
    assert c.shape == (m, 3)
    np.testing.assert_allclose(c, ref.curve(P, m), rtol=1e-12, atol=1e-10)
    np.testing.assert_allclose(c[0], P[0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(c[-1], P[-1], rtol=0, atol=1e-12)


def test_curve_degree_1_is_the_straight_segment():
    P = np.array([[1.0, 2.0, 3.0], [11.0, -4.0, 8.0]])
    m = 11
    c = np.asarray(paths.curve(P, m))
    u = np.arange(m) / (m - 1)
    expected = P[0] + u[:, None] * (P[1] - P[0])
    np.testing.assert_allclose(c, expected, rtol=0, atol=1e-12)


def test_curve_degree_2_is_the_quadratic_bezier():
    P = np.array([[0.0, 0.0, 0.0], [5.0, 10.0, 2.0], [10.0, 0.0, 4.0]])
    m = 9
    c = np.asarray(paths.curve(P, m))
    u = (np.arange(m) / (m - 1))[:, None]
    expected = (1 - u) ** 2 * P[0] + 2 * u * (1 - u) * P[1] + u**2 * P[2]
    np.testing.assert_allclose(c, expected, rtol=0, atol=1e-12)


def test_curve_degree_3_with_4_points_is_the_cubic_bezier():
    P = np.array([[0.0, 0.0, 0.0], [3.0, 9.0, 1.0], [7.0, -9.0, 2.0], [10.0, 0.0, 5.0]])
    m = 13
    c = np.asarray(paths.curve(P, m))
    u = (np.arange(m) / (m - 1))[:, None]
    expected = (
        (1 - u) ** 3 * P[0] + 3 * u * (1 - u) ** 2 * P[1] + 3 * u**2 * (1 - u) * P[2] + u**3 * P[3]
    )
    np.testing.assert_allclose(c, expected, rtol=0, atol=1e-12)


@pytest.mark.parametrize("n", NS)
def test_greville_matches_spec(n):
    k = min(3, n - 1)
    t = ref.knot_vector(n)
    expected = [sum(t[j + 1 : j + k + 1]) / k for j in range(n)]
    xi = np.asarray(paths.greville(n))
    assert xi.shape == (n,)
    np.testing.assert_allclose(xi, expected, rtol=0, atol=1e-15)
    assert xi[0] == 0.0
    assert xi[-1] == pytest.approx(1.0, abs=1e-15)
    assert np.all(np.diff(xi) > 0)


@pytest.mark.parametrize("m", [2, 3, 4, 7, 13, 49, 50, 61])
@pytest.mark.parametrize("n", NS)
def test_sample_segments_match_spec(n, m):
    seg = np.asarray(paths.sample_segments(n, m))
    assert seg.shape == (m,)
    assert seg.dtype == np.int64
    np.testing.assert_array_equal(seg, ref.sample_segments(n, m))
    assert seg[0] == 0
    assert seg[-1] == n - 2
    assert np.all(np.diff(seg) >= 0)
    assert seg.min() >= 0 and seg.max() <= n - 2


def test_sample_segments_ties_go_to_the_right_segment():
    # n = 5: xi = (0, 1/6, 1/2, 5/6, 1); with m = 3, u_1 = 0.5 == xi_2 -> segment 2.
    np.testing.assert_array_equal(paths.sample_segments(5, 3), [0, 2, 3])
    # n = 3: xi = (0, 1/2, 1); m = 5: u = 0, .25, .5, .75, 1
    np.testing.assert_array_equal(paths.sample_segments(3, 5), [0, 0, 1, 1, 1])
    # n = 2: one segment holds everything
    np.testing.assert_array_equal(paths.sample_segments(2, 4), [0, 0, 0, 0])
