"""Speed of this tree against an earlier commit, measured in the same run.

Checks the earlier commit out in a temporary git worktree and runs
``bench_cost.py``, ``bench_env.py --skip-protocol`` and
``bench_constraints.py`` of *each* tree on its own code (a script the old
tree lacks is run on the new one only), alternately (old, new, old, new,
...), so that both see the same machine load; prints every figure's median
over the rounds and the ratio new / old.  Run from the repository root::

    .venv/bin/python benchmarks/compare_commits.py b8b8a2a --rounds 3
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
#: (script, extra arguments, regex of a figure's label and value)
BENCHES = (
    ("bench_cost.py", [], r"^\s*(evaluate[^:]*?)\s*:\s*([\d,]+) (?:evals|paths)/s"),
    (
        "bench_env.py",
        ["--skip-protocol", "--steps", "20000"],
        r"^\s*(gymnasium\.make[^:]*|bare UAVPathEnv[^:]*?)\s*:\s*([\d,]+) steps/s",
    ),
    (
        "bench_constraints.py",
        ["--seconds", "1"],
        r"^\s*(\w+\s+(?:feasibility_first|weighted, n_samples = +\d+)|env [^:]*)"
        r":\s*([\d,.]+) (?:evals|steps)/s",
    ),
)


def run(tree: Path, script: str, extra: list[str]) -> dict[str, float]:
    if not (tree / "benchmarks" / script).is_file():
        return {}
    env = dict(os.environ, PYTHONPATH=str(tree))
    out = subprocess.run(
        [sys.executable, str(tree / "benchmarks" / script), *extra],
        cwd=tree,
        env=env,
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    pat = dict((s, p) for s, _, p in BENCHES)[script]
    return {
        " ".join(m.group(1).split()): float(m.group(2).replace(",", ""))
        for m in re.finditer(pat, out, re.M)
    }


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old", help="the earlier commit (e.g. the one before a change)")
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        old = Path(tmp) / "old"
        subprocess.run(
            ["git", "worktree", "add", "--detach", str(old), args.old],
            cwd=ROOT,
            check=True,
            capture_output=True,
        )
        try:
            figs: dict[tuple[str, str], dict[str, list[float]]] = {}
            for r in range(args.rounds):
                for label, tree in (("old", old), ("new", ROOT)):
                    for script, extra, _ in BENCHES:
                        for k, v in run(tree, script, extra).items():
                            figs.setdefault((script, k), {}).setdefault(label, []).append(v)
                print(f"round {r + 1}/{args.rounds} done", file=sys.stderr)
        finally:
            subprocess.run(
                ["git", "worktree", "remove", "--force", str(old)],
                cwd=ROOT,
                check=False,
                capture_output=True,
            )
    print(f"median over {args.rounds} alternating rounds: {args.old} (old) vs this tree (new)")
    med: dict[tuple[str, str], float] = {}
    for (script, k), d in figs.items():
        o = statistics.median(d.get("old", [float("nan")]))
        n = statistics.median(d.get("new", [float("nan")]))
        med[(script, k)] = n
        print(f"  {script:13s} {k:50s} old {o:12,.0f}  new {n:12,.0f}  new/old {n / o:6.3f}")
    # this tree: feasibility_first against weighted at an equal sample count (time ratio)
    for (script, k), ff in med.items():
        if script == "bench_constraints.py" and k.endswith(" feasibility_first"):
            label = k.split()[0]
            w = [
                v
                for (sc, kk), v in med.items()
                if sc == script and kk.startswith(f"{label} weighted")
            ]
            if w:
                print(
                    f"  {label}: time per evaluation, feasibility_first / weighted at an equal "
                    f"sample count: {w[0] / ff:5.2f} (target <= 1.25)"
                )


if __name__ == "__main__":
    main()
