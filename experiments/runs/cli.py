"""Command-line entry points behind ``train.py`` and ``eval.py``.

Both print one line for any error (invalid input is a ``ValueError``; a file
system error or anything unexpected is reported the same way) and exit with
status 2, without a traceback (``UAVPATH_DEBUG=1`` shows it for an
unexpected error).  Ctrl-C exits 130.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from experiments.cluster.tune import sweep_main
from experiments.runs.config import load_config
from experiments.runs.evaluation import EvalConfig, evaluate
from experiments.runs.training import RESUME_OVERRIDABLE, TrainConfig, train

__all__ = ["OneLineParser", "eval_main", "guarded", "one_line", "train_main"]


def one_line(message: object, limit: int = 400) -> str:
    """``message`` as one line: its lines joined, or the first one if that would be long."""
    lines = [ln.strip() for ln in str(message).splitlines() if ln.strip()]
    if not lines:
        return ""
    joined = " ".join(lines)
    if len(joined) <= limit:
        return joined
    first = lines[0]
    return (first if len(first) <= limit else first[:limit]) + " [...]"


def guarded(fn: Callable[[list[str]], int]) -> Callable[[Sequence[str] | None], int]:
    """Wrap a CLI body: any error -> one line on stderr and exit status 2 (Ctrl-C: 130)."""

    def main(argv: Sequence[str] | None = None) -> int:
        args = list(sys.argv[1:] if argv is None else argv)
        try:
            return fn(args)
        except (ValueError, OSError) as exc:
            print(f"error: {one_line(exc)}", file=sys.stderr)
            return 2
        except KeyboardInterrupt:
            print("interrupted", file=sys.stderr)
            return 130
        except Exception as exc:  # noqa: BLE001 - one line whatever the cause
            if os.environ.get("UAVPATH_DEBUG"):
                raise
            print(
                f"error: {type(exc).__name__}: {one_line(exc)} (UAVPATH_DEBUG=1 shows the "
                "traceback)",
                file=sys.stderr,
            )
            return 2

    main.__doc__ = fn.__doc__
    return main


class OneLineParser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose errors become a ``ValueError``.

    The usage is printed first, as argparse does; :func:`guarded` then prints
    the message as one line and exits 2.
    """

    def error(self, message: str) -> None:  # type: ignore[override]
        """Print the usage and raise ``ValueError(message)``."""
        self.print_usage(sys.stderr)
        raise ValueError(message)


@guarded
def train_main(argv: list[str]) -> int:
    """Train a PPO heuristic selector on a scenario set (or run a Ray Tune sweep)."""
    if any(a.startswith("sweep=") for a in argv) and not any(a in ("-h", "--help") for a in argv):
        return sweep_main(argv)

    ap = OneLineParser(
        prog="train.py",
        description="Train a PPO heuristic selector on UAVPath-v0.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog=(
            "Resume: --resume RUN_DIR continues from RUN_DIR/checkpoints with the run's own\n"
            "config.yaml; overrides may change only\n  " + ", ".join(RESUME_OVERRIDABLE) + ";\n"
            "any other (masks, n_envs, ppo.*, scenarios, validation, ...) is refused, and\n"
            "nothing in RUN_DIR is written.  A run stopped before its first checkpoint\n"
            "starts again from step 0 (with a note).\n"
            "Steps that count: env steps of completed PPO rollouts (n_steps x n_envs each);\n"
            "an interruption keeps the count of the last completed rollout and the\n"
            "unfinished one is collected again, so a resumed run ends where an\n"
            "uninterrupted one does: the first rollout boundary >= total_timesteps.\n"
            "Ctrl-C saves a checkpoint (exit 130); a validation in progress is finished and\n"
            "recorded first.  A diverged run (NaN weights) exits 2 and keeps the last\n"
            "checkpoint and best/.  Errors print one line and exit 2.\n"
            "Sweep: train.py sweep=FILE.yaml [key=value ...] runs a Ray Tune search over PPO\n"
            "configs and seeds (ASHA on the validation score; one run directory per trial;\n"
            "rerun to resume; summary.csv/.md and best_config.yaml in its out=).  Needs\n"
            "pip install -e '.[ray]'; ray_address=auto joins a running cluster (docs/ray.md)."
        ),
    )
    ap.add_argument("--config", help="YAML config file (TrainConfig fields)")
    ap.add_argument(
        "--resume", metavar="RUN_DIR", help="continue a run from its checkpoint (see below)"
    )
    ap.add_argument(
        "overrides",
        nargs="*",
        metavar="key=value",
        help="config overrides, e.g. total_timesteps=20000 ppo.learning_rate=1e-4",
    )
    args = ap.parse_args(argv)
    if args.resume:
        if args.config:
            raise ValueError(
                "--resume uses the run's own config.yaml; give overrides, not --config"
            )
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
    ap = OneLineParser(
        prog="eval.py",
        description="Compare heuristic selectors at equal work.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog=(
            "Agents: the 21 classic names (SCF-IE, GR-AM, ...), FIXED-K1 .. FIXED-R6, GA (the\n"
            "paper's GA), REF-GA (the reference GA), PPO (the shipped policy) or\n"
            "PPO:<run dir or model.zip>; the groups classic (21), fixed (12) and ga (both\n"
            "GAs; the group only in lower case: GA is the paper's GA alone) expand.\n"
            "Resume: runs are appended to OUT/results.partial.csv as they finish; rerunning\n"
            "with the same out= (after Ctrl-C, a kill or a crash) skips the runs already\n"
            "there for the same agent, scenario, seed and options and runs only the rest.\n"
            "out= a previous evaluation folder replaces its results and report (old\n"
            "plots are removed).  Errors print one line and exit 2.\n"
            "Backends: backend=processes (default: a local pool of n_jobs processes) or\n"
            "backend=ray (Ray Core tasks; pip install -e '.[ray]'): ray_address= (empty)\n"
            "starts a local instance with n_jobs CPUs, ray_address=auto joins a running\n"
            "cluster (ray start --head).  Same results.csv on both (docs/ray.md)."
        ),
    )
    ap.add_argument("--config", help="YAML config file (EvalConfig fields)")
    ap.add_argument(
        "overrides",
        nargs="*",
        metavar="key=value",
        help="config overrides, e.g. seeds=5 agents=[SCF-IE,PPO] budget=1000",
    )
    args = ap.parse_args(argv)
    cfg = load_config(EvalConfig, args.config, args.overrides)
    out = evaluate(cfg, command=["eval.py", *argv])
    print(f"report: {out.report_md}\nresults: {out.results_csv}")
    return 0
