"""Throughput of the cost model against a straightforward vectorised numpy version.

Measures, in one run and on one core (numba kernels are single-threaded;
the numpy baseline runs with one BLAS thread):

- ``evaluate``: one path per call (7 control points, 50 samples, one
  threat, w6 > 0);
- ``evaluate_batch``: 2,000 paths per call;

in the paper's ``weighted`` model next to ``numpy_cost`` below, a direct
vectorised transcription of SPEC §4 for that model, which also checks that
both agree; and in the default ``feasibility_first`` (C1, C2, C4 at the
constraint samples, a cell apart along the curve), with the mean number of
constraint samples ``M`` beside it.  ``bench_constraints.py`` compares the two
modes at an equal sample count.

Run: ``make bench`` or ``.venv/bin/python benchmarks/bench_cost.py``.
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import uavpath_env as ue  # noqa: E402
from uavpath_env.model.datasets import default_scenario  # noqa: E402
from uavpath_env.model.paths import design_matrix  # noqa: E402


def _bilinear(H: np.ndarray, cell: float, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    ny, nx = H.shape
    fx = np.clip(x / cell, 0, nx - 1)
    fy = np.clip(y / cell, 0, ny - 1)
    i0 = np.minimum(np.floor(fx).astype(int), nx - 2)
    j0 = np.minimum(np.floor(fy).astype(int), ny - 2)
    tx, ty = fx - i0, fy - j0
    return (
        (1 - tx) * (1 - ty) * H[j0, i0]
        + tx * (1 - ty) * H[j0, i0 + 1]
        + (1 - tx) * ty * H[j0 + 1, i0]
        + tx * ty * H[j0 + 1, i0 + 1]
    )


def numpy_cost(s: ue.Scenario, Ps: np.ndarray, V: np.ndarray | None) -> np.ndarray:
    """Totals of paths ``Ps`` (N, n, 3), vectorised over paths and samples."""
    H, cell = s.terrain.heights, s.terrain.cell_size
    ny, nx = H.shape
    m = s.n_samples
    B = design_matrix(Ps.shape[1], m)
    C = np.einsum("mn,knd->kmd", B, Ps)  # (N, m, 3)
    x, y, z = C[..., 0], C[..., 1], C[..., 2]
    d = z - _bilinear(H, cell, x, y)
    f1 = (d <= 0).sum(1)
    ri, rj = np.rint(x / cell).astype(int), np.rint(y / cell).astype(int)
    off = np.array([-1, 0, 1])
    a = ri[..., None, None] + off[None, None, None, :]  # (N, m, 1, 3)
    b = rj[..., None, None] + off[None, None, :, None]  # (N, m, 3, 1)
    a, b = np.broadcast_arrays(a, b)
    ok = (a >= 0) & (a < nx) & (b >= 0) & (b < ny)
    hq = H[np.clip(b, 0, ny - 1), np.clip(a, 0, nx - 1)]
    dist = np.sqrt(
        (x[..., None, None] - a * cell) ** 2
        + (y[..., None, None] - b * cell) ** 2
        + (z[..., None, None] - hq) ** 2
    )
    sgn = np.where(z[..., None, None] >= hq, dist, -dist)
    p21 = np.where(ok, np.maximum(0, (s.d_min - sgn) / s.d_min), 0).max(axis=(2, 3))
    p22 = np.maximum(0, (d - s.d_max) / s.d_max)
    u, v = C[:, :-2] - C[:, 1:-1], C[:, 2:] - C[:, 1:-1]
    nu, nv = np.linalg.norm(u, axis=2), np.linalg.norm(v, axis=2)
    with np.errstate(invalid="ignore", divide="ignore"):
        cos = np.clip((u * v).sum(2) / (nu * nv), -1, 1)
    theta = np.where((nu == 0) | (nv == 0), 180.0, np.degrees(np.arccos(cos)))
    p3 = np.maximum(0, (s.theta_min - theta) / s.theta_min)
    p4 = np.zeros_like(d)
    for th in s.threats:
        c = np.asarray(th.centre)
        if th.shape == "cylinder":
            dd = np.hypot(x - c[0], y - c[1])
        else:
            dd = np.linalg.norm(C - c, axis=2)
        p4 += np.maximum(0, (th.radius - dd) / th.radius)
    f5 = np.linalg.norm(np.diff(C, axis=1), axis=2).sum(1)
    hidden = (z < _bilinear(V, cell, x, y)).sum(1) if V is not None else np.zeros(len(Ps))
    n = np.stack(
        [
            f1 / m,
            np.minimum(1, p21 + p22).mean(1),
            p3.sum(1) / (m - 2),
            np.minimum(1, p4).mean(1),
            np.maximum(0, 1 - s.straight_length / f5),
            hidden / m,
        ],
        axis=1,
    )
    w = np.asarray(s.weights)
    if getattr(s, "constraints", "weighted") == "weighted":
        return n @ w
    # feasibility first (SPEC §4): J if f1 = f2 = f3 = f4 = 0, else J_max + 1 + V
    feasible = (f1 == 0) & ((p21 + p22).max(1) == 0) & (p3.sum(1) == 0) & (p4.sum(1) == 0)
    return np.where(feasible, n[:, 4:] @ w[4:], w[4] + w[5] + 1.0 + n[:, :4] @ w[:4])


def _rate(fn, n_items: int, min_time: float) -> float:
    """Items per second of ``fn`` (best of repeated timed blocks)."""
    fn()
    best = 0.0
    t_end = time.perf_counter() + min_time
    while True:
        t0 = time.perf_counter()
        fn()
        dt = time.perf_counter() - t0
        best = max(best, n_items / dt)
        if time.perf_counter() > t_end:
            return best


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=2.0, help="time per measurement")
    ap.add_argument("--batch", type=int, default=2000, help="paths per batch call")
    args = ap.parse_args(argv)
    rng = np.random.default_rng(0)
    s = default_scenario()
    s = s.with_(weights=ue.WEIGHT_PRESETS["line_of_sight"])  # w6 > 0, one threat
    model = ue.CostModel(s)
    V = s.visibility
    # the paper's random initial paths (the same draws and points in every version of
    # this benchmark, so that figures of two commits compare the same work)
    gen = s.with_(constraints="weighted")
    P = ue.initial_path(gen, 7, rng)
    Ps = np.stack([ue.initial_path(gen, 7, rng) for _ in range(args.batch)])
    mw = ue.CostModel(gen)
    ref = numpy_cost(gen, Ps, V)
    got = mw.evaluate_batch(Ps).total
    err = float(np.max(np.abs(ref - got)))
    assert err < 1e-9, f"numpy and kernel disagree by {err}"

    loop = 2000
    one_w = _rate(lambda: [mw.evaluate(P) for _ in range(loop)], loop, args.seconds)
    P1 = P[None]
    one_numpy = _rate(lambda: [numpy_cost(gen, P1, V) for _ in range(200)], 200, args.seconds)
    batch_w = _rate(lambda: mw.evaluate_batch(Ps), len(Ps), args.seconds)
    batch_numpy = _rate(lambda: numpy_cost(gen, Ps, V), len(Ps), args.seconds)
    one_kernel = _rate(lambda: [model.evaluate(P) for _ in range(loop)], loop, args.seconds)
    batch = model.evaluate_batch(Ps)
    batch_kernel = _rate(lambda: model.evaluate_batch(Ps), len(Ps), args.seconds)
    mean_M = float(np.mean(batch.constraint_samples))

    print("cost model throughput (7 control points, 50 samples, 1 threat, w6 > 0; one core)")
    print(f"  max |numpy - kernel| (weighted) over {len(Ps)} paths: {err:.1e}")
    print(
        f"  evaluate weighted, one path per call : {one_w:12,.0f} evals/s   "
        f"numpy {one_numpy:10,.0f} evals/s   ratio {one_w / one_numpy:6.1f}x"
    )
    print(
        f"  evaluate_batch weighted ({len(Ps)} paths) : {batch_w:12,.0f} paths/s   "
        f"numpy {batch_numpy:10,.0f} paths/s   ratio {batch_w / batch_numpy:6.1f}x"
    )
    print(
        f"  evaluate, one path per call : {one_kernel:12,.0f} evals/s   "
        f"(feasibility_first, mean M {mean_M:.0f} constraint samples)"
    )
    print(f"  evaluate_batch ({len(Ps)} paths) : {batch_kernel:12,.0f} paths/s")


if __name__ == "__main__":
    main()
