"""Tuning the baselines on the validation halves (issues 23 and 24): ``tools/tune_baselines.py``.

Every baseline family gets 32 configurations (:data:`SPACES`; 20 in issue
23's first search, widened to at least 28 when issue 24's policy search
reached 24, and to 32 when it reached 28),
each run on the three validation halves (:data:`VALIDATION_SETS`: the
shipped validation set, its line-of-sight variant and the real-terrain
validation half; never a test set, never Christmas Island) with seeds
:data:`TUNING_SEED` onwards (not the headline's 0-9), at both of the
headline's budgets (:data:`BUDGETS`: 1,000 and 5,000 evaluations), in two
rounds (successive halving over seeds):

1. the screen: every configuration at both budgets with the first
   :data:`SCREEN_SEEDS` seed(s);
2. the best :data:`FINALISTS` of each family by round-1 mean rank, again at
   both budgets with the rest of the ``--seeds`` seeds; a configuration
   whose round-1 runs all equal a better-placed one's (the same strategy,
   :func:`finalists`) does not take a finalist's place.

(Until issue 24's fourth tuning round 1 ran at 1,000 evaluations only and
took three finalists to 5,000, so a setting that pays only at 5,000 could
not get through: REFINE at step 0.03 and population 16, 15th of 32 at
1,000, is better than that tuning's winner at 5,000 on its own seeds.)

The score of a configuration is its mean rank among the family's
configurations over the blocks (agent, scenario, seed, budget): within each
block the configurations are ranked certified first (the path passes the
flown check, SPEC §4: a setting that buys rank with paths that fail as
flown is not a better baseline), then by final total (feasible first, since
an infeasible total carries the SPEC §4 penalty; ties averaged).  A family
of several agents (the seven SA selectors) ranks each agent's runs apart and
averages.  The winner is the finalist of best mean rank over its blocks of both
rounds (every ``--seeds`` seed at both budgets), ranked among the finalists.

Writes to ``--out`` (default ``reports/tuning``): ``results.csv`` (one row
per run, with ``family``, ``config`` and ``budget``), ``scores.csv`` (mean
rank, feasible and certified rates per configuration and round),
``summary.md`` (one table per family, winner first) and ``tuned.json`` (the
winners' :func:`agents.make_agent` settings, as :data:`agents.tuned.TUNED_PARAMS`
takes them), with ``config.yaml`` and ``run.json`` (command, versions).
Runs are stored as they finish (the evaluation's partial store), so a rerun
with the same ``--out`` continues.
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pandas as pd
import yaml

from agents.registry import CLASSIC_PLUS_AGENTS
from experiments.report.stats import flag_column
from experiments.runs.evaluation import run_jobs
from experiments.runs.provenance import package_versions
from uavpath_env.model.atomic import atomic_save, atomic_write_text, prepare_output_dir
from uavpath_env.model.datasets import data_path
from uavpath_env.model.scenario_io import load_scenario_set
from uavpath_env.model.validation import check_int

__all__ = [
    "BUDGETS",
    "FINALISTS",
    "SCREEN_SEEDS",
    "SPACES",
    "TUNING_SEED",
    "VALIDATION_SETS",
    "Config",
    "finalists",
    "run_from_args",
    "score",
    "tune",
]

#: The validation halves (file stems under ``uavpath_env/data/scenarios``).
VALIDATION_SETS = ("validation", "validation_los", "real_validation")
#: First seed of the tuning runs (the headline uses seeds 0-9).
TUNING_SEED = 1000
#: Configurations of each family that go on to round 2 (a quarter of 32).
FINALISTS = 8
#: Seeds of round 1 (the screen); round 2 runs the finalists with the rest.
SCREEN_SEEDS = 1
#: The budgets every configuration runs at in both rounds, cost evaluations.
BUDGETS = (1000, 5000)

#: Added to an uncertified run's total when ranking, so it ranks after every certified one.
UNCERTIFIED_OFFSET = 1e9

#: ``(label, make_agent keyword arguments)``.
Config = tuple[str, dict[str, Any]]


def _label(params: dict[str, Any]) -> str:
    flat = {
        **{k: v for k, v in params.items() if k != "env_options"},
        **params.get("env_options", {}),
    }
    return ", ".join(f"{k}={v}" for k, v in flat.items()) or "defaults"


def _cfgs(items: list[dict[str, Any]]) -> list[Config]:
    return [(_label(p), p) for p in items]


def _cma() -> list[Config]:
    grid: list[dict[str, Any]] = [
        {"sigma0": s, "popsize": p}
        for s, p in itertools.product((0.03, 0.05, 0.075, 0.1, 0.15, 0.2), (6, 8, 12, None))
    ]
    grid += [
        {"sigma0": 0.075, "popsize": 8, "incpopsize": 1.0},
        {"sigma0": 0.075, "popsize": 8, "restart": "random"},
        {"sigma0": 0.05, "popsize": 8, "incpopsize": 3.0},
        {"sigma0": 0.1, "popsize": 8, "start": "band"},
    ]
    # issue 24's second widening: around the winner (0.03, cma's default population)
    grid += [
        {"sigma0": s, "popsize": p} for s, p in ((0.02, None), (0.02, 8), (0.04, None), (0.03, 16))
    ]
    return _cfgs(grid)


def _de() -> list[Config]:
    grid: list[dict[str, Any]] = [
        {"strategy": st, "popsize": p, "mutation": m}
        for st, p, m in itertools.product(
            ("best1bin", "rand1bin", "currenttobest1bin"), (1, 2, 4), (0.5, (0.5, 1.0))
        )
    ]
    grid += [
        {"strategy": "best1bin", "popsize": 2, "mutation": 0.5, "recombination": 0.9},
        {"strategy": "best1bin", "popsize": 2, "mutation": 0.5, "recombination": 0.3},
        {"strategy": "best1bin", "popsize": 2, "mutation": 0.5, "init": "sobol"},
    ]
    # issue 24's widening: around the first search's winner (Sobol start)
    grid += [
        {"strategy": "best1bin", "popsize": p, "mutation": 0.5, "init": "sobol"} for p in (1, 3, 4)
    ]
    grid += [
        {"strategy": "best1bin", "popsize": 2, "mutation": m, "init": "sobol"}
        for m in (0.3, 0.7, (0.5, 1.0))
    ]
    grid += [
        {"strategy": "best1bin", "popsize": 2, "mutation": 0.5, "recombination": r, "init": "sobol"}
        for r in (0.5, 0.9)
    ]
    grid += [{"strategy": "currenttobest1bin", "popsize": 2, "mutation": 0.5, "init": "sobol"}]
    # issue 24's second widening: around the winner (recombination 0.9, Sobol start)
    grid += [
        {"strategy": "best1bin", "popsize": p, "mutation": 0.5, "recombination": r, "init": "sobol"}
        for p, r in ((2, 0.95), (3, 0.9))
    ]
    return _cfgs(grid)


def _refine() -> list[Config]:
    grid: list[dict[str, Any]] = [
        {"intensity": k, "sigma0": s, "popsize": p}
        for k, s, p in itertools.product((1, 2, 4), (0.05, 0.075, 0.1, 0.15), (8, 12))
    ]
    grid += [
        {"level": "SA-low"},
        {"level": "SA-low", "intensity": 4},
        {"level": "SA-high"},
    ]
    # issue 24's widening: CMA-ES's winning step (0.03) and larger populations
    grid += [{"intensity": 1, "sigma0": 0.03, "popsize": p} for p in (8, 12, 16)]
    grid += [
        {"intensity": 1, "sigma0": 0.05, "popsize": 16},
        {"intensity": 2, "sigma0": 0.03, "popsize": 8},
    ]
    return _cfgs(grid)


def _gr() -> list[Config]:
    grid: list[dict[str, Any]] = [
        {"env_options": {"n_control_points": n}} for n in ("auto", 3, 4, 5, 6, 7, 8, 10, 12)
    ]
    grid += [
        {"env_options": {"n_control_points": n, "search_margins": False}}
        for n in ("auto", 3, 4, 5, 6, 7, 8, 10, 12)
    ]
    grid += [
        {"env_options": {"feasible_moves": False}},
        {"env_options": {"feasible_start": False}},
    ]
    # issue 24's widening: around the first search's winner (margins off)
    grid += [
        {"env_options": {"n_control_points": n, "search_margins": False}} for n in (9, 11, 14, 16)
    ]
    grid += [
        {"env_options": {"n_control_points": 10, "search_margins": False, off: False}}
        for off in ("feasible_moves", "feasible_start")
    ]
    grid += [
        {"env_options": {"search_margins": False, off: False}}
        for off in ("feasible_moves", "feasible_start")
    ]
    # issue 24's second widening: around the winner (margins off, the paper's start)
    grid += [
        {"env_options": {"n_control_points": n, "search_margins": False, "feasible_start": False}}
        for n in (3, 5, 7)
    ]
    grid += [
        {"env_options": {"search_margins": False, "feasible_start": False, "feasible_moves": False}}
    ]
    return _cfgs(grid)


def _sa() -> list[Config]:
    return _cfgs(
        [
            {"env_options": {"sa_accept0": a, "sa_end_ratio": e}}
            for a, e in itertools.product((0.1, 0.2, 0.35, 0.5, 0.7), (1e-1, 1e-2, 1e-3, 1e-4))
        ]
        # issue 24's widening: around the first search's winner (0.35, 1e-4)
        + [
            {"env_options": {"sa_accept0": a, "sa_end_ratio": e}}
            for a, e in itertools.product((0.25, 0.45), (1e-3, 1e-4, 1e-5))
        ]
        + [{"env_options": {"sa_accept0": 0.35, "sa_end_ratio": e}} for e in (1e-5, 1e-6)]
        # issue 24's second widening: around the winner (0.35, 1e-5)
        + [
            {"env_options": {"sa_accept0": a, "sa_end_ratio": e}}
            for a, e in ((0.3, 1e-5), (0.4, 1e-5), (0.3, 1e-6), (0.4, 1e-4))
        ]
    )


def _ga() -> list[Config]:
    grid: list[dict[str, Any]] = [
        {"population": p, "mutation_rate": m, "crossover_rate": c}
        for p, m, c in itertools.product((50, 100, 200), (0.05, 0.1, 0.2), (0.7, 0.9))
    ]
    grid += [
        {"population": 200, "tournament": 3},
        {"population": 200, "tournament": 7},
        {"population": 30},
    ]
    # issue 24's widening: around the first search's winner (200, 0.2, 0.9)
    grid += [
        {"population": p, "mutation_rate": m, "crossover_rate": 0.9}
        for p, m in itertools.product((300, 400), (0.2, 0.3))
    ]
    grid += [{"population": 200, "mutation_rate": 0.3, "crossover_rate": c} for c in (0.7, 0.9)]
    grid += [{"population": 200, "mutation_rate": 0.2, "crossover_rate": 0.9, "tournament": 3}]
    # issue 24's second widening: around the winner (200, 0.3, 0.9)
    grid += [
        {"population": p, "mutation_rate": m, "crossover_rate": c}
        for p, m, c in ((150, 0.3, 0.9), (250, 0.3, 0.9), (200, 0.4, 0.9), (200, 0.3, 0.8))
    ]
    return _cfgs(grid)


def _ref_ga() -> list[Config]:
    grid = [
        {"population": p, "truncation": t, "nonuniform_mutation": m, "heuristic_crossover": h}
        for p, t, m, h in itertools.product((30, 50, 100), (0.3, 0.5), (0.15, 0.3), (0.5, 0.75))
    ]
    # issue 24's widening: around the first search's winner (100, 0.3, 0.3, 0.5)
    grid += [
        {"population": p, "truncation": 0.3, "nonuniform_mutation": 0.3, "heuristic_crossover": 0.5}
        for p in (150, 200)
    ]
    grid += [
        {
            "population": 100,
            "truncation": 0.3,
            "nonuniform_mutation": 0.45,
            "heuristic_crossover": h,
        }
        for h in (0.5, 0.25)
    ]
    # issue 24's second widening: around the winner (100, 0.3, 0.3, 0.5)
    grid += [
        {"population": p, "truncation": t, "nonuniform_mutation": 0.3, "heuristic_crossover": 0.5}
        for p, t in ((75, 0.3), (125, 0.3), (100, 0.2), (100, 0.4))
    ]
    return _cfgs(grid)


#: Family -> (its agents, its configurations).  Each configuration's first
#: entry names it; the code defaults are among them where a grid holds them.
SPACES: dict[str, tuple[tuple[str, ...], list[Config]]] = {
    "CMA-ES": (("CMA-ES",), _cma()),
    "DE": (("DE",), _de()),
    "REFINE": (("REFINE",), _refine()),
    "GR-AM": (("GR-AM",), _gr()),
    "SA": (tuple(CLASSIC_PLUS_AGENTS), _sa()),
    "GA": (("GA",), _ga()),
    "REF-GA": (("REF-GA",), _ref_ga()),
}


def _jobs(
    families: Sequence[str],
    configs: dict[str, list[int]],
    seeds: Sequence[int],
    budgets: Sequence[int],
) -> tuple[list[Any], list[tuple[str, int, int]]]:
    """The runs of ``configs`` (family -> configuration indices) with ``seeds`` at ``budgets``.

    Returns the evaluation jobs and, per job, its ``(family, configuration index, budget)``.
    """
    jobs: list[Any] = []
    tags: list[tuple[str, int, int]] = []
    for fam in families:
        agents, space = SPACES[fam]
        for ci in configs[fam]:
            params = space[ci][1]
            for stem in VALIDATION_SETS:
                sfile = str(data_path("scenarios", f"{stem}.yaml").resolve())
                for s in load_scenario_set(sfile):
                    for a in agents:
                        for budget in budgets:
                            for seed in seeds:
                                opts = {
                                    "budget": budget,
                                    "budget_mode": "evaluations",
                                    "n_control_points": "auto",
                                    "constraints": "",
                                    "agent_params": params,
                                }
                                jobs.append((a, sfile, s.name, seed, opts))
                                tags.append((fam, ci, budget))
    return jobs, tags


def score(df: pd.DataFrame) -> pd.DataFrame:
    """Mean rank, feasible and certified rate per (family, config) over the blocks.

    ``df`` has ``family``, ``config``, ``agent``, ``scenario``, ``seed``,
    ``budget``, ``total``, ``feasible``, ``certified``; ranks are within
    (family, agent, scenario, seed, budget): certified runs first, then lower total.
    """
    d = df.copy()
    block = ["family", "agent", "scenario", "seed", "budget"]
    cert = flag_column(d["certified"])
    d["key"] = d["total"] + (~cert) * UNCERTIFIED_OFFSET
    d["rank"] = d.groupby(block)["key"].rank(method="average")
    d["certified"] = cert
    g = d.groupby(["family", "config"])
    return pd.DataFrame(
        {
            "mean_rank": g["rank"].mean(),
            "feasible": g["feasible"].mean(),
            "certified": g["certified"].mean(),
            "mean_total": g["total"].mean(),
            "blocks": g["rank"].size(),
        }
    ).reset_index()


def finalists(
    round1: pd.DataFrame, k: int
) -> tuple[dict[str, list[int]], dict[tuple[str, int], int]]:
    """The ``k`` best configurations of each family by round-1 mean rank, repeats left out.

    ``round1`` has :func:`score`'s columns.  A configuration whose every
    round-1 run gives the same total and certificate as a better-placed one's
    (the same strategy under another setting, e.g. REFINE's generations per
    step under IE acceptance) does not take a finalist's place.  Returns the
    finalists per family and, for each repeat left out, the configuration it
    repeats, keyed by ``(family, configuration)``.
    """
    sc = score(round1)
    key = ["agent", "scenario", "seed", "budget"]
    chosen: dict[str, list[int]] = {}
    same: dict[tuple[str, int], int] = {}
    for fam in sc["family"].unique():
        d = round1[round1["family"] == fam].sort_values(key)
        runs = {
            int(c): tuple(zip(g["total"], flag_column(g["certified"]), strict=True))
            for c, g in d.groupby("config")
        }
        distinct: list[int] = []  # the first of each strategy, best first
        for c in sc[sc["family"] == fam].sort_values(["mean_rank", "config"])["config"]:
            twin = next((p for p in distinct if runs[p] == runs[int(c)]), None)
            if twin is None:
                distinct.append(int(c))
            else:
                same[(str(fam), int(c))] = twin
        chosen[str(fam)] = distinct[:k]
    return chosen, same


def _score_table(head: str, scores: pd.DataFrame, space: list[Config]) -> list[str]:
    """Markdown rows of one round's scores (already sorted), one configuration a row."""
    rows = [f"| {head} | configuration | mean rank | feasible | certified |", "| --- " * 5 + "|"]
    rows += [
        f"| {i + 1} | {space[int(r.config)][0]} | {r.mean_rank:.2f} | "
        f"{100 * r.feasible:.0f} % | {100 * r.certified:.0f} % |"
        for i, r in enumerate(scores.itertuples())
    ]
    return rows


def tune(
    out: Path,
    families: Sequence[str],
    seeds: int = 2,
    n_jobs: int = 0,
    progress: bool = True,
    command: list[str] | None = None,
    budgets: Sequence[int] = BUDGETS,
) -> dict[str, dict[str, Any]]:
    """Run both rounds for ``families``; returns the winners' settings (``tuned.json``).

    ``seeds``: seeds per (configuration, scenario, budget) over both rounds,
    the first :data:`SCREEN_SEEDS` of them in round 1 (all of them if fewer);
    ``budgets``: the cost evaluations per run, every configuration at each.
    """
    t0 = time.time()
    prepare_output_dir(out, "out")
    atomic_write_text(
        out / "config.yaml",
        yaml.safe_dump(
            {
                "families": list(families),
                "seeds": seeds,
                "screen_seeds": min(SCREEN_SEEDS, seeds),
                "finalists": FINALISTS,
                "budgets": list(budgets),
            }
        ),
    )
    n = n_jobs or (os.cpu_count() or 1)
    frames = []
    chosen = {f: list(range(len(SPACES[f][1]))) for f in families}
    same: dict[tuple[str, int], int] = {}
    screen = min(SCREEN_SEEDS, seeds)
    rounds = (
        range(TUNING_SEED, TUNING_SEED + screen),
        range(TUNING_SEED + screen, TUNING_SEED + seeds),
    )
    for rnd, rseeds in enumerate(rounds, start=1):
        jobs, tags = _jobs(families, chosen, list(rseeds), budgets)
        res = run_jobs(jobs, n, progress, out / f"round{rnd}.partial.csv", desc=f"round {rnd}")
        rows = []
        for (fam, ci, budget), (row, _, _) in zip(tags, res, strict=True):
            rows.append({"family": fam, "config": ci, "round": rnd, "budget": budget, **row})
        if rows:
            frames.append(pd.DataFrame(rows))
        if rnd == 1:
            chosen, same = finalists(frames[0], FINALISTS)
    allrows = pd.concat(frames, ignore_index=True)
    for col in ("feasible", "certified"):
        allrows[col] = flag_column(allrows[col])
    atomic_save(out / "results.csv", lambda tmp: allrows.to_csv(tmp, index=False))
    r1 = score(allrows[allrows["round"] == 1]).assign(round=1)
    fin = allrows[
        allrows.apply(lambda r: r["config"] in chosen[r["family"]], axis=1)
    ]  # the finalists' blocks of both rounds: every seed at every budget
    r2 = score(fin).assign(round=2)
    scores = pd.concat([r1, r2], ignore_index=True)
    scores["label"] = [
        SPACES[f][1][c][0] for f, c in zip(scores.family, scores.config, strict=True)
    ]
    atomic_save(out / "scores.csv", lambda tmp: scores.to_csv(tmp, index=False))
    winners: dict[str, dict[str, Any]] = {}
    lines = [f"# Baseline tuning on the validation halves ({', '.join(VALIDATION_SETS)})", ""]
    budget_txt = " + ".join(f"{b:,}" for b in budgets)
    lines += [
        f"Round 1: every configuration, {_seeds_text(screen)}, budgets {budget_txt}; "
        f"round 2: the best {FINALISTS} of each family, the rest of {_seeds_text(seeds)}; "
        "the winner has the best mean rank among the finalists over both rounds' blocks.",
        "",
    ]
    for fam in families:
        agents, space = SPACES[fam]
        s2 = r2[r2.family == fam].sort_values("mean_rank")
        best = int(s2.iloc[0]["config"])
        for a in agents:
            winners[a] = space[best][1]
        s1 = r1[r1.family == fam].sort_values("mean_rank")
        twins = [f"`{space[c][0]}` (as `{space[t][0]}`)" for (f, c), t in same.items() if f == fam]
        lines += [
            f"## {fam} ({len(space)} configurations; agents: {', '.join(agents)})",
            "",
            f"Winner: `{space[best][0]}`.",
            "",
            *(
                [
                    "Same runs as a better-placed one in round 1, not finalists: "
                    f"{', '.join(twins)}.",
                    "",
                ]
                if twins
                else []
            ),
            *_score_table(f"round 2 ({_seeds_text(seeds)}, {budget_txt})", s2, space),
            "",
            *_score_table(f"round 1 ({_seeds_text(screen)}, {budget_txt})", s1, space),
        ]
        lines.append("")
    atomic_write_text(out / "summary.md", "\n".join(lines))
    atomic_write_text(out / "tuned.json", json.dumps(winners, indent=2, default=list))
    meta = {
        "command": command if command is not None else sys.argv,
        "versions": package_versions(),
        "wall_seconds": round(time.time() - t0, 1),
        "runs": len(allrows),
    }
    atomic_write_text(out / "run.json", json.dumps(meta, indent=2))
    return winners


def _seeds_text(n: int) -> str:
    """``seed 1000`` or ``seeds 1000-1002``: the first ``n`` tuning seeds."""
    last = TUNING_SEED + n - 1
    return f"seed {TUNING_SEED}" if n == 1 else f"seeds {TUNING_SEED}-{last}"


def run_from_args(argv: Sequence[str]) -> dict[str, dict[str, Any]]:
    """``tools/tune_baselines.py``'s options: ``--families``, ``--seeds``, ``--jobs``, ``--out``.

    Raises ``ValueError`` naming the option for bad input.
    """
    ap = argparse.ArgumentParser(prog="tools/tune_baselines.py", add_help=False)
    ap.add_argument("--families", default=",".join(SPACES))
    ap.add_argument("--seeds", default="2")
    ap.add_argument("--jobs", default="0")
    ap.add_argument("--out", default="reports/tuning")
    ap.add_argument("--no-progress", action="store_true")
    args, rest = ap.parse_known_args(list(argv))
    if rest:
        raise ValueError(f"unknown option(s) {rest}; see tools/tune_baselines.py --help")
    fams = [f.strip() for f in args.families.split(",") if f.strip()]
    bad = [f for f in fams if f not in SPACES]
    if bad or not fams:
        raise ValueError(f"--families: unknown {bad}; valid: {list(SPACES)}")
    seeds = check_int(_int(args.seeds, "--seeds"), "--seeds", low=1, high=100)
    jobs = check_int(_int(args.jobs, "--jobs"), "--jobs", low=0, high=512)
    return tune(
        Path(args.out),
        fams,
        seeds,
        jobs,
        not args.no_progress,
        command=[sys.executable, "tools/tune_baselines.py", *argv],
    )


def _int(text: str, name: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise ValueError(f"{name} must be an integer, got {text!r}") from None
