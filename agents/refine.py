"""``REFINE``: always the refinement move of ``UAVPathWide-v0`` (a non-learned baseline).

The learned policy's strongest single move, applied at every step with IE
acceptance and intensity 1 (one CMA-ES generation a step), from the straight
start line, in the same env the shipped PPO policy runs in
(:mod:`uavpath_env.envs.wide_env`).  It answers "does the policy's learned
choice add anything to its best move?"; it is the CMA-ES agent's optimizer
on the hyper-heuristic's own path (5 control points on smooth terrain, 7 on
rough) with the refinement's step-size carry-over.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from agents.base import Selector
from uavpath_env.envs.wide_env import REFINE, STARTS, UAVPathWideEnv
from uavpath_env.model.validation import check_choice

__all__ = ["RefineOnly"]


class RefineOnly(Selector):
    """Always ``(refine, IE, k = 1)`` on ``UAVPathWide-v0`` with ``start="line"``.

    :param start: the env's start (``"line"`` or ``"random"``).
    :param rng: unused by the choice (kept for the common interface).
    """

    selector = "REFINE"

    def __init__(self, start: str = "line", *, rng: np.random.Generator | None = None) -> None:
        self.start = check_choice(start, "start", STARTS)
        super().__init__("IE", rng=rng, use_masks=False)

    @property
    def name(self) -> str:
        """``"REFINE"`` (``"REFINE-random"`` from the paper's random start)."""
        return "REFINE" if self.start == "line" else "REFINE-random"

    def make_env(self, scenario: Any, **kwargs: Any) -> Any:
        """The wide env with refinement and intensity on, over ``scenario``."""
        return UAVPathWideEnv(scenario, start=self.start, **kwargs)

    def predict(
        self,
        observation: Any = None,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, None]:
        """``(refine, IE, k = 1)``: ``array([12, 0, 0])``."""
        self._pending = REFINE
        return np.array([REFINE, 0, 0], dtype=np.int64), None

    def _select(self) -> int:  # pragma: no cover - predict is overridden
        raise RuntimeError("RefineOnly acts through predict()")
