"""Observation features that mean the same at every scale (groundwork for issue 24).

:class:`ScaleFreeObservation` wraps ``UAVPath-v0`` or ``UAVPathWide-v0``
and appends :data:`SCALE_FREE_NAMES` to its observation, all in ``[0, 1]``
and unchanged when every length of a scenario (ground spacing, heights,
endpoints, threats, clearance band, ``resolution``) is multiplied by the
same factor, so that a policy trained on one DEM's units reads another's
the same way:

- ``budget_left``: the share of the evaluation budget not spent (of the
  steps, without a budget);
- ``viol_collision`` .. ``viol_threat``: the current path's normalised terms
  n1..n4 (SPEC §4: the violation by constraint kind);
- ``length_term``, ``los_term``: its n5 and n6;
- ``current_feasible``, ``best_feasible``;
- ``band_over_relief``: ``w / (w + R)`` with ``w = d_max - d_min`` and ``R``
  the relief (highest minus lowest node) of the route's corridor, the
  endpoints' bounding box grown by a tenth of the route's length a side:
  1 on flat ground, 0.5 where the relief equals the band, near 0 far above;
- ``cells_per_chord``: ``log(1 + c) / log(1 + 1000)`` (clipped to 1) with
  ``c`` the straight route's length over the current path's chords, in
  cells;
- ``route_cells``: ``log(1 + L) / log(1 + 10000)`` (clipped) with ``L`` the
  straight route's length in cells.

The wrapped env's own entries come first, unchanged.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from uavpath_env.model.scenario import Scenario

__all__ = ["SCALE_FREE_NAMES", "ScaleFreeObservation", "corridor_relief", "scale_free_features"]

#: Names of the appended entries, in order.
SCALE_FREE_NAMES = (
    "budget_left",
    "viol_collision",
    "viol_clearance",
    "viol_curvature",
    "viol_threat",
    "length_term",
    "los_term",
    "current_feasible",
    "best_feasible",
    "band_over_relief",
    "cells_per_chord",
    "route_cells",
)


def corridor_relief(scenario: Scenario) -> float:
    """Relief of the route's corridor, metres (see the module docstring)."""
    t = scenario.terrain
    a, b = scenario.source[:2], scenario.destination[:2]
    pad = 0.1 * float(np.hypot(*(b - a)))
    lo = np.minimum(a, b) - pad
    hi = np.maximum(a, b) + pad
    c = t.cell_size
    i0, i1 = (int(np.clip(v / c, 0, t.nx - 1)) for v in (lo[0], hi[0]))
    j0, j1 = (int(np.clip(v / c, 0, t.ny - 1)) for v in (lo[1], hi[1]))
    h = t.heights[j0 : j1 + 1, i0 : i1 + 1]
    return float(h.max() - h.min())


def scale_free_features(env: Any) -> np.ndarray:
    """The :data:`SCALE_FREE_NAMES` entries of an env after ``reset`` (float32, ``[0, 1]``)."""
    u = env.unwrapped
    s: Scenario = u.scenario
    cur, best = u.current, u.best
    if u.budget is not None:
        left = 1.0 - u.evaluations / u.budget
    else:
        left = 1.0 - u.steps / u.max_steps
    n = cur.cost.normalized
    w = s.d_max - s.d_min
    relief = corridor_relief(s)
    cells = s.straight_length / s.terrain.cell_size
    chords = max(int(cur.points.shape[0]) - 1, 1)
    out = np.array(
        [
            left,
            n[0],
            n[1],
            n[2],
            n[3],
            n[4],
            n[5],
            float(cur.cost.feasible),
            float(best.cost.feasible),
            w / (w + relief) if w + relief > 0 else 1.0,
            math.log1p(cells / chords) / math.log1p(1000.0),
            math.log1p(cells) / math.log1p(10000.0),
        ],
        dtype=np.float64,
    )
    return np.clip(out, 0.0, 1.0).astype(np.float32)


class ScaleFreeObservation(gym.ObservationWrapper):
    """Append :data:`SCALE_FREE_NAMES` to a ``UAVPath`` env's observation.

    :param env: a ``UAVPath-v0`` or ``UAVPathWide-v0`` env (or a wrapper of one).
    """

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        box = env.observation_space
        if not isinstance(box, spaces.Box) or len(box.shape) != 1:
            raise ValueError(f"env: a flat Box observation is needed, got {box!r}")
        k = len(SCALE_FREE_NAMES)
        self.observation_space = spaces.Box(
            np.concatenate([box.low, np.zeros(k, np.float32)]).astype(np.float32),
            np.concatenate([box.high, np.ones(k, np.float32)]).astype(np.float32),
            dtype=np.float32,
        )

    def observation(self, observation: Any) -> np.ndarray:
        """The wrapped observation, then the scale-free entries."""
        extra = scale_free_features(self.env)
        return np.concatenate([np.asarray(observation, np.float32), extra])
