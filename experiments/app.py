"""The ``uavpath`` command: ``plan``, ``view``, ``train`` and ``eval``.

``uavpath plan SCENARIO --out DIR`` plans one flight with the best
non-learned selector of the README's headline at a planning budget
(:data:`DEFAULT_AGENT`, :data:`DEFAULT_BUDGET` evaluations), prints one
summary (feasible or not, which constraints fail where, total, length,
time) and writes ``path.json``, ``waypoints.csv``, ``path.geojson`` (a
georeferenced terrain, with pyproj), ``mission.kml`` and ``mission.plan``
(the same), ``plan.png`` (plan view and clearance profile) and
``view.html`` (an interactive 3-D view).  ``uavpath view path.json``
reopens a plan's files.  ``uavpath train`` and ``uavpath eval`` are
``train.py`` and ``eval.py``.  A bad scenario or path file, or a bad
argument, prints one line and exits 2.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

from experiments.cli import OneLineParser, eval_main, guarded, train_main

__all__ = ["DEFAULT_AGENT", "DEFAULT_BUDGET", "main", "plan_main", "view_main"]

#: The planning agent: the best non-learned selector of the README's headline
#: (feasible rate first, then mean rank), at :data:`DEFAULT_BUDGET` evaluations.
DEFAULT_AGENT = "GR-AM"
#: Cost evaluations of a plan (well under a second a run on the shipped scenarios).
DEFAULT_BUDGET = 20_000


def _plan_parser() -> argparse.ArgumentParser:
    ap = OneLineParser(
        prog="uavpath plan",
        description="Plan a flight on a scenario file and "
        "write its path, waypoints, exports, a picture and a 3-D view.",
    )
    ap.add_argument("scenario_file", help="a scenario or scenario-set file (YAML or JSON)")
    ap.add_argument(
        "--scenario", default=None, help="the scenario's name in a set (default: the first)"
    )
    ap.add_argument(
        "--agent",
        default=DEFAULT_AGENT,
        help=f"planning agent (default "
        f"{DEFAULT_AGENT}, the best non-learned selector of the headline; any "
        "eval.py agent name: SCF-IE, GA, REF-GA, PPO, ...)",
    )
    ap.add_argument(
        "--budget",
        type=int,
        default=DEFAULT_BUDGET,
        help=f"cost evaluations (default {DEFAULT_BUDGET:,})",
    )
    ap.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    ap.add_argument(
        "--altitude",
        choices=["terrain", "amsl"],
        default="terrain",
        help="KML / QGroundControl altitudes above the terrain or mean sea level",
    )
    ap.add_argument("--out", required=True, help="output folder (created)")
    ap.add_argument("--no-progress", action="store_true", help="no progress bar")
    return ap


def _make_agent(name: str) -> Any:
    from agents.registry import make_agent

    if name.upper() == "PPO" or name.upper().startswith("PPO:"):
        from agents.ppo import PPOSelector

        return PPOSelector(None if ":" not in name else name.split(":", 1)[1])
    return make_agent(name)


def _solve(agent: Any, scenario: Any, seed: int, budget: int, progress: bool) -> Any:
    """One run with a progress bar over the evaluations spent."""
    from tqdm.auto import tqdm

    from agents.base import Selector
    from agents.runner import run_agent

    with tqdm(
        total=budget,
        unit="eval",
        desc=f"plan {agent.name}",
        disable=not progress,
        dynamic_ncols=True,
        file=sys.stderr,
    ) as bar:
        if isinstance(agent, Selector):

            def step(info: dict[str, Any]) -> None:
                bar.update(int(info["evaluations"]) - bar.n)

            return run_agent(
                agent,
                scenario,
                seed,
                budget=budget,
                max_steps=20 * budget,
                record_actions=False,
                on_step=step,
            )
        r = agent.solve(scenario, seed, budget=budget)
        bar.update(budget - bar.n)
        return r


def summary(result: Any, detail: Any, wall: float, files: Any) -> list[str]:
    """The lines ``uavpath plan`` prints: feasibility and what fails where, cost, length, time."""
    from uavpath_env.export import describe_violations

    c = detail.cost
    lines = [
        f"{result.agent} on {result.scenario}, seed {result.seed}: "
        f"{'FEASIBLE' if c.feasible else 'INFEASIBLE'} after {result.evaluations:,} "
        f"evaluations ({wall:.2f} s)"
    ]
    if c.feasible and result.evals_to_feasible is not None:
        lines.append(f"  first feasible after {result.evals_to_feasible:,} evaluations")
    for v in describe_violations(detail):
        lines.append(f"  fails {v['text']}")
    flown = files.flown
    if flown is not None:
        if flown.certified:
            lines.append(f"  flown check: {flown.describe()}")
        else:
            lines.append(
                f"  WARNING: {'feasible in the model but ' if c.feasible else ''}"
                f"flown check {flown.describe()}"
            )
    lines.append(
        f"  total {c.total:.6g}  (objective J {c.objective:.6g}, violation V "
        f"{c.violation:.6g});  length {c.raw[4]:.1f} m, {int(c.raw[5])} of "
        f"{len(detail.model_index)} model samples hidden from the observer"
    )
    for key, why in files.skipped.items():
        lines.append(f"  no {key}: {why}")
    lines.append(
        "  wrote "
        + ", ".join(sorted(p.name for p in files.written.values()))
        + ", plan.png, view.html"
    )
    return lines


@guarded
def plan_main(argv: list[str]) -> int:
    """Plan a flight: ``uavpath plan SCENARIO --out DIR``."""
    from uavpath_env.export import write_plan
    from uavpath_env.render import scenario_overview
    from uavpath_env.scenario import Scenario
    from uavpath_env.view3d import view_html

    args = _plan_parser().parse_args(argv)
    if args.budget <= 0:
        raise ValueError(f"--budget must be a positive number of evaluations, got {args.budget}")
    if args.seed < 0:
        raise ValueError(f"--seed must be a non-negative integer, got {args.seed}")
    scen = Scenario.from_file(args.scenario_file, name=args.scenario)
    agent = _make_agent(args.agent)
    t0 = time.perf_counter()
    r = _solve(agent, scen, args.seed, args.budget, not args.no_progress)
    wall = time.perf_counter() - t0
    files = write_plan(
        args.out,
        scen,
        r.best_points,
        agent=r.agent,
        seed=args.seed,
        budget=args.budget,
        altitude=args.altitude,
        extra={
            "wall_seconds": wall,
            "evals_to_feasible": r.evals_to_feasible,
            "command": ["uavpath", "plan", *argv],
        },
    )
    out = Path(args.out)
    detail = files.detail
    assert detail is not None  # write_plan always evaluates the path
    scenario_overview(scen, r.best_points, out / "plan.png")
    view_html(
        scen,
        {r.agent: r.best_points},
        path=out / "view.html",
        details={r.agent: detail},
        title=f"{scen.name}: {r.agent}, seed {args.seed}",
    )
    print("\n".join(summary(r, detail, wall, files)))
    return 0


@guarded
def view_main(argv: list[str]) -> int:
    """Reopen a plan: ``uavpath view path.json [--out DIR]`` rewrites its view and picture."""
    from uavpath_env.export import read_path_json
    from uavpath_env.render import scenario_overview
    from uavpath_env.view3d import view_html

    ap = OneLineParser(
        prog="uavpath view", description="Rebuild a plan's 3-D view and picture from its path.json."
    )
    ap.add_argument("path_json", help="a path.json written by uavpath plan")
    ap.add_argument(
        "--out", default=None, help="folder for view.html and plan.png (default: beside path.json)"
    )
    args = ap.parse_args(argv)
    scen, P, cost = read_path_json(args.path_json)
    if scen is None:
        raise ValueError(f"{args.path_json}: holds no scenario to draw the path on")
    out = Path(args.out) if args.out else Path(args.path_json).resolve().parent
    out.mkdir(parents=True, exist_ok=True)
    view = view_html(scen, {"path": P}, path=out / "view.html", title=scen.name)
    scenario_overview(scen, P, out / "plan.png")
    state = "feasible" if cost.get("feasible") else "infeasible"
    print(
        f"{scen.name}: {state}, total {cost.get('total')}; wrote {out / 'view.html'} "
        f"({len(view) / 1e6:.1f} MB) and {out / 'plan.png'}"
    )
    return 0


COMMANDS = {"plan": plan_main, "view": view_main, "train": train_main, "eval": eval_main}


def main(argv: list[str] | None = None) -> int:
    """``uavpath COMMAND ...``: dispatch to :data:`COMMANDS`."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help"):
        print("usage: uavpath {plan,view,train,eval} ...\n\n" + __doc__.split("\n\n")[1])
        return 0 if argv else 2
    cmd, rest = argv[0], argv[1:]
    if cmd not in COMMANDS:
        print(f"uavpath: unknown command {cmd!r}; valid: {sorted(COMMANDS)}", file=sys.stderr)
        return 2
    return int(COMMANDS[cmd](rest) or 0)


if __name__ == "__main__":
    raise SystemExit(main())
