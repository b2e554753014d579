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
from uavpath_env.envs.wide_env import (
    ACCEPT_LEVELS,
    INTENSITIES,
    REFINE,
    REFINE_POPSIZE,
    REFINE_SIGMA0,
    STARTS,
    UAVPathWideEnv,
)
from uavpath_env.model.validation import check_choice, check_int, check_number

__all__ = ["RefineOnly"]


class RefineOnly(Selector):
    """Always ``(refine, level, k)`` on ``UAVPathWide-v0`` with ``start="line"``.

    The defaults are the env's (``k = 1``, IE, :data:`REFINE_SIGMA0`,
    :data:`REFINE_POPSIZE`); ``eval.py`` gives ``REFINE`` its tuned settings
    (:data:`agents.tuned.TUNED_PARAMS`, ``docs/baselines.md``, issue 23).

    :param start: the env's start (``"line"`` or ``"random"``).
    :param rng: unused by the choice (kept for the common interface).
    :param intensity: CMA-ES generations a step, one of
        :data:`~uavpath_env.envs.wide_env.INTENSITIES` (1, 2, 4, 12).
    :param level: the acceptance level, one of
        :data:`~uavpath_env.envs.wide_env.ACCEPT_LEVELS`.
    :param sigma0: the refinement's start step size (fraction of the box).
    :param popsize: CMA-ES candidates a generation.
    """

    selector = "REFINE"

    def __init__(
        self,
        start: str = "line",
        *,
        rng: np.random.Generator | None = None,
        intensity: int = 1,
        level: str = "IE",
        sigma0: float = REFINE_SIGMA0,
        popsize: int = REFINE_POPSIZE,
    ) -> None:
        self.start = check_choice(start, "start", STARTS)
        if intensity not in INTENSITIES:
            raise ValueError(f"intensity must be one of {INTENSITIES}, got {intensity!r}")
        self.intensity = int(intensity)
        self.level = check_choice(level, "level", ACCEPT_LEVELS)
        super().__init__("IE", rng=rng, use_masks=False)
        self.env_options = {
            "refine_sigma0": check_number(sigma0, "sigma0", low=1e-6, high=1.0),
            "refine_popsize": check_int(popsize, "popsize", low=2, high=1000),
        }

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
        """``(refine, level, intensity)``: ``array([12, 0, 0])`` with the defaults."""
        self._pending = REFINE
        action = [REFINE, ACCEPT_LEVELS.index(self.level), INTENSITIES.index(self.intensity)]
        return np.array(action, dtype=np.int64), None

    def _select(self) -> int:  # pragma: no cover - predict is overridden
        raise RuntimeError("RefineOnly acts through predict()")
