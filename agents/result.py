"""What a run of any agent returns: :class:`RunResult`."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from uavpath_env.model.cost import Cost

__all__ = ["RunResult"]


@dataclass
class RunResult:
    """The outcome of one episode.

    Attributes
    ----------
    agent : str
        Agent name, e.g. ``"SCF-IE"``.
    scenario : str
        Scenario name.
    seed : int
    trace : (evaluations,) float64 ndarray
        Best total cost after each cost evaluation (the first is the initial path).
    best_points : (n, 3) float64 ndarray
        Control points of the best path.
    best_cost : uavpath_env.Cost
        Its cost, re-evaluated with ``CostModel(scenario)``.
    steps : int
        Env steps taken.
    evaluations : int
        Cost evaluations spent (lookahead included).
    wall_seconds : float
    actions : (steps,) int64 ndarray
        Heuristic applied at each step (empty with ``record_actions=False``).
    evals_to_feasible : int or None
        The evaluation count at which the best path first was feasible
        (``None``: never).
    """

    agent: str
    scenario: str
    seed: int
    trace: np.ndarray
    best_points: np.ndarray
    best_cost: Cost
    steps: int
    evaluations: int
    wall_seconds: float
    actions: np.ndarray = field(default_factory=lambda: np.empty(0, dtype=np.int64))
    evals_to_feasible: int | None = None

    @property
    def best_total(self) -> float:
        """Best total cost found (``trace[-1]``)."""
        return float(self.trace[-1])
