"""One model against another on ablation studies' evaluations (:mod:`experiments.studies.paired`).

    .venv/bin/python tools/ablation_compare.py reports/designs24j \
        --eval eval eval-b5000 --agent 'PPO[mixed-tuned-long-lr1e-3lin-ent0-budgets-s0]' \
        --against PPO

For each ``--eval`` folder the studies' evaluations are united
(:func:`experiments.studies.ablation_union.union_results`, ``--exclude`` left
out) and ranked within their blocks; one line per folder, then one for all
folders' blocks pooled.  ``--out`` writes the lines as JSON (atomically).
Bad input: one line, exit 2.
"""

from __future__ import annotations

import json
from pathlib import Path

from experiments.runs.cli import OneLineParser, guarded
from experiments.studies.ablation_union import study_results, union_results
from experiments.studies.paired import paired_comparison
from uavpath_env.model.atomic import atomic_write_text


@guarded
def main(argv: list[str] | None) -> int:
    ap = OneLineParser(description="one model against another, block by block")
    ap.add_argument("outs", nargs="+", type=Path, help="ablation output folders")
    ap.add_argument("--eval", nargs="+", default=["eval"], help="evaluation folders in each")
    ap.add_argument("--agent", required=True, help="the agent label compared")
    ap.add_argument("--against", required=True, help="the agent label it is compared with")
    ap.add_argument("--exclude", nargs="+", default=[], metavar="AGENT", help="agents left out")
    ap.add_argument("--out", type=Path, default=None, help="write the lines as JSON here")
    args = ap.parse_args(argv)
    frames = {}
    for ev in args.eval:
        if "/" in ev or ev in ("", ".", ".."):
            raise ValueError(f"--eval: a folder name inside each study, got {ev!r}")
        frames[ev] = union_results(study_results(args.outs, ev, args.exclude))
    lines = [
        dict(paired_comparison([f], args.agent, args.against), eval=ev) for ev, f in frames.items()
    ]
    if len(frames) > 1:
        lines.append(
            dict(paired_comparison(list(frames.values()), args.agent, args.against), eval="pooled")
        )
    for r in lines:
        print(
            f"{r['eval']}: {r['agent']} {r['rank']:.2f} vs {r['against']} {r['rank_against']:.2f} "
            f"({r['blocks']} blocks: better {r['better']}, worse {r['worse']}, ties {r['ties']}; "
            f"one-sided Wilcoxon p = {r['p_less']:.3g}; certified {100 * r['certified']:.0f} % "
            f"vs {100 * r['certified_against']:.0f} %)"
        )
    if args.out is not None:
        atomic_write_text(args.out, json.dumps(lines, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(None))
