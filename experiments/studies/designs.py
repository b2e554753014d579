"""The paper's full experimental designs: Table 3 (hyper-heuristics) and Table 2 (GA settings).

Table 3 (§6.2): terrain (A–D) x objective weights (W1–W3) x mission
(shortest path, line of sight) x selector (7) x acceptance (3) x 30
replications, 1,000 iterations, the hyper-heuristic's control points (5
smooth, 7 rough): 15,120 runs.  The 24 scenarios of terrain x weights x
mission are written to ``design_scenarios.yaml`` in the output folder
(:func:`table3_scenarios`, the mission reading of
:mod:`uavpath_env.model.missions`) and run by :func:`experiments.runs.evaluation.evaluate`
(so the processes and Ray backends, resume and the progress bar are the
evaluation's).  Scenario names are ``<terrain>.<weights>.<SP|LOS>``.

Table 2 (§6.1): population (50, 100, 200) x crossover rate (0.7, 0.8, 0.9) x
crossover (one-point, knowledge-based, random) x mutation rate (0.05, 0.10,
0.15) x mutation (update, insert-delete, threshold, insert-delete-update) x
mutation point (random, knowledge-based) = 648 settings (:data:`GA_SETTINGS`),
x the four benchmark terrains x 30 replications, 1,000 generations each
(``run_ga(..., generations=1000)``): 77,760 GA runs.  One task is a
(setting, terrain) pair with a block of 10 replications (~0.6 s), so the
per-run overhead stays small, and all settings get replications 0-9 before
any gets 10-19 (a sweep stopped early is still a full factorial); finished
tasks are appended to
``results.partial.csv`` (flushed per task) and a rerun with the same ``out``
skips them (:class:`experiments.runs.store.ResultStore`).
"""

from __future__ import annotations

import itertools
import json
import os
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from tqdm.auto import tqdm

from agents.ga import run_ga
from experiments.cluster.ray_backend import ray_session, require_ray, run_tasks
from experiments.runs.evaluation import EvalConfig, evaluate
from experiments.runs.jobs import job_scenario
from experiments.runs.pool import run_pool
from experiments.runs.provenance import package_versions
from experiments.runs.store import ResultStore, StoredJob
from uavpath_env.model.atomic import atomic_save, atomic_write_text, prepare_output_dir
from uavpath_env.model.datasets import data_path
from uavpath_env.model.missions import MISSIONS, PAPER_PRESETS, mission_scenario
from uavpath_env.model.scenario import ScenarioSet
from uavpath_env.model.scenario_io import load_scenario_set

__all__ = [
    "GA_FACTORS",
    "GA_SETTINGS",
    "PAPER_GA_SETTING",
    "TABLE2_COLUMNS",
    "TABLE3_AGENTS",
    "TERRAINS",
    "design_factors",
    "run_table2",
    "run_table3",
    "table2_jobs",
    "table3_scenarios",
]

#: The four benchmark terrains (Table 4's columns A–D).
TERRAINS = ("A-smooth", "B-smooth", "C-rough", "D-rough")
#: The 21 hyper-heuristics in Table 4's order.
TABLE3_AGENTS = tuple(
    f"{s}-{a}" for s in ("SR", "RD", "RPD", "GR", "SCF", "RCF", "OCF") for a in ("OI", "AM", "IE")
)
#: Mission labels in scenario names.
MISSION_TAGS = {"shortest_path": "SP", "line_of_sight": "LOS"}

#: Table 2's factors, in its order (A–F), with the levels as :class:`agents.ga.GAConfig` values.
GA_FACTORS: dict[str, tuple[Any, ...]] = {
    "population": (50, 100, 200),
    "crossover_rate": (0.7, 0.8, 0.9),
    "crossover": ("one-point", "knowledge-based", "random"),
    "mutation_rate": (0.05, 0.10, 0.15),
    "mutation": ("update", "insert-delete", "threshold", "insert-delete-update"),
    "mutation_point": ("random", "knowledge-based"),
}
#: The 648 settings, as GAConfig field mappings, in factorial order (last factor fastest).
GA_SETTINGS: tuple[dict[str, Any], ...] = tuple(
    dict(zip(GA_FACTORS, combo)) for combo in itertools.product(*GA_FACTORS.values())
)
#: The paper's choice (§6.1); its mutation-point rule is not stated: the project's default.
PAPER_GA_SETTING: dict[str, Any] = {
    "population": 200,
    "crossover_rate": 0.9,
    "crossover": "random",
    "mutation_rate": 0.10,
    "mutation": "insert-delete-update",
    "mutation_point": "knowledge-based",
}
#: Columns of Table 2's results.
TABLE2_COLUMNS = [
    "setting",
    *GA_FACTORS,
    "scenario",
    "seed",
    "total",
    "violation",
    "objective",
    "feasible",
    "evaluations",
    "generations",
    "n_control_points",
    "wall_seconds",
]


# ------------------------------------------------------------------ Table 3
def table3_scenarios(terrains: Sequence[str] = TERRAINS, constraints: str = "weighted") -> Any:
    """The 24 (terrain, weights, mission) scenarios of Table 3, as a ScenarioSet.

    Each is the benchmark terrain with the preset's weights under the mission
    (:func:`uavpath_env.model.missions.mission_scenario`) and ``constraints`` set.
    """
    base = load_scenario_set(data_path("scenarios", "benchmark.yaml"))
    items = [
        mission_scenario(
            base.get(t),
            p,
            m,
            name=f"{t}.{p}.{MISSION_TAGS[m]}",
            constraints=constraints,
        )
        for t in terrains
        for p in PAPER_PRESETS
        for m in MISSIONS
    ]
    return ScenarioSet(items, name=f"table3-{constraints}")


def run_table3(
    out: str | Path,
    *,
    seeds: int = 30,
    budget: int = 1000,
    constraints: str = "weighted",
    jobs: int = 0,
    backend: str = "processes",
    ray_address: str = "",
    progress: bool = True,
    agents: Sequence[str] = TABLE3_AGENTS,
    terrains: Sequence[str] = TERRAINS,
    command: list[str] | None = None,
) -> Path:
    """Run Table 3's factorial with :func:`experiments.runs.evaluation.evaluate`; its results.csv.

    Resumes an interrupted run in the same ``out`` (the evaluation's partial store).
    """
    out = Path(out)
    prepare_output_dir(out, "out")
    design = out / "design_scenarios.yaml"
    table3_scenarios(terrains, constraints).to_file(design)
    cfg = EvalConfig(
        agents=list(agents),
        scenarios=str(design),
        seeds=seeds,
        budget=budget,
        budget_mode="iterations",
        n_jobs=jobs,
        out=str(out),
        title=f"paper Table 3 design ({constraints})",
        constraints=constraints,
        backend=backend,
        ray_address=ray_address,
        progress=progress,
        report=False,
        tuned=False,  # the paper's design: the agents' own (paper) settings
    )
    return evaluate(cfg, command=command if command is not None else sys.argv).results_csv


def design_factors(df: Any) -> Any:
    """Table 3 results with the factor columns: terrain, weights, mission, selector, acceptance."""
    parts = df["scenario"].str.split(".", expand=True)
    out = df.copy()
    out["terrain"] = parts[0]
    out["weights"] = parts[1]
    out["mission"] = parts[2]
    ag = df["agent"].str.split("-", expand=True)
    out["selector"] = ag[0]
    out["acceptance"] = ag[1]
    return out


# ------------------------------------------------------------------ Table 2
#: Replications per Table 2 task: the sweep runs replications 0-9 of every
#: setting first, then 10-19, ..., so a sweep stopped early is still a full
#: factorial (with fewer replications).
SEED_BLOCK = 10


def table2_jobs(
    sfile: str,
    *,
    seeds: int = 30,
    generations: int = 1000,
    terrains: Sequence[str] = TERRAINS,
    settings: Sequence[int] | None = None,
    constraints: str = "weighted",
    seed_block: int = SEED_BLOCK,
) -> list[tuple[Any, ...]]:
    """One job per (seed block, setting, terrain).

    A job is ``(sfile, terrain, setting, seeds, generations, constraints)``
    with ``seeds`` a block of ``seed_block`` consecutive replications; jobs
    are in block order (see :data:`SEED_BLOCK`).
    """
    idx = list(range(len(GA_SETTINGS))) if settings is None else list(settings)
    blocks = [tuple(range(k, min(k + seed_block, seeds))) for k in range(0, seeds, seed_block)]
    return [
        (sfile, t, i, block, generations, constraints)
        for block in blocks
        for i in idx
        for t in terrains
    ]


def _table2_task(job: tuple[Any, ...], shared: Any = None) -> list[dict[str, Any]]:
    """Run one (setting, terrain) job's replications; one result row each."""
    sfile, terrain, setting, seeds, generations, constraints = job
    scen = shared[terrain] if shared else job_scenario(sfile, terrain, constraints)
    params = GA_SETTINGS[int(setting)]
    rows = []
    for seed in seeds:
        t0 = time.perf_counter()
        r = run_ga(scen, int(seed), generations=int(generations), **params)
        c = r.cost
        rows.append(
            {
                "setting": int(setting),
                **params,
                "scenario": terrain,
                "seed": int(seed),
                "total": float(c.total),
                "violation": float(c.violation),
                "objective": float(c.objective),
                "feasible": bool(c.feasible),
                "evaluations": int(r.evaluations),
                "generations": int(r.generations),
                "n_control_points": int(r.control_points.shape[0]),
                "wall_seconds": time.perf_counter() - t0,
            }
        )
    return rows


def _table2_weight(job: tuple[Any, ...]) -> float:
    """Earlier seed blocks first; within a block the heaviest (population 200) first."""
    return -1000.0 * int(job[3][0]) + float(GA_SETTINGS[int(job[2])]["population"])


def run_table2(
    out: str | Path,
    *,
    seeds: int = 30,
    generations: int = 1000,
    constraints: str = "weighted",
    jobs: int = 0,
    backend: str = "processes",
    ray_address: str = "",
    progress: bool = True,
    terrains: Sequence[str] = TERRAINS,
    settings: Sequence[int] | None = None,
    command: list[str] | None = None,
    on_task: Callable[[int], None] | None = None,
) -> Path:
    """Run Table 2's factorial (GA settings x terrains x replications); its results.csv.

    Writes ``results.csv``, ``config.yaml`` and ``run.json`` (command, package
    versions, wall time) in ``out``; an interrupted run resumes from
    ``results.partial.csv``.  ``on_task(i)`` is called after each finished
    task (tests interrupt the sweep through it).
    """
    import pandas as pd

    if backend not in ("processes", "ray"):
        raise ValueError(f"backend must be 'processes' or 'ray', got {backend!r}")
    if backend == "ray":
        require_ray()
    t0 = time.time()
    out = Path(out)
    prepare_output_dir(out, "out")
    sfile = str(data_path("scenarios", "benchmark.yaml").resolve())
    job_list = table2_jobs(
        sfile,
        seeds=seeds,
        generations=generations,
        terrains=terrains,
        settings=settings,
        constraints=constraints,
    )
    config = {
        "design": "table2",
        "seeds": seeds,
        "generations": generations,
        "constraints": constraints,
        "terrains": list(terrains),
        "settings": "all 648" if settings is None else list(settings),
        "factors": {k: list(v) for k, v in GA_FACTORS.items()},
        "jobs": jobs,
        "backend": backend,
        "ray_address": ray_address,
        "scenario_file": sfile,
    }
    atomic_write_text(out / "config.yaml", yaml.safe_dump(config, sort_keys=False))
    meta: dict[str, Any] = {
        "command": command if command is not None else sys.argv,
        "versions": package_versions(),
        "started": time.strftime("%Y-%m-%dT%H:%M:%S"),
    }
    atomic_write_text(out / "run.json", json.dumps(meta, indent=2))
    store = ResultStore(out / "results.partial.csv", TABLE2_COLUMNS, key="task")
    kept = {i: got.rows for i, got in store.load(job_list, lambda j: len(j[3])).items()}
    if kept:
        print(f"resuming: {len(kept)} of {len(job_list)} tasks already done", file=sys.stderr)
    store.start(job_list, {i: StoredJob(rows, {}) for i, rows in kept.items()})
    results: list[Any] = [None] * len(job_list)
    for i, rows in kept.items():
        results[i] = rows
    todo = [i for i in range(len(job_list)) if results[i] is None]
    bar = tqdm(
        total=sum(len(j[3]) for j in job_list),
        initial=sum(len(job_list[i][3]) for i in kept),
        desc="table2",
        unit="run",
        disable=not progress,
        dynamic_ncols=True,
    )

    def done(i: int, rows: Any) -> None:
        results[i] = rows
        store.add(job_list[i], rows)
        bar.update(len(rows))
        if on_task is not None:
            on_task(i)

    n_jobs = jobs or (os.cpu_count() or 1)
    try:
        if backend == "ray":
            shared = {t: job_scenario(sfile, t, constraints) for t in terrains}
            with ray_session(ray_address, num_cpus=max(1, n_jobs)):
                run_tasks(
                    _table2_task,
                    job_list,
                    on_done=done,
                    todo=todo,
                    weight=_table2_weight,
                    shared=shared,
                    batch_size=1,
                )
        else:
            run_pool(
                _table2_task,
                job_list,
                min(n_jobs, max(1, len(todo))),
                on_done=done,
                weight=_table2_weight,
                todo=todo,
            )
    finally:
        bar.close()
        store.close()
    df = pd.DataFrame([r for rows in results for r in rows], columns=TABLE2_COLUMNS)
    df = _typed(df)
    atomic_save(out / "results.csv", lambda tmp: df.to_csv(tmp, index=False))
    meta.update(
        {
            "finished": time.strftime("%Y-%m-%dT%H:%M:%S"),
            "wall_seconds": time.time() - t0,
            "runs": int(len(df)),
            "runs_resumed": int(sum(len(v) for v in kept.values())),
        }
    )
    atomic_write_text(out / "run.json", json.dumps(meta, indent=2))
    (out / "results.partial.csv").unlink(missing_ok=True)
    return out / "results.csv"


def _typed(df: Any) -> Any:
    """Rows read back from the partial CSV are strings: give every column its type."""
    ints = ["setting", "population", "seed", "evaluations", "generations", "n_control_points"]
    floats = ["crossover_rate", "mutation_rate", "total", "violation", "objective", "wall_seconds"]
    for c in ints:
        df[c] = df[c].astype(np.int64)
    for c in floats:
        df[c] = df[c].astype(np.float64)
    df["feasible"] = df["feasible"].map(lambda v: v is True or str(v) == "True")
    return df
