"""Run selectors on scenarios: one seeded episode (:func:`run_agent`) or many (:func:`run_many`).

Seeding: ``numpy.random.SeedSequence(seed).spawn(2)`` gives two independent
streams, the first seeding the env (``env.reset(seed=...)``, hence the
initial path and every heuristic's randomness) and the second the agent's
generator, so the same ``seed`` repeats an episode bit for bit and
different agents on the same seed start from the same initial path.
"""

from __future__ import annotations

import multiprocessing
import os
import time
from collections.abc import Iterable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from agents.base import Selector
from agents.registry import make_agent
from uavpath_env.cost import Cost, CostModel
from uavpath_env.datasets import resolve_scenario
from uavpath_env.env import UAVPathEnv
from uavpath_env.scenario import Scenario

__all__ = ["RunResult", "resolve_scenario", "run_agent", "run_many"]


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


def _check_positive(value: Any, what: str, allow_none: bool) -> None:
    if value is None and allow_none:
        return
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value <= 0:
        raise ValueError(f"{what} must be a positive integer, got {value!r}")


def run_agent(agent: Selector | str, scenario: Scenario | str | os.PathLike[str] | None,
              seed: int, *, budget: int | None = None, max_steps: int = 1000,
              n_control_points: int | str = "auto", record_actions: bool = True,
              env_options: dict[str, Any] | None = None) -> RunResult:
    """Run one episode of ``agent`` on ``scenario``.

    The env is a bare :class:`UAVPathEnv` (no ``TimeLimit``) with the
    agent's acceptance; the loop stops after ``max_steps`` steps or when the
    env truncates (``budget`` evaluations spent).

    :param agent: a name for :func:`agents.make_agent` or a :class:`Selector`
        (reset and bound here).
    :param scenario: see :func:`resolve_scenario`.
    :param seed: non-negative integer; same seed, same episode.
    :param budget: cost evaluations (``None``: only ``max_steps``).
    :param max_steps: most steps (the paper's 1000 iterations).
    :param n_control_points: initial control points or ``"auto"`` (5 smooth, 7 rough).
    :param record_actions: keep the action of every step.
    :param env_options: further :class:`UAVPathEnv` keyword arguments (for
        example ``feasible_moves=False``, an ablation switch).
    """
    _check_positive(budget, "budget", allow_none=True)
    _check_positive(max_steps, "max_steps", allow_none=False)
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    if isinstance(agent, str):
        agent = make_agent(agent)
    elif not isinstance(agent, Selector):
        raise ValueError(f"agent must be an agent name or a Selector, got {type(agent).__name__}")
    scen = resolve_scenario(scenario)
    env_ss, agent_ss = np.random.SeedSequence(int(seed)).spawn(2)
    env_seed = int(env_ss.generate_state(1, dtype=np.uint32)[0])

    t0 = time.perf_counter()
    env = UAVPathEnv(scen, acceptance=agent.acceptance, budget=budget,
                     n_control_points=n_control_points, max_steps=int(max_steps),
                     **(env_options or {}))
    obs, _ = env.reset(seed=env_seed)
    agent.reset(np.random.default_rng(agent_ss))
    agent.bind(env)
    actions: list[int] = []
    steps = 0
    try:
        for _ in range(int(max_steps)):
            action, _ = agent.predict(obs)
            obs, _, terminated, truncated, info = env.step(int(action))
            agent.observe(info)
            steps += 1
            if record_actions:
                actions.append(int(info["action"]))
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


def _run_job(job: tuple[Any, Any, int], run_kwargs: dict[str, Any]) -> RunResult:
    agent, scenario, seed = job
    return run_agent(agent, scenario, seed, **run_kwargs)


def run_many(jobs: Iterable[tuple[Selector | str, Any, int]], *, n_jobs: int | None = None,
             progress: bool = True, **run_kwargs: Any) -> list[RunResult]:
    """Run many ``(agent, scenario, seed)`` episodes, results in job order.

    Episodes run in a ``ProcessPoolExecutor`` with the ``spawn`` start method
    (safe with numba's threads and on every platform); results do not depend
    on ``n_jobs``.  As with any spawn pool, a script that calls this at top
    level needs an ``if __name__ == "__main__":`` guard.

    :param jobs: ``(agent, scenario, seed)`` triples as for :func:`run_agent`;
        the agent must be a name unless ``n_jobs == 1``; scenarios are best
        given by benchmark name or file path (cheap to send to workers).
    :param n_jobs: worker processes (``None``: ``os.cpu_count()``, at most one
        per job); ``1`` runs in this process.
    :param progress: show a tqdm progress bar.
    :param run_kwargs: passed to :func:`run_agent` (``budget``, ``max_steps``, ...).
    """
    jobs = [tuple(j) for j in jobs]
    for j in jobs:
        if len(j) != 3:
            raise ValueError(f"each job must be (agent, scenario, seed), got {j!r}")
    if n_jobs is None:
        n_jobs = os.cpu_count() or 1
    _check_positive(n_jobs, "n_jobs", allow_none=False)
    _check_positive(run_kwargs.get("budget"), "budget", allow_none=True)
    n_jobs = max(1, min(int(n_jobs), len(jobs)))
    if n_jobs > 1 and any(isinstance(j[0], Selector) for j in jobs):
        raise ValueError("Selector instances can only run in-process (n_jobs=1); "
                         "pass agent names to run in parallel")

    from tqdm.auto import tqdm

    results: list[RunResult | None] = [None] * len(jobs)
    with tqdm(total=len(jobs), disable=not progress, desc="episodes") as bar:
        if n_jobs == 1:
            for i, job in enumerate(jobs):
                results[i] = _run_job(job, run_kwargs)
                bar.update(1)
        else:
            ctx = multiprocessing.get_context("spawn")
            from agents.jobstore import watch_parent

            # workers exit when this process dies (no orphans after a SIGKILL)
            with ProcessPoolExecutor(max_workers=n_jobs, mp_context=ctx,
                                     initializer=watch_parent) as pool:
                futures = {pool.submit(_run_job, job, run_kwargs): i for i, job in enumerate(jobs)}
                for fut in as_completed(futures):
                    results[futures[fut]] = fut.result()
                    bar.update(1)
    return results  # type: ignore[return-value]
