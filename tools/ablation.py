"""The issue-12 ablation of the learned selector (:mod:`experiments.studies.ablation`).

Run from the repository root, ``key=value`` overrides of
:class:`experiments.studies.ablation.AblationConfig`:

    .venv/bin/python tools/ablation.py                                   # everything
    .venv/bin/python tools/ablation.py steps=200000 seeds=[0,1,2] out=reports/ablation
    .venv/bin/python tools/ablation.py variants=[full,UAVPath-v0] seeds=[0]

An interrupted run resumes (finished trainings are kept).  Bad input: one
line, exit 2.
"""

from __future__ import annotations

import sys

from experiments.runs.cli import guarded
from experiments.studies.ablation import config_from_args, run_ablation


@guarded
def main(argv: list[str]) -> int:
    if any(a in ("-h", "--help") for a in argv):
        print(__doc__)
        return 0
    cfg = config_from_args(argv)
    path = run_ablation(cfg, command=[sys.executable, "tools/ablation.py", *argv])
    print(path.read_text(encoding="utf-8"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
