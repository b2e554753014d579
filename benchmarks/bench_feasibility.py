"""How often the search returns a feasible path (SPEC §4), and what each change buys.

Run from the repository root::

    .venv/bin/python benchmarks/bench_feasibility.py --pre-change    # all of it (~15 min)
    .venv/bin/python benchmarks/bench_feasibility.py --budgets 1000  # one budget

Prints, on the shipped test set (10 seeds):

1. for every non-learned agent (the paper's 21 combinations, the 12 FIXED
   baselines, both GAs) at each budget, the feasible rate and the mean rank
   of the final totals over (scenario, seed) blocks; "the best non-learned
   selector" is the one with the highest feasible rate, ties broken by mean
   rank (issue 9's definition);
2. an ablation for the env-based selectors at 1,000 evaluations: the paper's
   cost and operators (``constraints="weighted"``, the pre-change search,
   feasibility by the new definition), the feasibility-first total alone
   (``feasible_moves=False, feasible_start=False, search_margins=False``),
   plus the feasible placement of new points, plus the repaired initial
   path, plus the search's own margins (the default), with the certified
   rate (SPEC §4's flown check) beside the feasible rate;
3. the planted-solution check: scenarios built around a terrain-following
   path known to be feasible (threats placed off it, endpoints mid-band),
   the best selector at 20,000 evaluations, 10 seeds.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np
import pandas as pd

import uavpath_env as ue
from agents.registry import CLASSIC_AGENTS, FIXED_AGENTS
from experiments.report.stats import block_ranks
from experiments.runs.evaluation import EvalConfig, evaluate
from experiments.runs.pool import run_many

_NO_MARGINS = {"search_margins": False}
ABLATION = (
    ("paper: weighted cost and operators", "weighted", {}),
    (
        "feasibility-first total only",
        "",
        {"feasible_moves": False, "feasible_start": False, **_NO_MARGINS},
    ),
    ("+ new points in the feasible region", "", {"feasible_start": False, **_NO_MARGINS}),
    ("+ repaired initial path", "", dict(_NO_MARGINS)),
    ("+ search margins (default)", "", {}),
)


def ranked(df: pd.DataFrame) -> pd.DataFrame:
    """Feasible rate and mean rank (over scenario x seed blocks) per agent, best first."""
    df = df.assign(rank=block_ranks(df))
    g = df.groupby("agent")
    out = pd.DataFrame(
        {
            "feasible": g["feasible"].mean(),
            "certified": g["certified"].mean(),
            "mean_rank": g["rank"].mean(),
            "runs": g.size(),
        }
    )
    for q in range(1, 5):
        out[f"C{q}"] = g[f"f{q}"].apply(lambda v: float((v > 0).mean()))
    return out.sort_values(["feasible", "mean_rank"], ascending=[False, True])


def agents_table(
    budget: int, seeds: int, jobs: int, out: str, constraints: str = ""
) -> pd.DataFrame:
    cfg = EvalConfig(
        agents=["classic", "fixed", "ga"],
        seeds=seeds,
        budget=budget,
        n_jobs=jobs,
        out=out,
        progress=True,
        report=False,
        constraints=constraints,
    )
    t0 = time.perf_counter()
    df = evaluate(cfg, command=["bench_feasibility"]).results
    mode = constraints or "feasibility_first (default)"
    print(
        f"\n== test set, {budget:,} evaluations, {seeds} seeds, constraints={mode}: "
        f"{len(df)} runs in {time.perf_counter() - t0:.0f} s"
    )
    tab = ranked(df)
    print(tab.to_string(float_format=lambda v: f"{v:.3f}"))
    best = tab.index[0]
    print(
        f"best non-learned agent: {best}, feasible in {tab.loc[best, 'feasible']:.1%} of "
        f"its runs (mean rank {tab.loc[best, 'mean_rank']:.2f})"
    )
    return tab


def ablation(seeds: int, jobs: int, budget: int = 1000) -> None:
    test = ue.load_scenario_set(ue.data_path("scenarios", "test.yaml"))
    agents = list(CLASSIC_AGENTS) + list(FIXED_AGENTS)
    rows = []
    for label, constraints, opts in ABLATION:
        scen = [s.with_(constraints=constraints) if constraints else s for s in test]
        by_name = {s.name: s for s in scen}
        jobs_ = [(a, s, seed) for a in agents for s in scen for seed in range(seeds)]
        res = run_many(
            jobs_,
            n_jobs=jobs,
            progress=False,
            budget=budget,
            max_steps=20 * budget,
            record_actions=False,
            env_options=opts,
        )
        df = pd.DataFrame(
            [
                {
                    "agent": r.agent,
                    "scenario": r.scenario,
                    "seed": r.seed,
                    "feasible": r.best_cost.feasible,
                    "certified": ue.CostModel(by_name[r.scenario])
                    .flown_check(r.best_points)
                    .certified,
                    "to_feasible": np.nan if r.evals_to_feasible is None else r.evals_to_feasible,
                }
                for r in res
            ]
        )
        classic = df[df["agent"].isin(CLASSIC_AGENTS)]
        fixed = df[~df["agent"].isin(CLASSIC_AGENTS)]
        by = classic.groupby("agent")["feasible"].mean()
        rows.append(
            {
                "search": label,
                "21 classic": f"{classic['feasible'].mean():.1%}",
                "(certified)": f"{classic['certified'].mean():.1%}",
                "worst of 21": f"{by.min():.1%}",
                "12 FIXED": f"{fixed['feasible'].mean():.1%}",
                "(certified) ": f"{fixed['certified'].mean():.1%}",
                "GR-AM": f"{by['GR-AM']:.1%}",
                "median evals to feasible (21)": classic["to_feasible"].median(),
                "(12 FIXED)": fixed["to_feasible"].median(),
            }
        )
    print(
        f"\n== ablation: the 21 classic and 12 FIXED agents on the test set, {budget:,} "
        f"evaluations, {seeds} seeds (feasible rate of the returned path; evaluations until "
        "the best path was first feasible, over the runs that got there)"
    )
    print(pd.DataFrame(rows).to_string(index=False))


def planted_scenario(seed: int) -> tuple[ue.Scenario, np.ndarray]:
    """A rough terrain, a terrain-following path at mid-band, threats placed off it.

    Returns the scenario and the planted path's control points, which are feasible
    (checked): the search has at least one feasible answer to find.
    """
    rng = np.random.default_rng(10_000 + seed)
    t = ue.Terrain.diamond_square(96, roughness=0.5, max_height=40.0, seed=int(rng.integers(2**31)))
    d_min, d_max = 5.0, 40.0
    src_xy = np.array([8.0, 8.0 + rng.uniform(0, 20)])
    dst_xy = np.array([87.0, 87.0 - rng.uniform(0, 20)])
    mid = 0.5 * (d_min + d_max)
    # a gently curved route through three interior points, each at mid-band
    k = np.linspace(0.0, 1.0, 5)
    bend = rng.uniform(-15.0, 15.0)
    perp = np.array([-(dst_xy - src_xy)[1], (dst_xy - src_xy)[0]])
    perp /= np.linalg.norm(perp)
    xy = src_xy + k[:, None] * (dst_xy - src_xy) + (np.sin(np.pi * k) * bend)[:, None] * perp
    z = np.array([float(t.height(x, y)) for x, y in xy]) + mid
    P = np.column_stack([xy, z])
    base = ue.Scenario(
        terrain=t, source=P[0], destination=P[-1], name=f"planted-{seed}", d_max=d_max
    )
    samples = ue.curve(P, base.n_samples)
    # threats: two cylinders and a sphere beside the route, at least 2 radii off every sample
    threats: list[ue.Threat] = []
    while len(threats) < 3:
        c = rng.uniform(10.0, 86.0, 2)
        r = rng.uniform(6.0, 12.0)
        if np.min(np.hypot(*(samples[:, :2] - c).T)) < 1.5 * r:
            continue
        shape = "sphere" if len(threats) == 2 else "cylinder"
        threats.append(
            ue.Threat(centre=(c[0], c[1], mid + float(t.height(*c))), radius=r, shape=shape)
        )
    s = base.with_(threats=threats)
    return s, P


def planted(seeds: int, jobs: int, agent: str, budget: int = 20_000) -> None:
    scen = []
    for seed in range(seeds):
        s, P = planted_scenario(seed)
        c = ue.CostModel(s).evaluate(P)
        if not c.feasible:  # the construction failed its own check: try the next layout
            continue
        scen.append(s)
    res = run_many(
        [(agent, s, seed) for seed, s in enumerate(scen)],
        n_jobs=jobs,
        progress=False,
        budget=budget,
        max_steps=20 * budget,
        record_actions=False,
    )
    ok = sum(r.best_cost.feasible for r in res)
    cert = sum(ue.CostModel(s).flown_check(r.best_points).certified for s, r in zip(scen, res))
    print(
        f"\n== planted solutions: {len(scen)} scenarios with a known feasible path; {agent} at "
        f"{budget:,} evaluations found a feasible path in {ok} of {len(res)} "
        f"(target: >= 9 of 10), certified in {cert}"
    )


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--budgets", default="1000,20000")
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--out", default="reports/bench_feasibility")
    ap.add_argument("--skip-ablation", action="store_true")
    ap.add_argument("--skip-planted", action="store_true")
    ap.add_argument(
        "--pre-change",
        action="store_true",
        help="also the paper's weighted cost and operators at 1,000 evaluations "
        "(the search before feasibility first; feasibility as now defined)",
    )
    args = ap.parse_args(argv)
    best = "GR-AM"
    if args.pre_change:
        agents_table(1000, args.seeds, args.jobs, f"{args.out}/agents-weighted", "weighted")
    for b in (int(v) for v in args.budgets.split(",") if v):
        tab = agents_table(b, args.seeds, args.jobs, f"{args.out}/agents-{b}")
        if b >= 20_000:
            best = str(tab.index[0])
    if not args.skip_ablation:
        ablation(args.seeds, args.jobs)
    if not args.skip_planted:
        planted(args.seeds, args.jobs, best)


if __name__ == "__main__":
    main()
