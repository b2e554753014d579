"""The three-set headline (issue 23; :mod:`experiments.studies.headline`).

Run from the repository root:

    .venv/bin/python tools/run_headline.py                          # 1k and 5k, 10 seeds
    .venv/bin/python tools/run_headline.py --budgets 1000 --seeds 3 --out reports/h

Options: ``--budgets`` (comma-separated), ``--seeds``, ``--sets``
(comma-separated stems, default test,test_los,real_test), ``--agents``
(comma-separated names or groups), ``--jobs`` (0: all cores), ``--out``
(default reports/headline), ``--no-report`` (no per-set report.md and
plots), ``--tables-only`` (rebuild OUT/headline.md from the folders a run
left, running nothing).  Writes OUT/headline.md and one evaluation folder
per (set, budget); an interrupted run resumes.  Bad input: one line, exit 2.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from experiments.runs.cli import guarded
from experiments.studies.headline import (
    HEADLINE_AGENTS,
    HEADLINE_BUDGETS,
    HEADLINE_SETS,
    run_headline,
    tables_from,
)


def _ints(text: str, name: str) -> list[int]:
    try:
        return [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise ValueError(f"{name} must be comma-separated integers, got {text!r}") from None


def _int(text: str, name: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise ValueError(f"{name} must be an integer, got {text!r}") from None


@guarded
def main(argv: list[str]) -> int:
    if any(a in ("-h", "--help") for a in argv):
        print(__doc__)
        return 0
    ap = argparse.ArgumentParser(add_help=False)
    ap.add_argument("--budgets", default=",".join(map(str, HEADLINE_BUDGETS)))
    ap.add_argument("--seeds", default="10")
    ap.add_argument("--sets", default=",".join(HEADLINE_SETS))
    ap.add_argument("--agents", default=",".join(HEADLINE_AGENTS))
    ap.add_argument("--jobs", default="0")
    ap.add_argument("--out", default="reports/headline")
    ap.add_argument("--no-report", action="store_true")
    ap.add_argument("--tables-only", action="store_true")
    args, rest = ap.parse_known_args(argv)
    if rest:
        raise ValueError(f"unknown option(s) {rest}; see tools/run_headline.py --help")
    if args.tables_only:
        if not (Path(args.out) / "headline.json").is_file():
            raise ValueError(f"--out: {args.out} holds no headline run (headline.json)")
        print(tables_from(args.out).read_text(encoding="utf-8"))
        return 0
    budgets = _ints(args.budgets, "--budgets")
    seeds = _int(args.seeds, "--seeds")
    jobs = _int(args.jobs, "--jobs")
    path = run_headline(
        args.out,
        agents=[a.strip() for a in args.agents.split(",") if a.strip()],
        sets=[s.strip() for s in args.sets.split(",") if s.strip()],
        budgets=budgets,
        seeds=seeds,
        n_jobs=jobs,
        report=not args.no_report,
        command=[sys.executable, "tools/run_headline.py", *argv],
    )
    print(path.read_text(encoding="utf-8"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
