"""Time slices of the paper's designs and extrapolate to the full sweeps.

Run from the repository root: ``.venv/bin/python benchmarks/bench_designs.py``
(``--table3-seeds 1 --table2-settings 32``).  It times

- Table 3 at one replication (504 runs of the 15,120; every agent, terrain,
  weights and mission, so the mix is the full design's), and
- Table 2 on a spread of ``--table2-settings`` of the 648 GA settings (every
  population size and operator), four terrains, one replication, 1,000
  generations,

on the process pool with ``--jobs`` workers, and prints runs/s, the
extrapolated wall time of the full design, and the load average before and
after (the machine may be shared: say so when quoting).
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path


def _load() -> str:
    return ", ".join(f"{v:.2f}" for v in os.getloadavg())


def main() -> None:
    """Time both slices and print the extrapolations."""
    from experiments.studies.designs import GA_SETTINGS, run_table2, run_table3

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else "")
    ap.add_argument("--table3-seeds", type=int, default=1)
    ap.add_argument("--table2-settings", type=int, default=32)
    ap.add_argument("--jobs", type=int, default=0)
    args = ap.parse_args()
    jobs = args.jobs or (os.cpu_count() or 1)
    print(f"{os.cpu_count()} CPUs, {jobs} workers; load average before: {_load()}")
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        run_table3(Path(tmp) / "t3", seeds=args.table3_seeds, jobs=jobs, progress=False)
        dt = time.perf_counter() - t0
        n = 504 * args.table3_seeds
        print(
            f"table3: {n} runs in {dt:.1f} s = {n / dt:.1f} runs/s -> 15,120 runs in "
            f"{15120 / (n / dt) / 60:.1f} min (load after: {_load()})"
        )
        step = max(1, len(GA_SETTINGS) // max(1, args.table2_settings))
        settings = list(range(0, len(GA_SETTINGS), step))[: args.table2_settings]
        import pandas as pd

        t0 = time.perf_counter()
        csv = run_table2(Path(tmp) / "t2", seeds=1, settings=settings, jobs=jobs, progress=False)
        dt = time.perf_counter() - t0
        n = len(settings) * 4
        busy = float(pd.read_csv(csv)["wall_seconds"].sum()) / jobs  # without pool start-up
        print(
            f"table2: {n} GA runs ({len(settings)} settings x 4 terrains) in {dt:.1f} s wall "
            f"(pool start-up included), {busy:.1f} s of runs per worker -> 77,760 runs in "
            f"{77760 * busy / n / 60:.1f} min (load after: {_load()})"
        )


if __name__ == "__main__":
    main()
