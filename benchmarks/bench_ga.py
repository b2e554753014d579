"""Throughput of the paper's GA and of the reference GA on the default scenario.

Measures, in one run and on one core:

- the paper's steady-state GA, population 200, evaluating with
  :meth:`CostModel.evaluate_batch` (the initial population in one call, then
  the two offspring of each generation in one call), next to the same GA
  evaluating one path per :meth:`CostModel.evaluate` call
  (``batch_evaluation=False``; the runs are identical bit for bit);
- the reference GA (population 100, 50 new individuals per generation).

A steady-state generation breeds only 2 offspring (plus a probe evaluation
for each knowledge-based mutation), a reference-GA generation about 50, so
evaluations per second are reported next to generations per second.  Each
figure is the best of ``--repeats`` runs of ``--budget`` evaluations.

Run: ``.venv/bin/python benchmarks/bench_ga.py [--budget 20000] [--repeats 3]``.
"""

from __future__ import annotations

import argparse
import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from agents.ga import GAResult, run_ga  # noqa: E402
from agents.reference_ga import run_reference_ga  # noqa: E402
from uavpath_env.model.datasets import default_scenario  # noqa: E402


def _best_of(fn, repeats: int) -> GAResult:
    runs = [fn() for _ in range(repeats)]
    return min(runs, key=lambda r: r.wall_seconds)


def main(argv: list[str] | None = None) -> dict[str, float]:
    """Run the benchmark, print the figures and return them."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budget", type=int, default=20_000, help="cost evaluations per run")
    ap.add_argument("--repeats", type=int, default=3, help="runs per figure (best kept)")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    s = default_scenario()
    run_ga(s, 0, budget=300)  # warm the compiled kernels
    run_reference_ga(s, 0, budget=300)

    cases = {
        "GA (evaluate_batch)": lambda: run_ga(s, args.seed, budget=args.budget, population=200),
        "GA (evaluate loop)": lambda: run_ga(
            s, args.seed, budget=args.budget, population=200, batch_evaluation=False
        ),
        "REF-GA (evaluate_batch)": lambda: run_reference_ga(s, args.seed, budget=args.budget),
    }
    res = {name: _best_of(fn, args.repeats) for name, fn in cases.items()}
    a, b = res["GA (evaluate_batch)"], res["GA (evaluate loop)"]
    if not np.array_equal(a.trace, b.trace):
        raise RuntimeError("batch and loop evaluation gave different runs")

    print(f"scenario {s.name}, budget {args.budget} evaluations, best of {args.repeats}")
    print(
        f"{'algorithm':<26}{'generations':>12}{'seconds':>10}{'gen/s':>11}{'eval/s':>11}"
        f"{'best total':>12}"
    )
    out: dict[str, float] = {}
    for name, r in res.items():
        gps = r.generations / r.wall_seconds
        eps = r.evaluations / r.wall_seconds
        out[f"{name} gen/s"] = gps
        out[f"{name} eval/s"] = eps
        print(
            f"{name:<26}{r.generations:>12d}{r.wall_seconds:>10.3f}{gps:>11.0f}{eps:>11.0f}"
            f"{r.best_total:>12.6f}"
        )
    ratio = b.wall_seconds / a.wall_seconds
    out["GA batch / loop speed ratio"] = ratio
    print(f"GA speed-up of evaluate_batch over the evaluate loop: {ratio:.2f}x")
    return out


if __name__ == "__main__":
    main()
