"""The acceptance criteria of the hyper-heuristic (paper §5.2) and the SA schedule.

- :data:`ACCEPTANCE`: all moves, only improving, improving or equal (the
  paper's three, from which the ``classic`` group and Table 4 are built).
- :data:`ACCEPTANCE_PLUS`: those and simulated annealing ``"SA"`` (issue 12,
  the ``classic+`` agents), with the schedule constants :data:`SA_WARMUP`,
  :data:`SA_MIN_WORSE`, :data:`SA_WARMUP_MAX`, :data:`SA_ACCEPT0` and
  :data:`SA_END_RATIO` and :func:`sa_temperature` (the rule:
  :class:`uavpath_env.envs.env.UAVPathEnv`, ``acceptance``).
"""

from __future__ import annotations

from uavpath_env.model.validation import check_number

__all__ = [
    "ACCEPTANCE",
    "ACCEPTANCE_PLUS",
    "SA_ACCEPT0",
    "SA_END_RATIO",
    "SA_MIN_WORSE",
    "SA_WARMUP",
    "SA_WARMUP_MAX",
    "check_sa_settings",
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


def check_sa_settings(accept0: float, end_ratio: float) -> tuple[float, float]:
    """``(sa_accept0, sa_end_ratio)`` checked: each in ``(0, 1)`` (end ratio up to 1).

    Raises ``ValueError`` naming the field.
    """
    a = check_number(accept0, "sa_accept0", low=1e-6, high=1.0 - 1e-6)
    e = check_number(end_ratio, "sa_end_ratio", low=1e-12, high=1.0)
    return a, e


def sa_temperature(t0: float, progress: float, end_ratio: float = SA_END_RATIO) -> float:
    """The SA temperature at ``progress`` (budget fraction spent) after the warm-up.

    Geometric cooling from ``t0`` to ``end_ratio * t0`` (default
    :data:`SA_END_RATIO`) at the budget's end
    (``progress == 1``): ``t0 * SA_END_RATIO ** ((progress - w) / (1 - w))``
    with ``w = SA_WARMUP``, the exponent clipped to ``[0, 1]`` (a warm-up that
    ran past ``w`` starts a little cooler than ``t0``).
    """
    w = SA_WARMUP
    x = min(1.0, max(0.0, (progress - w) / (1.0 - w)))
    return float(t0 * end_ratio**x)
