"""Run any agent on a scenario by name or instance: :func:`run_agent`.

A heuristic selector runs one seeded episode (:func:`agents.episode.run_episode`,
whose options it takes); any other agent (the GAs, CMA-ES, DE) runs its
``solve``.  Many runs over processes: :func:`experiments.runs.pool.run_many`.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Any

from agents.base import Selector
from agents.episode import run_episode
from agents.registry import make_agent
from agents.result import RunResult
from agents.solver import Solver
from uavpath_env.model.datasets import resolve_scenario
from uavpath_env.model.scenario import Scenario
from uavpath_env.model.validation import MAX_BUDGET, check_positive_int, check_seed

__all__ = ["RunResult", "resolve_scenario", "run_agent"]


def run_agent(
    agent: Selector | Solver | str,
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
    """Run ``agent`` once on ``scenario`` with ``seed``.

    :param agent: a name for :func:`agents.make_agent` (every agent ``eval.py``
        accepts, ``"PPO"`` included) or an agent it built.
    :param scenario: see :func:`resolve_scenario`.
    :param seed: non-negative integer; same seed, same run.
    :param budget: cost evaluations; a selector may leave it ``None`` (then
        only ``max_steps`` stops it), a solver needs it.
    :param max_steps: a selector's most steps (the paper's 1000 iterations).
    :param n_control_points: initial control points or ``"auto"``.
    :param record_actions: keep a selector's action of every step.
    :param env_options: further env keyword arguments of a selector's env.
    :param on_step: called with each of a selector's step ``info``.
    :param initial_points: an ``(n, 3)`` path a selector starts from.

    The last five options are a selector's (:func:`agents.episode.run_episode`);
    given to a solver they raise ``ValueError``.
    """
    check_seed(seed)
    if isinstance(agent, str):
        agent = make_agent(agent)
    if isinstance(agent, Selector):
        return run_episode(
            agent,
            scenario,
            seed,
            budget=budget,
            max_steps=max_steps,
            n_control_points=n_control_points,
            record_actions=record_actions,
            env_options=env_options,
            on_step=on_step,
            initial_points=initial_points,
        )
    if not isinstance(agent, Solver):
        raise ValueError(
            f"agent must be an agent name or an agent of agents.make_agent, got {agent!r}"
        )
    selector_only = {
        "max_steps": max_steps != 1000,
        "env_options": env_options is not None,
        "on_step": on_step is not None,
        "initial_points": initial_points is not None,
    }
    given = [k for k, v in selector_only.items() if v]
    if given:
        raise ValueError(
            f"{', '.join(given)}: options of a heuristic selector's episode; "
            f"{agent.name} is a solver (budget and n_control_points apply)"
        )
    if budget is None:
        raise ValueError(f"budget: {agent.name} needs a budget of cost evaluations")
    check_positive_int(budget, "budget", high=MAX_BUDGET)
    return agent.solve(
        resolve_scenario(scenario), int(seed), budget=budget, n_control_points=n_control_points
    )
