"""Evaluation reports: summary tables, significance tests, plots, Markdown and HTML.

Input is the long results table of an evaluation, one row per agent x scenario
x seed (columns ``agent``, ``scenario``, ``seed``, ``total`` and, optionally,
``feasible``, ``violation``, ``objective``, ``evals_to_feasible``, ``n1..n6``,
``f1..f6``, ``evaluations``, ``steps``, ``wall_seconds``), and the best-so-far
traces of the runs.  Lower total is better everywhere.  Under the default
``feasibility_first`` constraints (SPEC §4) a feasible path's total is its
objective ``J <= J_max = w5 + w6`` and an infeasible one's ``J_max + 1 + V``,
so means of totals mix two ranges: the report ranks and tests on totals
(rank statistics order feasibility first correctly) and shows beside them the
feasible rate and the mean ``J`` of the feasible runs.  Optional columns that
a results table lacks (older results) are reported as "n/a".

Functions
---------
summarize
    Per (agent, scenario): mean, sd, median, feasible rate, mean objective of
    the feasible runs, best feasible total, median evaluations to the first
    feasible path, mean rank within (scenario, seed) blocks, CHeSC Formula-1
    points, plus an ``"ALL"`` row.
infeasibility
    Per agent, "why infeasible": the share of all runs whose final best path
    violates each hard constraint C1–C4, the feasible rate and the
    evaluations to the first feasible path.
statistics
    Friedman test, Holm-corrected Wilcoxon signed-rank tests (best agent vs
    the others; each focus agent vs the classic hyper-heuristics, with the
    one-sided "focus < best classic" headline), per-scenario one-way ANOVA
    and Tukey HSD.  Returns plain JSON-serialisable dicts; degenerate input
    gives ``"status": "n/a"`` with a reason instead of an exception.
holm
    Holm step-down adjustment of p-values.
convergence_plot, boxplot
    PNG pictures (own :class:`~matplotlib.figure.Figure`, no pyplot).
write_report
    ``summary.csv``, ``statistics.json``, ``report.md``, ``report.html`` and
    ``plots/*.png`` in one directory, every file written atomically.

The Markdown and the HTML come from one list of simple blocks (headings,
paragraphs, tables, code, images), so both always hold the same content.
"""

from __future__ import annotations

import dataclasses
import html
import json
import math
import os
import re
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np
import pandas as pd
import yaml
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Patch
from matplotlib.ticker import LogFormatter
from scipy import stats as sps

from uavpath_env.atomic import atomic_write_text

__all__ = [
    "CLASSIC_PATTERN",
    "F1_POINTS",
    "ReportPaths",
    "INFEASIBILITY_COLUMNS",
    "SUMMARY_COLUMNS",
    "boxplot",
    "convergence_plot",
    "holm",
    "infeasibility",
    "is_classic",
    "statistics",
    "summarize",
    "tukey_pairs",
    "write_report",
]

#: CHeSC Formula-1 points of places 1..8 (0 after).
F1_POINTS: tuple[int, ...] = (10, 8, 6, 5, 4, 3, 2, 1)
#: Names of the 21 classic hyper-heuristics (selector-acceptance).
CLASSIC_PATTERN = re.compile(r"^(SR|RD|RPD|GR|SCF|RCF|OCF)-(AM|OI|IE)$")
#: Name of the aggregate scenario row in :func:`summarize`.
ALL = "ALL"
#: Classic agent always drawn in convergence plots when present (the paper's reference).
REFERENCE_AGENT = "SR-IE"
#: Columns of :func:`summarize` (and of ``summary.csv``), in order.
SUMMARY_COLUMNS = ("agent", "scenario", "mean", "sd", "median", "feasible_rate",
                   "mean_objective_feasible", "best_feasible_total", "median_evals_to_feasible",
                   "mean_rank", "f1_points", "n_runs")
#: The hard constraints C1–C4 (SPEC §4 terms 1–4): (column of
#: :func:`infeasibility`, raw-term column of the results, name in the report).
CONSTRAINTS = (("c1_collision", "f1", "C1 collision"), ("c2_clearance", "f2", "C2 clearance"),
               ("c3_curvature", "f3", "C3 curvature"), ("c4_threats", "f4", "C4 threats"))
#: Columns of :func:`infeasibility`, in order.
INFEASIBILITY_COLUMNS = ("agent", "n_runs", "feasible_rate", *(c[0] for c in CONSTRAINTS),
                         "n_reached_feasible", "median_evals_to_feasible",
                         "mean_evals_to_feasible", "mean_rank")
_REQUIRED = ("agent", "scenario", "seed", "total")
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


@dataclass
class ReportPaths:
    """Files written by :func:`write_report`.

    :param markdown: ``report.md``.
    :param html: ``report.html``.
    :param plots: every PNG under ``plots/``, in the order they appear in the report.
    :param summary_csv: ``summary.csv`` (the :func:`summarize` table).
    :param statistics_json: ``statistics.json`` (the :func:`statistics` dict).
    """

    markdown: Path
    html: Path
    plots: list[Path]
    summary_csv: Path
    statistics_json: Path | None = None


# --------------------------------------------------------------------------- helpers
def is_classic(agent: str) -> bool:
    """Whether ``agent`` is one of the 21 classic hyper-heuristics (``"SR-OI"``, ...)."""
    return bool(CLASSIC_PATTERN.match(str(agent)))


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


def _check_results(results: pd.DataFrame) -> pd.DataFrame:
    """Validate the results table and return a cleaned copy.

    Non-finite totals become NaN (they count as missing runs).
    """
    if not isinstance(results, pd.DataFrame):
        raise ValueError(f"results must be a pandas DataFrame, got {type(results).__name__}")
    missing = [c for c in _REQUIRED if c not in results.columns]
    if missing:
        raise ValueError(f"results lacks column(s) {missing}; it has {list(results.columns)}")
    df = results.copy()
    df["agent"] = df["agent"].astype(str)
    df["scenario"] = df["scenario"].astype(str)
    total = pd.to_numeric(df["total"], errors="coerce").astype(float)
    df["total"] = total.where(np.isfinite(total))
    return df


def _unique(seq: Sequence[str] | pd.Series) -> list[str]:
    """Distinct values in order of first appearance."""
    return list(dict.fromkeys(str(v) for v in seq))


def _num(x: Any) -> float | None:
    """A finite Python float, or ``None``."""
    try:
        v = float(x)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def _na(reason: str, **extra: Any) -> dict[str, Any]:
    return {"status": "n/a", "reason": reason, **extra}


def _flag(v: Any) -> float:
    """A results cell read as feasible (1.0), infeasible (0.0) or missing (NaN).

    Accepts booleans, numbers and the strings a CSV round trip can leave
    (``"True"``, ``"false"``, ``"1"``, ``"0"``, empty).
    """
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return np.nan
    if isinstance(v, str):
        t = v.strip().lower()
        if t in ("true", "1", "1.0", "yes"):
            return 1.0
        if t in ("false", "0", "0.0", "no"):
            return 0.0
        return np.nan
    try:
        if pd.isna(v):
            return np.nan
    except (TypeError, ValueError):
        pass
    return float(bool(v))


def _feasible_col(df: pd.DataFrame) -> pd.Series:
    """``feasible`` as 1.0 / 0.0 / NaN (all NaN without that column)."""
    if "feasible" not in df.columns:
        return pd.Series(np.nan, index=df.index, dtype=float)
    return df["feasible"].map(_flag).astype(float)


def _num_col(df: pd.DataFrame, name: str) -> pd.Series:
    """A numeric column with non-finite values as NaN (all NaN when it is absent)."""
    if name not in df.columns:
        return pd.Series(np.nan, index=df.index, dtype=float)
    v = pd.to_numeric(df[name], errors="coerce").astype(float)
    return v.where(np.isfinite(v))


def _block_ranks(df: pd.DataFrame) -> pd.Series:
    """Rank of each row's total among the rows of its (scenario, seed) block (1 = best)."""
    return df.groupby(["scenario", "seed"], sort=False)["total"].rank(method="average",
                                                                      ascending=True)


def _f1_points(medians: pd.Series) -> pd.Series:
    """Formula-1 points from per-agent medians (lower is better, ties share the average).

    Agents with a NaN median get 0 and take no place.
    """
    points = pd.Series(0.0, index=medians.index)
    valid = medians.dropna().sort_values(kind="mergesort")
    pos = 0
    for _, group in valid.groupby(valid.values, sort=True):
        k = len(group)
        share = [F1_POINTS[i] if i < len(F1_POINTS) else 0 for i in range(pos, pos + k)]
        points[group.index] = float(np.mean(share))
        pos += k
    return points


def holm(pvalues: Sequence[float | None]) -> list[float | None]:
    """Holm step-down adjusted p-values.

    Sort the ``m`` valid p-values ascending, multiply the ``i``-th (0-based)
    by ``m - i``, take the running maximum and clip at 1.  ``None`` or NaN
    entries are not counted in ``m`` and stay ``None``.

    :param pvalues: raw p-values in any order.
    :return: adjusted p-values in the input order.
    """
    vals = [_num(p) for p in pvalues]
    idx = [i for i, v in enumerate(vals) if v is not None]
    out: list[float | None] = [None] * len(vals)
    m = len(idx)
    order = sorted(idx, key=lambda i: vals[i])
    running = 0.0
    for rank, i in enumerate(order):
        adj = min(1.0, (m - rank) * vals[i])
        running = max(running, adj)
        out[i] = running
    return out


def _save(fig: Figure, path: Path) -> Path:
    from uavpath_env.render import save_figure

    return save_figure(fig, path)


def _new_figure(figsize: tuple[float, float], dpi: float = 110.0) -> Figure:
    fig = Figure(figsize=figsize, dpi=dpi, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _slug(name: str) -> str:
    s = re.sub(r"[^A-Za-z0-9_.-]+", "_", str(name)).strip("._")
    return s or "scenario"


# --------------------------------------------------------------------------- summary
def summarize(results: pd.DataFrame) -> pd.DataFrame:
    """Per-(agent, scenario) summary of final totals.

    :param results: one row per agent x scenario x seed with at least
        ``agent``, ``scenario``, ``seed``, ``total`` (final best cost, lower is
        better) and, optionally, ``feasible``, ``objective`` and
        ``evals_to_feasible``.  Non-finite totals count as missing runs.
    :return: a DataFrame with columns :data:`SUMMARY_COLUMNS` (always all of
        them; a column computed from an optional results column that is
        absent is NaN):

        ``mean``, ``sd`` (``ddof=1``; NaN for one run), ``median`` of the totals;
        ``feasible_rate`` (fraction of runs with ``feasible`` true; NaN without
        that column); ``mean_objective_feasible`` (mean ``objective`` J over
        the feasible runs; NaN when none is feasible); ``best_feasible_total``
        (smallest finite total among the feasible runs; NaN when none);
        ``median_evals_to_feasible`` (median ``evals_to_feasible`` over the
        runs that reached a feasible path); ``mean_rank`` (the agent's rank among the agents of each
        (scenario, seed) block, average ties, 1 = best, averaged over its
        blocks); ``f1_points`` (CHeSC Formula-1: agents ranked by median total
        per scenario, 10, 8, 6, 5, 4, 3, 2, 1 points to the first eight, tied
        agents share the average of their places' points); ``n_runs``.

        Each agent also gets a ``scenario == "ALL"`` row: ``mean`` is the mean
        of its per-scenario means, ``sd`` the sd of those means, ``median``
        the median of its per-scenario medians, ``mean_rank`` its mean rank
        over all its blocks, ``f1_points`` the sum over scenarios,
        ``feasible_rate``, ``mean_objective_feasible``,
        ``median_evals_to_feasible`` and ``n_runs`` over all its runs;
        ``best_feasible_total`` is NaN there (totals of different scenarios
        do not compare).

        Rows are ordered by scenario (first appearance, ``"ALL"`` last), then
        mean rank, then agent name.
    """
    df = _check_results(results)
    if df.empty:
        return pd.DataFrame({c: pd.Series(dtype=object if c in ("agent", "scenario") else float)
                             for c in SUMMARY_COLUMNS})
    df["_feasible"] = _feasible_col(df)
    feasible = df["_feasible"] == 1.0
    df["_objective"] = _num_col(df, "objective").where(feasible)
    df["_feasible_total"] = df["total"].where(feasible)
    df["_etf"] = _num_col(df, "evals_to_feasible")
    df["_rank"] = _block_ranks(df)
    scen_order = _unique(df["scenario"])

    g = df.groupby(["agent", "scenario"], sort=False)
    per = pd.DataFrame({
        "mean": g["total"].mean(),
        "sd": g["total"].std(ddof=1),
        "median": g["total"].median(),
        "feasible_rate": g["_feasible"].mean(),
        "mean_objective_feasible": g["_objective"].mean(),
        "best_feasible_total": g["_feasible_total"].min(),
        "median_evals_to_feasible": g["_etf"].median(),
        "mean_rank": g["_rank"].mean(),
        "n_runs": g["total"].count().astype(int),
    }).reset_index()
    per["f1_points"] = 0.0
    for idx in per.groupby("scenario", sort=False).groups.values():
        pts = _f1_points(per.loc[idx, "median"])
        per.loc[idx, "f1_points"] = pts.to_numpy()

    ga = df.groupby("agent", sort=False)
    pa = per.groupby("agent", sort=False)
    agg = pd.DataFrame({
        "mean": pa["mean"].mean(),
        "sd": pa["mean"].std(ddof=1),
        "median": pa["median"].median(),
        "feasible_rate": ga["_feasible"].mean(),
        "mean_objective_feasible": ga["_objective"].mean(),
        "best_feasible_total": np.nan,
        "median_evals_to_feasible": ga["_etf"].median(),
        "mean_rank": ga["_rank"].mean(),
        "f1_points": pa["f1_points"].sum(),
        "n_runs": ga["total"].count().astype(int),
    }).reset_index()
    agg["scenario"] = ALL

    out = pd.concat([per, agg], ignore_index=True)
    order = {s: i for i, s in enumerate([*scen_order, ALL])}
    out["_order"] = out["scenario"].map(order)
    out = out.sort_values(["_order", "mean_rank", "agent"], na_position="last", kind="mergesort")
    out = out[list(SUMMARY_COLUMNS)].reset_index(drop=True)
    out["n_runs"] = out["n_runs"].astype(int)
    return out


def infeasibility(results: pd.DataFrame) -> pd.DataFrame:
    """Per agent, why its final best paths are infeasible.

    :param results: as for :func:`summarize`; the shares need the raw terms
        ``f1..f4`` (a path violates constraint Cq iff ``fq > 0``, SPEC §4).
    :return: one row per agent with columns :data:`INFEASIBILITY_COLUMNS`:
        ``n_runs`` (rows of the agent, all scenarios); ``feasible_rate`` (as in
        :func:`summarize`'s ``"ALL"`` row); ``c1_collision`` .. ``c4_threats``:
        the share of *all* the agent's runs (with a finite ``f_q``) whose final
        best path violates that constraint, NaN without the column; a run can
        violate several, so the shares need not add up to ``1 - feasible_rate``;
        ``n_reached_feasible`` (runs with an ``evals_to_feasible``; NaN without
        the column), ``median_evals_to_feasible`` and ``mean_evals_to_feasible``
        over those runs; ``mean_rank`` (as in :func:`summarize`).  Sorted by
        feasible rate (highest first), then mean rank, then agent.
    """
    df = _check_results(results)
    if df.empty:
        return pd.DataFrame({c: pd.Series(dtype=object if c == "agent" else float)
                             for c in INFEASIBILITY_COLUMNS})
    df["_feasible"] = _feasible_col(df)
    df["_rank"] = _block_ranks(df)
    df["_etf"] = _num_col(df, "evals_to_feasible")
    cols: dict[str, pd.Series] = {}
    for key, raw, _ in CONSTRAINTS:
        v = _num_col(df, raw)
        df[key] = (v > 0.0).astype(float).where(v.notna())
    g = df.groupby("agent", sort=False)
    cols["n_runs"] = g.size().astype(int)
    cols["feasible_rate"] = g["_feasible"].mean()
    for key, _, _ in CONSTRAINTS:
        cols[key] = g[key].mean()
    cols["n_reached_feasible"] = (g["_etf"].count().astype(float)
                                  if "evals_to_feasible" in df.columns
                                  else pd.Series(np.nan, index=cols["n_runs"].index))
    cols["median_evals_to_feasible"] = g["_etf"].median()
    cols["mean_evals_to_feasible"] = g["_etf"].mean()
    cols["mean_rank"] = g["_rank"].mean()
    out = pd.DataFrame(cols).reset_index()
    out["_neg_feasible"] = -out["feasible_rate"]
    out = out.sort_values(["_neg_feasible", "mean_rank", "agent"], na_position="last",
                          kind="mergesort")
    out = out[list(INFEASIBILITY_COLUMNS)].reset_index(drop=True)
    out["n_runs"] = out["n_runs"].astype(int)
    return out


# --------------------------------------------------------------------------- statistics
def _quiet(fn, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with np.errstate(all="ignore"):
            return fn(*args, **kwargs)


def _wilcoxon(a: np.ndarray, b: np.ndarray, alternative: str = "two-sided") -> dict[str, Any]:
    """Paired Wilcoxon signed-rank test of ``a - b`` (``zero_method="zsplit"``)."""
    n = int(a.size)
    res: dict[str, Any] = {"n": n, "mean_a": _num(np.mean(a)) if n else None,
                           "mean_b": _num(np.mean(b)) if n else None,
                           "median_diff": _num(np.median(a - b)) if n else None}
    if n == 0:
        return {**res, **_na("no complete blocks")}
    d = a - b
    if np.all(d == 0):
        return {**res, "status": "ok", "statistic": 0.0, "pvalue": 1.0,
                "note": "all paired differences are zero"}
    try:
        r = _quiet(sps.wilcoxon, a, b, zero_method="zsplit", alternative=alternative)
    except ValueError:
        try:
            r = _quiet(sps.wilcoxon, a, b, zero_method="zsplit", alternative=alternative,
                       method="approx")
        except ValueError as exc:
            return {**res, **_na(f"wilcoxon failed: {exc}")}
    p = _num(r.pvalue)
    if p is None:
        return {**res, **_na("wilcoxon gave a non-finite p-value")}
    return {**res, "status": "ok", "statistic": _num(r.statistic), "pvalue": p}


def _holm_tests(tests: list[dict[str, Any]], alpha: float) -> list[dict[str, Any]]:
    adj = holm([t.get("pvalue") if t.get("status") == "ok" else None for t in tests])
    for t, p in zip(tests, adj):
        t["p_holm"] = p
        t["significant"] = None if p is None else bool(p < alpha)
    return tests


def _pairwise(wide: pd.DataFrame, ref: str, others: Sequence[str],
              alpha: float) -> list[dict[str, Any]]:
    a = wide[ref].to_numpy(dtype=float)
    tests = []
    for o in others:
        t = _wilcoxon(a, wide[o].to_numpy(dtype=float))
        tests.append({"agent": o, **t})
    return _holm_tests(tests, alpha)


def _friedman(wide: pd.DataFrame) -> dict[str, Any]:
    k, n = wide.shape[1], wide.shape[0]
    base = {"n_agents": int(k), "n_blocks": int(n)}
    if k < 3:
        return _na(f"needs at least 3 agents, got {k}", **base)
    if n < 2:
        return _na(f"needs at least 2 complete blocks, got {n}", **base)
    x = wide.to_numpy(dtype=float)
    if np.all(x == x[:, :1]):
        return _na("all agents tie in every block", **base)
    try:
        r = _quiet(sps.friedmanchisquare, *[x[:, j] for j in range(k)])
    except ValueError as exc:
        return _na(f"friedmanchisquare failed: {exc}", **base)
    stat, p = _num(r.statistic), _num(r.pvalue)
    if stat is None or p is None:
        return _na("friedmanchisquare gave a non-finite result", **base)
    return {"status": "ok", "statistic": stat, "pvalue": p, **base}


def tukey_pairs(samples: Sequence[np.ndarray], pairs: Sequence[tuple[int, int]],
                confidence_level: float = 0.95) -> tuple[np.ndarray, ...]:
    """Tukey HSD (Tukey-Kramer) for selected pairs of samples.

    The same computation as :func:`scipy.stats.tukey_hsd` (``equal_var=True``)
    and its ``confidence_interval``, evaluated only for ``pairs``: scipy
    integrates the studentized-range distribution for all ``k (k - 1) / 2``
    pairs, which takes about half a minute for 40 agents, while a report
    needs only the pairs of a few reference agents.

    :param samples: ``k`` 1-D arrays, each with at least two values.
    :param pairs: ``(i, j)`` indices into ``samples``.
    :param confidence_level: of the family-wise confidence intervals.
    :return: ``(mean_diff, ci_low, ci_high, pvalue)``, each ``(len(pairs),)``
        float arrays; ``mean_diff`` is ``mean(samples[i]) - mean(samples[j])``.
    :raises ValueError: for fewer than two samples, a sample with fewer than two
        values, or no residual degrees of freedom.
    """
    k = len(samples)
    if k < 2:
        raise ValueError(f"needs at least 2 samples, got {k}")
    arrs = [np.asarray(a, dtype=np.float64).ravel() for a in samples]
    n = np.array([a.size for a in arrs], dtype=np.float64)
    if n.min() < 2:
        raise ValueError("every sample needs at least 2 values")
    means = np.array([a.mean() for a in arrs])
    vars_ = np.array([a.var(ddof=1) for a in arrs])
    df = float(n.sum() - k)
    mse = float(np.sum(vars_ * (n - 1)) / df)
    ii = np.array([p[0] for p in pairs], dtype=np.int64)
    jj = np.array([p[1] for p in pairs], dtype=np.int64)
    diff = means[ii] - means[jj]
    stand_err = np.sqrt((1.0 / n[ii] + 1.0 / n[jj]) * mse / 2.0)
    with np.errstate(all="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        pval = sps.studentized_range.sf(np.abs(diff) / stand_err, k, df) if len(pairs) \
            else np.empty(0)
        radius = sps.studentized_range.ppf(confidence_level, k, df) * stand_err
    return diff, diff - radius, diff + radius, np.asarray(pval, dtype=np.float64)


def _anova_tukey(groups: dict[str, np.ndarray], refs: Sequence[str]) -> dict[str, Any]:
    names = [a for a, v in groups.items() if v.size > 0]
    arrays = [groups[a] for a in names]
    out: dict[str, Any] = {"n_agents": len(names),
                           "n_runs": int(sum(v.size for v in arrays))}
    if len(names) < 2:
        out["anova"] = _na(f"needs at least 2 agents with runs, got {len(names)}")
        out["tukey"] = _na(out["anova"]["reason"])
        return out
    df_b, df_w = len(names) - 1, int(sum(v.size for v in arrays)) - len(names)
    within = sum(float(np.sum((v - v.mean()) ** 2)) for v in arrays)
    if df_w < 1:
        out["anova"] = _na("no within-group degrees of freedom (one run per agent)")
    elif within == 0.0:
        out["anova"] = _na("zero within-group variance (F undefined or infinite)")
    else:
        try:
            r = _quiet(sps.f_oneway, *arrays)
            f, p = _num(r.statistic), _num(r.pvalue)
            out["anova"] = ({"status": "ok", "F": f, "pvalue": p, "df_between": df_b,
                             "df_within": df_w} if f is not None and p is not None
                            else _na("f_oneway gave a non-finite result"))
        except ValueError as exc:
            out["anova"] = _na(f"f_oneway failed: {exc}")
    refs = [r for r in refs if r in names]
    if not refs:
        out["tukey"] = _na("no reference agent has runs in this scenario")
        return out
    if min(v.size for v in arrays) < 2:
        out["tukey"] = _na("every agent needs at least 2 runs", reference=refs)
        return out
    if within == 0.0:
        out["tukey"] = _na("zero within-group variance", reference=refs)
        return out
    pos = {a: i for i, a in enumerate(names)}
    pairs_ij, seen = [], set()
    for ref in refs:
        for b in names:
            if b != ref and frozenset((ref, b)) not in seen:
                seen.add(frozenset((ref, b)))
                pairs_ij.append((pos[ref], pos[b]))
    try:
        diff, low, high, pval = tukey_pairs(arrays, pairs_ij)
    except ValueError as exc:
        out["tukey"] = _na(f"Tukey HSD failed: {exc}", reference=refs)
        return out
    pairs = [{"a": names[i], "b": names[j], "mean_diff": _num(d), "ci_low": _num(lo),
              "ci_high": _num(hi), "pvalue": _num(p)}
             for (i, j), d, lo, hi, p in zip(pairs_ij, diff, low, high, pval)]
    out["tukey"] = {"status": "ok", "reference": refs, "confidence_level": 0.95,
                    "pairs": pairs}
    return out


def statistics(results: pd.DataFrame, focus: Sequence[str] = (), *,
               alpha: float = 0.05) -> dict:
    """Significance tests on the final totals (lower is better).

    Blocks are (scenario, seed) pairs; the block tests use only complete
    blocks (every agent has a finite total there); how many were dropped is
    recorded.

    :param results: as for :func:`summarize`.
    :param focus: agents to compare against the classic hyper-heuristics
        (e.g. the PPO ones); names not in ``results`` are reported n/a.
    :param alpha: significance level used for the ``significant`` flags and the
        headline sentence.
    :return: a JSON-serialisable dict (floats or ``None``, never NaN) with keys

        ``agents``, ``alpha``, ``n_blocks``, ``n_complete_blocks``,
        ``n_dropped_blocks``, ``mean_ranks`` (agent -> mean rank over complete
        blocks), ``best_agent``;
        ``friedman``: ``scipy.stats.friedmanchisquare`` over all agents;
        ``best_vs_others``: two-sided Wilcoxon signed-rank tests (paired on
        blocks, ``zero_method="zsplit"``; all-zero differences give p = 1) of
        the best agent against every other agent, Holm-corrected;
        ``focus``: per focus agent the same tests against every classic agent
        (``vs_classic``), the ``best_classic`` (lowest mean total over the
        complete blocks) and the one-sided test "focus < best classic"
        (``one_sided``, with a plain ``sentence``);
        ``per_scenario``: per scenario the one-way ANOVA across agents
        (``scipy.stats.f_oneway``) and Tukey HSD (:func:`tukey_pairs`, the
        computation of ``scipy.stats.tukey_hsd`` restricted to the reported pairs)
        pairs involving the focus agents (without focus: the scenario's best
        agent by mean rank) with mean difference ``a - b``, 95 % CI and p.

        Any part that cannot be computed is ``{"status": "n/a", "reason": ...}``.
    """
    df = _check_results(results)
    focus = [str(f) for f in focus]
    agents = _unique(df["agent"])
    out: dict[str, Any] = {"agents": agents, "alpha": float(alpha), "focus_agents": focus}
    valid = df.dropna(subset=["total"])
    n_nonfinite = int(len(df) - len(valid))
    wide = (valid.pivot_table(index=["scenario", "seed"], columns="agent", values="total",
                              aggfunc="mean", sort=False)
            .reindex(columns=agents)) if len(valid) else pd.DataFrame(columns=agents)
    dup = int(valid.duplicated(["agent", "scenario", "seed"]).sum())
    complete = wide.dropna(axis=0, how="any")
    out.update({
        "n_blocks": int(len(wide)),
        "n_complete_blocks": int(len(complete)),
        "n_dropped_blocks": int(len(wide) - len(complete)),
        "n_nonfinite_totals": n_nonfinite,
        "n_duplicate_rows_averaged": dup,
    })

    if len(complete) and len(agents):
        ranks = complete.rank(axis=1, method="average", ascending=True).mean(axis=0)
        means = complete.mean(axis=0)
    else:
        ranks = _block_ranks(valid).groupby(valid["agent"]).mean().reindex(agents) \
            if len(valid) else pd.Series(dtype=float)
        means = valid.groupby("agent")["total"].mean().reindex(agents) \
            if len(valid) else pd.Series(dtype=float)
    out["mean_ranks"] = {a: _num(ranks.get(a)) for a in agents}
    out["mean_totals"] = {a: _num(means.get(a)) for a in agents}
    ranked = sorted((a for a in agents if _num(ranks.get(a)) is not None),
                    key=lambda a: (ranks[a], _num(means.get(a)) or math.inf, a))
    best = ranked[0] if ranked else None
    out["best_agent"] = best

    out["friedman"] = _friedman(complete)

    if best is None:
        out["best_vs_others"] = _na("no agent has a finite total")
    elif len(agents) < 2:
        out["best_vs_others"] = _na("only one agent", best=best)
    elif len(complete) == 0:
        out["best_vs_others"] = _na("no complete blocks", best=best)
    else:
        others = [a for a in agents if a != best]
        out["best_vs_others"] = {"status": "ok", "best": best, "n_blocks": int(len(complete)),
                                 "tests": _pairwise(complete, best, others, alpha)}

    classics = [a for a in agents if is_classic(a)]
    focus_out: dict[str, Any] = {}
    for f in focus:
        if f not in agents:
            focus_out[f] = _na("agent not in results")
            continue
        rivals = [c for c in classics if c != f]
        if not rivals:
            focus_out[f] = _na("no classic agent in results")
            continue
        if len(complete) == 0:
            focus_out[f] = _na("no complete blocks")
            continue
        best_classic = min(rivals, key=lambda c: (means[c], c))
        one = _wilcoxon(complete[f].to_numpy(dtype=float),
                        complete[best_classic].to_numpy(dtype=float), alternative="less")
        one["alternative"] = "less"
        if one["status"] == "ok":
            one["significant"] = bool(one["pvalue"] < alpha)
        one["sentence"] = _headline(f, best_classic, one, alpha)
        focus_out[f] = {"status": "ok", "best_classic": best_classic,
                        "n_blocks": int(len(complete)),
                        "vs_classic": _pairwise(complete, f, rivals, alpha),
                        "one_sided": one}
    out["focus"] = focus_out

    summ = summarize(df) if len(df) else None
    per_scen: dict[str, Any] = {}
    for scen in _unique(df["scenario"]):
        sub = valid[valid["scenario"] == scen]
        groups = {a: sub.loc[sub["agent"] == a, "total"].to_numpy(dtype=float) for a in agents}
        if focus:
            refs = [f for f in focus if f in agents]
        else:
            srow = summ[(summ["scenario"] == scen)].dropna(subset=["mean_rank"])
            refs = [str(srow.iloc[0]["agent"])] if len(srow) else []
        per_scen[scen] = _anova_tukey(groups, refs)
    out["per_scenario"] = per_scen
    return out


def _fmt(x: Any, digits: int = 4) -> str:
    v = _num(x)
    if v is None:
        return "n/a"
    return f"{v:.{digits}g}"


def _fmt_p(p: Any) -> str:
    v = _num(p)
    if v is None:
        return "n/a"
    if v < 1e-4:
        return f"{v:.1e}"
    return f"{v:.3g}" if v < 0.1 else f"{v:.2f}"


def _headline(focus: str, classic: str, one: Mapping[str, Any], alpha: float) -> str:
    """One plain sentence: focus mean vs best classic mean and the one-sided p."""
    head = (f"{focus} mean {_fmt(one.get('mean_a'))} vs best classic {classic} "
            f"{_fmt(one.get('mean_b'))}")
    if one.get("status") != "ok":
        return f"{head}: one-sided Wilcoxon test n/a ({one.get('reason')})."
    verdict = ("significantly lower" if one["pvalue"] < alpha else "not significantly lower")
    return (f"{head}: one-sided Wilcoxon p = {_fmt_p(one['pvalue'])} over {one['n']} blocks "
            f"\u2014 {verdict} (\u03b1 = {alpha:g}).")


# --------------------------------------------------------------------------- plots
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


def convergence_plot(traces: Mapping[tuple, np.ndarray], scenario: str, agents: Sequence[str],
                     path: Path, budget: int | None = None, *,
                     focus: Sequence[str] = ()) -> Path:
    """Median and interquartile band of the best total cost against evaluations.

    :param traces: ``{(agent, scenario, seed): (evaluations,) array}``, each the
        best total after every cost evaluation (the first is the initial path).
    :param scenario: which scenario's traces to draw.
    :param agents: agents to draw, in legend order; agents without traces are skipped.
    :param path: output PNG, written atomically.
    :param budget: if given, every trace is cut or padded (with its last value)
        to ``budget + 1`` points; otherwise padded to the longest trace.
    :param focus: agents drawn with thicker lines.
    :return: ``path``.
    """
    per_agent: dict[str, list[np.ndarray]] = {}
    for key, tr in traces.items():
        if len(key) < 3 or str(key[1]) != str(scenario):
            continue
        arr = np.asarray(tr, dtype=float).ravel()
        if arr.size == 0:
            continue
        per_agent.setdefault(str(key[0]), []).append(arr)
    drawn = [str(a) for a in dict.fromkeys(agents) if str(a) in per_agent]
    fig = _new_figure((8.0, 5.0))
    ax = fig.add_subplot()
    if not drawn:
        ax.text(0.5, 0.5, "no traces for these agents", ha="center", va="center",
                transform=ax.transAxes)
    else:
        if budget is not None:
            length = int(budget) + 1
        else:
            length = max(t.size for a in drawn for t in per_agent[a])
        x = np.arange(length)
        all_vals = []
        for colour, a in zip(_colours(len(drawn)), drawn):
            m = np.vstack([_pad(t, length) for t in per_agent[a]])
            with np.errstate(all="ignore"), warnings.catch_warnings():
                warnings.simplefilter("ignore")
                q25, med, q75 = np.nanpercentile(m, [25, 50, 75], axis=0)
            all_vals.append(m[np.isfinite(m)])
            thick = a in focus
            ax.plot(x, med, color=colour, linewidth=2.6 if thick else 1.5,
                    label=f"{a} (n = {m.shape[0]})", zorder=3 if thick else 2)
            ax.fill_between(x, q25, q75, color=colour, alpha=0.18, linewidth=0, zorder=1)
        vals = np.concatenate(all_vals) if all_vals else np.empty(0)
        if _log_worthy(vals):
            _log_axis(ax, "y")
        ax.set_xlim(0, max(length - 1, 1))
        ax.legend(loc="upper right", fontsize="small", framealpha=0.9,
                  title="median, band = IQR", title_fontsize="small")
    ax.set_xlabel("cost evaluations")
    ax.set_ylabel("best total cost")
    ax.set_title(f"{scenario}: best total cost against cost evaluations")
    ax.grid(True, which="both", alpha=0.3)
    return _save(fig, Path(path))


def boxplot(results: pd.DataFrame, scenario: str, path: Path, *,
            focus: Sequence[str] = ()) -> Path:
    """Horizontal boxplots of the final totals per agent on one scenario.

    Agents are sorted by median total (best at the top) and coloured by
    family (focus, classic hyper-heuristic, fixed heuristic, GA, other); the
    figure grows with the number of agents so ~40 stay readable.

    :param results: as for :func:`summarize`.
    :param scenario: which scenario to draw.
    :param path: output PNG, written atomically.
    :param focus: agents to highlight.
    :return: ``path``.
    """
    df = _check_results(results)
    sub = df[(df["scenario"] == str(scenario))].dropna(subset=["total"])
    med = sub.groupby("agent")["total"].median().sort_values(kind="mergesort")
    names = list(med.index)
    n = len(names)
    fig = _new_figure((8.0, max(3.0, 0.27 * n + 1.6)))
    ax = fig.add_subplot()
    if n == 0:
        ax.text(0.5, 0.5, "no finite totals", ha="center", va="center", transform=ax.transAxes)
    else:
        data = [sub.loc[sub["agent"] == a, "total"].to_numpy(dtype=float) for a in names]
        pos = np.arange(n, 0, -1)  # best at the top
        horizontal = ({"orientation": "horizontal"} if _MPL_VERSION >= (3, 10)
                      else {"vert": False})
        bp = ax.boxplot(data, positions=pos, widths=0.6, **horizontal,
                        patch_artist=True, showfliers=True,
                        medianprops={"color": "black", "linewidth": 1.4},
                        flierprops={"marker": ".", "markersize": 3, "alpha": 0.6})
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
        handles = [Patch(facecolor=_FAMILY_COLOURS[f], alpha=0.7, edgecolor="0.3",
                         label=_FAMILY_LABELS[f]) for f in _FAMILY_COLOURS if f in present]
        # outside the axes, under the x label: boxes can sit anywhere inside
        fig.legend(handles=handles, loc="outside lower center", ncol=min(len(handles), 4),
                   fontsize="small", frameon=False)
    ax.set_xlabel("final best total cost (lower is better)")
    ax.set_title(f"{scenario}: final total cost per agent (sorted by median)")
    ax.grid(True, axis="x", which="both", alpha=0.3)
    return _save(fig, Path(path))


def _best_path_plot(scenario_obj: Any, name: str, agent: str, seed: Any, points: Any,
                    total: float | None, path: Path) -> tuple[Path, Any]:
    """Plan view and clearance profile of a best path, violating samples marked.

    Both panels mark the cost samples that violate C1–C4 with red crosses
    (:func:`uavpath_env.render.violations`); the title says feasible or
    infeasible and which constraints fail.

    :return: ``(path, violations)``, the :class:`uavpath_env.render.Violations`
        of the drawn path.
    """
    from uavpath_env.render import plot_clearance, plot_scenario, violations

    pts = np.asarray(points, dtype=float)
    viol = violations(scenario_obj, pts)
    cost = viol.detail.cost
    parts = [f"total {total:.4g}" if total is not None else f"total {float(cost.total):.4g}"]
    for attr, sym in (("objective", "J"), ("violation", "V")):
        v = _num(getattr(cost, attr, None))
        if v is not None:
            parts.append(f"{sym} {v:.4g}")
    fig = _new_figure((15.0, 6.8))
    ax_plan, ax_prof = fig.subplots(1, 2, width_ratios=(1.0, 1.15))
    plot_scenario(scenario_obj, pts, ax=ax_plan, title="plan view")
    plot_clearance(scenario_obj, pts, ax=ax_prof, title="clearance along the path")
    fig.suptitle(f"{name}: best path \u2014 {agent}, seed {seed}, {', '.join(parts)}\n"
                 f"{viol.summary}",
                 color="black" if viol.feasible else "#b2182b")
    fig.canvas.draw()  # let constrained layout settle the legend under the map
    return _save(fig, Path(path)), viol


# --------------------------------------------------------------------------- documents
@dataclass
class _Block:
    kind: str  # "h", "p", "table", "code", "img"
    text: str = ""
    level: int = 2
    header: Sequence[str] = ()
    rows: Sequence[Sequence[str]] = ()
    align: str = ""  # one of "l"/"r" per column


def _md_inline(text: str) -> str:
    return text.replace("|", "\\|")


def _to_markdown(blocks: Sequence[_Block]) -> str:
    out: list[str] = []
    for b in blocks:
        if b.kind == "h":
            out.append(f"{'#' * b.level} {b.text}")
        elif b.kind == "p":
            out.append(b.text)
        elif b.kind == "code":
            out.append(f"```yaml\n{b.text.rstrip()}\n```")
        elif b.kind == "img":
            out.append(f"![{b.text}]({b.header[0]})")
        elif b.kind == "table":
            align = b.align or "l" * len(b.header)
            lines = ["| " + " | ".join(_md_inline(h) for h in b.header) + " |",
                     "|" + "|".join("---:" if a == "r" else ":---" for a in align) + "|"]
            lines += ["| " + " | ".join(_md_inline(c) for c in r) + " |" for r in b.rows]
            out.append("\n".join(lines))
    return "\n\n".join(out) + "\n"


def _html_inline(text: str) -> str:
    s = html.escape(text, quote=False)
    s = re.sub(r"\*\*(.+?)\*\*", r"<strong>\1</strong>", s)
    return re.sub(r"`(.+?)`", r"<code>\1</code>", s)


_CSS = """
body { font-family: -apple-system, "Segoe UI", Helvetica, Arial, sans-serif; margin: 2em auto;
       max-width: 1100px; padding: 0 1em; color: #222; line-height: 1.45; }
h1 { border-bottom: 2px solid #3182bd; padding-bottom: .2em; }
h2 { border-bottom: 1px solid #ddd; padding-bottom: .15em; margin-top: 2em; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 3px 8px; }
th { background: #f0f4f8; }
tr:nth-child(even) td { background: #fafafa; }
td.r, th.r { text-align: right; font-variant-numeric: tabular-nums; }
td.l, th.l { text-align: left; }
pre { background: #f6f8fa; padding: .8em; overflow-x: auto; border-radius: 4px; }
img { max-width: 100%; height: auto; border: 1px solid #eee; margin: .5em 0; }
figure { margin: 1em 0; }
figcaption { font-size: .85em; color: #555; }
"""


def _to_html(blocks: Sequence[_Block], title: str) -> str:
    body: list[str] = []
    for b in blocks:
        if b.kind == "h":
            lvl = min(max(b.level, 1), 6)
            body.append(f"<h{lvl}>{_html_inline(b.text)}</h{lvl}>")
        elif b.kind == "p":
            body.append(f"<p>{_html_inline(b.text)}</p>")
        elif b.kind == "code":
            body.append(f"<pre><code>{html.escape(b.text.rstrip())}</code></pre>")
        elif b.kind == "img":
            src = html.escape(b.header[0], quote=True)
            alt = html.escape(b.text, quote=True)
            body.append(f'<figure><img src="{src}" alt="{alt}">'
                        f"<figcaption>{html.escape(b.text)}</figcaption></figure>")
        elif b.kind == "table":
            align = b.align or "l" * len(b.header)
            head = "".join(f'<th class="{a}">{_html_inline(h)}</th>'
                           for h, a in zip(b.header, align))
            rows = "\n".join("<tr>" + "".join(f'<td class="{a}">{_html_inline(c)}</td>'
                                              for c, a in zip(r, align)) + "</tr>"
                             for r in b.rows)
            body.append(f"<table>\n<thead><tr>{head}</tr></thead>\n<tbody>\n{rows}\n"
                        "</tbody>\n</table>")
    return ("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            f"<title>{html.escape(title)}</title>\n<style>{_CSS}</style>\n</head>\n<body>\n"
            + "\n".join(body) + "\n</body>\n</html>\n")


def _plain(obj: Any) -> Any:
    """Config values as YAML/JSON-safe builtins."""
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


def _pct(x: Any) -> str:
    v = _num(x)
    return "n/a" if v is None else f"{100.0 * v:.0f}%"


def _points(x: Any) -> str:
    v = _num(x)
    return "n/a" if v is None else f"{v:g}"


_MODES = ("feasibility_first", "weighted")


def _constraints_mode(lookup: Mapping[str, Any], scen_order: Sequence[str],
                      cfg: Any) -> str | None:
    """``"feasibility_first"``, ``"weighted"``, ``"mixed"`` or ``None`` (unknown).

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


def _reading_note(mode: str | None) -> str:
    """How to read the totals, honest about the constraint mode."""
    ranks = ("Mean rank is the rank among agents within each (scenario, seed) block (1 = best, "
             "ties averaged); F1 points follow CHeSC (10, 8, 6, 5, 4, 3, 2, 1 by median total "
             "per scenario). A path is feasible when it violates none of the hard constraints "
             "C1 collision, C2 clearance, C3 curvature, C4 threats (SPEC \u00a74); mean J is "
             "the mean objective J = w5\u00b7n5 + w6\u00b7n6 (length, line of sight) over the "
             "feasible runs only.")
    ff = ("Totals are feasibility first: a feasible final path costs its objective "
          "J \u2264 J_max = w5 + w6, an infeasible one J_max + 1 + V (V its weighted "
          "violation), so every feasible path beats every infeasible one. Means of totals mix "
          "these two ranges and are no measure of quality; read the feasible rate first, then "
          "the mean rank (rank-based, so it orders feasibility first correctly) and the mean "
          "J of the feasible runs.")
    if mode == "feasibility_first":
        return "All numbers are final best total costs (lower is better). " + ff + " " + ranks
    if mode == "weighted":
        return ("All numbers are final best total costs, the paper's weighted sum of the six "
                "normalized terms (Eq. 1; lower is better): a path may cost less than a "
                "feasible one while crossing a threat, so read the feasible rate beside "
                "it. " + ranks)
    lead = ("Scenarios differ in their `constraints` mode. " if mode == "mixed"
            else "The scenarios' `constraints` mode was not given. ")
    return ("All numbers are final best total costs (lower is better). " + lead
            + "Under `feasibility_first` (the default): " + ff + " " + ranks)


def _etf(x: Any) -> str:
    v = _num(x)
    if v is None:
        return "n/a"
    return f"{v:.0f}" if abs(v) >= 100 else f"{v:.4g}"


def _reached(n_reached: Any, n_runs: Any) -> str:
    v = _num(n_reached)
    return "n/a" if v is None else f"{int(v)} of {int(n_runs)}"


def _infeasibility_blocks(inf: pd.DataFrame, focus: Sequence[str]) -> list[_Block]:
    B = [_Block("h", "Why infeasible", 2)]
    B.append(_Block("p", (
        "Per agent over all its runs: the share of runs whose final best path violates each "
        "hard constraint (raw term f1..f4 > 0: C1 a sample at or under the ground, C2 a "
        "clearance test failed \u2014 3 \u00d7 3 node neighbourhood under d_min or above "
        "d_max, C3 an angle below theta_min, C4 a sample inside a threat). A run can violate "
        "several, so the shares need not add up to 1 \u2212 feasible. Evaluations to "
        "feasible: the cost evaluation at which a run first held a feasible path, over the "
        "runs that reached one. Sorted by feasible rate, then mean rank.")))
    names = [c[2] for c in CONSTRAINTS]
    B.append(_Block("table", header=["agent", "feasible", *names, "reached feasible",
                                     "evals to feasible (median)", "(mean)", "runs"],
                    rows=[[r.agent + (" \u2605" if r.agent in focus else ""),
                           _pct(r.feasible_rate), *(_pct(getattr(r, c[0])) for c in CONSTRAINTS),
                           _reached(r.n_reached_feasible, r.n_runs),
                           _etf(r.median_evals_to_feasible), _etf(r.mean_evals_to_feasible),
                           str(int(r.n_runs))] for r in inf.itertuples(index=False)],
                    align="lrrrrrrrrr"))
    return B


def _test_rows(tests: Sequence[Mapping[str, Any]], alpha: float) -> list[list[str]]:
    rows = []
    for t in tests:
        if t.get("status") != "ok":
            rows.append([t["agent"], _fmt(t.get("mean_b")), _fmt(t.get("median_diff")),
                         "n/a", "n/a", "n/a", f"n/a: {t.get('reason')}"])
            continue
        sig = "yes" if t.get("significant") else "no"
        note = t.get("note", "")
        rows.append([t["agent"], _fmt(t.get("mean_b")), _fmt(t.get("median_diff")),
                     _fmt(t.get("statistic")), _fmt_p(t.get("pvalue")),
                     _fmt_p(t.get("p_holm")), sig + (f" ({note})" if note else "")])
    return rows


def _feasibility_of(overall: pd.DataFrame | None, agent: str) -> str:
    """``"feasible 80%, mean J 0.123"`` from the summary's ``"ALL"`` rows."""
    if overall is None or agent not in overall.index:
        return "feasible n/a, mean J n/a"
    r = overall.loc[agent]
    return f"feasible {_pct(r['feasible_rate'])}, mean J {_fmt(r['mean_objective_feasible'])}"


def _statistics_blocks(st: Mapping[str, Any], scen_order: Sequence[str],
                       mode: str | None = None,
                       overall: pd.DataFrame | None = None) -> list[_Block]:
    """The statistics section; ``overall``: the summary's ``"ALL"`` rows indexed by agent."""
    alpha = st["alpha"]
    B: list[_Block] = [_Block("h", "Statistics", 2)]
    if mode == "weighted":
        order = "lower total is better."
    else:
        order = ("lower total is better"
                 + (" and, under `feasibility_first`" if mode != "feasibility_first" else "")
                 + ", any feasible run beats any infeasible one. The Friedman and Wilcoxon "
                 "signed-rank tests work on ranks, so they respect that order; the means in the "
                 "tables (and the ANOVA and Tukey HSD, which compare means) mix the feasible "
                 "range with the infeasible one and are only a rough guide.")
    B.append(_Block("p", (
        f"Blocks are (scenario, seed) pairs: {st['n_blocks']} in all, "
        f"{st['n_complete_blocks']} complete (every agent has a finite total), "
        f"{st['n_dropped_blocks']} incomplete block(s) dropped from the paired tests. "
        f"Significance level \u03b1 = {alpha:g}; " + order)))
    if st.get("n_nonfinite_totals"):
        B.append(_Block("p", f"{st['n_nonfinite_totals']} non-finite total(s) were treated as "
                             "missing runs."))
    if st.get("n_duplicate_rows_averaged"):
        B.append(_Block("p", f"{st['n_duplicate_rows_averaged']} duplicate agent/scenario/seed "
                             "row(s) were averaged for the paired tests."))

    B.append(_Block("h", "Friedman test", 3))
    fr = st["friedman"]
    if fr["status"] == "ok":
        B.append(_Block("p", (
            f"Friedman test over {fr['n_agents']} agents and {fr['n_blocks']} complete blocks: "
            f"\u03c7\u00b2 = {_fmt(fr['statistic'])}, p = {_fmt_p(fr['pvalue'])} \u2014 "
            + ("the agents differ significantly." if fr["pvalue"] < alpha
               else "no significant difference between the agents."))))
    else:
        B.append(_Block("p", f"Friedman test: n/a ({fr['reason']})."))

    header = ["agent", "agent mean", "median diff", "W", "p", "p (Holm)",
              f"significant at {alpha:g}"]
    align = "lrrrrrl"
    B.append(_Block("h", "Best agent against every other agent", 3))
    bvo = st["best_vs_others"]
    if bvo["status"] == "ok":
        best = bvo["best"]
        B.append(_Block("p", (
            f"Best agent by mean rank: **{best}** (mean rank "
            f"{_fmt(st['mean_ranks'].get(best), 3)}, {_feasibility_of(overall, best)}, mean "
            f"total {_fmt(st['mean_totals'].get(best))}). Two-sided Wilcoxon signed-rank tests "
            f"paired on {bvo['n_blocks']} blocks, Holm-corrected; median diff = median of "
            f"({best} \u2212 agent).")))
        B.append(_Block("table", header=header, rows=_test_rows(bvo["tests"], alpha),
                        align=align))
    else:
        B.append(_Block("p", f"n/a ({bvo['reason']})."))

    B.append(_Block("h", "Focus agents against the classic hyper-heuristics", 3))
    if not st["focus"]:
        B.append(_Block("p", "No focus agents were given."))
    for f, fo in st["focus"].items():
        B.append(_Block("h", f, 4))
        if fo["status"] != "ok":
            B.append(_Block("p", f"{f}: n/a ({fo['reason']})."))
            continue
        B.append(_Block("p", "**Headline:** " + fo["one_sided"]["sentence"]))
        bc = fo["best_classic"]
        B.append(_Block("p", (
            f"Beside it: {f} mean rank {_fmt(st['mean_ranks'].get(f), 3)}, "
            f"{_feasibility_of(overall, f)}; {bc} mean rank "
            f"{_fmt(st['mean_ranks'].get(bc), 3)}, {_feasibility_of(overall, bc)} "
            f"(best classic = lowest mean total over the complete blocks).")))
        B.append(_Block("p", (
            f"Two-sided Wilcoxon signed-rank tests of {f} against each classic agent, paired "
            f"on {fo['n_blocks']} blocks, Holm-corrected; median diff = median of "
            f"({f} \u2212 agent).")))
        B.append(_Block("table", header=header, rows=_test_rows(fo["vs_classic"], alpha),
                        align=align))

    B.append(_Block("h", "Per-scenario one-way ANOVA and Tukey HSD", 3))
    rows = []
    for scen in scen_order:
        an = st["per_scenario"][scen]["anova"]
        if an["status"] == "ok":
            rows.append([scen, _fmt(an["F"]), f"{an['df_between']}, {an['df_within']}",
                         _fmt_p(an["pvalue"])])
        else:
            rows.append([scen, "n/a", "n/a", f"n/a: {an['reason']}"])
    B.append(_Block("table", header=["scenario", "F", "df", "p"], rows=rows, align="lrrl"))
    for scen in scen_order:
        tk = st["per_scenario"][scen]["tukey"]
        B.append(_Block("h", f"Tukey HSD \u2014 {scen}", 4))
        if tk["status"] != "ok":
            B.append(_Block("p", f"n/a ({tk['reason']})."))
            continue
        B.append(_Block("p", (
            f"Pairs involving {', '.join(tk['reference'])}; mean diff = mean(a) \u2212 mean(b), "
            f"{100 * tk['confidence_level']:.0f}% family-wise confidence interval.")))
        B.append(_Block("table", header=["a", "b", "mean diff", "95% CI", "p"],
                        rows=[[p["a"], p["b"], _fmt(p["mean_diff"]),
                               f"[{_fmt(p['ci_low'])}, {_fmt(p['ci_high'])}]",
                               _fmt_p(p["pvalue"])] for p in tk["pairs"]],
                        align="llrrr"))
    return B


def write_report(results: pd.DataFrame, traces: Mapping[tuple, np.ndarray] | None,
                 out_dir: Path, *, scenarios: Any = None,
                 best_paths: Mapping[str, tuple] | None = None, focus: Sequence[str] = (),
                 title: str = "uavpath evaluation", config: Mapping[str, Any] | None = None,
                 curve_agents: int = 6) -> ReportPaths:
    """Write the evaluation report.

    Files (all written atomically: temporary file, then :func:`os.replace`):
    ``out_dir/summary.csv`` (:func:`summarize`), ``out_dir/statistics.json``
    (:func:`statistics`), ``out_dir/report.md``, ``out_dir/report.html`` (the
    same content, self-contained styling, images linked relatively) and
    ``out_dir/plots/*.png``: per scenario a boxplot, a convergence plot (the
    focus agents, the scenario's ``curve_agents`` best agents by mean rank and
    SR-IE when present) and, with ``best_paths`` and ``scenarios``, the best
    path drawn with :func:`uavpath_env.render.plot_scenario`.

    :param results: as for :func:`summarize`.
    :param traces: ``{(agent, scenario, seed): best-so-far array}`` (may be empty or None).
    :param out_dir: output directory (created).
    :param scenarios: a :class:`uavpath_env.ScenarioSet`, a dict name -> Scenario, or
        an iterable of scenarios, used to draw the best paths.
    :param best_paths: ``{scenario name: (agent, seed, (n, 3) control points)}``.
    :param focus: agents to highlight and to test against the classic agents.
    :param title: report title.
    :param config: the evaluation's resolved configuration, shown as YAML; an
        integer ``budget`` in it fixes the convergence plots' x range.
    :param curve_agents: how many best agents per scenario the convergence plots show.
    :return: the paths written.
    """
    out_dir = Path(out_dir)
    plots_dir = out_dir / "plots"
    plots_dir.mkdir(parents=True, exist_ok=True)
    df = _check_results(results)
    focus = [str(f) for f in focus]
    traces = traces or {}
    summ = summarize(df)
    inf = infeasibility(df)
    st = statistics(df, focus)
    scen_order = _unique(df["scenario"])
    lookup = _scenario_lookup(scenarios)
    cfg = _plain(config) if config is not None else None
    mode = _constraints_mode(lookup, scen_order, cfg)
    budget = cfg.get("budget") if isinstance(cfg, dict) else None
    if isinstance(cfg, dict) and cfg.get("budget_mode", "evaluations") != "evaluations":
        budget = None  # an iteration budget does not bound the traces' lengths
    budget = budget if isinstance(budget, int) and not isinstance(budget, bool) \
        and budget > 0 else None

    summary_csv = atomic_write_text(out_dir / "summary.csv", summ.to_csv(index=False))
    stats_json = atomic_write_text(out_dir / "statistics.json",
                                    json.dumps(st, indent=2, allow_nan=False) + "\n")

    seeds = df["seed"].nunique() if len(df) else 0
    agents = _unique(df["agent"])
    B: list[_Block] = [_Block("h", title, 1)]
    B.append(_Block("p", (
        f"{len(agents)} agents, {len(scen_order)} scenarios, {seeds} seeds, {len(df)} runs"
        + (f", constraints `{mode}`" if mode in _MODES else "") + ". "
        + _reading_note(mode))))
    if focus:
        B.append(_Block("p", "Focus agents: " + ", ".join(focus) + "."))
    B.append(_Block("h", "Configuration", 2))
    if cfg is None:
        B.append(_Block("p", "No configuration was given."))
    else:
        B.append(_Block("code", yaml.safe_dump(cfg, sort_keys=False, allow_unicode=True)))

    overall = summ[summ["scenario"] == ALL]
    B.append(_Block("h", "Overall", 2))
    B.append(_Block("p", "Mean rank over all blocks, feasible rate over all runs, mean J "
                         "over all feasible runs, mean of the per-scenario mean totals, total "
                         "F1 points; sorted by mean rank."))
    B.append(_Block("table", header=["#", "agent", "mean rank", "feasible", "mean J (feasible)",
                                     "mean of means", "F1 points", "runs"],
                    rows=[[str(i + 1), r.agent + (" \u2605" if r.agent in focus else ""),
                           _fmt(r.mean_rank, 3), _pct(r.feasible_rate),
                           _fmt(r.mean_objective_feasible), _fmt(r.mean), _points(r.f1_points),
                           str(int(r.n_runs))]
                          for i, r in enumerate(overall.itertuples(index=False))],
                    align="rlrrrrrr"))
    if focus:
        B.append(_Block("p", "\u2605 focus agent."))
    B.extend(_infeasibility_blocks(inf, focus))

    plots: list[Path] = []
    B.append(_Block("h", "Scenarios", 2))
    used: set[str] = set()
    for scen in scen_order:
        B.append(_Block("h", scen, 3))
        rows = summ[summ["scenario"] == scen]
        B.append(_Block("table", header=["#", "agent", "mean rank", "feasible",
                                         "mean J (feasible)", "best feasible total", "median",
                                         "mean \u00b1 sd", "F1 points", "runs"],
                        rows=[[str(i + 1), r.agent + (" \u2605" if r.agent in focus else ""),
                               _fmt(r.mean_rank, 3), _pct(r.feasible_rate),
                               _fmt(r.mean_objective_feasible), _fmt(r.best_feasible_total),
                               _fmt(r.median), f"{_fmt(r.mean)} \u00b1 {_fmt(r.sd, 2)}",
                               _points(r.f1_points), str(int(r.n_runs))]
                              for i, r in enumerate(rows.itertuples(index=False))],
                        align="rlrrrrrrrr"))
        slug, k = _slug(scen), 1
        while slug in used:  # distinct names may share a slug ("a b", "a_b")
            k += 1
            slug = f"{_slug(scen)}-{k}"
        used.add(slug)
        bp = boxplot(df, scen, plots_dir / f"boxplot_{slug}.png", focus=focus)
        plots.append(bp)
        B.append(_Block("img", f"{scen}: final total cost per agent",
                        header=[f"plots/{bp.name}"]))
        ranked = [a for a in rows.dropna(subset=["mean_rank"])["agent"]]
        chosen = [f for f in focus if f in agents] + ranked[:max(int(curve_agents), 0)]
        if REFERENCE_AGENT in agents:
            chosen.append(REFERENCE_AGENT)
        chosen = list(dict.fromkeys(chosen))
        if any(len(k) >= 3 and str(k[1]) == scen and str(k[0]) in chosen for k in traces):
            cp = convergence_plot(traces, scen, chosen, plots_dir / f"convergence_{slug}.png",
                                  budget=budget, focus=focus)
            plots.append(cp)
            B.append(_Block("img", f"{scen}: best total cost against cost evaluations",
                            header=[f"plots/{cp.name}"]))
        else:
            B.append(_Block("p", "No convergence traces for this scenario."))
        if best_paths and scen in best_paths:
            agent, seed, pts = best_paths[scen]
            if scen in lookup:
                hit = df[(df["scenario"] == scen) & (df["agent"] == str(agent))
                         & (df["seed"] == seed)]["total"]
                total = _num(hit.iloc[0]) if len(hit) else None
                pp, viol = _best_path_plot(lookup[scen], scen, str(agent), seed, pts, total,
                                           plots_dir / f"best_path_{slug}.png")
                plots.append(pp)
                B.append(_Block("img", f"{scen}: best path ({agent}, seed {seed}), "
                                       f"{viol.summary}; red crosses: violating samples",
                                header=[f"plots/{pp.name}"]))
            else:
                B.append(_Block("p", f"Best path ({agent}, seed {seed}) not drawn: scenario "
                                     f"{scen!r} was not given in `scenarios`."))

    B.extend(_statistics_blocks(st, scen_order, mode, overall.set_index("agent")))

    md = atomic_write_text(out_dir / "report.md", _to_markdown(B))
    page = atomic_write_text(out_dir / "report.html", _to_html(B, title))
    return ReportPaths(markdown=md, html=page, plots=plots, summary_csv=summary_csv,
                       statistics_json=stats_json)
