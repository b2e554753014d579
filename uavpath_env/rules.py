"""Conventions of the paper that several modules share: one home each.

- :data:`ACCEPTANCE`: the acceptance criteria of the hyper-heuristic (§5.2):
  all moves, only improving, improving or equal.
- :func:`control_point_cap`: the most control points an operator may create
  (the curve's sample count: more points than samples cannot shape it).
- :func:`is_rough`, :func:`hyper_heuristic_control_points` and
  :func:`ga_control_points`: the paper's "auto" initial control-point counts,
  two rules of its own: 5 on smooth and 7 on rough terrain for the
  hyper-heuristic (§6.2), 5 and 8 for the GA (§6.1).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from uavpath_env.scenario import Scenario
    from uavpath_env.terrain import Terrain

__all__ = [
    "ACCEPTANCE",
    "ROUGH_THRESHOLD",
    "control_point_cap",
    "ga_control_points",
    "hyper_heuristic_control_points",
    "is_rough",
]

#: Acceptance criteria: all moves, only improving, improving or equal.
ACCEPTANCE = ("AM", "OI", "IE")
#: A terrain whose roughness statistic is at least this counts as rough.
ROUGH_THRESHOLD = 1.0


def control_point_cap(scenario: Scenario) -> int:
    """Most control points a path may get: ``max(n_samples, n_max, 3)``."""
    return max(scenario.n_samples, scenario.n_max, 3)


def is_rough(terrain: Terrain) -> bool:
    """Whether ``terrain.roughness() >= ROUGH_THRESHOLD`` (diamond–square is, hills are not)."""
    return terrain.roughness() >= ROUGH_THRESHOLD


def hyper_heuristic_control_points(scenario: Scenario) -> int:
    """The hyper-heuristic's initial control points (paper §6.2): 7 rough, 5 smooth."""
    return 7 if is_rough(scenario.terrain) else 5


def ga_control_points(scenario: Scenario) -> int:
    """The GA's initial control points (paper §6.1): 8 rough, 5 smooth."""
    return 8 if is_rough(scenario.terrain) else 5
