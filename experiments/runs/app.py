"""The ``uavpath`` command: ``plan``, ``view``, ``train`` and ``eval``.

``uavpath plan SCENARIO --out DIR`` plans one flight with the best
non-learned selector of the README's headline at a planning budget
(:data:`DEFAULT_AGENT`, :data:`DEFAULT_BUDGET` evaluations) and certifies it
(:mod:`experiments.runs.planner`: the flown check of SPEC §4, with a repair and
searches with margins where the first path is not certified), prints one
summary (FEASIBLE only for a certified path, the certificate, what the
planner did, which constraints fail where, total, length, time; exit status
3 and a last line naming the failing constraint and where when no certified
path was found) and writes ``path.json``, ``waypoints.csv``, ``path.geojson`` (a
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

from tqdm.auto import tqdm

from agents.base import Selector
from agents.registry import make_agent
from experiments.runs.cli import OneLineParser, eval_main, guarded, train_main
from experiments.runs.planner import plan_certified
from uavpath_env.export.plan import describe_violations, read_path_json, write_plan
from uavpath_env.model.scenario import Scenario
from uavpath_env.model.validation import MAX_BUDGET, MAX_SEED
from uavpath_env.model.visibility import save_partial
from uavpath_env.views.view3d import view_html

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


def _solve(agent: Any, scenario: Any, seed: int, budget: int, progress: bool) -> Any:
    """The certifying planner's run (``experiments.runs.planner.plan_certified``), with a bar."""
    with tqdm(
        total=budget,
        unit="eval",
        desc=f"plan {agent.name}",
        disable=not progress,
        dynamic_ncols=True,
        file=sys.stderr,
    ) as bar:
        done = [0]

        def step(info: dict[str, Any]) -> None:
            bar.update(min(budget, done[0] + int(info["evaluations"])) - bar.n)

        out = plan_certified(
            agent, scenario, seed, budget, on_step=step if isinstance(agent, Selector) else None
        )
        bar.update(budget - bar.n)
        return out


def summary(result: Any, detail: Any, wall: float, files: Any, outcome: Any = None) -> list[str]:
    """The lines ``uavpath plan`` prints: the verdict, the certificate, cost, length, time.

    FEASIBLE only for a certified path (SPEC §4's flown check); a path that is
    feasible at its constraint samples but not certified is NOT CERTIFIED.
    """
    c = detail.cost
    flown = files.flown
    certified = flown is not None and flown.certified
    verdict = "FEASIBLE" if certified else ("NOT CERTIFIED" if c.feasible else "INFEASIBLE")
    lines = [
        f"{result.agent} on {result.scenario}, seed {result.seed}: "
        f"{verdict} after {result.evaluations:,} evaluations ({wall:.2f} s)"
    ]
    if flown is not None:
        lines.append(f"  {flown.describe()}")
    if outcome is not None:
        for act in outcome.actions():
            lines.append(f"  {act}")
    if c.feasible and result.evals_to_feasible is not None:
        lines.append(f"  first feasible after {result.evals_to_feasible:,} evaluations")
    for v in describe_violations(detail):
        lines.append(f"  fails {v['text']}")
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


def failure_line(flown: Any, cost: Any) -> str:
    """One line for a plan without a certified path: the constraint and where it fails."""
    fails = flown.failures()
    if not fails:
        return "no certified path found"
    e = fails[0]
    at = e["at"]
    where = f" at x {at[0]:.1f} m, y {at[1]:.1f} m, z {at[2]:.1f} m" if at is not None else ""
    model = "feasible at its constraint samples but " if cost.feasible else ""
    return (
        f"no certified path found: the best path is {model}fails {e['text']}{where} "
        f"(margin {e['margin']:.3g} m, needs {e['required']:.3g} m)"
    )


#: ``uavpath plan``'s exit status when no certified path was found.
EXIT_NOT_CERTIFIED = 3


@guarded
def plan_main(argv: list[str]) -> int:
    """Plan a flight: ``uavpath plan SCENARIO --out DIR``.

    Exits 0 with a certified path, :data:`EXIT_NOT_CERTIFIED` (3) without one
    (the files are written either way, the last line says what fails where),
    2 for bad input.
    """
    from uavpath_env.views.render import scenario_overview

    args = _plan_parser().parse_args(argv)
    if not 0 < args.budget <= MAX_BUDGET:
        raise ValueError(
            f"--budget must be a number of evaluations in [1, {MAX_BUDGET:,}], got {args.budget}"
        )
    if not 0 <= args.seed <= MAX_SEED:
        raise ValueError(f"--seed must be a non-negative integer below 2**63, got {args.seed}")
    # n_max by the auto rule unless the file sets it (rules.auto_n_max)
    scen = Scenario.from_file(args.scenario_file, name=args.scenario, defaults={"n_max": "auto"})
    agent = make_agent(args.agent)
    t0 = time.perf_counter()
    outcome = _solve(agent, scen, args.seed, args.budget, not args.no_progress)
    r = outcome.result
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
            "evaluations": r.evaluations,
            "planner": [st.to_dict() for st in outcome.stages],
            "command": ["uavpath", "plan", *argv],
        },
    )
    save_partial(scen.terrain, scen.observer_point)  # the next plan on this DEM starts here
    out = Path(args.out)
    detail = files.detail
    assert detail is not None and files.flown is not None  # write_plan evaluates the path
    scenario_overview(scen, r.best_points, out / "plan.png")
    view_html(
        scen,
        {r.agent: r.best_points},
        path=out / "view.html",
        details={r.agent: detail},
        title=f"{scen.name}: {r.agent}, seed {args.seed}",
    )
    print("\n".join(summary(r, detail, wall, files, outcome)))
    if not files.flown.certified:
        print(failure_line(files.flown, detail.cost), file=sys.stderr)
        return EXIT_NOT_CERTIFIED
    return 0


@guarded
def view_main(argv: list[str]) -> int:
    """Reopen a plan: ``uavpath view path.json [--out DIR]`` rewrites its view and picture."""
    from uavpath_env.views.render import scenario_overview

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
