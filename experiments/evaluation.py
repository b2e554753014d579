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
flushed at once, see :mod:`experiments.jobstore`), so a crash or a kill loses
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

import json
import os
import sys
import time
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from agents.registry import (
    BLACKBOX_AGENTS,
    CLASSIC_AGENTS,
    CLASSIC_PLUS_AGENTS,
    FIXED_AGENTS,
    GA_AGENTS,
    make_agent,
)
from experiments.config import to_mapping
from experiments.jobstore import PartialStore, clean_previous
from experiments.pool import run_pool
from experiments.provenance import package_versions
from uavpath_env.atomic import (
    atomic_save,
    atomic_write_text,
    check_output_dir,
    prepare_output_dir,
)
from uavpath_env.cost import CostModel
from uavpath_env.datasets import data_path
from uavpath_env.scenario import Scenario, load_scenario_set

__all__ = ["EvalConfig", "EvalOutput", "GA_AGENTS", "evaluate", "expand_agents", "run_job"]

RESULT_COLUMNS = (
    ["agent", "scenario", "seed", "total", "violation", "objective"]
    + [f"n{q}" for q in range(1, 7)]
    + [f"f{q}" for q in range(1, 7)]
    + ["feasible", "certified", "min_threat_margin", "min_clearance_margin"]
    + ["evals_to_feasible", "evaluations", "steps", "n_control_points"]
    + ["constraint_samples", "wall_seconds"]
)
#: Values of ``EvalConfig.budget_mode`` (``"generations"``: the GAs' own generations).
EVAL_BUDGET_MODES = ("evaluations", "iterations", "generations")
#: Values of ``EvalConfig.constraints``: keep each scenario's own, or set one mode for all.
CONSTRAINT_CHOICES = ("", "feasibility_first", "weighted")


@dataclass
class EvalConfig:
    """What to evaluate; saved as ``config.yaml`` next to the results.

    :param agents: agent names or groups (see the module docstring).
    :param scenarios: scenario-set file (default: the shipped test set).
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
        ``"ray"`` (Ray Core tasks, :mod:`experiments.ray_backend`; same results).
    :param ray_address: with ``backend="ray"``: ``""`` starts a local Ray instance
        with ``n_jobs`` CPUs, ``"auto"`` (or an address) joins a running cluster.
    :param agent_params: configuration fields per GA agent, e.g.
        ``{"GA": {"population": 100}}`` (:class:`agents.ga.GAConfig`); the
        agent keeps its name in the results.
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

    def __post_init__(self) -> None:
        if self.seeds <= 0:
            raise ValueError(f"seeds must be > 0, got {self.seeds}")
        if self.seed_offset < 0:
            raise ValueError(f"seed_offset must be >= 0, got {self.seed_offset}")
        if self.budget <= 0:
            raise ValueError(f"budget must be > 0, got {self.budget}")
        if self.budget_mode not in EVAL_BUDGET_MODES:
            raise ValueError(
                f"budget_mode must be one of {EVAL_BUDGET_MODES} ('generations': GAs only), "
                f"got {self.budget_mode!r}"
            )
        if self.n_jobs < 0:
            raise ValueError(f"n_jobs must be >= 0, got {self.n_jobs}")
        if not self.agents:
            raise ValueError("agents must name at least one agent")
        if self.backend not in ("processes", "ray"):
            raise ValueError(f"backend must be 'processes' or 'ray', got {self.backend!r}")
        if not isinstance(self.agent_params, dict) or any(
            str(k).upper() not in GA_AGENTS or not isinstance(v, dict)
            for k, v in self.agent_params.items()
        ):
            raise ValueError(
                f"agent_params must map GA agents {list(GA_AGENTS)} to parameter mappings, "
                f"got {self.agent_params!r}"
            )
        if self.constraints not in CONSTRAINT_CHOICES:
            raise ValueError(
                f"constraints must be one of {CONSTRAINT_CHOICES[1:]} (or empty: "
                f"each scenario's own), got {self.constraints!r}"
            )

    def scenario_file(self) -> Path:
        """The scenario-set file."""
        return Path(self.scenarios) if self.scenarios else data_path("scenarios", "test.yaml")


@dataclass
class EvalOutput:
    """Where :func:`evaluate` wrote its outputs."""

    out_dir: Path
    results_csv: Path
    report_md: Path | None
    report_html: Path | None
    results: Any  # pandas.DataFrame


def expand_agents(names: list[str]) -> list[str]:
    """Expand groups and check every name (``ValueError`` listing the valid ones)."""
    out: list[str] = []
    for raw in names:
        name = str(raw).strip()
        low = name.lower()
        if low == "classic":
            out.extend(CLASSIC_AGENTS)
        elif low == "classic+":
            out.extend(CLASSIC_PLUS_AGENTS)
        elif low == "blackbox":
            out.extend(BLACKBOX_AGENTS)
        elif low == "fixed":
            out.extend(FIXED_AGENTS)
        elif name == "ga":  # lower case only: "GA" is the paper's GA alone
            out.extend(GA_AGENTS)
        elif name.upper() in GA_AGENTS:
            out.append(name.upper())
        elif name.upper() in ("PPO", "PPO-12") or name.upper().startswith("PPO:"):
            spec = name.upper() if ":" not in name else "PPO:" + name.split(":", 1)[1]
            _ppo(spec)  # loads and checks the model now, before any run starts
            out.append(spec)
        else:
            try:
                make_agent(name)
            except ValueError as exc:
                raise ValueError(
                    f"unknown agent {name!r}: {exc}; also valid: groups 'classic', "
                    f"'classic+', 'blackbox', 'fixed', 'ga', the GAs {list(GA_AGENTS)}, "
                    "'PPO' (the shipped policy), 'PPO-12' (the shipped 12-action one) "
                    "and 'PPO:<run dir or model.zip>'"
                ) from exc
            out.append(name.upper())
    seen: set[str] = set()
    return [a for a in out if not (a in seen or seen.add(a))]  # type: ignore[func-returns-value]


def agent_label(spec: str) -> str:
    """The name an agent gets in results: ``PPO:runs/x`` -> ``PPO[x]``.

    ``PPO:runs/x/best`` (or ``.../best/model.zip``) -> ``PPO[x/best]``; a
    model file of another name is named by its stem: ``PPO:runs/x/m2.zip`` -> ``PPO[m2]``.
    """
    if not spec.upper().startswith("PPO:"):
        return spec
    p = Path(spec.split(":", 1)[1])
    if p.suffix == ".zip":
        p = p.parent if p.name == "model.zip" else p.parent / p.stem
    parts = [p.parent.name, p.name] if p.name in ("best", "checkpoints") else [p.name]
    return f"PPO[{'/'.join(x for x in parts if x)}]"


# ------------------------------------------------------------------ workers
@lru_cache(maxsize=4)
def _scenario_set(path: str) -> Any:
    return load_scenario_set(path)


@lru_cache(maxsize=64)
def _scenario(path: str, name: str, constraints: str) -> Scenario:
    """Scenario ``name`` of the set file ``path``, with ``constraints`` set where not empty.

    Cached: the copy keeps its visibility raster across runs.
    """
    s = _scenario_set(path).get(name)
    return (
        s if not constraints or s.constraints == constraints else s.with_(constraints=constraints)
    )


@lru_cache(maxsize=8)
def _ppo(spec: str) -> Any:
    from agents.ppo import SHIPPED_POLICIES, PPOSelector

    path = SHIPPED_POLICIES[spec.upper()] if ":" not in spec else spec.split(":", 1)[1]
    return PPOSelector(path, label=agent_label(spec))


def run_job(
    job: tuple[str, str, str, int, dict[str, Any]], scenario: Scenario | None = None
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
        scenario if scenario is not None else _scenario(sfile, sname, opts.get("constraints") or "")
    )
    ppo = spec.upper().startswith("PPO")
    agent = _ppo(spec) if ppo else make_agent(spec, **(opts.get("agent_params") or {}))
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
    label = agent_label(spec) if ppo else agent.name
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
    (:class:`experiments.jobstore.PartialStore`), and runs already stored there by
    an interrupted call with the same jobs are reused, not run again.
    """
    from tqdm.auto import tqdm

    results: list[Any] = [None] * len(jobs)
    store = None
    if partial is not None:
        store = PartialStore(partial.parent, RESULT_COLUMNS, partial.name)
        kept = store.load(jobs)
        if kept:
            print(
                f"resuming: {len(kept)} of {len(jobs)} runs already in {partial}", file=sys.stderr
            )
        for i, res in kept.items():
            results[i] = res
        store.start(jobs, kept)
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
            store.add(jobs[i], res)
        bar.update(1)

    try:
        if backend == "ray":
            from experiments.ray_backend import run_eval_jobs

            run_eval_jobs(
                jobs, n_jobs, address=ray_address, on_done=done, weight=_weight, todo=todo
            )
        else:
            run_pool(run_job, jobs, n_jobs, on_done=done, weight=_weight, todo=todo)
    finally:
        bar.close()
        if store is not None:
            store.close()
    return results


def _weight(job: tuple[str, str, str, int, dict[str, Any]]) -> float:
    spec = job[0]
    if spec.startswith("GR-") and job[4]["budget_mode"] == "iterations":
        return 12.0
    if spec.upper().startswith("PPO"):
        return 5.0
    return 1.0


def report_views(df: Any, res: list[Any], focus: list[str]) -> dict[str, dict[str, Any]]:
    """Per scenario, the best path of each focus agent and of the best classic agent.

    The best classic agent (or, without focus agents, the best agent) is the
    one of lowest mean rank over all (scenario, seed) blocks (ranks order
    feasibility first); a path is the agent's lowest-total run on the scenario.
    Returns ``{scenario: {label: (n, 3) control points}}``.
    """
    ranks = df.groupby(["scenario", "seed"])["total"].rank()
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
    import yaml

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
        from experiments.ray_backend import require_ray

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
    params = {str(k).upper(): dict(v) for k, v in cfg.agent_params.items()}
    for name, p in params.items():  # checked before anything runs (ValueError naming a field)
        from agents.ga import GAConfig
        from agents.ga_common import config_from
        from agents.reference_ga import ReferenceGAConfig

        config_from(GAConfig if name == "GA" else ReferenceGAConfig, None, p)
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

        focus = [a for a in df["agent"].unique() if str(a).startswith("PPO")]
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
    PartialStore(out, RESULT_COLUMNS).remove()
    return EvalOutput(out, out / "results.csv", md, html, df)
