"""Speed of UAVPath-v0 and of the paper's full hyper-heuristic protocol.

Prints, from one run:

1. env steps per second under a uniform random policy (one env, one
   process, default scenario), through ``gymnasium.make`` (with its
   wrappers) and on the bare env, and the share of a step spent in
   ``heuristics.propose_evaluate`` (the Python operator choice and random
   draws, then the compiled call that makes the move and evaluates it);
2. the wall time of the paper's full protocol: the 21 selector x acceptance
   combinations x the 4 benchmark terrains x 30 seeds x 1,000 iterations
   (GR spends 12 evaluations an iteration), over all cores
   (``--seeds`` scales it down for a quick look).

Run: ``.venv/bin/python benchmarks/bench_env.py`` (``--skip-protocol`` for part 1 only).
"""

from __future__ import annotations

import argparse
import os
import time

import gymnasium as gym
import numpy as np

import uavpath_env  # noqa: F401  (registers UAVPath-v0)
from uavpath_env.envs.env import UAVPathEnv


def random_steps(env: gym.Env, n: int, seed: int = 0) -> float:
    """Steps per second of a uniform random policy over ``n`` steps."""
    rng = np.random.default_rng(seed)
    actions = rng.integers(0, 12, n)
    env.reset(seed=seed)
    t0 = time.perf_counter()
    for a in actions:
        _, _, term, trunc, _ = env.step(int(a))
        if term or trunc:
            env.reset()
    return n / (time.perf_counter() - t0)


def evaluation_share(n: int, seed: int = 0) -> tuple[float, float]:
    """Fraction of step time in the compiled move + cost evaluation, and evaluations per step.

    A step makes its heuristic's move and evaluates it in one compiled call
    (``heuristics.propose_evaluate``); that call is timed, together with any
    evaluation on the other paths (reset, lookahead).
    """
    import uavpath_env.envs.env as env_mod

    env = UAVPathEnv()
    env.reset(seed=seed)
    model = env.context.model
    spent = [0.0]

    def timed(fn):  # noqa: ANN001, ANN202
        def inner(*a):  # noqa: ANN002, ANN202
            t = time.perf_counter()
            out = fn(*a)
            spent[0] += time.perf_counter() - t
            return out

        return inner

    name = "propose_evaluate" if hasattr(env_mod, "propose_evaluate") else "_apply_evaluated"
    move = getattr(env_mod, name)
    setattr(env_mod, name, timed(move))
    model._evaluate_segments = timed(model._evaluate_segments)  # type: ignore[method-assign]
    try:
        rng = np.random.default_rng(seed)
        evals0 = model.n_evaluations
        t0 = time.perf_counter()
        for a in rng.integers(0, 12, n):
            env.step(int(a))
            if env.steps >= 1000:
                env.reset()
        total = time.perf_counter() - t0
    finally:
        setattr(env_mod, name, move)
    return spent[0] / total, (model.n_evaluations - evals0) / n


def protocol(seeds: int, n_jobs: int, results: str = "") -> tuple[float, int]:
    """Wall seconds of 21 combinations x 4 terrains x ``seeds`` x 1000 iterations.

    With ``results``, the rows are also written there as CSV (the paper's
    Table 4 is formatted from them by ``tools/paper_tables.py``).
    """
    from agents.registry import CLASSIC_AGENTS
    from experiments.runs.evaluation import run_jobs
    from uavpath_env.model.datasets import benchmark_scenarios, data_path

    sfile = str(data_path("scenarios", "benchmark.yaml"))
    # the paper's protocol runs the paper's cost: the weighted sum (SPEC §4)
    opts = {
        "budget": 1000,
        "budget_mode": "iterations",
        "n_control_points": "auto",
        "constraints": "weighted",
    }
    jobs = [
        (a, sfile, s.name, seed, opts)
        for a in CLASSIC_AGENTS
        for s in benchmark_scenarios()
        for seed in range(seeds)
    ]
    t0 = time.perf_counter()
    res = run_jobs(jobs, n_jobs, progress=True, desc="protocol")
    wall = time.perf_counter() - t0
    if results:
        import pandas as pd

        pd.DataFrame([r[0] for r in res]).to_csv(results, index=False)
    return wall, sum(r[0]["evaluations"] for r in res)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=20_000, help="steps for the random policy")
    ap.add_argument("--seeds", type=int, default=30, help="seeds of the protocol (paper: 30)")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="worker processes")
    ap.add_argument("--skip-protocol", action="store_true")
    ap.add_argument("--results", default="", help="write the protocol's rows to this CSV")
    args = ap.parse_args(argv)

    made = gym.make("UAVPath-v0")
    bare = UAVPathEnv()
    weighted = (
        UAVPathEnv(bare.scenarios[0].with_(constraints="weighted"))
        if hasattr(bare.scenarios[0], "constraints")
        else None
    )
    random_steps(bare, 2000)  # warm-up (numba, caches)
    sps_made = random_steps(made, args.steps)
    sps_bare = random_steps(bare, args.steps)
    sps_weighted = random_steps(weighted, args.steps) if weighted is not None else float("nan")
    share, epstep = evaluation_share(args.steps)
    print("UAVPath-v0 under a uniform random policy (default scenario, one process)")
    print(f"  gymnasium.make (TimeLimit, OrderEnforcing, checker): {sps_made:10,.0f} steps/s")
    print(f"  bare UAVPathEnv                                   : {sps_bare:10,.0f} steps/s")
    print(f"  bare UAVPathEnv, constraints='weighted'           : {sps_weighted:10,.0f} steps/s")
    print(
        f"  share of a step in propose_evaluate (draws, compiled move + evaluation): "
        f"{100 * share:5.1f} %  "
        f"({epstep:.2f} evaluations per step)"
    )
    print("  target: >= 15,000 steps/s (gymnasium.make, default scenario)")
    if not args.skip_protocol:
        wall, evals = protocol(args.seeds, args.jobs, args.results)
        runs = 21 * 4 * args.seeds
        print(
            f"paper protocol: 21 combinations x 4 terrains x {args.seeds} seeds x 1000 "
            f"iterations = {runs} runs, {evals:,} evaluations, {args.jobs} processes"
        )
        print(f"  wall time: {wall:7.1f} s   (target <= 300 s for 30 seeds)")


if __name__ == "__main__":
    main()
