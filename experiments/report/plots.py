"""The figures of an evaluation report (own :class:`~matplotlib.figure.Figure`, no pyplot).

Functions
---------
convergence_plot
    Median and interquartile band of the best total against cost evaluations.
boxplot
    Final totals per agent on one scenario, coloured by agent family.
best_path_plot
    Plan view and clearance profile of a scenario's best path.

Every PNG is written atomically (:func:`uavpath_env.views.render.save_figure`).
"""

from __future__ import annotations

import re
import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Patch
from matplotlib.ticker import LogFormatter

from experiments.report.stats import check_results, finite, is_classic
from uavpath_env.views.render import plot_clearance, plot_scenario, save_figure, violations

__all__ = ["best_path_plot", "boxplot", "convergence_plot"]

_MPL_VERSION = tuple(int(v) for v in re.findall(r"\d+", matplotlib.__version__)[:2])

_FAMILY_COLOURS = {
    "focus": "#e6550d",
    "classic": "#3182bd",
    "fixed": "#9e9e9e",
    "GA": "#31a354",
    "other": "#756bb1",
}
_FAMILY_LABELS = {
    "focus": "focus agent",
    "classic": "classic hyper-heuristic",
    "fixed": "fixed heuristic",
    "GA": "genetic algorithm",
    "other": "other",
}


def _family(agent: str, focus: Sequence[str]) -> str:
    if agent in focus:
        return "focus"
    if is_classic(agent):
        return "classic"
    upper = str(agent).upper()
    if upper.startswith("FIXED-"):
        return "fixed"
    if upper in ("GA", "REF-GA") or upper.endswith("-GA") or upper.startswith("GA"):
        return "GA"
    return "other"


def _save(fig: Figure, path: Path) -> Path:

    return save_figure(fig, path)


def _new_figure(figsize: tuple[float, float], dpi: float = 110.0) -> Figure:
    fig = Figure(figsize=figsize, dpi=dpi, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _pad(trace: np.ndarray, length: int) -> np.ndarray:
    t = np.asarray(trace, dtype=float).ravel()[:length]
    if t.size < length:
        t = np.concatenate([t, np.full(length - t.size, t[-1])])
    return t


def _log_worthy(values: np.ndarray) -> bool:
    v = values[np.isfinite(values)]
    return bool(v.size and v.min() > 0 and v.max() / v.min() > 10.0)


class _PlainLogFormatter(LogFormatter):
    """LogFormatter's choice of which ticks to label, printed as ``f"{x:g}"``."""

    def __call__(self, x: float, pos: int | None = None) -> str:
        """Label ``x`` as ``f"{x:g}"`` where :class:`LogFormatter` labels it at all."""
        return f"{x:g}" if super().__call__(x, pos) else ""


def _log_axis(ax: Any, which: str) -> None:
    """Log scale with plain tick labels ("20", "0.005") instead of 2 x 10^1."""
    axis = ax.yaxis if which == "y" else ax.xaxis
    (ax.set_yscale if which == "y" else ax.set_xscale)("log")
    axis.set_major_formatter(_PlainLogFormatter())
    axis.set_minor_formatter(_PlainLogFormatter(labelOnlyBase=False, minor_thresholds=(2, 0.5)))


def _colours(n: int) -> list:
    from matplotlib import colormaps

    cmap = colormaps["tab10" if n <= 10 else "tab20"]
    return [cmap(i % cmap.N) for i in range(n)]


# --------------------------------------------------------------------------- convergence
def _traces_of(traces: Mapping[tuple, np.ndarray], scenario: str) -> dict[str, list[np.ndarray]]:
    """Collect the non-empty traces of ``scenario``, per agent."""
    per_agent: dict[str, list[np.ndarray]] = {}
    for key, tr in traces.items():
        if len(key) < 3 or str(key[1]) != str(scenario):
            continue
        arr = np.asarray(tr, dtype=float).ravel()
        if arr.size == 0:
            continue
        per_agent.setdefault(str(key[0]), []).append(arr)
    return per_agent


def _draw_bands(
    ax: Any,
    per_agent: Mapping[str, list[np.ndarray]],
    drawn: Sequence[str],
    length: int,
    focus: Sequence[str],
) -> None:
    """One median line and IQR band per agent in ``drawn``; a log axis if the range asks.

    ``trace[i]`` is the best total after ``i + 1`` evaluations, so it is drawn
    at x = i + 1: the x axis runs over evaluations 1..``length``.
    """
    x = np.arange(1, length + 1)
    all_vals = []
    for colour, a in zip(_colours(len(drawn)), drawn):
        m = np.vstack([_pad(t, length) for t in per_agent[a]])
        with np.errstate(all="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            q25, med, q75 = np.nanpercentile(m, [25, 50, 75], axis=0)
        all_vals.append(m[np.isfinite(m)])
        thick = a in focus
        ax.plot(
            x,
            med,
            color=colour,
            linewidth=2.6 if thick else 1.5,
            label=f"{a} (n = {m.shape[0]})",
            zorder=3 if thick else 2,
        )
        ax.fill_between(x, q25, q75, color=colour, alpha=0.18, linewidth=0, zorder=1)
    vals = np.concatenate(all_vals) if all_vals else np.empty(0)
    if _log_worthy(vals):
        _log_axis(ax, "y")
    ax.set_xlim(1, max(length, 2))
    ax.legend(
        loc="upper right",
        fontsize="small",
        framealpha=0.9,
        title="median, band = IQR",
        title_fontsize="small",
    )


def convergence_plot(
    traces: Mapping[tuple, np.ndarray],
    scenario: str,
    agents: Sequence[str],
    path: Path,
    budget: int | None = None,
    *,
    focus: Sequence[str] = (),
) -> Path:
    """Draw the median and interquartile band of the best total cost against evaluations.

    Parameters
    ----------
    traces : mapping
        ``{(agent, scenario, seed): (evaluations,) array}``, each the best
        total after every cost evaluation: ``trace[i]`` is the best after
        ``i + 1`` evaluations (the first evaluates the initial path), drawn at
        x = ``i + 1``.
    scenario : str
        Which scenario's traces to draw.
    agents : sequence of str
        Agents to draw, in legend order; agents without traces are skipped.
    path : pathlib.Path
        Output PNG, written atomically.
    budget : int, optional
        If given, every trace is cut or padded (with its last value) to
        ``budget`` points, evaluations 1..``budget``; otherwise padded to the
        longest trace.
    focus : sequence of str
        Agents drawn with thicker lines.

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    per_agent = _traces_of(traces, scenario)
    drawn = [str(a) for a in dict.fromkeys(agents) if str(a) in per_agent]
    fig = _new_figure((8.0, 5.0))
    ax = fig.add_subplot()
    if not drawn:
        ax.text(
            0.5, 0.5, "no traces for these agents", ha="center", va="center", transform=ax.transAxes
        )
    else:
        if budget is not None:
            length = int(budget)
        else:
            length = max(t.size for a in drawn for t in per_agent[a])
        _draw_bands(ax, per_agent, drawn, length, focus)
    ax.set_xlabel("cost evaluations")
    ax.set_ylabel("best total cost")
    ax.set_title(f"{scenario}: best total cost against cost evaluations")
    ax.grid(True, which="both", alpha=0.3)
    return _save(fig, Path(path))


# --------------------------------------------------------------------------- boxplots
def _draw_boxes(
    fig: Figure, ax: Any, data: Sequence[np.ndarray], names: Sequence[str], focus: Sequence[str]
) -> None:
    """Horizontal boxes, best at the top, coloured by family, with a family legend."""
    n = len(names)
    pos = np.arange(n, 0, -1)  # best at the top
    horizontal = {"orientation": "horizontal"} if _MPL_VERSION >= (3, 10) else {"vert": False}
    bp = ax.boxplot(
        data,
        positions=pos,
        widths=0.6,
        **horizontal,
        patch_artist=True,
        showfliers=True,
        medianprops={"color": "black", "linewidth": 1.4},
        flierprops={"marker": ".", "markersize": 3, "alpha": 0.6},
    )
    fams = [_family(a, focus) for a in names]
    for box, fam in zip(bp["boxes"], fams):
        box.set_facecolor(_FAMILY_COLOURS[fam])
        box.set_alpha(0.85 if fam == "focus" else 0.6)
        box.set_edgecolor("black" if fam == "focus" else "0.3")
        box.set_linewidth(1.6 if fam == "focus" else 0.8)
    ax.set_yticks(pos, names, fontsize=8 if n > 25 else 9)
    for lab, fam in zip(ax.get_yticklabels(), fams):
        if fam == "focus":
            lab.set_fontweight("bold")
            lab.set_color(_FAMILY_COLOURS["focus"])
    ax.set_ylim(0.3, n + 0.7)
    if _log_worthy(np.concatenate(data)):
        _log_axis(ax, "x")
    present = list(dict.fromkeys(fams))
    handles = [
        Patch(facecolor=_FAMILY_COLOURS[f], alpha=0.7, edgecolor="0.3", label=_FAMILY_LABELS[f])
        for f in _FAMILY_COLOURS
        if f in present
    ]
    # outside the axes, under the x label: boxes can sit anywhere inside
    fig.legend(
        handles=handles,
        loc="outside lower center",
        ncol=min(len(handles), 4),
        fontsize="small",
        frameon=False,
    )


def boxplot(results: pd.DataFrame, scenario: str, path: Path, *, focus: Sequence[str] = ()) -> Path:
    """Draw horizontal boxplots of the final totals per agent on one scenario.

    Agents are sorted by median total (best at the top) and coloured by
    family (focus, classic hyper-heuristic, fixed heuristic, GA, other); the
    figure grows with the number of agents so ~40 stay readable.

    Parameters
    ----------
    results : pandas.DataFrame
        As for :func:`experiments.report.stats.summarize`.
    scenario : str
        Which scenario to draw.
    path : pathlib.Path
        Output PNG, written atomically.
    focus : sequence of str
        Agents to highlight.

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    df = check_results(results)
    sub = df[(df["scenario"] == str(scenario))].dropna(subset=["total"])
    med = sub.groupby("agent")["total"].median().sort_values(kind="mergesort")
    names = list(med.index)
    fig = _new_figure((8.0, max(3.0, 0.27 * len(names) + 1.6)))
    ax = fig.add_subplot()
    if not names:
        ax.text(0.5, 0.5, "no finite totals", ha="center", va="center", transform=ax.transAxes)
    else:
        data = [sub.loc[sub["agent"] == a, "total"].to_numpy(dtype=float) for a in names]
        _draw_boxes(fig, ax, data, names, focus)
    ax.set_xlabel("final best total cost (lower is better)")
    ax.set_title(f"{scenario}: final total cost per agent (sorted by median)")
    ax.grid(True, axis="x", which="both", alpha=0.3)
    return _save(fig, Path(path))


# --------------------------------------------------------------------------- best path
def best_path_plot(
    scenario_obj: Any,
    name: str,
    agent: str,
    seed: Any,
    points: Any,
    total: float | None,
    path: Path,
) -> tuple[Path, Any]:
    """Draw the plan view and clearance profile of a best path, violating samples marked.

    Both panels mark the cost samples that violate C1–C4 with red crosses
    (:func:`uavpath_env.views.render.violations`); the title says feasible or
    infeasible and which constraints fail.  On a line-of-sight scenario
    (``w6 > 0``) the plan view also marks the samples the observer cannot see
    (black open squares) and those it can (green dots); the title counts the
    hidden samples (the observer is the map's large open circle).

    Parameters
    ----------
    scenario_obj : uavpath_env.Scenario
        The scenario the path was planned on.
    name, agent : str
        Scenario name and agent, for the title.
    seed : object
        The run's seed, for the title.
    points : array_like
        ``(n, 3)`` control points of the path.
    total : float or None
        The run's final total (``None``: the drawn path's own total).
    path : pathlib.Path
        Output PNG, written atomically.

    Returns
    -------
    tuple
        ``(path, violations)``, the :class:`uavpath_env.views.render.Violations` of
        the drawn path.
    """
    pts = np.asarray(points, dtype=float)
    viol = violations(scenario_obj, pts)
    cost = viol.detail.cost
    parts = [f"total {total:.4g}" if total is not None else f"total {float(cost.total):.4g}"]
    for attr, sym in (("objective", "J"), ("violation", "V")):
        v = finite(getattr(cost, attr, None))
        if v is not None:
            parts.append(f"{sym} {v:.4g}")
    fig = _new_figure((15.0, 6.8))
    ax_plan, ax_prof = fig.subplots(1, 2, width_ratios=(1.0, 1.15))
    plot_scenario(scenario_obj, pts, ax=ax_plan, title="plan view")
    plot_clearance(scenario_obj, pts, ax=ax_prof, title="clearance along the path")
    los = _mark_line_of_sight(ax_plan, scenario_obj, viol.detail)
    fig.suptitle(
        f"{name}: best path \u2014 {agent}, seed {seed}, {', '.join(parts)}\n{viol.summary}" + los,
        color="black" if viol.feasible else "#b2182b",
    )
    fig.canvas.draw()  # let constrained layout settle the legend under the map
    return _save(fig, Path(path)), viol


def _mark_line_of_sight(ax: Any, scenario_obj: Any, detail: Any) -> str:
    """On a line-of-sight scenario, mark hidden and visible samples; the title's note."""
    w = np.asarray(getattr(scenario_obj, "weights", np.zeros(6)), dtype=float)
    if w.shape != (6,) or not w[5] > 0:
        return ""
    samples = np.asarray(detail.samples, dtype=float)
    hidden = np.asarray(detail.sample_terms, dtype=float)[:, 5] > 0
    ax.scatter(samples[~hidden, 0], samples[~hidden, 1], s=14, c="#1a9850", marker="o", zorder=6)
    ax.scatter(
        samples[hidden, 0],
        samples[hidden, 1],
        s=40,
        facecolors="none",
        edgecolors="black",
        linewidths=1.2,
        marker="s",
        zorder=6,
    )
    return (
        f"\nline of sight: {int(hidden.sum())} of {hidden.size} samples hidden from the "
        "observer (large circle): black squares hidden, green dots visible"
    )
