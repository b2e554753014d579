"""Command-line entry points behind ``train.py`` and ``eval.py``.

Both print the message of any invalid input (``ValueError``) and exit with
status 2, without a traceback.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

__all__ = ["eval_main", "guarded", "train_main"]


def guarded(fn: Callable[[list[str]], int]) -> Callable[[Sequence[str] | None], int]:
    """Wrap a CLI body: ``ValueError`` -> message on stderr and exit status 2."""

    def main(argv: Sequence[str] | None = None) -> int:
        args = list(sys.argv[1:] if argv is None else argv)
        try:
            return fn(args)
        except ValueError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        except KeyboardInterrupt:
            print("interrupted", file=sys.stderr)
            return 130

    main.__doc__ = fn.__doc__
    return main


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # exit 2 with the usage, as argparse does
        self.print_usage(sys.stderr)
        raise ValueError(message)


@guarded
def train_main(argv: list[str]) -> int:
    """Train a PPO heuristic selector on a scenario set."""
    from agents.config import load_config
    from agents.training import TrainConfig, train

    ap = _Parser(prog="train.py", description="Train a PPO heuristic selector on UAVPath-v0.")
    ap.add_argument("--config", help="YAML config file (TrainConfig fields)")
    ap.add_argument("--resume", metavar="RUN_DIR", help="continue a run from its checkpoint")
    ap.add_argument("overrides", nargs="*", metavar="key=value",
                    help="config overrides, e.g. total_timesteps=20000 ppo.learning_rate=1e-4")
    args = ap.parse_args(argv)
    if args.resume:
        if args.config:
            raise ValueError("--resume uses the run's own config.yaml; give overrides, "
                             "not --config")
        saved = Path(args.resume) / "config.yaml"
        if not saved.is_file():
            raise ValueError(f"--resume: {args.resume} is not a run directory (no config.yaml)")
        cfg = load_config(TrainConfig, saved, args.overrides)
    else:
        cfg = load_config(TrainConfig, args.config, args.overrides)
    res = train(cfg, resume=args.resume, command=["train.py", *argv])
    state = "interrupted" if res.interrupted else "finished"
    print(f"{state}: {res.timesteps} steps in {res.wall_seconds:.0f} s; run in {res.run_dir}")
    return 130 if res.interrupted else 0


@guarded
def eval_main(argv: list[str]) -> int:
    """Evaluate agents on a scenario set at equal budget and write a report."""
    from agents.config import load_config
    from agents.evaluation import EvalConfig, evaluate

    ap = _Parser(prog="eval.py", description="Compare heuristic selectors at equal work.")
    ap.add_argument("--config", help="YAML config file (EvalConfig fields)")
    ap.add_argument("overrides", nargs="*", metavar="key=value",
                    help="config overrides, e.g. seeds=5 agents=[SCF-IE,PPO] budget=1000")
    args = ap.parse_args(argv)
    cfg = load_config(EvalConfig, args.config, args.overrides)
    out = evaluate(cfg, command=["eval.py", *argv])
    print(f"report: {out.report_md}\nresults: {out.results_csv}")
    return 0
