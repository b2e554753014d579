"""Line of sight at real-DEM size: the lazy raster against the full trace (issue 22).

Synthetic georeferenced tiles of realistic relief at 30 m (diamond-square,
900 m of relief; an SRTM 1-arc-second tile is 3601^2 nodes), a
line-of-sight scenario (w6 = 0.15) corner to corner, observer mid-tile. For
513^2, 1025^2, 2049^2 and 3601^2 nodes this prints, in seconds on this machine:

- ``full trace``: the whole raster, what every first plan waited for before
  this change (measured up to 2049^2; at 3601^2 only with --full-3601, ~7 min
  on 2 cores, else extrapolated as O(N^3) from 2049^2 and marked so). The
  issue measured 1.4 s at 513^2 and 11.9 s at 1025^2, so a slowed baseline shows;
- ``first eval``: the cost model built and one path evaluated, lazily;
- ``plan``: GR-AM for --budget evaluations (default 20,000), lazily, and the
  share of nodes it traced;
- that every traced node equals the full raster's, bit for bit (where it is traced).

    python benchmarks/bench_visibility.py [--budget 20000] [--full-3601]
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np

import uavpath_env as ue
from agents import run_agent
from uavpath_env.model import visibility as vis


def scenario(n: int) -> ue.Scenario:
    cell = 30.0
    span = (n - 1) * cell
    d = {
        "name": f"los-{n}",
        "terrain": {
            "generator": "diamond_square",
            "size": n,
            "roughness": 0.55,
            "max_height": 900.0,
            "seed": 7,
            "cell_size": cell,
        },
        "source": {"xy": [0.05 * span, 0.07 * span], "clearance": 150.0},
        "destination": {"xy": [0.93 * span, 0.95 * span], "clearance": 150.0},
        "observer": {"xy": [0.5 * span, 0.45 * span], "clearance": 30.0},
        "d_min": 100.0,
        "d_max": 400.0,
        "weights": [0.2, 0.1, 0.2, 0.15, 0.2, 0.15],
        "n_max": "auto",
    }
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return ue.Scenario.from_dict(d)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budget", type=int, default=20_000)
    ap.add_argument("--full-3601", action="store_true", help="also trace the whole 3601^2 raster")
    args = ap.parse_args()
    warm = scenario(65)
    run_agent("GR-AM", warm, 0, budget=50)  # compile the kernels first
    vis.compute_visibility(warm.terrain, warm.observer_point)
    full_t: dict[int, float] = {}
    print(
        f"{'DEM':>7} {'full trace':>16} {'first eval':>10} {'plan':>8} {'traced':>7} "
        f"{'full / first eval':>17}"
    )
    for n in (513, 1025, 2049, 3601):
        s = scenario(n)
        rng = np.random.default_rng(0)
        t0 = time.perf_counter()
        ue.CostModel(s).evaluate(ue.initial_path(s, 7, rng))
        first_t = time.perf_counter() - t0
        t0 = time.perf_counter()
        r = run_agent("GR-AM", s, 0, budget=args.budget, record_actions=False)
        plan_t = time.perf_counter() - t0
        frac = vis.traced_fraction(s.terrain, s.observer_point)
        if n < 3601 or args.full_3601:
            t0 = time.perf_counter()
            full = vis.compute_visibility(s.terrain, s.observer_point)
            full_t[n] = time.perf_counter() - t0
            L = s.lazy_visibility
            m = ~np.isnan(L)
            assert np.array_equal(L[m], full[m]), "lazy raster differs from the full one"
            note = "  "
        else:
            full_t[n] = full_t[2049] * (3601 / 2049) ** 3
            note = " *"
        print(
            f"{n:>5}^2 {full_t[n]:>13.1f}{note} {first_t:>10.2f} {plan_t:>8.1f} "
            f"{100 * frac:>6.2f}% {full_t[n] / first_t:>16.0f}x   (GR-AM best total "
            f"{r.best_total:.4g}, feasible {r.best_cost.feasible})"
        )
    print("* extrapolated as O(N^3) from 2049^2 (--full-3601 measures it)")


if __name__ == "__main__":
    main()
