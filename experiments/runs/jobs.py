"""One evaluation job and its result row: :func:`run_job` (what every backend runs).

A job is ``(agent, scenario file, scenario name, seed, options)``; the
options hold ``budget``, ``budget_mode``, ``n_control_points``,
``constraints`` and, for the GAs, ``agent_params``.  The scenario is read
from its file once per process (:func:`job_scenario`, cached).
"""

from __future__ import annotations

import time
from functools import lru_cache
from typing import Any

import numpy as np

from agents.registry import agent_weight, make_agent
from uavpath_env.model.cost import CostModel
from uavpath_env.model.scenario import Scenario, ScenarioSet
from uavpath_env.model.scenario_io import load_scenario_set

__all__ = ["RESULT_COLUMNS", "Job", "job_scenario", "job_weight", "run_job"]

#: ``(agent, scenario file, scenario name, seed, options)``.
Job = tuple[str, str, str, int, dict[str, Any]]

#: Columns of ``results.csv``, one row per job.
RESULT_COLUMNS = (
    ["agent", "scenario", "seed", "total", "violation", "objective"]
    + [f"n{q}" for q in range(1, 7)]
    + [f"f{q}" for q in range(1, 7)]
    + ["feasible", "certified", "min_threat_margin", "min_clearance_margin"]
    + ["evals_to_feasible", "evaluations", "steps", "n_control_points"]
    + ["constraint_samples", "wall_seconds"]
)


@lru_cache(maxsize=4)
def _scenario_set(path: str) -> ScenarioSet:
    return load_scenario_set(path)


@lru_cache(maxsize=64)
def job_scenario(path: str, name: str, constraints: str) -> Scenario:
    """Scenario ``name`` of the set file ``path``, with ``constraints`` set where not empty.

    Cached: the copy keeps its visibility raster across runs.
    """
    s = _scenario_set(path).get(name)
    return (
        s if not constraints or s.constraints == constraints else s.with_(constraints=constraints)
    )


def run_job(
    job: Job, scenario: Scenario | None = None
) -> tuple[dict[str, Any], np.ndarray, np.ndarray]:
    """Run one (agent, scenario file, scenario name, seed, options) job.

    ``scenario`` is the job's scenario when the caller has it already (the Ray
    backend ships it once through the object store); by default it is read
    from the file (cached per process).

    Returns the result row, the trace (best total after each evaluation) and
    the best control points ``(n, 3)``.
    """
    spec, sfile, sname, seed, opts = job
    scen: Scenario = (
        scenario
        if scenario is not None
        else job_scenario(sfile, sname, opts.get("constraints") or "")
    )
    agent = make_agent(spec, **(opts.get("agent_params") or {}))
    t0 = time.perf_counter()
    r = agent.solve(
        scen,
        int(seed),
        budget=int(opts["budget"]),
        budget_mode=opts["budget_mode"],
        n_control_points=opts.get("n_control_points", "auto"),
    )
    trace, pts, cost, steps, evals = r.trace, r.best_points, r.best_cost, r.steps, r.evaluations
    to_feasible = r.evals_to_feasible
    label = agent.name
    wall = time.perf_counter() - t0
    flown = CostModel(scen).flown_check(pts)  # SPEC §4: the path as flown, not timed
    row: dict[str, Any] = {
        "agent": label,
        "scenario": sname,
        "seed": int(seed),
        **cost.as_dict(),
        "certified": flown.certified,
        "min_threat_margin": flown.min_threat_margin,
        "min_clearance_margin": flown.min_clearance_margin,
        "evals_to_feasible": to_feasible,
        "evaluations": int(evals),
        "steps": int(steps),
        "n_control_points": int(np.asarray(pts).shape[0]),
        "wall_seconds": wall,
    }
    return row, np.asarray(trace, dtype=np.float64), np.asarray(pts, dtype=np.float64)


def job_weight(job: Job) -> float:
    """Relative cost of ``job``, to run the long ones first (``agents.registry.agent_weight``)."""
    return agent_weight(job[0], job[4]["budget_mode"])
