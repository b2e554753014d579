"""A real-size DEM in and out (issue 22): a compressed tiled 3601^2 GeoTIFF loaded, planned, viewed.

Writes a 3601 x 3601 float32 GeoTIFF (30 m, UTM, 256 x 256 tiles, LZW with
the floating-point predictor, as national agencies ship them) to a temporary
folder, then prints the time to load it with ``Terrain.load`` (the file's
size beside it), the peak memory of the load, the time of a first
line-of-sight plan on it (GR-AM, --budget evaluations, the lazy raster),
and the size of the 3-D view page (``view.html``, plotly.js included; the
target is 8 MB).

    python benchmarks/bench_dem.py [--budget 1000]
"""

from __future__ import annotations

import argparse
import tempfile
import time
import tracemalloc
import warnings
from pathlib import Path

import numpy as np
import tifffile

import uavpath_env as ue
from agents import run_agent
from uavpath_env.views.view3d import view_html

N = 3601


def write_tile(path: Path) -> None:
    t = ue.Terrain.diamond_square(N, 0.55, 900.0, seed=11, cell_size=30.0)
    tags = [
        (33550, "d", 3, (30.0, 30.0, 0.0)),  # ModelPixelScale
        (33922, "d", 6, (0.0, 0.0, 0.0, 500000.0, 4100000.0, 0.0)),  # ModelTiepoint
        # GeoKeyDirectory: projected, UTM 33N (EPSG:32633), metres
        (34735, "H", 16, (1, 1, 0, 3, 1024, 0, 1, 1, 3072, 0, 1, 32633, 3076, 0, 1, 9001)),
    ]
    tifffile.imwrite(
        path,
        t.heights.astype(np.float32),
        tile=(256, 256),
        compression="lzw",
        predictor=3,
        extratags=tags,
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budget", type=int, default=1000)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        f = Path(tmp) / "tile.tif"
        write_tile(f)
        tracemalloc.start()
        t0 = time.perf_counter()
        terrain = ue.Terrain.load(f)
        load_s = time.perf_counter() - t0
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        span = (N - 1) * terrain.cell_size
        print(
            f"load: {terrain.ny} x {terrain.nx} at {terrain.cell_size} m, "
            f"{f.stat().st_size / 2**20:.0f} MiB LZW tiled file, {load_s:.1f} s, "
            f"peak {peak / 2**20:.0f} MiB (heights {terrain.heights.nbytes / 2**20:.0f} MiB), "
            f"CRS {terrain.georef.crs if terrain.georef else None}"
        )
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            s = ue.Scenario.from_dict(
                {
                    "name": "tile",
                    "terrain": {"file": str(f)},
                    "source": {"xy": [0.05 * span, 0.07 * span], "clearance": 150.0},
                    "destination": {"xy": [0.93 * span, 0.95 * span], "clearance": 150.0},
                    "observer": {"xy": [0.5 * span, 0.45 * span], "clearance": 30.0},
                    "d_min": 100.0,
                    "d_max": 400.0,
                    "weights": [0.2, 0.1, 0.2, 0.15, 0.2, 0.15],
                    "n_max": "auto",
                }
            )
        t0 = time.perf_counter()
        r = run_agent("GR-AM", s, 0, budget=args.budget, record_actions=False)
        plan_s = time.perf_counter() - t0
        print(
            f"first plan: GR-AM {args.budget} evaluations in {plan_s:.1f} s (kernels compiled "
            f"in this run), best total {r.best_total:.4g}, feasible {r.best_cost.feasible}"
        )
        t0 = time.perf_counter()
        html = view_html(s, {"GR-AM": r.best_points}, path=Path(tmp) / "view.html")
        view_s = time.perf_counter() - t0
        size = len(html.encode("utf-8"))
        print(f"view.html: {size / 2**20:.2f} MiB (target 8 MiB) in {view_s:.1f} s")


if __name__ == "__main__":
    main()
