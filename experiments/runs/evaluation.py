"""Evaluating agents on a scenario set at equal work: what ``eval.py`` calls.

:func:`evaluate` runs every (agent, scenario, seed) triple for the same
budget of cost evaluations (or, with ``budget_mode="iterations"``, the same
number of hyper-heuristic iterations, as the paper's Table 4), spread over
processes, and writes to the output folder::

    results.csv      one row per agent x scenario x seed (final best cost, terms, ...)
    traces.npz       best total after each evaluation, per run
    report.md / .html, summary.csv, plots/   (experiments.report)
    config.yaml      the resolved EvalConfig
    run.json         command line, package versions, wall time

Rows are also appended to ``results.partial.csv`` as runs finish (header
flushed at once, see :mod:`experiments.runs.store`), so a crash or a kill loses
only the runs in progress, and a rerun with the same ``out`` and the same
jobs continues: runs already there (same agent, scenario, seed and options)
are skipped (stored runs the rerun does not ask for are dropped).  An
earlier evaluation's results, report and plots in ``out`` are removed first,
so nothing stale is left.  Pool workers exit when the
evaluating process dies.

Agent names: the 21 classic ``"SCF-IE"``-style names, ``"FIXED-K1"`` ..
``"FIXED-R6"``, ``"GA"`` (the paper's GA), ``"REF-GA"``, ``"PPO"`` (the
shipped policy), ``"PPO-12"`` (the shipped 12-action ``UAVPath-v0`` policy)
or ``"PPO:<run dir or model.zip>"``; the groups
``"classic"`` (21), ``"fixed"`` (12) and ``"ga"`` (both GAs; this group only
in lower case, since ``"GA"`` is the paper's GA alone) expand.
"""

from __future__ import annotations

import copy
import json
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from tqdm.auto import tqdm

from agents.registry import (
    CLASSIC_AGENTS,
    GA_AGENTS,
    expand_agents,
    is_learned,
    make_agent,
)
from agents.tuned import tuned_params
from experiments.cluster.ray_backend import require_ray, run_eval_jobs
from experiments.runs.config import to_mapping
from experiments.runs.jobs import RESULT_COLUMNS, job_weight, run_job
from experiments.runs.pool import run_pool
from experiments.runs.provenance import package_versions
from experiments.runs.store import ResultStore, StoredJob, clean_previous
from uavpath_env.model.atomic import (
    atomic_save,
    atomic_write_text,
    check_output_dir,
    prepare_output_dir,
)
from uavpath_env.model.datasets import data_path
from uavpath_env.model.scenario_io import load_scenario_set
from uavpath_env.model.validation import (
    MAX_BUDGET,
    MAX_JOBS,
    MAX_SEED,
    MAX_SEEDS,
    check_int,
)

__all__ = [
    "RESULT_COLUMNS",
    "EvalConfig",
    "EvalOutput",
    "GA_AGENTS",
    "evaluate",
    "expand_agents",
    "run_job",
    "run_jobs",
]

#: Values of ``EvalConfig.budget_mode`` (``"generations"``: the GAs' own generations).
EVAL_BUDGET_MODES = ("evaluations", "iterations", "generations")
#: Values of ``EvalConfig.constraints``: keep each scenario's own, or set one mode for all.
CONSTRAINT_CHOICES = ("", "feasibility_first", "weighted")


@dataclass
class EvalConfig:
    """What to evaluate; saved as ``config.yaml`` next to the results.

    :param agents: agent names or groups (see the module docstring).
    :param scenarios: scenario-set file, or the name of a shipped set
        (``test``, ``test_los``, ``real_test``, ``validation``, ...; default
        the shipped test set).
    :param seeds: runs per agent and scenario (seeds ``seed_offset .. + seeds - 1``).
    :param seed_offset: first seed.
    :param budget: cost evaluations per run (``budget_mode="evaluations"``), or
        iterations (env steps; GR spends 12 evaluations per iteration) with
        ``budget_mode="iterations"``.
    :param budget_mode: ``"evaluations"`` (equal work), ``"iterations"`` (the
        paper's) or ``"generations"`` (GA agents only: ``budget`` generations
        of each GA's own, whatever its population; the paper's Table 2).
    :param n_control_points: initial control points or "auto".
    :param n_jobs: worker processes (0: one per core).
    :param out: output folder ("" -> ``reports/eval-<timestamp>``).
    :param progress: show a progress bar.
    :param report: write report.md/.html and plots.
    :param title: report title.
    :param constraints: ``""`` keeps each scenario's own ``constraints`` (SPEC
        §4; ``"feasibility_first"`` unless its file says otherwise);
        ``"feasibility_first"`` or ``"weighted"`` (the paper's weighted sum,
        which the paper's tables use) sets it for every scenario.
    :param backend: ``"processes"`` (a local process pool, ``n_jobs`` workers) or
        ``"ray"`` (Ray Core tasks, :mod:`experiments.cluster.ray_backend`; same results).
    :param ray_address: with ``backend="ray"``: ``""`` starts a local Ray instance
        with ``n_jobs`` CPUs, ``"auto"`` (or an address) joins a running cluster.
    :param agent_params: :func:`agents.make_agent` keyword arguments per
        agent name, e.g. ``{"GA": {"population": 100}}`` (:class:`agents.ga.GAConfig`),
        ``{"CMA-ES": {"sigma0": 0.1}}``, ``{"GR-SA": {"env_options":
        {"sa_accept0": 0.2}}}``; laid over the tuned settings; the agent keeps
        its name in the results.
    :param tuned: give each agent its tuned settings
        (:data:`agents.tuned.TUNED_PARAMS`, issue 23) under ``agent_params``;
        ``False``: the agents' code defaults (the paper's, for the GAs).
    """

    agents: list[str] = field(default_factory=lambda: ["PPO", "classic", "fixed", "ga"])
    scenarios: str = ""
    seeds: int = 10
    seed_offset: int = 0
    budget: int = 1000
    budget_mode: str = "evaluations"
    n_control_points: int | str = "auto"
    n_jobs: int = 0
    out: str = ""
    progress: bool = True
    report: bool = True
    title: str = "uavpath: heuristic selectors at equal work"
    constraints: str = ""
    backend: str = "processes"
    ray_address: str = ""
    agent_params: dict[str, dict[str, Any]] = field(default_factory=dict)
    tuned: bool = True

    def __post_init__(self) -> None:
        check_int(self.seeds, "seeds", low=1, high=MAX_SEEDS)
        check_int(self.seed_offset, "seed_offset", low=0, high=MAX_SEED - MAX_SEEDS)
        check_int(self.budget, "budget", low=1, high=MAX_BUDGET)
        if self.budget_mode not in EVAL_BUDGET_MODES:
            raise ValueError(
                f"budget_mode must be one of {EVAL_BUDGET_MODES} ('generations': GAs only), "
                f"got {self.budget_mode!r}"
            )
        check_int(self.n_jobs, "n_jobs", low=0, high=MAX_JOBS)
        if not self.agents:
            raise ValueError("agents must name at least one agent")
        if self.backend not in ("processes", "ray"):
            raise ValueError(f"backend must be 'processes' or 'ray', got {self.backend!r}")
        if not isinstance(self.agent_params, dict) or any(
            not isinstance(v, dict) for v in self.agent_params.values()
        ):
            raise ValueError(
                f"agent_params must map agent names to parameter mappings, "
                f"got {self.agent_params!r}"
            )
        for k, v in self.agent_params.items():  # a ValueError naming the field, before any run
            try:
                make_agent(str(k), **copy.deepcopy(v))
            except (TypeError, ValueError) as exc:
                raise ValueError(f"agent_params[{k!r}]: {exc}") from exc
        if not isinstance(self.tuned, bool):
            raise ValueError(f"tuned must be true or false, got {self.tuned!r}")
        if self.constraints not in CONSTRAINT_CHOICES:
            raise ValueError(
                f"constraints must be one of {CONSTRAINT_CHOICES[1:]} (or empty: "
                f"each scenario's own), got {self.constraints!r}"
            )

    def scenario_file(self) -> Path:
        """The scenario-set file: a path, or a shipped set's name (``"real_test"``)."""
        if not self.scenarios:
            return data_path("scenarios", "test.yaml")
        p = Path(self.scenarios)
        if not p.exists() and p.suffix == "" and len(p.parts) == 1:
            return data_path("scenarios", f"{self.scenarios}.yaml")
        return p


@dataclass
class EvalOutput:
    """Where :func:`evaluate` wrote its outputs."""

    out_dir: Path
    results_csv: Path
    report_md: Path | None
    report_html: Path | None
    results: Any  # pandas.DataFrame


def agent_settings(
    agents: list[str], agent_params: dict[str, dict[str, Any]], tuned: bool
) -> dict[str, dict[str, Any]]:
    """Each agent's :func:`agents.make_agent` keyword arguments: tuned ones, then ``agent_params``.

    Keys are the agent names as given; an agent with no settings is left out.
    """
    given = {str(k).strip().upper(): dict(v) for k, v in agent_params.items()}
    out: dict[str, dict[str, Any]] = {}
    for a in agents:
        p = tuned_params(a) if tuned else {}
        extra = given.get(a.strip().upper(), {})
        if "env_options" in p and "env_options" in extra:
            extra = {**extra, "env_options": {**p["env_options"], **extra["env_options"]}}
        p.update(extra)
        if p:
            out[a] = p
    return out


def run_jobs(
    jobs: list[tuple[str, str, str, int, dict[str, Any]]],
    n_jobs: int,
    progress: bool = True,
    partial: Path | None = None,
    desc: str = "evaluate",
    backend: str = "processes",
    ray_address: str = "",
) -> list[tuple[dict[str, Any], np.ndarray, np.ndarray]]:
    """Run jobs over ``n_jobs`` processes (1: in this process), results in job order.

    With ``partial`` (a CSV path) finished runs are stored as they finish
    (:class:`experiments.runs.store.ResultStore`), and runs already stored there by
    an interrupted call with the same jobs are reused, not run again.
    """
    results: list[Any] = [None] * len(jobs)
    store = None
    if partial is not None:
        store = ResultStore(partial, RESULT_COLUMNS, key="job", arrays=True)
        kept = {
            i: (got.rows[0], got.arrays["trace"], got.arrays["points"])
            for i, got in store.load(jobs).items()
            if {"trace", "points"} <= set(got.arrays)
        }
        if kept:
            print(
                f"resuming: {len(kept)} of {len(jobs)} runs already in {partial}", file=sys.stderr
            )
        for i, res in kept.items():
            results[i] = res
        store.start(jobs, {i: StoredJob([r[0]], {}) for i, r in kept.items()})
    todo = [i for i in range(len(jobs)) if results[i] is None]
    bar = tqdm(
        total=len(jobs),
        initial=len(jobs) - len(todo),
        desc=desc,
        unit="run",
        disable=not progress,
        dynamic_ncols=True,
    )

    def done(i: int, res: Any) -> None:
        results[i] = res
        if store is not None:
            row, trace, pts = res
            store.add(jobs[i], [row], {"trace": trace, "points": pts})
        bar.update(1)

    try:
        if backend == "ray":
            run_eval_jobs(
                jobs, n_jobs, address=ray_address, on_done=done, weight=job_weight, todo=todo
            )
        else:
            run_pool(run_job, jobs, n_jobs, on_done=done, weight=job_weight, todo=todo)
    finally:
        bar.close()
        if store is not None:
            store.close()
    return results


def report_views(df: Any, res: list[Any], focus: list[str]) -> dict[str, dict[str, Any]]:
    """Per scenario, the best path of each focus agent and of the best classic agent.

    The best classic agent (or, without focus agents, the best agent) is the
    one of lowest mean rank over all (scenario, seed) blocks (ranks order
    feasibility first); a path is the agent's lowest-total run on the scenario.
    Returns ``{scenario: {label: (n, 3) control points}}``.
    """
    from experiments.report import block_ranks

    ranks = block_ranks(df)
    mean_rank = ranks.groupby(df["agent"]).mean()
    classic = mean_rank[mean_rank.index.isin(CLASSIC_AGENTS)]
    pool = classic if len(classic) else mean_rank
    chosen = [*focus, str(pool.idxmin())] if len(pool) else list(focus)
    out: dict[str, dict[str, Any]] = {}
    best: dict[tuple[str, str], tuple[float, Any]] = {}
    for row, _, pts in res:
        key = (row["scenario"], row["agent"])
        if row["agent"] in chosen and (key not in best or row["total"] < best[key][0]):
            best[key] = (row["total"], pts)
    for (scen, agent), (_, pts) in best.items():
        out.setdefault(scen, {})[agent] = pts
    return out


def _default_out() -> Path:
    return Path("reports") / f"eval-{time.strftime('%Y%m%d-%H%M%S')}"


def evaluate(cfg: EvalConfig, *, command: list[str] | None = None) -> EvalOutput:
    """Run the evaluation ``cfg`` describes and write results, traces and the report."""
    import pandas as pd

    t0 = time.time()
    agents = expand_agents(cfg.agents)
    if cfg.budget_mode == "generations" and any(a not in GA_AGENTS for a in agents):
        raise ValueError(
            "budget_mode 'generations' is for the GAs only "
            f"{list(GA_AGENTS)}, got agents {[a for a in agents if a not in GA_AGENTS]}"
        )
    sfile = cfg.scenario_file()
    sset = load_scenario_set(sfile)  # validates the file (and raises on an empty set)
    out = Path(cfg.out) if cfg.out else _default_out()
    if cfg.backend == "ray":  # before anything is written: one line if Ray is missing
        require_ray()
    check_output_dir(out, "out")
    prepare_output_dir(out, "out")
    clean_previous(out)  # nothing stale from an earlier evaluation in the same folder
    cfg.out = str(out)
    atomic_write_text(out / "config.yaml", yaml.safe_dump(to_mapping(cfg), sort_keys=False))
    meta: dict[str, Any] = {
        "command": command if command is not None else sys.argv,
        "versions": package_versions(),
        "started": time.strftime("%Y-%m-%dT%H:%M:%S"),
        "agents": agents,
        "scenarios": sset.names,
        "scenario_file": str(sfile),
    }
    atomic_write_text(out / "run.json", json.dumps(meta, indent=2))
    opts = {
        "budget": cfg.budget,
        "budget_mode": cfg.budget_mode,
        "n_control_points": cfg.n_control_points,
        "constraints": cfg.constraints,
    }
    seeds = range(cfg.seed_offset, cfg.seed_offset + cfg.seeds)
    params = agent_settings(agents, cfg.agent_params, cfg.tuned)
    jobs = [
        (
            a,
            str(Path(sfile).resolve()),
            s.name,
            seed,
            {**opts, "agent_params": params[a]} if params.get(a) else opts,
        )
        for a in agents
        for s in sset
        for seed in seeds
    ]
    n_jobs = cfg.n_jobs or (os.cpu_count() or 1)
    res = run_jobs(
        jobs,
        min(n_jobs, len(jobs)),
        cfg.progress,
        out / "results.partial.csv",
        backend=cfg.backend,
        ray_address=cfg.ray_address,
    )
    df = pd.DataFrame([r[0] for r in res], columns=list(RESULT_COLUMNS))
    atomic_save(out / "results.csv", lambda tmp: df.to_csv(tmp, index=False))
    traces = {(r[0]["agent"], r[0]["scenario"], r[0]["seed"]): r[1] for r in res}
    arrays = {f"{a}|{s}|{seed}": t for (a, s, seed), t in traces.items()}
    # numpy's stub types **kwds of savez_compressed as bool (the allow_pickle slot)
    atomic_save(out / "traces.npz", lambda tmp: np.savez_compressed(tmp, **arrays))  # type: ignore[arg-type]
    best_paths: dict[str, Any] = {}
    for row, _, pts in res:
        cur = best_paths.get(row["scenario"])
        if cur is None or row["total"] < cur[3]:
            best_paths[row["scenario"]] = (row["agent"], row["seed"], pts, row["total"])
    md = html = None
    if cfg.report:
        from experiments.report import write_report

        focus = [a for a in df["agent"].unique() if is_learned(str(a))]
        scen_objs = {
            s.name: s if not cfg.constraints else s.with_(constraints=cfg.constraints) for s in sset
        }
        paths = write_report(
            df,
            traces,
            out,
            scenarios=scen_objs,
            best_paths={k: v[:3] for k, v in best_paths.items()},
            focus=focus,
            title=cfg.title,
            config=to_mapping(cfg),
            views=report_views(df, res, focus),
        )
        md, html = paths.markdown, paths.html
    meta.update(
        {
            "finished": time.strftime("%Y-%m-%dT%H:%M:%S"),
            "wall_seconds": time.time() - t0,
            "runs": len(jobs),
        }
    )
    atomic_write_text(out / "run.json", json.dumps(meta, indent=2))
    # complete: the partial results are no longer needed
    ResultStore(out / "results.partial.csv", RESULT_COLUMNS, key="job", arrays=True).remove()
    return EvalOutput(out, out / "results.csv", md, html, df)
