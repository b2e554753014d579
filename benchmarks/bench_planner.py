"""The certifying planner: how often it certifies, what safety costs in length, how fast.

Prints, from one run:

1. on the shipped test set at the planner's budget (20,000 evaluations),
   ``--seeds`` seeds a scenario: the share of plans certified by the flown
   check, what the planner did (repairs, searches with margins), and the
   length of the certified paths against the same agent's model-feasible
   paths on the same seeds (the agent searching the scenario's own cost,
   without the search margins: ``env_options={"search_margins": False}``),
   as the mean of the per-run ratios;
2. ``uavpath plan`` on Christmas Island, the whole command in this process
   (search, certificate, the files, the picture, the 3-D view), cold and then
   warm (compiled kernels and the visibility raster cached), wall seconds.

Targets (issue 20): certified >= 95 %; certified paths at most 5 % longer on
average; Christmas Island within 10 s warm.

Run: ``.venv/bin/python benchmarks/bench_planner.py --seeds 10``.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

import uavpath_env as ue
from agents import make_agent, run_agent
from experiments.runs import app
from experiments.runs.app import DEFAULT_AGENT, DEFAULT_BUDGET
from experiments.runs.planner import plan_certified


def plan_set(seeds: int, budget: int) -> None:
    S = ue.load_scenario_set(ue.data_path("scenarios", "test.yaml"), defaults={"n_max": "auto"})
    n = cert = plain_cert = repaired = margined = 0
    ratios: list[float] = []
    t0 = time.perf_counter()
    for s in S:
        for seed in range(seeds):
            out = plan_certified(make_agent(DEFAULT_AGENT), s, seed, budget)
            n += 1
            cert += out.certified
            plain_cert += out.stages[0].certified
            repaired += any(st.name == "repair" for st in out.stages)
            margined += any(st.name.startswith("margins") for st in out.stages)
            model = run_agent(
                DEFAULT_AGENT,
                s,
                seed,
                budget=budget,
                max_steps=20 * budget,
                record_actions=False,
                env_options={"search_margins": False},
            )
            if out.certified and model.best_cost.feasible:
                ratios.append(out.result.best_cost.raw[4] / model.best_cost.raw[4])
    wall = time.perf_counter() - t0
    r = np.asarray(ratios)
    print(
        f"planner ({DEFAULT_AGENT}, {budget:,} evaluations) on the shipped test set, "
        f"{len(S)} scenarios x {seeds} seeds ({wall:.0f} s with the comparison runs):"
    )
    print(
        f"  certified {cert}/{n} ({100 * cert / n:.0f} %, target 95 %); certified by the "
        f"search alone {plain_cert}/{n}; repaired {repaired}; searched again with margins "
        f"{margined}"
    )
    print(
        f"  length of the certified paths / the same agent's model-feasible paths (no "
        f"search margins), same seeds: mean {r.mean():.4f} (target <= 1.05), median "
        f"{np.median(r):.4f}, max {r.max():.4f}, over {len(r)} pairs"
    )


def christmas() -> None:
    path = ue.data_path("scenarios", "christmas.yaml")
    times = []
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(2):
            out = Path(tmp) / f"plan{k}"
            t0 = time.perf_counter()
            with contextlib.redirect_stdout(io.StringIO()) as buf:
                rc = app.main(["plan", str(path), "--out", str(out), "--no-progress"])
            times.append(time.perf_counter() - t0)
        first = buf.getvalue().splitlines()[:2]
    print(
        f"uavpath plan christmas.yaml ({DEFAULT_AGENT}, {DEFAULT_BUDGET:,} evaluations, the "
        f"whole command): cold {times[0]:.1f} s, warm {times[1]:.1f} s (target 10 s), exit {rc}"
    )
    for line in first:
        print(f"  {line.strip()}")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--budget", type=int, default=DEFAULT_BUDGET)
    ap.add_argument("--skip-set", action="store_true")
    args = ap.parse_args(argv)
    warnings.simplefilter("ignore", UserWarning)
    christmas()
    if not args.skip_set:
        plan_set(args.seeds, args.budget)


if __name__ == "__main__":
    main()
