"""One seeded episode of a heuristic selector in its env (:func:`run_episode`).

Seeding: ``numpy.random.SeedSequence(seed).spawn(2)`` gives two independent
streams, the first seeding the env (``env.reset(seed=...)``, hence the
initial path and every heuristic's randomness) and the second the agent's
generator, so the same ``seed`` repeats an episode bit for bit and
different agents on the same seed start from the same initial path.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np
from gymnasium.spaces import Discrete

from agents.result import RunResult
from uavpath_env.envs.env import UAVPathEnv
from uavpath_env.model.cost import CostModel
from uavpath_env.model.datasets import resolve_scenario
from uavpath_env.model.scenario import Scenario
from uavpath_env.model.validation import MAX_BUDGET, check_positive_int, check_seed

if TYPE_CHECKING:
    from agents.base import Selector

__all__ = ["run_episode"]


def run_episode(
    agent: Selector,
    scenario: Scenario | str | Any,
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
    """Run one episode of the selector ``agent`` on ``scenario``.

    The env is a bare :class:`UAVPathEnv` (no ``TimeLimit``) with the
    agent's acceptance, or the env of the agent's ``make_env(scenario,
    **kwargs)`` where it has one (a PPO policy trained on ``UAVPathWide-v0``);
    the loop stops after ``max_steps`` steps or when the env truncates
    (``budget`` evaluations spent).  The agent is reset and bound here.

    :param agent: a :class:`agents.base.Selector`.
    :param scenario: see :func:`uavpath_env.model.datasets.resolve_scenario`.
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
        check_positive_int(budget, "budget", high=MAX_BUDGET)
    check_positive_int(max_steps, "max_steps")
    check_seed(seed)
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
