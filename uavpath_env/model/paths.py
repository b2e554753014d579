"""Clamped B-spline paths (SPEC §3) and Greville segment attribution (SPEC §5).

A path is an ``(n, 3)`` array of control points in world metres; ``P[0]`` is
the source and ``P[-1]`` the destination.  Its curve is the clamped B-spline
of degree ``k = min(3, n - 1)`` on the uniform clamped knot vector, sampled
at ``u_i = i / (m - 1)``.
"""

from __future__ import annotations

from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike
from scipy.interpolate import BSpline

from uavpath_env.model import _kernels
from uavpath_env.model.validation import check_int

if TYPE_CHECKING:
    from uavpath_env.model.scenario import Scenario

__all__ = [
    "as_control_points",
    "curve",
    "degree",
    "design_matrix",
    "greville",
    "initial_path",
    "knot_vector",
    "sample_segments",
]


def degree(n: int) -> int:
    """B-spline degree for ``n`` control points: ``min(3, n - 1)``."""
    return min(3, n - 1)


def _check_n(n: int, field: str = "n") -> int:
    return check_int(n, field, low=2)


@lru_cache(maxsize=256)
def knot_vector(n: int) -> np.ndarray:
    """Uniform clamped knot vector for ``n`` control points, shape ``(n + k + 1,)``.

    ``k + 1`` zeros, the ``n - k - 1`` interior knots ``1/(n-k), 2/(n-k), ...``
    and ``k + 1`` ones.
    """
    n = _check_n(n)
    k = degree(n)
    inner = np.arange(1, n - k) / (n - k)
    t = np.concatenate([np.zeros(k + 1), inner, np.ones(k + 1)])
    t.setflags(write=False)
    return t


@lru_cache(maxsize=256)
def design_matrix(n: int, m: int) -> np.ndarray:
    """Basis values ``B[i, j] = N_{j,k}(u_i)``, shape ``(m, n)``, read-only and cached.

    Built with :meth:`scipy.interpolate.BSpline.design_matrix`; the curve
    samples of a path ``P`` are ``B @ P``.  The last row is exactly
    ``(0, ..., 0, 1)`` so the curve ends on ``P[-1]``.
    """
    n = _check_n(n)
    m = _check_n(m, "n_samples")
    k = degree(n)
    u = np.arange(m) / (m - 1)
    B = BSpline.design_matrix(u, knot_vector(n), k).toarray()
    B[-1, :] = 0.0
    B[-1, -1] = 1.0
    B = np.ascontiguousarray(B, dtype=np.float64)
    B.setflags(write=False)
    return B


@lru_cache(maxsize=256)
def greville(n: int) -> np.ndarray:
    """Greville abscissae ``xi_j = (t_{j+1} + ... + t_{j+k}) / k``, shape ``(n,)``."""
    n = _check_n(n)
    k = degree(n)
    t = knot_vector(n)
    xi = np.array([t[j + 1 : j + k + 1].sum() / k for j in range(n)])
    xi.setflags(write=False)
    return xi


@lru_cache(maxsize=256)
def sample_segments(n: int, m: int) -> np.ndarray:
    """Segment index of each sample, shape ``(m,)`` int64 (SPEC §5).

    Segment ``s`` (``0 <= s <= n - 2``) holds the samples with
    ``xi_s <= u_i < xi_{s+1}``; the last sample belongs to segment ``n - 2``.
    """
    n = _check_n(n)
    m = _check_n(m, "n_samples")
    u = np.arange(m) / (m - 1)
    xi = greville(n)
    seg = np.searchsorted(xi, u, side="right") - 1
    seg = np.clip(seg, 0, n - 2).astype(np.int64)
    seg.setflags(write=False)
    return seg


def as_control_points(control_points: ArrayLike, field: str = "control_points") -> np.ndarray:
    """Validate and convert to a C-contiguous float64 ``(n, 3)`` array, ``n >= 2``.

    Raises
    ------
    ValueError
        If the input is not a finite numeric ``(n, 3)`` array with ``n >= 2``.
    """
    try:
        P = np.asarray(control_points, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{field} must be a numeric (n, 3) array: {exc}") from exc
    if P.ndim != 2 or P.shape[1] != 3:
        raise ValueError(f"{field} must have shape (n, 3), got {P.shape}")
    if P.shape[0] < 2:
        raise ValueError(f"{field} must hold at least 2 points, got {P.shape[0]}")
    if not np.isfinite(P).all():
        raise ValueError(f"{field} must be finite (found NaN or inf)")
    return np.ascontiguousarray(P)


def curve(control_points: ArrayLike, m: int) -> np.ndarray:
    """Curve samples ``c_i = sum_j N_{j,k}(u_i) P_j``, shape ``(m, 3)`` in metres."""
    P = as_control_points(control_points)
    return design_matrix(P.shape[0], m) @ P


def initial_path(
    scenario: Scenario, n_points: int, rng: np.random.Generator, *, repair: bool | None = None
) -> np.ndarray:
    """The paper's initial solution (§5.1.1).

    ``n_points - 2`` interior control points with ``x, y`` uniform over the
    terrain extent and ``z`` uniform in the feasible band
    ``h(x, y) + [d_min, d_max]``, between the scenario's source and
    destination.

    Under ``constraints="feasibility_first"`` the same draws avoid the
    violations they cheaply can: the interior points are taken in the order
    of their projection on the line source–destination (a random order
    zig-zags, and its sharp angles break the curvature limit), each is moved
    out of the threats it falls in and its height is drawn from the band that
    passes the 3 x 3 clearance test (``_kernels.feasible_point``).  The
    ``"weighted"`` mode keeps the paper's rule exactly.  ``repair`` overrides
    the choice (``None``: by the scenario's ``constraints``; ``False``: the
    paper's rule, an ablation switch).

    Returns
    -------
    (n_points, 3) float64 ndarray
    """
    n = _check_n(n_points, "n_points")
    t = scenario.terrain
    k = n - 2
    x = rng.uniform(0.0, t.x_max, k)
    y = rng.uniform(0.0, t.y_max, k)
    P = np.empty((n, 3))
    P[0] = scenario.source
    P[-1] = scenario.destination
    if repair is None:
        repair = scenario.constraints == "feasibility_first"
    if not repair:
        z = t.height(x, y) + rng.uniform(scenario.d_min, scenario.d_max, k)
        z = np.minimum(z, scenario.ceiling)
        P[1:-1, 0], P[1:-1, 1], P[1:-1, 2] = x, y, z
        return P
    uz = rng.random(k)
    d = scenario.destination[:2] - scenario.source[:2]
    order = np.argsort(
        (x - scenario.source[0]) * d[0] + (y - scenario.source[1]) * d[1], kind="stable"
    )
    _kernels.feasible_points(
        t.heights,
        t.cell_size,
        scenario.threat_array,
        t.x_max,
        t.y_max,
        scenario.d_min,
        scenario.d_max,
        x[order],
        y[order],
        uz[order],
        P[1:-1],
    )
    np.minimum(P[1:-1, 2], scenario.ceiling, out=P[1:-1, 2])
    return P
