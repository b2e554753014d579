"""Conventions of the paper that several modules share: one home each.

- :data:`ACCEPTANCE`: the acceptance criteria of the hyper-heuristic (§5.2):
  all moves, only improving, improving or equal (the paper's three, from
  which the ``classic`` group and Table 4 are built).
- :data:`ACCEPTANCE_PLUS`: those and simulated annealing ``"SA"`` (issue 12,
  the ``classic+`` agents), with the schedule constants :data:`SA_WARMUP`,
  :data:`SA_MIN_WORSE`, :data:`SA_WARMUP_MAX`, :data:`SA_ACCEPT0` and
  :data:`SA_END_RATIO` and :func:`sa_temperature` (the rule:
  :class:`uavpath_env.env.UAVPathEnv`, ``acceptance``).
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
    "ACCEPTANCE_PLUS",
    "ROUGH_THRESHOLD",
    "SA_ACCEPT0",
    "SA_END_RATIO",
    "SA_MIN_WORSE",
    "SA_WARMUP",
    "SA_WARMUP_MAX",
    "control_point_cap",
    "ga_control_points",
    "hyper_heuristic_control_points",
    "is_rough",
    "sa_temperature",
]

#: Acceptance criteria: all moves, only improving, improving or equal.
ACCEPTANCE = ("AM", "OI", "IE")
#: The paper's three and simulated annealing (not part of the paper's 21 or Table 4).
ACCEPTANCE_PLUS = ("AM", "OI", "IE", "SA")
#: SA warm-up: the first 2 % of the budget (of evaluations, or of steps without one).
SA_WARMUP = 0.02
#: SA warm-up: it lasts past SA_WARMUP until this many worsening deltas are recorded ...
SA_MIN_WORSE = 5
#: ... but never past this budget fraction (GR spends 12 evaluations a step).
SA_WARMUP_MAX = 0.1
#: SA start temperature: the warm-up's mean worsening is accepted with this probability.
SA_ACCEPT0 = 0.5
#: SA geometric cooling: the temperature at the budget's end is ``SA_END_RATIO * T0``.
SA_END_RATIO = 1e-3
#: A terrain whose ruggedness statistic is at least this counts as rough.
ROUGH_THRESHOLD = 1.0


def control_point_cap(scenario: Scenario) -> int:
    """Most control points a path may get: ``max(n_samples, n_max, 3)``."""
    return max(scenario.n_samples, scenario.n_max, 3)


def is_rough(terrain: Terrain) -> bool:
    """Whether ``terrain.ruggedness() >= ROUGH_THRESHOLD`` (diamond–square is, hills are not)."""
    return terrain.ruggedness() >= ROUGH_THRESHOLD


def hyper_heuristic_control_points(scenario: Scenario) -> int:
    """The hyper-heuristic's initial control points (paper §6.2): 7 rough, 5 smooth."""
    return 7 if is_rough(scenario.terrain) else 5


def ga_control_points(scenario: Scenario) -> int:
    """The GA's initial control points (paper §6.1): 8 rough, 5 smooth."""
    return 8 if is_rough(scenario.terrain) else 5


def sa_temperature(t0: float, progress: float) -> float:
    """The SA temperature at ``progress`` (budget fraction spent) after the warm-up.

    Geometric cooling from ``t0`` to ``SA_END_RATIO * t0`` at the budget's end
    (``progress == 1``): ``t0 * SA_END_RATIO ** ((progress - w) / (1 - w))``
    with ``w = SA_WARMUP``, the exponent clipped to ``[0, 1]`` (a warm-up that
    ran past ``w`` starts a little cooler than ``t0``).
    """
    w = SA_WARMUP
    x = min(1.0, max(0.0, (progress - w) / (1.0 - w)))
    return float(t0 * SA_END_RATIO**x)
