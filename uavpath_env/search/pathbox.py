"""The box encoding of a path's interior control points, and the straight start line.

:class:`PathBox` maps the ``n - 2`` interior control points of an ``n``-point
path to a vector in ``[0, 1]^(3 (n - 2))`` and back: what a continuous
optimizer works on (the ``CMA-ES`` and ``DE`` agents of :mod:`agents.blackbox`,
and the refinement move of ``UAVPathWide-v0``, :mod:`uavpath_env.envs.wide_env`).
"""

from __future__ import annotations

import numpy as np

from uavpath_env.model.scenario import Scenario

__all__ = ["PathBox"]


class PathBox:
    """The encoding: interior control points <-> a vector in ``[0, 1]^(3 (n - 2))``.

    :param scenario: the scenario (endpoints, extent, altitude band).
    :param n: control points of the path, >= 3.

    Attributes
    ----------
    lo, hi : (3,) float64 ndarray
        World bounds of a control point: ``(0, 0, min ground + d_min)`` and
        ``(x_max, y_max, ceiling)``.
    dim : int
        ``3 (n - 2)``.
    """

    def __init__(self, scenario: Scenario, n: int) -> None:
        t = scenario.terrain
        self.scenario = scenario
        self.n = int(n)
        zlo = t.min_height + scenario.d_min
        zhi = max(scenario.ceiling, zlo + 1e-6)
        self.lo = np.array([0.0, 0.0, zlo])
        self.hi = np.array([t.x_max, t.y_max, zhi])
        self.span = self.hi - self.lo
        self.dim = 3 * (self.n - 2)

    def decode(self, u: np.ndarray) -> np.ndarray:
        """``(..., dim)`` unit vectors -> ``(..., n, 3)`` paths (clipped to the box)."""
        u = np.clip(np.asarray(u, dtype=np.float64), 0.0, 1.0)
        inner = self.lo + u.reshape(*u.shape[:-1], self.n - 2, 3) * self.span
        shape = (*u.shape[:-1], self.n, 3)
        out = np.empty(shape)
        out[..., 0, :] = self.scenario.source
        out[..., -1, :] = self.scenario.destination
        out[..., 1:-1, :] = inner
        return out

    def encode(self, path: np.ndarray) -> np.ndarray:
        """An ``(n, 3)`` path's interior -> a ``(dim,)`` unit vector (clipped)."""
        u = (np.asarray(path, dtype=np.float64)[1:-1] - self.lo) / self.span
        return np.clip(u, 0.0, 1.0).reshape(-1)

    def start(self, kind: str = "terrain") -> np.ndarray:
        """The start path ``(n, 3)``: the straight line, each point at mid-band (module doc)."""
        s = self.scenario
        a, b = s.source, s.destination
        t = np.linspace(0.0, 1.0, self.n)[:, None]
        P = a + t * (b - a)
        inner = P[1:-1]
        if kind == "terrain":
            h = s.terrain.height(inner[:, 0], inner[:, 1])
            inner[:, 2] = h + 0.5 * (s.d_min + s.d_max)
        else:
            inner[:, 2] = 0.5 * (self.lo[2] + self.hi[2])
        inner[:] = np.clip(inner, self.lo, self.hi)
        return P
