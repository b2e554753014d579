"""The main job (``make run``): train a short PPO run, then compare it at equal work.

1. trains PPO with the shipped policy's recipe (its ``config.yaml``: env,
   its options, training scenarios, reward, the training envs' budgets, PPO
   settings; :func:`shipped_recipe`)
   for ``--timesteps`` steps into ``runs/main``;
2. runs the three-set headline (:mod:`experiments.studies.headline`, issue
   23) with that policy added: the shipped policies (``PPO``, ``PPO-12``),
   ``REFINE``, the 21 classic combinations and the seven SA selectors, the
   12 fixed-heuristic baselines, both GAs and the black-box optimizers
   (CMA-ES, DE), every baseline with its tuned settings, on the shipped test
   set, its line-of-sight variant and the real-terrain test half,
   ``--seeds`` seeds each at each of ``--budgets`` cost evaluations, writing
   ``reports/main/report.md`` (the headline tables: mean rank, one-sided
   Wilcoxon against the best, feasible and certified rates per set) and one
   evaluation report per (set, budget) beside it.

``python -m experiments.runs.mainjob --help`` lists the options; invalid input exits 2.
"""

from __future__ import annotations

import argparse
import shutil
import time
from pathlib import Path
from typing import Any

import yaml

from agents.ppo import DEFAULT_POLICY
from experiments.runs.cli import OneLineParser, guarded
from experiments.runs.config import from_mapping
from experiments.runs.evaluation import EvalConfig
from experiments.runs.training import TrainConfig, train
from experiments.studies.headline import HEADLINE_AGENTS, HEADLINE_SETS, run_headline
from uavpath_env.model.atomic import atomic_write_text, check_output_dir

__all__ = ["RECIPE_KEYS", "main", "shipped_recipe"]

#: The fields of the shipped policy's config that make its recipe.
RECIPE_KEYS = (
    "env",
    "wide",
    "scenarios",
    "reward",
    "acceptance",
    "masks",
    "normalize",
    "n_envs",
    "train_budgets",
    "real_share",
    "ppo",
)


def shipped_recipe() -> dict[str, Any]:
    """The training recipe of the shipped default policy (``RECIPE_KEYS`` of its config)."""
    data = yaml.safe_load((DEFAULT_POLICY / "config.yaml").read_text(encoding="utf-8")) or {}
    return {k: data[k] for k in RECIPE_KEYS if k in data}


def _budgets(text: str) -> list[int]:
    try:
        out = [int(x) for x in str(text).split(",") if x.strip()]
    except ValueError:
        raise ValueError(f"--budgets must be comma-separated integers, got {text!r}") from None
    if not out:
        raise ValueError("--budgets must name at least one budget")
    return out


@guarded
def main(argv: list[str]) -> int:
    """Train a short PPO run and compare it with every classic selector."""
    ap: argparse.ArgumentParser = OneLineParser(
        prog="python -m experiments.runs.mainjob", description=__doc__.splitlines()[0]
    )
    ap.add_argument("--timesteps", type=int, default=30_000, help="PPO training steps")
    ap.add_argument("--seeds", type=int, default=5, help="runs per agent and scenario")
    ap.add_argument(
        "--budgets",
        default="1000",
        help="cost evaluations per run, comma-separated (the headline's: 1000,5000)",
    )
    ap.add_argument("--jobs", type=int, default=0, help="worker processes (0: all cores)")
    ap.add_argument("--runs", default="runs/main", help="training run directory")
    ap.add_argument("--out", default="reports/main", help="report folder")
    args = ap.parse_args(argv)
    budgets = _budgets(args.budgets)
    t0 = time.time()
    run_dir = Path(args.runs)
    cfg = from_mapping(
        TrainConfig,
        {
            **shipped_recipe(),
            "total_timesteps": args.timesteps,
            "budget": budgets[0],
            "run_dir": str(run_dir),
            "eval_freq": max(args.timesteps // 3, 1),
            "checkpoint_freq": 10_000,
        },
    )  # validates before anything is removed
    for b in budgets:
        EvalConfig(seeds=args.seeds, budget=b, n_jobs=args.jobs)

    check_output_dir(run_dir, "--runs")
    check_output_dir(args.out, "--out")
    if run_dir.exists():
        shutil.rmtree(run_dir)
    res = train(cfg, command=["python", "-m", "experiments.runs.mainjob", *argv])
    print(f"trained {res.timesteps} steps in {res.wall_seconds:.0f} s -> {res.run_dir}")
    report = run_headline(
        args.out,
        agents=[f"PPO:{res.run_dir}", *HEADLINE_AGENTS],
        sets=HEADLINE_SETS,
        budgets=budgets,
        seeds=args.seeds,
        n_jobs=args.jobs,
        title="uavpath main job: the learned selector against every baseline on three sets",
        command=["python", "-m", "experiments.runs.mainjob", *argv],
    )
    final = Path(args.out) / "report.md"
    atomic_write_text(final, report.read_text(encoding="utf-8"))
    print(final.read_text(encoding="utf-8"))
    print(f"report: {final} (per set: {args.out}/<set>-<budget>/report.html)")
    print(f"main job done in {time.time() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(None))  # None: the arguments of sys.argv
