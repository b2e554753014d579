"""Speed of UAVPathWide-v0 and of the instance stream, against UAVPath-v0 in the same run.

Prints evaluations per second (the unit an episode is made of: 1,000
evaluations) and steps per second under uniform random actions, one env, one
process, for:

1. ``UAVPath-v0`` on the default scenario (the baseline of the ratios);
2. ``UAVPathWide-v0`` on the default scenario (every move, level and intensity);
3. ``UAVPathWide-v0`` with ``refine`` only (CMA-ES generations, ``cma``'s
   ask/tell in Python: what the shipped policy spends 98 % of its evaluations on);
4. ``UAVPathWide-v0`` on ``scenario="stream"`` (a new random scenario each reset).

Run: ``.venv/bin/python benchmarks/bench_wide.py [--episodes N]``.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import numpy as np

from uavpath_env.envs.env import UAVPathEnv
from uavpath_env.envs.wide_env import REFINE, UAVPathWideEnv


def run(
    env: object, act: Callable[[np.random.Generator], object], episodes: int
) -> tuple[float, float]:
    """Evaluations/s and steps/s of ``episodes`` episodes (budget 1,000 each)."""
    rng = np.random.default_rng(0)
    evals = steps = 0
    env.reset(seed=0)  # type: ignore[attr-defined]
    t0 = time.perf_counter()
    for _ in range(episodes):
        env.reset()  # type: ignore[attr-defined]
        while True:
            _, _, _, trunc, _ = env.step(act(rng))  # type: ignore[attr-defined]
            steps += 1
            if trunc:
                break
        evals += env.evaluations  # type: ignore[attr-defined]
    dt = time.perf_counter() - t0
    return evals / dt, steps / dt


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=10)
    n = ap.parse_args().episodes
    cases = [
        ("UAVPath-v0, default scenario", UAVPathEnv(budget=1000), lambda r: int(r.integers(12))),
        (
            "UAVPathWide-v0, random actions",
            UAVPathWideEnv(budget=1000),
            lambda r: r.integers([13, 4, 4]),
        ),
        ("UAVPathWide-v0, refine only", UAVPathWideEnv(budget=1000), lambda r: [REFINE, 0, 0]),
        (
            "UAVPathWide-v0, stream, random actions",
            UAVPathWideEnv("stream", budget=1000),
            lambda r: r.integers([13, 4, 4]),
        ),
    ]
    base = None
    for name, env, act in cases:
        run(env, act, 1)  # warm-up (numba, cma)
        eps, sps = run(env, act, n)
        base = base or eps
        print(f"  {name:42s}: {eps:10,.0f} evaluations/s {sps:10,.0f} steps/s  ({eps / base:.2f}x)")


if __name__ == "__main__":
    main()
