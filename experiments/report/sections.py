"""The evaluation report's sections, and :func:`write_report`, which writes them all.

Each ``_..._blocks`` function builds one section as a list of
:class:`~experiments.report.document.Block`; :func:`write_report` computes
the numbers once (:class:`_Report`), draws the figures and joins the
sections into ``report.md`` and ``report.html``.
"""

from __future__ import annotations

import dataclasses
import json
import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import yaml

from experiments.report.document import Block, to_html, to_markdown
from experiments.report.plots import best_path_plot, boxplot, convergence_plot
from experiments.report.significance import compare_agents
from experiments.report.significance_section import significance_blocks
from experiments.report.stats import (
    ALL,
    CONSTRAINTS,
    REFERENCE_AGENT,
    block_ranks,
    check_results,
    finite,
    format_number,
    format_percent,
    infeasibility,
    summarize,
    unique,
)
from uavpath_env.model.atomic import atomic_write_text
from uavpath_env.views.view3d import view_html

__all__ = ["ReportPaths", "write_report"]

_MODES = ("feasibility_first", "weighted")
_STAR = " \u2605"


@dataclass
class ReportPaths:
    """Files written by :func:`write_report`.

    Parameters
    ----------
    markdown : pathlib.Path
        ``report.md``.
    html : pathlib.Path
        ``report.html``.
    plots : list of pathlib.Path
        Every PNG under ``plots/``, in the order they appear in the report.
    summary_csv : pathlib.Path
        ``summary.csv`` (the :func:`~experiments.report.stats.summarize` table).
    statistics_json : pathlib.Path or None
        ``statistics.json`` (the
        :func:`~experiments.report.significance.compare_agents` dict).
    """

    markdown: Path
    html: Path
    plots: list[Path]
    summary_csv: Path
    statistics_json: Path | None = None


# --------------------------------------------------------------------------- inputs
def _plain(obj: Any) -> Any:
    """Convert config values to YAML/JSON-safe builtins."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return _plain(dataclasses.asdict(obj))
    if isinstance(obj, Mapping):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple, set)):
        return [_plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _plain(obj.tolist())
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    if obj is None or isinstance(obj, (str, int, float, bool)):
        return obj
    return str(obj)


def _scenario_lookup(scenarios: Any) -> dict[str, Any]:
    if scenarios is None:
        return {}
    if isinstance(scenarios, Mapping):
        return {str(k): v for k, v in scenarios.items()}
    if hasattr(scenarios, "name") and hasattr(scenarios, "terrain"):  # a single Scenario
        return {str(scenarios.name): scenarios}
    return {str(s.name): s for s in scenarios}


def _constraints_mode(lookup: Mapping[str, Any], scen_order: Sequence[str], cfg: Any) -> str | None:
    """Return ``"feasibility_first"``, ``"weighted"``, ``"mixed"`` or ``None`` (unknown).

    An explicit ``constraints`` in the configuration wins; otherwise the
    scenarios' own ``constraints`` fields decide.
    """
    if isinstance(cfg, Mapping) and cfg.get("constraints") in _MODES:
        return str(cfg["constraints"])
    modes = {getattr(lookup[s], "constraints", None) for s in scen_order if s in lookup}
    modes = {m for m in modes if m in _MODES}
    if len(modes) == 1:
        return modes.pop()
    return "mixed" if modes else None


def _trace_budget(cfg: Any) -> int | None:
    """Return the evaluation budget that fixes the convergence plots' x range, if any."""
    budget = cfg.get("budget") if isinstance(cfg, dict) else None
    if isinstance(cfg, dict) and cfg.get("budget_mode", "evaluations") != "evaluations":
        return None  # an iteration budget does not bound the traces' lengths
    ok = isinstance(budget, int) and not isinstance(budget, bool) and budget > 0
    return budget if ok else None


@dataclass
class _Report:
    """Everything the sections read, computed once."""

    df: pd.DataFrame
    traces: Mapping[tuple, np.ndarray]
    focus: list[str]
    plots_dir: Path
    best_paths: Mapping[str, tuple] | None
    curve_agents: int
    cfg: Any
    lookup: dict[str, Any]
    views: Mapping[str, Mapping[str, np.ndarray]] | None = None
    summ: pd.DataFrame = field(init=False)
    inf: pd.DataFrame = field(init=False)
    st: dict = field(init=False)
    agents: list[str] = field(init=False)
    scen_order: list[str] = field(init=False)
    mode: str | None = field(init=False)
    overall: pd.DataFrame = field(init=False)
    plots: list[Path] = field(default_factory=list)

    def __post_init__(self) -> None:
        """Compute the summary, the infeasibility table and the tests."""
        self.summ = summarize(self.df)
        self.inf = infeasibility(self.df)
        self.st = compare_agents(self.df, self.focus)
        self.agents = unique(self.df["agent"])
        self.scen_order = unique(self.df["scenario"])
        self.mode = _constraints_mode(self.lookup, self.scen_order, self.cfg)
        self.overall = self.summ[self.summ["scenario"] == ALL]

    def name(self, agent: str) -> str:
        """Return ``agent`` with a star if it is a focus agent."""
        return agent + (_STAR if agent in self.focus else "")


# --------------------------------------------------------------------------- cells
def _points(x: Any) -> str:
    v = finite(x)
    return "n/a" if v is None else f"{v:g}"


def _etf(x: Any) -> str:
    v = finite(x)
    if v is None:
        return "n/a"
    return f"{v:.0f}" if abs(v) >= 100 else f"{v:.4g}"


def _reached(n_reached: Any, n_runs: Any) -> str:
    v = finite(n_reached)
    return "n/a" if v is None else f"{int(v)} of {int(n_runs)}"


def _slug(name: str) -> str:
    s = re.sub(r"[^A-Za-z0-9_.-]+", "_", str(name)).strip("._")
    return s or "scenario"


def _slugs(names: Sequence[str]) -> dict[str, str]:
    """Give each scenario a distinct file-name slug ("a b" and "a_b" would share one)."""
    out: dict[str, str] = {}
    used: set[str] = set()
    for name in names:
        slug, k = _slug(name), 1
        while slug in used:
            k += 1
            slug = f"{_slug(name)}-{k}"
        used.add(slug)
        out[name] = slug
    return out


# --------------------------------------------------------------------------- sections
def _reading_note(mode: str | None) -> str:
    """Say how to read the totals, honest about the constraint mode."""
    ranks = (
        "Mean rank is the rank among agents within each (scenario, seed) block (1 = best, "
        "ties averaged); F1 points follow CHeSC (10, 8, 6, 5, 4, 3, 2, 1 by median total "
        "per scenario). A path is feasible when it violates none of the hard constraints "
        "C1 collision, C2 clearance, C3 curvature, C4 threats (SPEC \u00a74); mean J is "
        "the mean objective J = w5\u00b7n5 + w6\u00b7n6 (length, line of sight) over the "
        "feasible runs only."
    )
    ff = (
        "Totals are feasibility first: a feasible final path costs its objective "
        "J \u2264 J_max = w5 + w6, an infeasible one J_max + 1 + V (V its weighted "
        "violation), so every feasible path beats every infeasible one. Means of totals mix "
        "these two ranges and are no measure of quality; read the feasible rate first, then "
        "the mean rank (rank-based, so it orders feasibility first correctly) and the mean "
        "J of the feasible runs."
    )
    if mode == "feasibility_first":
        return "All numbers are final best total costs (lower is better). " + ff + " " + ranks
    if mode == "weighted":
        return (
            "All numbers are final best total costs, the paper's weighted sum of the six "
            "normalized terms (Eq. 1; lower is better): a path may cost less than a "
            "feasible one while crossing a threat, so read the feasible rate beside "
            "it. " + ranks
        )
    lead = (
        "Scenarios differ in their `constraints` mode. "
        if mode == "mixed"
        else "The scenarios' `constraints` mode was not given. "
    )
    return (
        "All numbers are final best total costs (lower is better). "
        + lead
        + "Under `feasibility_first` (the default): "
        + ff
        + " "
        + ranks
    )


def _title_blocks(r: _Report, title: str) -> list[Block]:
    seeds = r.df["seed"].nunique() if len(r.df) else 0
    B = [Block("h", title, 1)]
    B.append(
        Block(
            "p",
            (
                f"{len(r.agents)} agents, {len(r.scen_order)} scenarios, {seeds} seeds, "
                f"{len(r.df)} runs"
                + (f", constraints `{r.mode}`" if r.mode in _MODES else "")
                + ". "
                + _reading_note(r.mode)
            ),
        )
    )
    if r.focus:
        B.append(Block("p", "Focus agents: " + ", ".join(r.focus) + "."))
    return B


def _config_blocks(cfg: Any) -> list[Block]:
    B = [Block("h", "Configuration", 2)]
    if cfg is None:
        B.append(Block("p", "No configuration was given."))
    else:
        B.append(Block("code", yaml.safe_dump(cfg, sort_keys=False, allow_unicode=True)))
    return B


def _overall_blocks(r: _Report) -> list[Block]:
    B = [Block("h", "Overall", 2)]
    B.append(
        Block(
            "p",
            "Mean rank over all blocks, feasible rate over all runs and beside it the "
            "certified rate (the flown check of SPEC \u00a74 holds: the path keeps every "
            "constraint all along the curve, not only at its constraint samples), mean J "
            "over all feasible runs, mean of the per-scenario mean totals, total "
            "F1 points; sorted by mean rank.",
        )
    )
    B.append(
        Block(
            "table",
            header=[
                "#",
                "agent",
                "mean rank",
                "feasible",
                "certified",
                "mean J (feasible)",
                "mean of means",
                "F1 points",
                "runs",
            ],
            rows=[
                [
                    str(i + 1),
                    r.name(row.agent),
                    format_number(row.mean_rank, 3),
                    format_percent(row.feasible_rate),
                    format_percent(row.certified_rate),
                    format_number(row.mean_objective_feasible),
                    format_number(row.mean),
                    _points(row.f1_points),
                    str(int(row.n_runs)),
                ]
                for i, row in enumerate(r.overall.itertuples(index=False))
            ],
            align="rlrrrrrrr",
        )
    )
    if r.focus:
        B.append(Block("p", "\u2605 focus agent."))
    return B


def _is_los(scenario: Any) -> bool:
    """A line-of-sight scenario (the paper's Obj2): ``w6 > 0``."""
    w = np.asarray(getattr(scenario, "weights", np.zeros(6)), dtype=float)
    return bool(w.shape == (6,) and w[5] > 0)


def _mission_blocks(r: _Report) -> list[Block]:
    """Results per mission, where the scenarios include line-of-sight ones (``w6 > 0``)."""
    missions = {s: ("line of sight" if _is_los(r.lookup[s]) else "shortest path") for s in r.lookup}
    if "line of sight" not in missions.values():
        return []
    df = r.df[r.df["scenario"].isin(list(missions))].copy()
    if df.empty:
        return []
    df["mission"] = df["scenario"].map(missions)
    has_feas = "feasible" in df.columns
    has_cert = "certified" in df.columns
    has_obj = "objective" in df.columns
    has_f6 = "f6" in df.columns
    B = [Block("h", "Per mission", 2)]
    B.append(
        Block(
            "p",
            "Shortest path (w6 = 0) and line of sight (w6 > 0: term f6 counts the "
            "samples hidden from the observer). Per agent and mission: mean rank "
            "within each (scenario, seed) block, feasible and certified rates, mean J of "
            "the feasible runs, mean hidden samples (f6) and runs.",
        )
    )
    df["_rank"] = block_ranks(df)
    rows = []
    for (mission, agent), g in df.groupby(["mission", "agent"], sort=True):
        feas = g["feasible"].astype(bool) if has_feas else None
        cert = g["certified"].astype(bool) if has_cert else None
        rows.append(
            [
                str(mission),
                r.name(str(agent)),
                format_number(g["_rank"].mean(), 3),
                format_percent(feas.mean()) if feas is not None else "n/a",
                format_percent(cert.mean()) if cert is not None else "n/a",
                format_number(g.loc[feas, "objective"].mean())
                if feas is not None and has_obj and feas.any()
                else "n/a",
                format_number(g["f6"].mean(), 3) if has_f6 else "n/a",
                str(len(g)),
            ]
        )
    B.append(
        Block(
            "table",
            header=[
                "mission",
                "agent",
                "mean rank",
                "feasible",
                "certified",
                "mean J (feasible)",
                "hidden samples",
                "runs",
            ],
            rows=rows,
            align="llrrrrrr",
        )
    )
    return B


def _infeasibility_blocks(r: _Report) -> list[Block]:
    B = [Block("h", "Why infeasible", 2)]
    B.append(
        Block(
            "p",
            (
                "Per agent over all its runs: the share of runs whose final best path violates "
                "each hard constraint (raw term f1..f4 > 0: C1 a sample at or under the ground, "
                "C2 a clearance test failed \u2014 3 \u00d7 3 node neighbourhood under d_min or "
                "above d_max, C3 an angle below theta_min, C4 a sample inside a threat). A run can "
                "violate several, so the shares need not add up to 1 \u2212 feasible. "
                "Feasible but not certified: feasible at its constraint samples, but the flown "
                "check (SPEC \u00a74) finds the curve grazing a constraint between them. "
                "Evaluations to feasible: the cost evaluation at which a run first held a feasible "
                "path (by its search's own measure), over the runs that reached one. Sorted by "
                "feasible rate, then mean rank."
            ),
        )
    )
    names = [c[2] for c in CONSTRAINTS]
    B.append(
        Block(
            "table",
            header=[
                "agent",
                "feasible",
                "certified",
                *names,
                "feasible but not certified",
                "reached feasible",
                "evals to feasible (median)",
                "(mean)",
                "runs",
            ],
            rows=[
                [
                    r.name(row.agent),
                    format_percent(row.feasible_rate),
                    format_percent(row.certified_rate),
                    *(format_percent(getattr(row, c[0])) for c in CONSTRAINTS),
                    format_percent(row.feasible_not_certified),
                    _reached(row.n_reached_feasible, row.n_runs),
                    _etf(row.median_evals_to_feasible),
                    _etf(row.mean_evals_to_feasible),
                    str(int(row.n_runs)),
                ]
                for row in r.inf.itertuples(index=False)
            ],
            align="lrrrrrrrrrrr",
        )
    )
    return B


def _scenario_table(r: _Report, rows: pd.DataFrame) -> Block:
    return Block(
        "table",
        header=[
            "#",
            "agent",
            "mean rank",
            "feasible",
            "certified",
            "mean J (feasible)",
            "best feasible total",
            "median",
            "mean \u00b1 sd",
            "F1 points",
            "runs",
        ],
        rows=[
            [
                str(i + 1),
                r.name(row.agent),
                format_number(row.mean_rank, 3),
                format_percent(row.feasible_rate),
                format_percent(row.certified_rate),
                format_number(row.mean_objective_feasible),
                format_number(row.best_feasible_total),
                format_number(row.median),
                f"{format_number(row.mean)} \u00b1 {format_number(row.sd, 2)}",
                _points(row.f1_points),
                str(int(row.n_runs)),
            ]
            for i, row in enumerate(rows.itertuples(index=False))
        ],
        align="rlrrrrrrrrr",
    )


def _boxplot_blocks(r: _Report, scen: str, slug: str) -> list[Block]:
    bp = boxplot(r.df, scen, r.plots_dir / f"boxplot_{slug}.png", focus=r.focus)
    r.plots.append(bp)
    return [Block("img", f"{scen}: final total cost per agent", header=[f"plots/{bp.name}"])]


def _convergence_blocks(r: _Report, scen: str, slug: str, rows: pd.DataFrame) -> list[Block]:
    """Draw the focus agents, the ``curve_agents`` best by mean rank and SR-IE."""
    ranked = list(rows.dropna(subset=["mean_rank"])["agent"])
    chosen = [f for f in r.focus if f in r.agents] + ranked[: max(int(r.curve_agents), 0)]
    if REFERENCE_AGENT in r.agents:
        chosen.append(REFERENCE_AGENT)
    chosen = list(dict.fromkeys(chosen))
    if not any(len(k) >= 3 and str(k[1]) == scen and str(k[0]) in chosen for k in r.traces):
        return [Block("p", "No convergence traces for this scenario.")]
    cp = convergence_plot(
        r.traces,
        scen,
        chosen,
        r.plots_dir / f"convergence_{slug}.png",
        budget=_trace_budget(r.cfg),
        focus=r.focus,
    )
    r.plots.append(cp)
    return [
        Block(
            "img", f"{scen}: best total cost against cost evaluations", header=[f"plots/{cp.name}"]
        )
    ]


def _best_path_blocks(r: _Report, scen: str, slug: str) -> list[Block]:
    if not r.best_paths or scen not in r.best_paths:
        return []
    agent, seed, pts = r.best_paths[scen]
    if scen not in r.lookup:
        return [
            Block(
                "p",
                f"Best path ({agent}, seed {seed}) not drawn: scenario "
                f"{scen!r} was not given in `scenarios`.",
            )
        ]
    df = r.df
    hit = df[(df["scenario"] == scen) & (df["agent"] == str(agent)) & (df["seed"] == seed)]["total"]
    total = finite(hit.iloc[0]) if len(hit) else None
    pp, viol = best_path_plot(
        r.lookup[scen], scen, str(agent), seed, pts, total, r.plots_dir / f"best_path_{slug}.png"
    )
    r.plots.append(pp)
    return [
        Block(
            "img",
            f"{scen}: best path ({agent}, seed {seed}), "
            f"{viol.summary}; red crosses: violating samples"
            + (
                "; black squares / green dots: samples hidden from / visible to the observer"
                if _is_los(r.lookup[scen])
                else ""
            ),
            header=[f"plots/{pp.name}"],
        )
    ]


def _view_blocks(r: _Report, scen: str, slug: str) -> list[Block]:
    """An interactive 3-D view of the scenario's chosen paths (``views``), linked."""
    paths = (r.views or {}).get(scen)
    if not paths or scen not in r.lookup:
        return []

    target = r.plots_dir / f"view_{slug}.html"
    view_html(
        r.lookup[scen],
        dict(paths),
        path=target,
        include_plotlyjs="directory",
        title=f"{scen}: {', '.join(paths)}",
    )
    r.plots.append(target)
    return [
        Block(
            "p",
            f"[Interactive 3-D view](plots/{target.name}) of the best paths of "
            f"{', '.join(paths)} (terrain, threats, samples coloured by clearance, "
            "violating samples marked).",
        )
    ]


def _scenarios_blocks(r: _Report) -> list[Block]:
    B = [Block("h", "Scenarios", 2)]
    for scen, slug in _slugs(r.scen_order).items():
        rows = r.summ[r.summ["scenario"] == scen]
        B.append(Block("h", scen, 3))
        B.append(_scenario_table(r, rows))
        B.extend(_boxplot_blocks(r, scen, slug))
        B.extend(_convergence_blocks(r, scen, slug, rows))
        B.extend(_best_path_blocks(r, scen, slug))
        B.extend(_view_blocks(r, scen, slug))
    return B


# --------------------------------------------------------------------------- the report
def _sections(r: _Report, title: str) -> list[Block]:
    """Build the whole document, section by section, drawing the figures on the way."""
    return [
        *_title_blocks(r, title),
        *_config_blocks(r.cfg),
        *_overall_blocks(r),
        *_mission_blocks(r),
        *_infeasibility_blocks(r),
        *_scenarios_blocks(r),
        *significance_blocks(r.st, r.scen_order, r.mode, r.overall.set_index("agent")),
    ]


def write_report(
    results: pd.DataFrame,
    traces: Mapping[tuple, np.ndarray] | None,
    out_dir: Path,
    *,
    scenarios: Any = None,
    best_paths: Mapping[str, tuple] | None = None,
    focus: Sequence[str] = (),
    title: str = "uavpath evaluation",
    config: Mapping[str, Any] | None = None,
    curve_agents: int = 6,
    views: Mapping[str, Mapping[str, np.ndarray]] | None = None,
) -> ReportPaths:
    """Write the evaluation report.

    Files (all written atomically: temporary file, then :func:`os.replace`):
    ``out_dir/summary.csv`` (:func:`~experiments.report.stats.summarize`),
    ``out_dir/statistics.json``
    (:func:`~experiments.report.significance.compare_agents`),
    ``out_dir/report.md``, ``out_dir/report.html`` (the same content,
    self-contained styling, images linked relatively) and
    ``out_dir/plots/*.png``: per scenario a boxplot, a convergence plot (the
    focus agents, the scenario's ``curve_agents`` best agents by mean rank and
    SR-IE when present) and, with ``best_paths`` and ``scenarios``, the best
    path drawn with :func:`uavpath_env.views.render.plot_scenario`.

    Parameters
    ----------
    results : pandas.DataFrame
        As for :func:`~experiments.report.stats.summarize`.
    traces : mapping or None
        ``{(agent, scenario, seed): best-so-far array}`` (may be empty or None).
    out_dir : pathlib.Path
        Output directory (created).
    scenarios : object, optional
        A :class:`uavpath_env.ScenarioSet`, a dict name -> Scenario, or an
        iterable of scenarios, used to draw the best paths.
    best_paths : mapping, optional
        ``{scenario name: (agent, seed, (n, 3) control points)}``.
    focus : sequence of str
        Agents to highlight and to test against the classic agents.
    title : str
        Report title.
    config : mapping, optional
        The evaluation's resolved configuration, shown as YAML; an integer
        ``budget`` in it fixes the convergence plots' x range.
    curve_agents : int
        How many best agents per scenario the convergence plots show.
    views : mapping, optional
        ``{scenario name: {label: (n, 3) control points}}``: an interactive
        3-D view per scenario (``plots/view_<scenario>.html``, plotly.js
        written once beside them), linked from the scenario's section.

    Returns
    -------
    ReportPaths
        The paths written.
    """
    out_dir = Path(out_dir)
    plots_dir = out_dir / "plots"
    plots_dir.mkdir(parents=True, exist_ok=True)
    r = _Report(
        df=check_results(results),
        traces=traces or {},
        focus=[str(f) for f in focus],
        plots_dir=plots_dir,
        best_paths=best_paths,
        curve_agents=curve_agents,
        cfg=_plain(config) if config is not None else None,
        lookup=_scenario_lookup(scenarios),
        views=views,
    )
    summary_csv = atomic_write_text(out_dir / "summary.csv", r.summ.to_csv(index=False))
    stats_json = atomic_write_text(
        out_dir / "statistics.json", json.dumps(r.st, indent=2, allow_nan=False) + "\n"
    )
    blocks = _sections(r, title)
    md = atomic_write_text(out_dir / "report.md", to_markdown(blocks))
    page = atomic_write_text(out_dir / "report.html", to_html(blocks, title))
    return ReportPaths(
        markdown=md, html=page, plots=r.plots, summary_csv=summary_csv, statistics_json=stats_json
    )
