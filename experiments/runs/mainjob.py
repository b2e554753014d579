"""The main job (``make run``): train a short PPO run, then compare it at equal work.

1. trains PPO with the shipped policy's recipe (its ``config.yaml``: env,
   its options, training scenarios, reward, PPO settings; :func:`shipped_recipe`)
   for ``--timesteps`` steps into ``runs/main``;
2. evaluates that policy, the shipped policies (``PPO``, ``PPO-12``), the 21
   classic combinations, the 12 fixed-heuristic baselines, both GAs and the
   black-box optimizers (CMA-ES, DE) on the held-out test set, ``--seeds``
   seeds each at ``--budget`` cost evaluations, writing the report to
   ``reports/main``.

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
from experiments.runs.evaluation import EvalConfig, evaluate
from experiments.runs.training import TrainConfig, train
from uavpath_env.model.atomic import check_output_dir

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
    "ppo",
)


def shipped_recipe() -> dict[str, Any]:
    """The training recipe of the shipped default policy (``RECIPE_KEYS`` of its config)."""
    data = yaml.safe_load((DEFAULT_POLICY / "config.yaml").read_text(encoding="utf-8")) or {}
    return {k: data[k] for k in RECIPE_KEYS if k in data}


@guarded
def main(argv: list[str]) -> int:
    """Train a short PPO run and compare it with every classic selector."""
    ap: argparse.ArgumentParser = OneLineParser(
        prog="python -m experiments.runs.mainjob", description=__doc__.splitlines()[0]
    )
    ap.add_argument("--timesteps", type=int, default=30_000, help="PPO training steps")
    ap.add_argument("--seeds", type=int, default=5, help="runs per agent and scenario")
    ap.add_argument("--budget", type=int, default=1000, help="cost evaluations per run")
    ap.add_argument("--jobs", type=int, default=0, help="worker processes (0: all cores)")
    ap.add_argument("--runs", default="runs/main", help="training run directory")
    ap.add_argument("--out", default="reports/main", help="report folder")
    args = ap.parse_args(argv)
    t0 = time.time()
    run_dir = Path(args.runs)
    cfg = from_mapping(
        TrainConfig,
        {
            **shipped_recipe(),
            "total_timesteps": args.timesteps,
            "budget": args.budget,
            "run_dir": str(run_dir),
            "eval_freq": max(args.timesteps // 3, 1),
            "checkpoint_freq": 10_000,
        },
    )  # validates before anything is removed
    EvalConfig(seeds=args.seeds, budget=args.budget, n_jobs=args.jobs)

    check_output_dir(run_dir, "--runs")
    check_output_dir(args.out, "--out")
    if run_dir.exists():
        shutil.rmtree(run_dir)
    res = train(cfg, command=["python", "-m", "experiments.runs.mainjob", *argv])
    print(f"trained {res.timesteps} steps in {res.wall_seconds:.0f} s -> {res.run_dir}")
    ecfg = EvalConfig(
        agents=[f"PPO:{res.run_dir}", "PPO", "PPO-12", "classic", "fixed", "ga", "blackbox"],
        seeds=args.seeds,
        budget=args.budget,
        n_jobs=args.jobs,
        out=args.out,
        title="uavpath main job: PPO vs classic selectors on the test set",
    )
    out = evaluate(ecfg, command=["python", "-m", "experiments.runs.mainjob", *argv])
    print(f"report: {out.report_md} and {out.report_html}")
    print(f"main job done in {time.time() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(None))  # None: the arguments of sys.argv
