"""How the refinement's CMA-ES state follows a path that another move changed (issue 24).

The refinement move of ``UAVPathWide-v0`` (:mod:`uavpath_env.envs.wide_env`)
runs a CMA-ES (the ``cma`` package) on a path's
:class:`~uavpath_env.search.pathbox.PathBox` encoding.  When a heuristic
move is accepted, the current path is no longer the strategy's mean.  Under
``refine_carry="restart"`` (the issue-12 behaviour, ``REFINE``'s) the next
refine starts a new strategy there; under ``"recentre"`` the strategy is
carried over:

- same number of control points: the mean moves to the new path's encoding;
  step size, covariance and evolution paths are kept (:func:`recentre`);
- a different number: a new strategy at the new path whose per-coordinate
  standard deviations are those of the old covariance mapped to the new
  points (:func:`interior_weights`, :func:`mapped_stds`), with the old step
  size.

Aimed refinement (:func:`aim_window`) picks the interior points a local
CMA-ES works on: the costliest interior control point (by
:attr:`Solution.point_cost`, the violation shares while the path is
infeasible, the line-of-sight shares once it is feasible) and its interior
neighbours.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from uavpath_env.search.heuristics import Solution

__all__ = [
    "CARRY_MODES",
    "aim_window",
    "arc_fractions",
    "interior_weights",
    "mapped_stds",
    "recentre",
    "window_coordinates",
]

#: ``refine_carry`` values: a new strategy after another move, or the old one carried over.
CARRY_MODES = ("restart", "recentre")


def arc_fractions(points: np.ndarray) -> np.ndarray:
    """``(n,)`` cumulative polyline length of ``(n, 3)`` control points over the total, in [0, 1].

    Horizontal lengths (x, y) only; a path of zero length gives evenly spaced fractions.
    """
    p = np.asarray(points, dtype=np.float64)
    seg = np.hypot(*(np.diff(p[:, :2], axis=0).T))
    tot = float(seg.sum())
    if tot <= 0.0:
        return np.linspace(0.0, 1.0, p.shape[0])
    return np.concatenate([[0.0], np.cumsum(seg) / tot])


def interior_weights(old_points: np.ndarray, new_points: np.ndarray) -> np.ndarray:
    """``(n - 2, m - 2)`` weights of the old interior points in each new one.

    Each new interior point sits at its arc-length fraction of the new path;
    its row holds the linear-interpolation weights of the two old control
    points around that fraction on the old path (an endpoint's weight is
    dropped: endpoints do not move).  ``m``, ``n``: old and new numbers of
    control points.
    """
    fo = arc_fractions(old_points)
    fn = arc_fractions(new_points)[1:-1]
    m = fo.shape[0]
    w = np.zeros((fn.shape[0], m))
    j = np.clip(np.searchsorted(fo, fn, side="right") - 1, 0, m - 2)
    span = fo[j + 1] - fo[j]
    t = np.where(span > 0, (fn - fo[j]) / np.where(span > 0, span, 1.0), 0.5)
    t = np.clip(t, 0.0, 1.0)
    rows = np.arange(fn.shape[0])
    w[rows, j] += 1.0 - t
    w[rows, j + 1] += t
    return w[:, 1:-1]


def mapped_stds(cov: np.ndarray, weights: np.ndarray, floor: float = 0.25) -> np.ndarray:
    """Per-coordinate standard deviations of the covariance ``cov`` mapped by ``weights``.

    :param cov: ``(3 (m - 2), 3 (m - 2))`` covariance of the old encoding
        (point-major: x, y, z of each interior point).
    :param weights: ``(n - 2, m - 2)`` from :func:`interior_weights`.
    :param floor: the least standard deviation, as a fraction of the old
        coordinates' mean one (a point between an endpoint and an old point
        keeps some spread).
    :returns: ``(3 (n - 2),)`` standard deviations, relative to the step size
        (``sigma`` multiplies them), with mean 1.
    """
    t = np.kron(np.asarray(weights, dtype=np.float64), np.eye(3))
    var = np.einsum("ij,jk,ik->i", t, np.asarray(cov, dtype=np.float64), t)
    old = float(np.mean(np.sqrt(np.maximum(np.diag(cov), 0.0)))) or 1.0
    sd = np.maximum(np.sqrt(np.maximum(var, 0.0)), floor * old)
    return sd / float(sd.mean())


def recentre(es: Any, x: np.ndarray) -> None:
    """Move a ``cma.CMAEvolutionStrategy``'s mean to ``x`` (its step size and covariance stay)."""
    es.mean = np.array(x, dtype=np.float64, copy=True)


def aim_window(sol: Solution, rng: np.random.Generator) -> tuple[int, ...]:
    """The interior point indices aimed refinement works on: the costliest and its neighbours.

    Ties and a path whose points all cost 0 draw the point uniformly among
    the tied interior points (one ``rng.integers`` draw, only then).
    """
    n = sol.n
    if n <= 2:
        return ()
    pc = np.asarray(sol.point_cost, dtype=np.float64)[1:-1]
    top = np.flatnonzero(pc == pc.max())
    c = int(top[0] if top.size == 1 else top[int(rng.integers(top.size))]) + 1
    return tuple(i for i in (c - 1, c, c + 1) if 1 <= i <= n - 2)


def window_coordinates(window: tuple[int, ...]) -> np.ndarray:
    """The encoding's coordinate indices of the interior points ``window`` (3 each)."""
    return np.array([3 * (i - 1) + a for i in window for a in range(3)], dtype=np.int64)
