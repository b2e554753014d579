"""The model's rules for control points: one home each.

(The acceptance criteria and the simulated-annealing schedule are the
search's: :mod:`uavpath_env.search.acceptance`.)

- :func:`control_point_cap`: the most control points an operator may create
  (the curve's sample count: more points than samples cannot shape it).
- :func:`is_rough`, :func:`hyper_heuristic_control_points` and
  :func:`ga_control_points`: the paper's "auto" initial control-point counts,
  two rules of its own: 5 on smooth and 7 on rough terrain for the
  hyper-heuristic (§6.2), 5 and 8 for the GA (§6.1); where the scenario's
  ``n_max`` came from the ``"auto"`` rule, at least ``ceil(n_max / 3)``.
- :func:`route_demand` and :func:`auto_n_max`: the ``n_max: "auto"`` rule
  (SPEC §2).  Two ``"auto"`` values, named apart: ``n_control_points="auto"``
  is how many control points a search *starts* with (an agent's option),
  ``n_max: "auto"`` is the scenario's *cap* on them (a scenario field,
  resolved to an integer when the scenario is built).

The ``n_max`` rule.  Along the straight route from source to destination,
sampled a cell apart, the centre of the clearance band ``h + (d_min +
d_max) / 2`` is a profile the path has to follow within the band.  Its
Douglas–Peucker simplification with a tolerance of a quarter of the band,
``(d_max - d_min) / 4`` (half of the half-band: room for the B-spline to
smooth the corners), has ``V`` vertices, the endpoints included: the route's
*demand* (:func:`route_demand`).  Then ``n_max = max(15, 2 V)`` (the paper's
15 on the shipped 128 x 128 terrains, where ``V`` is 3 to 11; twice the
demand leaves room to route around threats), at most
:data:`AUTO_N_MAX_LIMIT`, and the scenario's ``n_samples`` is raised to
``3 n_max`` where it is smaller (so the model samples can still see the
curve's shape).  Route length, relief against the band and cell size all
enter through ``V``: a 30 km route over real relief with a 100 m band needs
tens of points, a flat one needs 2.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from uavpath_env.model.scenario import Scenario
    from uavpath_env.model.terrain import Terrain

__all__ = [
    "ROUGH_THRESHOLD",
    "AUTO_N_MAX_FLOOR",
    "AUTO_N_MAX_LIMIT",
    "auto_n_max",
    "control_point_cap",
    "ga_control_points",
    "hyper_heuristic_control_points",
    "is_rough",
    "route_demand",
]

#: A terrain whose ruggedness statistic is at least this counts as rough.
ROUGH_THRESHOLD = 1.0


#: ``n_max: "auto"`` is never below the paper's 15 ...
AUTO_N_MAX_FLOOR = 15
#: ... and never above a third of the most model samples a scenario may have.
AUTO_N_MAX_LIMIT = 3333
#: The profile of :func:`route_demand` has at most this many samples (a cell apart
#: or, on longer routes, further).
_PROFILE_LIMIT = 1_000_000


def _douglas_peucker(s: np.ndarray, c: np.ndarray, tol: float) -> int:
    """Vertices kept by Douglas–Peucker on the profile ``(s, c)`` with tolerance ``tol``."""
    keep = np.zeros(len(s), dtype=bool)
    keep[0] = keep[-1] = True
    stack = [(0, len(s) - 1)]
    while stack:
        a, b = stack.pop()
        if b <= a + 1:
            continue
        t = (s[a + 1 : b] - s[a]) / (s[b] - s[a])
        err = np.abs(c[a + 1 : b] - (c[a] + t * (c[b] - c[a])))
        k = int(np.argmax(err))
        if err[k] > tol:
            i = a + 1 + k
            keep[i] = True
            stack += [(a, i), (i, b)]
    return int(keep.sum())


def route_demand(
    terrain: Terrain, source: np.ndarray, destination: np.ndarray, d_min: float, d_max: float
) -> int:
    """Control points a path needs to follow the band along the straight route (module docstring).

    Parameters
    ----------
    terrain : Terrain
    source, destination : (3,) array_like
        Metres.
    d_min, d_max : float
        The clearance band, metres.

    Returns
    -------
    int
        ``V >= 2``: the Douglas–Peucker vertices of the band's centre line.
    """
    a = np.asarray(source, dtype=np.float64)
    b = np.asarray(destination, dtype=np.float64)
    L = float(np.hypot(*(b[:2] - a[:2])))
    N = int(min(_PROFILE_LIMIT, max(2, math.ceil(L / terrain.cell_size) + 1)))
    u = np.linspace(0.0, 1.0, N)
    xy = a[:2] + np.outer(u, b[:2] - a[:2])
    c = terrain.height(xy[:, 0], xy[:, 1]) + 0.5 * (d_min + d_max)
    c[0], c[-1] = a[2], b[2]  # the endpoints' own heights
    if N < 3:
        return 2
    return _douglas_peucker(u * max(L, 1e-12), c, 0.25 * (d_max - d_min))


def auto_n_max(
    terrain: Terrain, source: np.ndarray, destination: np.ndarray, d_min: float, d_max: float
) -> int:
    """``n_max: "auto"``: ``max(15, 2 V)`` with ``V`` the route's demand, at most 3,333."""
    V = route_demand(terrain, source, destination, d_min, d_max)
    return int(min(AUTO_N_MAX_LIMIT, max(AUTO_N_MAX_FLOOR, 2 * V)))


def _scaled(scenario: Scenario, paper: int) -> int:
    """The paper's count, or ``ceil(n_max / 3)`` where ``n_max`` came from the auto rule."""
    if getattr(scenario, "n_max_auto", False):
        return max(paper, math.ceil(scenario.n_max / 3))
    return paper


def control_point_cap(scenario: Scenario) -> int:
    """Most control points a path may get: ``max(n_samples, n_max, 3)``."""
    return max(scenario.n_samples, scenario.n_max, 3)


def is_rough(terrain: Terrain) -> bool:
    """Whether ``terrain.ruggedness() >= ROUGH_THRESHOLD`` (diamond–square is, hills are not)."""
    return terrain.ruggedness() >= ROUGH_THRESHOLD


def hyper_heuristic_control_points(scenario: Scenario) -> int:
    """The hyper-heuristic's initial control points (paper §6.2): 7 rough, 5 smooth.

    At least ``ceil(n_max / 3)`` where the scenario's ``n_max`` is ``"auto"``.
    """
    return _scaled(scenario, 7 if is_rough(scenario.terrain) else 5)


def ga_control_points(scenario: Scenario) -> int:
    """The GA's initial control points (paper §6.1): 8 rough, 5 smooth.

    At least ``ceil(n_max / 3)`` where the scenario's ``n_max`` is ``"auto"``
    (CMA-ES and DE use this count too).
    """
    return _scaled(scenario, 8 if is_rough(scenario.terrain) else 5)
