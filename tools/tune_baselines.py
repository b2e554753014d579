"""Tune the baselines on the validation halves (issue 23; :mod:`experiments.studies.tuning`).

Run from the repository root:

    .venv/bin/python tools/tune_baselines.py                       # every family, 2 seeds
    .venv/bin/python tools/tune_baselines.py --families CMA-ES,DE --seeds 3 --out reports/t

Options: ``--families`` (comma-separated: CMA-ES, DE, REFINE, GR-AM, SA,
GA, REF-GA), ``--seeds`` (per scenario and budget), ``--jobs`` (0: all
cores), ``--out`` (default reports/tuning), ``--no-progress``.  Writes
results.csv, scores.csv, summary.md and tuned.json there; an interrupted
run resumes.  Bad input: one line, exit 2.
"""

from __future__ import annotations

import json
import sys

from experiments.runs.cli import guarded
from experiments.studies.tuning import run_from_args


@guarded
def main(argv: list[str]) -> int:
    if any(a in ("-h", "--help") for a in argv):
        print(__doc__)
        return 0
    winners = run_from_args(argv)
    print(json.dumps(winners, indent=2, default=list))
    return 0


if __name__ == "__main__":
    sys.exit(main())
