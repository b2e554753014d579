"""The observation of ``UAVPath-v0``: its layout, defined once, and the kernel that writes it.

The layout (names, bounds and the named indices below) is documented in the
table of :class:`uavpath_env.UAVPathEnv`'s docstring (a test checks the two
agree); :func:`write_observation` writes it through the same named indices,
so layout and kernel cannot drift apart.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from uavpath_env.search.heuristics import HEURISTIC_NAMES, N_HEURISTICS

__all__ = ["OBS_HIGH", "OBS_LOW", "OBS_NAMES", "OBS_SIZE", "write_observation"]


# Named indices (compile-time constants of write_observation).
CURRENT_N = 0  # 6 entries
BEST_N = 6  # 6 entries
CURRENT_REL = 12
BEST_REL = 13
LAST_DELTA = 14
ACCEPTED = 15
IMPROVED_BEST = 16
STALL = 17
BUDGET_USED = 18
N_POINTS = 19
FEASIBLE = 20
CURRENT_VIOLATION = 21
BEST_VIOLATION = 22
BEST_FEASIBLE = 23
LAST_ACTION = 24  # 12 entries each from here on
SUCCESS = LAST_ACTION + N_HEURISTICS
GAIN = SUCCESS + N_HEURISTICS
OBS_SIZE = GAIN + N_HEURISTICS


def _layout() -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
    rows: list[tuple[int, str, float, float]] = []
    for q in range(6):
        rows.append((CURRENT_N + q, f"current_n{q + 1}", 0.0, 1.0))
        rows.append((BEST_N + q, f"best_n{q + 1}", 0.0, 1.0))
    rows += [
        (CURRENT_REL, "current_rel", 0.0, 2.0),
        (BEST_REL, "best_rel", 0.0, 1.0),
        (LAST_DELTA, "last_delta", -1.0, 1.0),
        (ACCEPTED, "accepted", 0.0, 1.0),
        (IMPROVED_BEST, "improved_best", 0.0, 1.0),
        (STALL, "stall", 0.0, 1.0),
        (BUDGET_USED, "budget_used", 0.0, 1.0),
        (N_POINTS, "n_points", 0.0, 1.0),
        (FEASIBLE, "feasible", 0.0, 1.0),
        (CURRENT_VIOLATION, "current_violation", 0.0, 1.0),
        (BEST_VIOLATION, "best_violation", 0.0, 1.0),
        (BEST_FEASIBLE, "best_feasible", 0.0, 1.0),
    ]
    for h, name in enumerate(HEURISTIC_NAMES):
        rows.append((LAST_ACTION + h, f"last_{name}", 0.0, 1.0))
        rows.append((SUCCESS + h, f"success_{name}", 0.0, 1.0))
        rows.append((GAIN + h, f"gain_{name}", -1.0, 1.0))
    rows.sort()
    assert [r[0] for r in rows] == list(range(OBS_SIZE))
    names = tuple(r[1] for r in rows)
    low = np.array([r[2] for r in rows], np.float32)
    high = np.array([r[3] for r in rows], np.float32)
    low.setflags(write=False)
    high.setflags(write=False)
    return names, low, high


#: Names of the observation entries, in order; and their bounds, ``(OBS_SIZE,)`` float32.
OBS_NAMES, OBS_LOW, OBS_HIGH = _layout()


@nb.njit(cache=True, nogil=True)
def write_observation(
    obs,
    cur_n,
    best_n,
    cur_total,
    best_total,
    cur_feasible,
    scale,
    delta,
    accepted,
    improved_best,
    stall,
    used,
    n_frac,
    a,
    acted,
    improved,
    ema,
    succ,
    gain,
    gain_obs,
    cur_viol,
    best_viol,
    best_feasible,
    viol_scale,
):
    """Update the per-heuristic statistics and write the observation ``obs`` (OBS_SIZE,).

    ``a`` is the last action (-1 at reset: no one-hot); when it ``acted``,
    its EMAs ``succ``, ``gain`` (12,) move by ``ema`` towards ``improved``
    and ``-delta / scale`` (``gain_obs`` holds the EMA clipped to [-1, 1]).
    Totals and ``delta`` are divided by ``scale`` (the initial total),
    violations by ``viol_scale`` (``w1 + w2 + w3 + w4``, their bound).
    """
    nh = succ.shape[0]
    if acted:
        succ[a] += ema * ((1.0 if improved else 0.0) - succ[a])
        gain[a] += ema * (-delta / scale - gain[a])
        gain_obs[a] = min(max(gain[a], -1.0), 1.0)
    for q in range(6):
        # terms 1, 2, 4 count constraint samples over M0 and may exceed 1 (SPEC §4)
        obs[CURRENT_N + q] = min(cur_n[q], 1.0)
        obs[BEST_N + q] = min(best_n[q], 1.0)
    obs[CURRENT_REL] = min(cur_total / scale, 2.0)
    obs[BEST_REL] = min(best_total / scale, 1.0)
    obs[LAST_DELTA] = min(max(delta / scale, -1.0), 1.0)
    obs[ACCEPTED] = 1.0 if accepted else 0.0
    obs[IMPROVED_BEST] = 1.0 if improved_best else 0.0
    obs[STALL] = min(math.log1p(stall) / math.log1p(1000.0), 1.0)
    obs[BUDGET_USED] = min(used, 1.0)
    obs[N_POINTS] = min(n_frac, 1.0)
    obs[FEASIBLE] = 1.0 if cur_feasible else 0.0
    obs[CURRENT_VIOLATION] = min(cur_viol / viol_scale, 1.0)
    obs[BEST_VIOLATION] = min(best_viol / viol_scale, 1.0)
    obs[BEST_FEASIBLE] = 1.0 if best_feasible else 0.0
    for h in range(nh):
        obs[LAST_ACTION + h] = 1.0 if h == a else 0.0
        obs[SUCCESS + h] = succ[h]
        obs[GAIN + h] = gain_obs[h]
