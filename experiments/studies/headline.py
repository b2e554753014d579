"""The three-set headline (issue 23): every agent on three test sets at two budgets.

The learned selector's target, measured the same way everywhere (the
README, the main job's report, ``tools/run_headline.py``):

- the sets :data:`HEADLINE_SETS`: the shipped test set, its line-of-sight
  variant and the real-terrain test half (Olinda and Christmas Island);
- every agent of :data:`HEADLINE_AGENTS` (52 with the groups expanded, the
  shipped policies PPO, PPO-ENT0, PPO-XLONG, PPO-TUNED-LONG, PPO-MIXED, PPO-WIDE and PPO-12
  among them),
  with its tuned settings (:data:`agents.tuned.TUNED_PARAMS`);
- the budgets (default 1,000 and 5,000 cost evaluations) and seeds (0-9).

Each (set, budget) is an ordinary :func:`experiments.runs.evaluation.evaluate`
run in ``OUT/<set>-<budget>/`` (results.csv, traces, report, plots, config,
run.json; resumable), and ``OUT/headline.md`` holds the tables of
:mod:`experiments.report.headline`: the mean ranks at a glance, then per
(set, budget) every agent's mean rank, the one-sided Wilcoxon p against the
best agent, feasible and certified rates.
"""

from __future__ import annotations

import json
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from agents.registry import agent_label, expand_agents
from experiments.report.headline import headline_markdown, overview_markdown, targets_markdown
from experiments.runs.evaluation import EvalConfig, agent_settings, evaluate
from experiments.runs.provenance import package_versions
from experiments.runs.store import clean_previous
from uavpath_env.model.atomic import atomic_write_text, prepare_output_dir
from uavpath_env.model.datasets import data_path
from uavpath_env.model.validation import MAX_BUDGET, MAX_SEEDS, check_int

__all__ = [
    "HEADLINE_AGENTS",
    "HEADLINE_BUDGETS",
    "HEADLINE_SETS",
    "check_budgets",
    "run_headline",
    "tables_from",
    "write_headline",
]

#: The three test sets (file stems under ``uavpath_env/data/scenarios``).
HEADLINE_SETS = ("test", "test_los", "real_test")
#: The shipped policies, newest first (the order of their rows).
_POLICIES = ("PPO", "PPO-ENT0", "PPO-XLONG", "PPO-TUNED-LONG", "PPO-MIXED", "PPO-WIDE", "PPO-12")
#: Every agent ``eval.py`` compares (groups expand to 52 agents).
HEADLINE_AGENTS = (
    *_POLICIES,
    "REFINE",
    "classic",
    "classic+",
    "fixed",
    "ga",
    "blackbox",
)
#: The headline's budgets, cost evaluations.
HEADLINE_BUDGETS = (1000, 5000)
#: Agents whose rows the overview always shows.
FOCUS = (
    *_POLICIES,
    "REFINE",
    "CMA-ES",
    "GR-AM",
    "DE",
    "GA",
    "REF-GA",
)


def check_budgets(budgets: Sequence[Any]) -> list[int]:
    """The headline's budgets: a non-empty list of distinct integers in ``[1, MAX_BUDGET]``."""
    out = [check_int(b, "budgets", low=1, high=MAX_BUDGET) for b in budgets]
    if not out:
        raise ValueError("budgets must name at least one budget")
    if len(set(out)) != len(out):
        raise ValueError(f"budgets must be distinct, got {out}")
    return out


def write_headline(
    out: Path,
    results: dict[tuple[str, int], pd.DataFrame],
    labels: Sequence[str],
    *,
    seeds: int,
    title: str,
    top: int | None = None,
    walls: dict[str, float] | None = None,
) -> Path:
    """Write ``OUT/headline.md`` from the (set, budget) results; returns its path."""
    focus = [a for a in labels if a in FOCUS or a.startswith("PPO")]
    sets = list(dict.fromkeys(s for s, _ in results))
    budgets = list(dict.fromkeys(b for _, b in results))
    lines = [
        f"# {title}",
        "",
        f"{len(labels)} agents, seeds 0-{seeds - 1}, budgets "
        f"{', '.join(f'{b:,}' for b in budgets)} cost evaluations; sets: {', '.join(sets)}. "
        "Mean rank over the (scenario, seed) blocks (1 = best); p: one-sided Wilcoxon "
        "signed-rank test of the best agent's totals against the agent's over the blocks, "
        "and the same p Holm-adjusted over the table's comparisons (the best agent is "
        "picked from the same data).",
        "",
        "## Mean rank at a glance (position among all agents in brackets)",
        "",
        overview_markdown(results, focus),
        "",
    ]
    if "PPO" in labels:
        lines += [
            "## The learned selector's targets (issue 24)",
            "",
            "First place, a one-sided Wilcoxon p < 0.05 against the best other agent, and a "
            "certified rate at least that agent's, in every (set, budget).",
            "",
            targets_markdown(results, "PPO"),
            "",
        ]
    for (s, b), df in results.items():
        lines += [
            f"## {s} at {b:,} evaluations",
            "",
            headline_markdown(df, f"{s} @ {b:,}", top=top, always=focus),
            "",
        ]
    if walls:
        total = sum(walls.values())
        lines.append(
            f"Wall time: {total:.0f} s ({', '.join(f'{k} {v:.0f} s' for k, v in walls.items())})."
        )
    path = out / "headline.md"
    atomic_write_text(path, "\n".join(lines) + "\n")
    return path


def tables_from(out: str | Path, *, title: str = "uavpath: the three-set headline") -> Path:
    """Rebuild ``OUT/headline.md`` from the (set, budget) folders a headline run left."""
    out = Path(out)
    meta = json.loads((out / "headline.json").read_text(encoding="utf-8"))
    results = {
        (s, int(b)): pd.read_csv(out / f"{s}-{b}" / "results.csv")
        for b in meta["budgets"]
        for s in meta["sets"]
    }
    return write_headline(
        out,
        results,
        meta["agents"],
        seeds=int(meta["seeds"]),
        title=title,
        walls=meta.get("wall_seconds_per_run"),
    )


def run_headline(
    out: str | Path,
    *,
    agents: Sequence[str] = HEADLINE_AGENTS,
    sets: Sequence[str] = HEADLINE_SETS,
    budgets: Sequence[int] = HEADLINE_BUDGETS,
    seeds: int = 10,
    n_jobs: int = 0,
    progress: bool = True,
    report: bool = True,
    top: int | None = None,
    title: str = "uavpath: the three-set headline",
    command: list[str] | None = None,
) -> Path:
    """Evaluate ``agents`` on each set at each budget; returns ``OUT/headline.md``.

    ``top``: rows per (set, budget) table in ``headline.md`` (``None``: every
    agent; the focus agents are always shown).
    """
    t0 = time.time()
    out = Path(out)
    budgets = check_budgets(budgets)
    check_int(seeds, "seeds", low=1, high=MAX_SEEDS)
    if not sets or len(set(sets)) != len(sets):
        raise ValueError(f"sets must name distinct shipped sets, got {list(sets)}")
    for s in sets:
        data_path("scenarios", f"{s}.yaml")  # a ValueError naming the set before any run
    names = expand_agents(list(agents))
    for b in budgets:  # every field checked before anything runs
        EvalConfig(agents=list(agents), seeds=seeds, budget=b, n_jobs=n_jobs)
    prepare_output_dir(out, "out")
    clean_previous(out)  # no stale report of an earlier evaluation in the same folder
    results: dict[tuple[str, int], pd.DataFrame] = {}
    walls: dict[str, float] = {}
    for b in budgets:
        for s in sets:
            t1 = time.time()
            cfg = EvalConfig(
                agents=list(agents),
                scenarios=str(data_path("scenarios", f"{s}.yaml")),
                seeds=seeds,
                budget=int(b),
                n_jobs=n_jobs,
                out=str(out / f"{s}-{b}"),
                progress=progress,
                report=report,
                title=f"{title}: {s} at {b:,} evaluations",
            )
            res = evaluate(cfg, command=command)
            results[(s, int(b))] = res.results
            walls[f"{s}-{b}"] = round(time.time() - t1, 1)
    labels = [agent_label(a) for a in names]
    path = write_headline(out, results, labels, seeds=seeds, title=title, top=top, walls=walls)
    meta: dict[str, Any] = {
        "command": command if command is not None else sys.argv,
        "versions": package_versions(),
        "agents": labels,
        "sets": list(sets),
        "budgets": budgets,
        "seeds": seeds,
        "settings": agent_settings(names, {}, True),
        "wall_seconds": round(time.time() - t0, 1),
        "wall_seconds_per_run": walls,
    }
    atomic_write_text(out / "headline.json", json.dumps(meta, indent=2, default=list))
    return path
