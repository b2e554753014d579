"""One design table from several ablation studies (:mod:`experiments.studies.ablation_union`).

    .venv/bin/python tools/ablation_union.py reports/designs24 reports/designs24b \
        --out docs/designs24/union.csv
    .venv/bin/python tools/ablation_union.py reports/A reports/B --exclude GR-AM PPO

Prints the table as plain text; ``--out`` also writes it as CSV (atomically).
Bad input: one line, exit 2.
"""

from __future__ import annotations

from pathlib import Path

from experiments.runs.cli import OneLineParser, guarded
from experiments.studies.ablation_union import union_table
from uavpath_env.model.atomic import atomic_write_text


@guarded
def main(argv: list[str]) -> int:
    ap = OneLineParser(description="one design table from several ablation studies")
    ap.add_argument("outs", nargs="+", type=Path, help="ablation output folders")
    ap.add_argument("--out", type=Path, default=None, help="write the table as CSV here")
    ap.add_argument(
        "--eval",
        default="eval",
        help="the evaluations' folder in each study (eval-b5000: eval_budget=5000)",
    )
    ap.add_argument(
        "--exclude",
        nargs="+",
        default=[],
        metavar="AGENT",
        help="agents left out of every study (a reference retuned between studies)",
    )
    args = ap.parse_args(argv)
    if "/" in args.eval or args.eval in ("", ".", ".."):
        raise ValueError(f"--eval: a folder name inside each study, got {args.eval!r}")
    table = union_table(args.outs, eval_dir=args.eval, exclude=args.exclude)
    if args.out is not None:
        atomic_write_text(args.out, table.to_csv(index=False))
    print(table.to_string(index=False, float_format=lambda x: f"{x:.3g}"))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
