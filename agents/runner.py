"""Run a selector on a scenario: one seeded episode (:func:`run_agent`).

Many episodes over processes: :func:`experiments.pool.run_many`.

Seeding: ``numpy.random.SeedSequence(seed).spawn(2)`` gives two independent
streams, the first seeding the env (``env.reset(seed=...)``, hence the
initial path and every heuristic's randomness) and the second the agent's
generator, so the same ``seed`` repeats an episode bit for bit and
different agents on the same seed start from the same initial path.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from gymnasium.spaces import Discrete

from agents.base import Selector
from uavpath_env.cost import Cost, CostModel
from uavpath_env.datasets import resolve_scenario
from uavpath_env.env import UAVPathEnv
from uavpath_env.scenario import Scenario
from uavpath_env.validation import check_positive_int, check_seed

__all__ = ["RunResult", "resolve_scenario", "run_agent"]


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


def run_agent(
    agent: Selector | str,
    scenario: Scenario | str | os.PathLike[str] | None,
    seed: int,
    *,
    budget: int | None = None,
    max_steps: int = 1000,
    n_control_points: int | str = "auto",
    record_actions: bool = True,
    env_options: dict[str, Any] | None = None,
    on_step: Callable[[dict[str, Any]], None] | None = None,
    initial_points: Any = None,
) -> RunResult:
    """Run one episode of ``agent`` on ``scenario``.

    The env is a bare :class:`UAVPathEnv` (no ``TimeLimit``) with the
    agent's acceptance, or the env of the agent's ``make_env(scenario,
    **kwargs)`` where it has one (a PPO policy trained on ``UAVPathWide-v0``);
    the loop stops after ``max_steps`` steps or when the env truncates
    (``budget`` evaluations spent).

    :param agent: a name for :func:`agents.make_agent` or a :class:`Selector`
        (reset and bound here).
    :param scenario: see :func:`resolve_scenario`.
    :param seed: non-negative integer; same seed, same episode.
    :param budget: cost evaluations (``None``: only ``max_steps``).
    :param max_steps: most steps (the paper's 1000 iterations).
    :param n_control_points: initial control points or ``"auto"`` (5 smooth, 7 rough).
    :param record_actions: keep the action of every step (a ``MultiDiscrete``
        action as its flat index, ``numpy.ravel_multi_index``).
    :param env_options: further :class:`UAVPathEnv` keyword arguments (for
        example ``feasible_moves=False``, an ablation switch).
    :param on_step: called with each step's ``info`` (a progress bar, a log).
    :param initial_points: an ``(n, 3)`` path to start from instead of the
        seeded random initial path (``env.reset``'s ``control_points``
        option; the seed still drives every later draw).
    """
    if budget is not None:
        check_positive_int(budget, "budget")
    check_positive_int(max_steps, "max_steps")
    check_seed(seed)
    if isinstance(agent, str):
        from agents.registry import make_agent  # (registry -> solver -> runner)

        agent = make_agent(agent)
    if not isinstance(agent, Selector):
        raise ValueError(
            f"agent must be a heuristic selector's name or a Selector, got "
            f"{agent!r} (a GA runs with its own solve())"
        )
    scen = resolve_scenario(scenario)
    env_ss, agent_ss = np.random.SeedSequence(int(seed)).spawn(2)
    env_seed = int(env_ss.generate_state(1, dtype=np.uint32)[0])

    t0 = time.perf_counter()
    kwargs: dict[str, Any] = {
        "acceptance": agent.acceptance,
        "budget": budget,
        "n_control_points": n_control_points,
        "max_steps": int(max_steps),
        **(env_options or {}),
    }
    make_env = getattr(agent, "make_env", None)  # a policy of another env (UAVPathWide-v0)
    env = make_env(scen, **kwargs) if make_env is not None else UAVPathEnv(scen, **kwargs)
    multi = not isinstance(env.action_space, Discrete)
    options = None if initial_points is None else {"control_points": initial_points}
    obs, _ = env.reset(seed=env_seed, options=options)
    agent.reset(np.random.default_rng(agent_ss))
    agent.bind(env)
    actions: list[int] = []
    steps = 0
    try:
        for _ in range(int(max_steps)):
            action, _ = agent.predict(obs)
            obs, _, terminated, truncated, info = env.step(action if multi else int(action))
            agent.observe(info)
            steps += 1
            if record_actions:
                a = info["action"]
                actions.append(
                    int(np.ravel_multi_index(a, env.action_space.nvec))  # type: ignore[union-attr]
                    if multi
                    else int(a)
                )
            if on_step is not None:
                on_step(info)
            if terminated or truncated:
                break
    finally:
        agent.bind(None)
    wall = time.perf_counter() - t0
    best_points = np.array(env.best_control_points, dtype=np.float64)
    return RunResult(
        agent=agent.name,
        scenario=scen.name,
        seed=int(seed),
        trace=np.asarray(env.trace, dtype=np.float64).copy(),
        best_points=best_points,
        best_cost=CostModel(scen).evaluate(best_points),
        steps=steps,
        evaluations=int(env.evaluations),
        wall_seconds=wall,
        actions=np.asarray(actions, dtype=np.int64),
        evals_to_feasible=env.evals_to_feasible,
    )
