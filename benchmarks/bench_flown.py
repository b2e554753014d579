"""Honest feasibility: are the paths eval.py calls feasible safe as flown?

Runs agents as ``eval.py`` does (``experiments.runs.evaluation.run_job``: the
agent's own ``solve``, no planner repair) on the shipped test set (five
generated scenarios and Christmas Island) and re-samples every returned
curve densely with an implementation of its own, written from the
definitions and sharing no code with the project: scipy's ``BSpline`` on the
clamped uniform knots, bilinear ground, the 3 x 3 clearance test at every
dense sample and the threats, at a mean spacing of an eighth of a cell.  A
path survives when, at every dense sample, it is above the ground, its
clearance test holds within 2 % of ``d_min`` and ``d_max`` within that too,
and no threat is entered by more than 1 % of its radius.

Prints, per agent: the feasible rate; the share of the feasible paths that
survive; the certified rate (the flown check of SPEC §4) and whether every
certified path survives; the deepest threat intrusion and the least height
above ground seen.  Targets (issue 20): feasible >= 95 %, survive >= 95 %
of the feasible, every certified path survives.

Run: ``.venv/bin/python benchmarks/bench_flown.py --agents GR-AM,PPO,CMA-ES
--seeds 10 --budget 20000`` (``--jobs`` worker processes).
"""

from __future__ import annotations

import argparse
import math
import time
import warnings

import numpy as np
from scipy.interpolate import BSpline

import uavpath_env as ue
from experiments.runs.evaluation import run_jobs


def dense_curve(P: np.ndarray, count: int) -> np.ndarray:
    """The clamped uniform B-spline of ``P`` at ``count`` parameters evenly spaced."""
    n = len(P)
    k = min(3, n - 1)
    t = [0.0] * (k + 1) + [i / (n - k) for i in range(1, n - k)] + [1.0] * (k + 1)
    return BSpline(np.asarray(t), P, k)(np.linspace(0.0, 1.0, count))


def ground(H: np.ndarray, cell: float, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    ny, nx = H.shape
    gx, gy = np.clip(x / cell, 0, nx - 1.0), np.clip(y / cell, 0, ny - 1.0)
    i = np.minimum(np.floor(gx).astype(int), nx - 2)
    j = np.minimum(np.floor(gy).astype(int), ny - 2)
    fx, fy = gx - i, gy - j
    return (H[j, i] * (1 - fx) + H[j, i + 1] * fx) * (1 - fy) + (
        H[j + 1, i] * (1 - fx) + H[j + 1, i + 1] * fx
    ) * fy


def survives(s: ue.Scenario, P: np.ndarray) -> tuple[bool, float, float]:
    """Whether ``P`` keeps C1, C2, C4 at a dense sampling; the deepest intrusion, least height."""
    H = np.asarray(s.terrain.heights, float)
    cell = float(s.terrain.cell_size)
    rough = dense_curve(P, 400)
    L = float(np.linalg.norm(np.diff(rough, axis=0), axis=1).sum())
    C = dense_curve(P, max(4000, int(math.ceil(8 * L / cell)) + 1))
    x, y, z = C.T
    d = z - ground(H, cell, x, y)
    ny, nx = H.shape
    a0, b0 = np.rint(x / cell).astype(int), np.rint(y / cell).astype(int)
    smin = np.full(len(C), np.inf)
    for db in (-1, 0, 1):
        for da in (-1, 0, 1):
            a, b = a0 + da, b0 + db
            ok = (a >= 0) & (a < nx) & (b >= 0) & (b < ny)
            hq = H[np.clip(b, 0, ny - 1), np.clip(a, 0, nx - 1)]
            dist = np.sqrt((x - a * cell) ** 2 + (y - b * cell) ** 2 + (z - hq) ** 2)
            smin = np.where(ok, np.minimum(smin, np.where(z >= hq, dist, -dist)), smin)
    depth, rel = 0.0, 0.0
    for th in s.threats:
        cx, cy, cz = th.centre
        if th.shape == "cylinder":
            dist = np.hypot(x - cx, y - cy)
        else:
            dist = np.sqrt((x - cx) ** 2 + (y - cy) ** 2 + (z - cz) ** 2)
        depth = max(depth, float((th.radius - dist).max()))
        rel = max(rel, float(((th.radius - dist) / th.radius).max()))
    tol = 0.02 * s.d_min
    good = (
        d.min() > 0
        and bool((d >= s.d_min - tol).all())
        and bool((d <= s.d_max + tol).all())
        and bool((smin >= s.d_min - tol).all())
        and rel <= 0.01
    )
    return bool(good), depth, float(d.min())


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--agents", default="GR-AM,PPO,CMA-ES")
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--budget", type=int, default=20_000)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--scenarios", default=str(ue.data_path("scenarios", "test.yaml")))
    args = ap.parse_args(argv)
    warnings.simplefilter("ignore", UserWarning)
    S = ue.load_scenario_set(args.scenarios)
    agents = [a.strip() for a in args.agents.split(",") if a.strip()]
    opts = {"budget": args.budget, "budget_mode": "evaluations", "n_control_points": "auto"}
    jobs = [
        (a, args.scenarios, s.name, seed, opts)
        for a in agents
        for s in S
        for seed in range(args.seeds)
    ]
    t0 = time.perf_counter()
    res = run_jobs(jobs, args.jobs, progress=True, desc="flown")
    wall = time.perf_counter() - t0
    print(
        f"eval.py runs (agent.solve, no repair) on {args.scenarios.split('/')[-1]}: "
        f"{len(S)} scenarios x {args.seeds} seeds, {args.budget:,} evaluations; "
        f"dense re-sampling at cell / 8 (tolerance 2 % of d_min, 1 % of the radius); "
        f"{wall:.0f} s on {args.jobs} processes"
    )
    by = {s.name: s for s in S}
    for a in agents:
        rows = [(job, r) for job, r in zip(jobs, res) if job[0] == a]
        n = len(rows)
        feas = ok = cert = cert_ok = 0
        deepest, lowest = 0.0, math.inf
        per: dict[str, list[int]] = {}
        for job, (row, _trace, pts) in rows:
            s = by[job[2]]
            good, depth, dmin = survives(s, np.asarray(pts))
            f, c = bool(row["feasible"]), bool(row["certified"])
            feas += f
            cert += c
            if f:
                ok += good
                deepest, lowest = max(deepest, depth), min(lowest, dmin)
            cert_ok += c and good
            per.setdefault(job[2], [0, 0, 0])
            per[job[2]][0] += f
            per[job[2]][1] += f and good
            per[job[2]][2] += c
        print(
            f"  {a:8s} feasible {feas}/{n} ({100 * feas / n:.0f} %, target 95 %); "
            f"of those, survive {ok}/{feas} ({100 * ok / max(feas, 1):.0f} %, target 95 %); "
            f"certified {cert}/{n}, of which survive {cert_ok}/{cert} (target all); "
            f"deepest threat intrusion {deepest:.3f} m, least height above ground {lowest:.2f} m"
        )
        print(
            "           per scenario (feasible / survive / certified): "
            + "; ".join(f"{k} {v[0]}/{v[1]}/{v[2]}" for k, v in per.items())
        )


if __name__ == "__main__":
    main()
