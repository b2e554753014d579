"""Whole plans on real-size DEMs (issue 22): `uavpath plan` on a 3601^2 tile, and Christmas cold.

1. A 3601^2 tile (synthetic, georeferenced: UTM 33N, 30 m, LZW tiled
   GeoTIFF; diamond-square relief of 900 m), a line-of-sight mission
   (w6 = 0.05), the observer at the source, the route from 5 % to 95 % of
   the diagonal: ``uavpath plan`` with its default agent and budget, seed 0,
   the compiled kernels cached, the visibility cache empty.  Prints the wall
   time and the peak memory (max RSS) of the command.  With --compare, the
   same plan again with the fully traced raster in the cache (tracing it takes
   ~7 min at 3601^2 on 2 cores) and whether the two paths are equal, bit for bit.
2. Christmas Island: ``uavpath plan`` with a cold visibility cache and with
   the full raster cached (warm), and the difference.

    python benchmarks/bench_plan_dem.py [--size 3601] [--compare]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import tifffile
import yaml

ROOT = Path(__file__).resolve().parents[1]
CHRISTMAS = ROOT / "uavpath_env" / "data" / "scenarios" / "christmas.yaml"


def write_tile(folder: Path, n: int) -> Path:
    import uavpath_env as ue

    t = ue.Terrain.diamond_square(n, 0.55, 900.0, seed=11, cell_size=30.0)
    tags = [
        (33550, "d", 3, (30.0, 30.0, 0.0)),
        (33922, "d", 6, (0.0, 0.0, 0.0, 500000.0, 4100000.0, 0.0)),
        (34735, "H", 16, (1, 1, 0, 3, 1024, 0, 1, 1, 3072, 0, 1, 32633, 3076, 0, 1, 9001)),
    ]
    tif = folder / "tile.tif"
    tifffile.imwrite(
        tif,
        t.heights.astype(np.float32),
        tile=(256, 256),
        compression="lzw",
        predictor=3,
        extratags=tags,
    )
    span = (n - 1) * 30.0
    src = [0.05 * span, 0.05 * span]
    scen = {
        "name": f"tile-{n}",
        "terrain": {"file": tif.name},
        "source": {"xy": src, "clearance": 150.0},
        "destination": {"xy": [0.95 * span, 0.95 * span], "clearance": 150.0},
        "observer": {"xy": src, "clearance": 150.0},
        "d_min": 100.0,
        "d_max": 400.0,
        "weights": [0.2, 0.2, 0.2, 0.2, 0.15, 0.05],
        "n_max": "auto",
    }
    f = folder / "tile.yaml"
    f.write_text(yaml.safe_dump(scen), encoding="utf-8")
    return f


def plan(scenario: Path, out: Path, cache: Path, *extra: str) -> tuple[float, float, int]:
    """Wall seconds, peak RSS (MiB) and exit code of one `uavpath plan` process."""
    env = {**os.environ, "UAVPATH_CACHE": str(cache)}
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    t0 = time.perf_counter()
    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "experiments.runs.app",
            "plan",
            str(scenario),
            "--out",
            str(out),
            "--no-progress",
            *extra,
        ],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
    )
    wall = time.perf_counter() - t0
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    if p.returncode not in (0, 3):
        print(p.stderr[-2000:], file=sys.stderr)
    return wall, max(peak, before) / 1024.0, p.returncode


def fill_cache(scenario: Path, cache: Path) -> float:
    """Trace the full raster of ``scenario`` into ``cache`` (a separate process); seconds."""
    code = (
        "import sys, warnings; warnings.simplefilter('ignore'); import uavpath_env as ue; "
        "s = ue.load_scenario_set(sys.argv[1])[0]; s.visibility"
    )
    t0 = time.perf_counter()
    subprocess.run(
        [sys.executable, "-c", code, str(scenario)],
        cwd=ROOT,
        check=True,
        env={**os.environ, "UAVPATH_CACHE": str(cache)},
    )
    return time.perf_counter() - t0


def points(out: Path) -> np.ndarray:
    return np.array(json.loads((out / "path.json").read_text())["control_points"])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=3601)
    ap.add_argument("--compare", action="store_true", help="also plan with the full raster")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        warm_up = plan(CHRISTMAS, d / "warm-up", d / "c0", "--budget", "200")  # compile, cache
        print(f"(warm-up plan, kernels compiled and cached: {warm_up[0]:.1f} s)")
        f = write_tile(d, args.size)
        wall, peak, rc = plan(f, d / "lazy", d / "cache-empty")
        print(
            f"uavpath plan, {args.size}^2 tile, line of sight, default agent and budget: "
            f"{wall:.1f} s, peak {peak:,.0f} MiB, exit {rc} (target: <= 60 s, <= 2 GB)"
        )
        if args.compare:
            fill = fill_cache(f, d / "cache-full")
            wall2, peak2, rc2 = plan(f, d / "full", d / "cache-full")
            same = np.array_equal(points(d / "lazy"), points(d / "full"))
            print(
                f"  with the full raster cached (traced in {fill:.0f} s): {wall2:.1f} s, "
                f"peak {peak2:,.0f} MiB; same path bit for bit: {same}"
            )
        cold = plan(CHRISTMAS, d / "christmas-cold", d / "xmas-empty")
        fill = fill_cache(CHRISTMAS, d / "xmas-full")
        warm = plan(CHRISTMAS, d / "christmas-warm", d / "xmas-full")
        same = np.array_equal(points(d / "christmas-cold"), points(d / "christmas-warm"))
        print(
            f"Christmas Island: cold visibility cache {cold[0]:.1f} s, warm (full raster cached, "
            f"traced in {fill:.1f} s) {warm[0]:.1f} s: the cold cache adds "
            f"{cold[0] - warm[0]:+.1f} s (target <= 1 s); same path: {same}"
        )


if __name__ == "__main__":
    main()
