"""Line of sight at real-DEM size: the lazy raster against the full one (issue 22).

For square diamond-square DEMs of 513^2, 1025^2 and 3601^2 nodes at 30 m
(an SRTM 1-arc-second tile is 3601^2), a line-of-sight scenario corner to
corner with the observer in the middle, this prints:

- the time of the full raster (what every first plan waited for before),
  measured at 513^2 and 1025^2 and extrapolated to 3601^2 as O(N^3) from
  1025^2 (the 3601^2 raster is ~9 minutes on 2 cores; --full-3601 measures it);
- the time of a first plan with the lazy raster: the cost model built and
  GR-AM run for --budget evaluations, and the share of nodes it traced;
- that the lazy raster's traced nodes equal the full raster's, bit for bit
  (at 513^2 and 1025^2).

    python benchmarks/bench_visibility.py [--budget 1000] [--full-3601]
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
    ap.add_argument("--budget", type=int, default=1000)
    ap.add_argument("--full-3601", action="store_true", help="also trace the whole 3601^2 raster")
    args = ap.parse_args()
    warm = scenario(65)
    run_agent("GR-AM", warm, 0, budget=50)  # compile the kernels first
    vis.compute_visibility(warm.terrain, warm.observer_point)
    full_t: dict[int, float] = {}
    print(f"{'DEM':>10} {'full raster':>12} {'first plan (lazy)':>18} {'traced':>7} {'ratio':>7}")
    for n in (513, 1025, 3601):
        s = scenario(n)
        t0 = time.perf_counter()
        r = run_agent("GR-AM", s, 0, budget=args.budget, record_actions=False)
        lazy_t = time.perf_counter() - t0
        frac = vis.traced_fraction(s.terrain, s.observer_point)
        if n < 3601 or args.full_3601:
            t0 = time.perf_counter()
            full = vis.compute_visibility(s.terrain, s.observer_point)
            full_t[n] = time.perf_counter() - t0
            L = s.lazy_visibility
            m = ~np.isnan(L)
            assert np.array_equal(L[m], full[m]), "lazy raster differs from the full one"
            note = ""
        else:
            full_t[n] = full_t[1025] * (3601 / 1025) ** 3
            note = " (extrapolated)"
        print(
            f"{n:>5}^2    {full_t[n]:>10.1f} s{note} {lazy_t:>14.1f} s {100 * frac:>6.2f}% "
            f"{full_t[n] / lazy_t:>6.1f}x   best total {r.best_total:.4g}, "
            f"feasible {r.best_cost.feasible}"
        )
    print("ratio: the full raster's time over the lazy first plan's (plan included)")


if __name__ == "__main__":
    main()
