"""The Ray backend against the process pool on the paper's protocol, in one run.

The protocol (as ``benchmarks/bench_env.py``): the 21 classic selector x
acceptance combinations x the 4 benchmark terrains x 30 seeds = 2,520 runs of
1,000 iterations, constraints weighted.  Prints, from one run:

1. the whole protocol with ``backend=processes`` (``--cpus`` workers) and with
   ``backend=ray`` on a local Ray instance of ``--cpus`` CPUs: wall seconds of
   each, Ray's start-up apart (``ray.init`` of the local instance, not in the
   Ray wall time), and Ray's overhead ``(ray - processes) / processes``
   (target: at most 15 %);
2. the batch size of the Ray tasks: one run per task against ``--batch``
   runs per task on a slice of the protocol (``--batch-seeds`` seeds, after
   the protocol, on warm workers, each twice, alternating);
3. whether both backends gave the same rows (all but ``wall_seconds``).

Run: ``.venv/bin/python benchmarks/bench_ray.py`` (``--seeds 5`` for a quick
look).  Without Ray it prints a note and exits 0 (``make bench`` runs it).
"""

from __future__ import annotations

import argparse
import os
import sys
import time

from tqdm.auto import tqdm


def protocol_jobs(seeds: int) -> list[tuple]:
    from agents.registry import CLASSIC_AGENTS
    from uavpath_env.model.datasets import benchmark_scenarios, data_path

    sfile = str(data_path("scenarios", "benchmark.yaml"))
    opts = {
        "budget": 1000,
        "budget_mode": "iterations",
        "n_control_points": "auto",
        "constraints": "weighted",
    }
    return [
        (a, sfile, s.name, seed, opts)
        for a in CLASSIC_AGENTS
        for s in benchmark_scenarios()
        for seed in range(seeds)
    ]


def run_ray(jobs: list[tuple], cpus: int, batch_size: int | None, desc: str) -> tuple[float, list]:
    from experiments.cluster.ray_backend import run_eval_jobs
    from experiments.runs.jobs import job_weight

    bar = tqdm(total=len(jobs), desc=desc, unit="run", dynamic_ncols=True)
    t0 = time.perf_counter()
    res = run_eval_jobs(
        jobs, cpus, weight=job_weight, batch_size=batch_size, on_done=lambda i, r: bar.update(1)
    )
    wall = time.perf_counter() - t0
    bar.close()
    return wall, res


def rows(res: list) -> list[dict]:
    return [{k: v for k, v in r[0].items() if k != "wall_seconds"} for r in res]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=30, help="seeds of the protocol (paper: 30)")
    ap.add_argument("--cpus", type=int, default=2, help="workers / Ray CPUs")
    ap.add_argument("--batch", type=int, default=4, help="runs a task to compare with 1")
    ap.add_argument(
        "--batch-seeds", type=int, default=3, help="seeds of the batch-size comparison (0: skip it)"
    )
    args = ap.parse_args(argv)
    from experiments.cluster.ray_backend import auto_batch_size, ray_available, ray_session

    if not ray_available():
        print("bench_ray: Ray is not installed (pip install -e '.[ray]'); skipped")
        return 0
    from experiments.runs.evaluation import run_jobs

    jobs = protocol_jobs(args.seeds)
    print(
        f"protocol: {len(jobs)} runs (21 classic x 4 benchmark terrains x {args.seeds} "
        f"seeds, 1000 iterations, weighted); {args.cpus} CPUs; {os.cpu_count()} cores here"
    )

    t0 = time.perf_counter()
    res_p = run_jobs(jobs, args.cpus, progress=True, desc="processes")
    wall_p = time.perf_counter() - t0

    t0 = time.perf_counter()
    with ray_session("", num_cpus=args.cpus):
        startup = time.perf_counter() - t0
        # first, on cold workers (as the process pool had): the protocol itself
        wall_r, res_r = run_ray(jobs, args.cpus, None, "ray")
        batch_line = ""
        if args.batch_seeds:  # then, on warm workers, both batch sizes
            small = protocol_jobs(args.batch_seeds)
            walls: dict[int, list[float]] = {1: [], args.batch: []}
            for b in (1, args.batch, 1, args.batch):
                walls[b].append(run_ray(small, args.cpus, b, f"ray, {b} runs/task")[0])
            batch_line = (
                f"batch size ({len(small)} runs, warm workers): 1 run a task "
                f"{' / '.join(f'{w:.1f}' for w in walls[1])} s, {args.batch} runs a "
                f"task {' / '.join(f'{w:.1f}' for w in walls[args.batch])} s"
            )
        t1 = time.perf_counter()
    shutdown = time.perf_counter() - t1
    same = rows(res_p) == rows(res_r)
    over = (wall_r - wall_p) / wall_p
    if batch_line:
        print(batch_line)
    print(f"processes: {wall_p:.1f} s")
    print(
        f"ray:       {wall_r:.1f} s (+ start-up {startup:.1f} s, shutdown {shutdown:.1f} s, "
        f"reported apart); batch {auto_batch_size(len(jobs), args.cpus)} runs a task"
    )
    print(
        f"ray overhead: {100 * over:+.1f} % of the processes wall time "
        f"({100 * (wall_r - wall_p) / wall_r:+.1f} % of Ray's); target <= 15 %: "
        f"{'met' if over <= 0.15 else 'NOT met'}"
    )
    print(f"same rows on both backends (wall_seconds aside): {same}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
