"""The constraint samples of SPEC §4: their count, their cost, and the env's step rate.

Prints, from one run on one core:

1. ``feasibility_first`` evaluations per second, one path per call, on the
   default scenario (A-smooth, 128 x 128 at 1 m) and on Christmas Island
   (879 x 1045 at 5 m, a 4.9 km route), with the mean number of constraint
   samples ``M`` per evaluation beside them;
2. the same paths in the ``weighted`` model with ``n_samples = M`` (the mean
   ``M``, rounded): at an equal sample count, so that the per-sample kernel is
   compared and not the per-call overhead; the ratio is
   ``time(feasibility_first) / time(weighted)`` (target <= 1.25);
3. the env's random-policy step rate on the default scenario
   (``gymnasium.make("UAVPath-v0")``; target >= 15,000 steps/s).

The paths are the env's initial paths (the paper's random ones, repaired as in
``feasibility_first``) and the best paths of short GR-AM runs (what a search
evaluates late), 100 of each per scenario, seeded.

Run: ``.venv/bin/python benchmarks/bench_constraints.py`` (``--seconds`` per figure).
"""

from __future__ import annotations

import argparse
import os
import time
import warnings

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402

import uavpath_env as ue  # noqa: E402
from uavpath_env.model.paths import as_control_points  # noqa: E402
from uavpath_env.model.rules import hyper_heuristic_control_points  # noqa: E402
from uavpath_env.model.scenario import MAX_SAMPLES  # noqa: E402


def paths_of(s: ue.Scenario, count: int) -> list[np.ndarray]:
    """``count`` initial paths and ``count`` short-run best paths of ``s`` (seeded)."""
    from agents import make_agent

    rng = np.random.default_rng(0)
    n0 = hyper_heuristic_control_points(s)
    out = [ue.initial_path(s, n0, rng) for _ in range(count)]
    agent = make_agent("GR-AM")
    for seed in range(count):
        out.append(agent.solve(s, seed, budget=300).best_points)
    return [as_control_points(P) for P in out]


def per_eval(model: ue.CostModel, Ps: list[np.ndarray], seconds: float) -> float:
    """Seconds per evaluation, one path per call (best of repeated passes)."""
    for P in Ps:
        model._evaluate(P)
    best = float("inf")
    t_end = time.perf_counter() + seconds
    while True:
        t0 = time.perf_counter()
        for P in Ps:
            model._evaluate(P)
        best = min(best, (time.perf_counter() - t0) / len(Ps))
        if time.perf_counter() > t_end:
            return best


def env_rate(steps: int) -> float:
    env = gym.make("UAVPath-v0")
    rng = np.random.default_rng(0)
    env.reset(seed=0)
    for a in rng.integers(0, 12, 2000):  # warm-up
        _, _, _, tr, _ = env.step(int(a))
        if tr:
            env.reset()
    actions = rng.integers(0, 12, steps)
    env.reset(seed=1)
    t0 = time.perf_counter()
    for a in actions:
        _, _, term, trunc, _ = env.step(int(a))
        if term or trunc:
            env.reset()
    return steps / (time.perf_counter() - t0)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=2.0, help="time per figure")
    ap.add_argument("--paths", type=int, default=100, help="paths of each kind per scenario")
    ap.add_argument("--steps", type=int, default=20_000, help="env steps")
    args = ap.parse_args(argv)
    warnings.simplefilter("ignore", UserWarning)
    scenarios = {
        "default": ue.default_scenario(),
        "christmas": ue.load_scenario_set(ue.data_path("scenarios", "christmas.yaml"))[0],
    }
    print("constraint samples (SPEC §4), one path per call, one core")
    for label, s in scenarios.items():
        Ps = paths_of(s, args.paths)
        ff = ue.CostModel(s)
        M = np.array([ff.evaluate(P).constraint_samples for P in Ps])
        t_ff = per_eval(ff, Ps, args.seconds)
        m_eq = int(min(round(M.mean()), MAX_SAMPLES))
        w = ue.CostModel(s.with_(constraints="weighted", n_samples=m_eq))
        t_w = per_eval(w, Ps, args.seconds)
        print(
            f"  {label:9s} feasibility_first: {1 / t_ff:10,.0f} evals/s   mean M {M.mean():7.0f} "
            f"(min {M.min()}, max {M.max()}; m = {s.n_samples}, M0 = {s.m0})"
        )
        print(
            f"  {label:9s} weighted, n_samples = {m_eq:5d}: {1 / t_w:10,.0f} evals/s   "
            f"feasibility_first / weighted at an equal sample count: {t_ff / t_w:5.2f} "
            f"(target <= 1.25)"
        )
    rate = env_rate(args.steps)
    print(f"  env gymnasium.make('UAVPath-v0'), random policy: {rate:10,.0f} steps/s")
    print("  (target >= 15,000 steps/s)")


if __name__ == "__main__":
    main()
