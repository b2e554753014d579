"""Shared machinery of the heuristic selectors (paper §5.2; SPEC §7).

A *selector* chooses, at each step of a ``UAVPath-v0`` episode, which of the
twelve low-level heuristics (SPEC §6) to apply next.  Every selector has the
stable-baselines3 policy method :meth:`Selector.predict`, so a trained PPO
model and a classic selector are evaluated by the same code.  Unlike a neural
policy a classic selector learns from the env's ``info`` dicts rather than
from the observation, so the caller feeds it:

- :meth:`Selector.reset` with a seeded generator at the start of an episode,
- :meth:`Selector.bind` with the env (selectors that look ahead — GR, RCF —
  call ``env.unwrapped.lookahead``; every bound selector avoids heuristics
  that ``env.unwrapped.action_masks()`` marks as unable to act),
- :meth:`Selector.observe` with the ``info`` of every ``env.step``.

:func:`agents.episode.run_episode` (and so :meth:`Selector.solve`) does all
three.  A selector used through ``predict`` alone (e.g. by ``evaluate_policy``)
still runs, but it then sees no feedback: RD and RPD never leave their first heuristic, the choice
function never learns, and GR/RCF need a bound env.

Each public method does the bookkeeping and calls a small hook that
subclasses override: :meth:`Selector._on_reset`, :meth:`Selector._on_observe`
and :meth:`Selector._select`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from agents.episode import run_episode
from agents.result import RunResult
from uavpath_env.model.validation import MAX_BUDGET, check_choice, check_positive_int
from uavpath_env.search.acceptance import ACCEPTANCE  # the acceptance criteria's one home
from uavpath_env.search.heuristics import HEURISTIC_NAMES, N_HEURISTICS

__all__ = ["ACCEPTANCE", "HEURISTIC_NAMES", "N_HEURISTICS", "Selector"]


class Selector:
    """Base class of the heuristic selectors.

    :param acceptance: move acceptance the selector is run with, one of
        ``"AM"``, ``"OI"``, ``"IE"``.  The selector does not apply it itself:
        :func:`agents.episode.run_episode` builds the env with this criterion.
    :param rng: random generator; :meth:`reset` replaces it at each episode.
        ``None`` means ``numpy.random.default_rng(0)`` so that a selector is
        reproducible even when nobody seeds it (pass your own generator to get
        different streams).
    :param use_masks: when bound to an env, choose only among the heuristics
        that ``env.unwrapped.action_masks()`` allows (all of them when none
        is allowed).

    Attributes
    ----------
    selector : str
        Short name of the selection mechanism (``"SR"``, ``"GR"``, ...).
    acceptance : str
        ``"AM"``, ``"OI"`` or ``"IE"``.
    name : str
        ``"<selector>-<acceptance>"``, e.g. ``"SCF-IE"``.
    rng : numpy.random.Generator
        The generator every random choice draws from.
    env : gymnasium.Env or None
        The bound env, unwrapped.
    last_action : int or None
        Action of the last observed step.
    n_steps : int
        Steps observed since :meth:`reset`.
    clock : int
        Cost evaluations observed since :meth:`reset` (the sum of
        ``info["step_evaluations"]``, at least 1 per step): the selectors'
        notion of time (SPEC §7).
    """

    selector: str = "BASE"
    #: Whether :meth:`predict` calls ``env.unwrapped.lookahead`` (needs :meth:`bind`).
    needs_env: bool = False
    # per-episode state, set by _clear()
    last_action: int | None
    n_steps: int
    clock: int
    _pending: int | None

    def __init__(
        self,
        acceptance: str = "IE",
        *,
        rng: np.random.Generator | None = None,
        use_masks: bool = True,
    ) -> None:
        if not isinstance(acceptance, str) or acceptance.upper() not in ACCEPTANCE:
            raise ValueError(f"unknown acceptance {acceptance!r}; valid: {list(ACCEPTANCE)}")
        self.acceptance = acceptance.upper()
        self.use_masks = bool(use_masks)
        #: Env keyword arguments of this agent's episodes (its tuned settings,
        #: e.g. ``{"sa_accept0": 0.2}``); a call's ``env_options`` win over them.
        self.env_options: dict[str, Any] = {}
        self.n_actions = N_HEURISTICS
        self.env: Any = None
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self._clear()
        self._on_reset()

    @property
    def name(self) -> str:
        """The selector's label, ``"<selector>-<acceptance>"`` (for example ``"SR-IE"``)."""
        return f"{self.selector}-{self.acceptance}"

    def __repr__(self) -> str:
        return f"{type(self).__name__}(name={self.name!r})"

    # ------------------------------------------------------------------ public API
    def solve(
        self,
        scenario: Any,
        seed: int,
        *,
        budget: int,
        budget_mode: str = "evaluations",
        n_control_points: int | str = "auto",
        record_actions: bool = False,
        env_options: dict[str, Any] | None = None,
        on_step: Callable[[dict[str, Any]], None] | None = None,
        initial_points: Any = None,
    ) -> RunResult:
        """One seeded episode on ``scenario`` (:class:`agents.solver.Solver`'s interface).

        ``budget_mode="evaluations"``: ``budget`` cost evaluations (at most
        ``20 * budget`` steps); ``"iterations"``: ``budget`` env steps, the
        paper's iterations (GR spends 12 evaluations an iteration).  The
        selector-only options ``record_actions``, ``env_options``,
        ``on_step`` and ``initial_points`` are those of
        :func:`agents.episode.run_episode`.
        """
        check_choice(budget_mode, "budget_mode", ("evaluations", "iterations"))
        check_positive_int(budget, "budget", high=MAX_BUDGET)
        evaluations = budget_mode == "evaluations"
        return run_episode(
            self,
            scenario,
            int(seed),
            budget=budget if evaluations else None,
            max_steps=20 * budget if evaluations else budget,
            n_control_points=n_control_points,
            record_actions=record_actions,
            env_options={**self.env_options, **(env_options or {})},
            on_step=on_step,
            initial_points=initial_points,
        )

    def reset(self, rng: np.random.Generator | None = None) -> None:
        """Start an episode: forget what was learnt and take a new generator.

        :param rng: the generator of this episode (kept when ``None``).
        """
        if rng is not None:
            if not isinstance(rng, np.random.Generator):
                raise TypeError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
            self.rng = rng
        self._clear()
        self._on_reset()

    def bind(self, env: Any) -> None:
        """Give the selector the env it acts on (``env.unwrapped`` is kept)."""
        self.env = None if env is None else env.unwrapped

    def observe(self, info: Mapping[str, Any]) -> None:
        """Feed back the ``info`` of the step just taken.

        Reads ``"action"`` (a tuple's first component), ``"improved"``, ``"delta"`` and
        ``"step_evaluations"`` (missing keys: the predicted action, not
        improved, 0.0 and 1).
        """
        raw = info.get("action", -1 if self._pending is None else self._pending)
        # a MultiDiscrete action (UAVPathWide-v0): its move, the first component
        action = int(raw) if np.ndim(raw) == 0 else int(np.asarray(raw).reshape(-1)[0])
        spent = max(1, int(info.get("step_evaluations", 1)))
        self.n_steps += 1
        self.clock += spent
        self._on_observe(action, info, spent)
        self.last_action = action
        self._pending = None

    def predict(
        self,
        observation: Any = None,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = False,
    ) -> tuple[int | np.ndarray, None]:
        """Choose the next heuristic (stable-baselines3 policy interface).

        :param observation: the env's observation, ``(d,)`` or a batch of one
            ``(1, d)``; classic selectors do not read it.
        :param state: ignored (no recurrent state).
        :param episode_start: ignored; call :meth:`reset` at episode start.
        :param deterministic: ignored; randomness comes from :attr:`rng`.
        :returns: ``(action, None)``; the action is an ``int``, or an
            ``int64`` array of shape ``(1,)`` for a batched observation.
        """
        batched = observation is not None and np.ndim(observation) == 2
        if batched and np.shape(observation)[0] != 1:
            raise ValueError(
                "classic selectors act on one env: a batched observation must have "
                f"shape (1, d), got {np.shape(observation)}"
            )
        if self.needs_env and self.env is None:
            raise RuntimeError(f"{self.name} looks ahead: call bind(env) before predict()")
        action = int(self._select())
        self._pending = action
        if batched:
            return np.array([action], dtype=np.int64), None
        return action, None

    # ------------------------------------------------------------------ helpers
    def valid_actions(self) -> np.ndarray:
        """Indices of the heuristics that can act now (all when unbound or none can)."""
        if self.use_masks and self.env is not None and hasattr(self.env, "action_masks"):
            mask = np.asarray(self.env.action_masks(), dtype=bool)
            if mask.any():
                return np.flatnonzero(mask)
        return np.arange(self.n_actions)

    def _clear(self) -> None:
        self.last_action = None
        self.n_steps = 0
        self.clock = 0
        self._pending = None

    # ------------------------------------------------------------------ hooks
    def _on_reset(self) -> None:
        """Hook: reset the selector's own state (``self.rng`` is already set)."""

    def _on_observe(self, action: int, info: Mapping[str, Any], spent: int) -> None:
        """Hook: learn from a step.

        :param action: the heuristic applied.
        :param info: the step's info.
        :param spent: cost evaluations of the step, at least 1.
        """

    def _select(self) -> int:
        """Hook: return the next action."""
        raise TypeError(f"{type(self).__name__} must override _select()")
