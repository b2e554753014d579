"""The numbers of an evaluation report: summaries, ranks, Formula-1 points.

Input is the long results table of an evaluation, one row per agent x scenario
x seed (columns ``agent``, ``scenario``, ``seed``, ``total`` and, optionally,
``feasible``, ``violation``, ``objective``, ``evals_to_feasible``, ``n1..n6``,
``f1..f6``, ``evaluations``, ``steps``, ``wall_seconds``).  Lower total is
better everywhere.  Optional columns that a results table lacks (older
results) give NaN.  The significance tests on the same table are in
:mod:`experiments.report.significance`.

This module needs numpy and pandas only: it imports no matplotlib.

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
is_classic
    Whether an agent is one of the 21 classic hyper-heuristics.

The helpers :func:`check_results`, :func:`block_ranks`, :func:`unique`,
:func:`finite`, :func:`na`, :func:`format_number`, :func:`format_p` and
:func:`format_percent` are shared with the other modules of this package.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

__all__ = [
    "ALL",
    "CLASSIC_PATTERN",
    "CONSTRAINTS",
    "F1_POINTS",
    "INFEASIBILITY_COLUMNS",
    "REFERENCE_AGENT",
    "SUMMARY_COLUMNS",
    "flag_column",
    "infeasibility",
    "is_classic",
    "summarize",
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
SUMMARY_COLUMNS = (
    "agent",
    "scenario",
    "mean",
    "sd",
    "median",
    "feasible_rate",
    "certified_rate",
    "mean_objective_feasible",
    "best_feasible_total",
    "median_evals_to_feasible",
    "mean_rank",
    "f1_points",
    "n_runs",
)
#: The hard constraints C1–C4 (SPEC §4 terms 1–4): (column of
#: :func:`infeasibility`, raw-term column of the results, name in the report).
CONSTRAINTS = (
    ("c1_collision", "f1", "C1 collision"),
    ("c2_clearance", "f2", "C2 clearance"),
    ("c3_curvature", "f3", "C3 curvature"),
    ("c4_threats", "f4", "C4 threats"),
)
#: Columns of :func:`infeasibility`, in order.
INFEASIBILITY_COLUMNS = (
    "agent",
    "n_runs",
    "feasible_rate",
    "certified_rate",
    *(c[0] for c in CONSTRAINTS),
    "feasible_not_certified",
    "n_reached_feasible",
    "median_evals_to_feasible",
    "mean_evals_to_feasible",
    "mean_rank",
)
_REQUIRED = ("agent", "scenario", "seed", "total")


# --------------------------------------------------------------------------- helpers
def is_classic(agent: str) -> bool:
    """Tell whether ``agent`` is one of the 21 classic hyper-heuristics (``"SR-OI"``, ...)."""
    return bool(CLASSIC_PATTERN.match(str(agent)))


def check_results(results: pd.DataFrame) -> pd.DataFrame:
    """Validate the results table and return a cleaned copy.

    Parameters
    ----------
    results : pandas.DataFrame
        The long results table (at least ``agent``, ``scenario``, ``seed``, ``total``).

    Returns
    -------
    pandas.DataFrame
        A copy with ``agent`` and ``scenario`` as strings and non-finite
        totals as NaN (they count as missing runs).

    Raises
    ------
    ValueError
        If ``results`` is no DataFrame or lacks a required column.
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


def unique(seq: Sequence[str] | pd.Series) -> list[str]:
    """Return the distinct values of ``seq`` as strings, in order of first appearance."""
    return list(dict.fromkeys(str(v) for v in seq))


def finite(x: Any) -> float | None:
    """Return ``x`` as a finite Python float, or ``None``."""
    try:
        v = float(x)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def format_number(x: Any, digits: int = 4) -> str:
    """Format ``x`` with ``digits`` significant digits (``"n/a"`` if not finite)."""
    v = finite(x)
    if v is None:
        return "n/a"
    return f"{v:.{digits}g}"


def format_p(p: Any) -> str:
    """Format a p-value: ``1.2e-05``, ``0.0123``, ``0.45`` (``"n/a"`` if not finite)."""
    v = finite(p)
    if v is None:
        return "n/a"
    if v < 1e-4:
        return f"{v:.1e}"
    return f"{v:.3g}" if v < 0.1 else f"{v:.2f}"


def format_percent(x: Any) -> str:
    """Format a fraction as a whole percentage, ``"80%"`` (``"n/a"`` if not finite)."""
    v = finite(x)
    return "n/a" if v is None else f"{100.0 * v:.0f}%"


def na(reason: str, **extra: Any) -> dict[str, Any]:
    """Return the ``{"status": "n/a", "reason": ...}`` of a part that cannot be computed."""
    return {"status": "n/a", "reason": reason, **extra}


def _flag(v: Any) -> float:
    """Read a results cell as feasible (1.0), infeasible (0.0) or missing (NaN).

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


def flag_column(values: pd.Series) -> pd.Series:
    """A results column of flags (``feasible``, ``certified``) as booleans; missing is False.

    Each cell is read as :func:`_flag` reads it (booleans, numbers, the
    strings of a CSV round trip).
    """
    return values.map(_flag).astype(float) == 1.0


def _feasible_col(df: pd.DataFrame) -> pd.Series:
    """``feasible`` as 1.0 / 0.0 / NaN (all NaN without that column)."""
    if "feasible" not in df.columns:
        return pd.Series(np.nan, index=df.index, dtype=float)
    return df["feasible"].map(_flag).astype(float)


def _certified_col(df: pd.DataFrame) -> pd.Series:
    """``certified`` (the flown check of SPEC §4) as 1.0 / 0.0 / NaN (NaN without the column)."""
    if "certified" not in df.columns:
        return pd.Series(np.nan, index=df.index, dtype=float)
    return df["certified"].map(_flag).astype(float)


def _num_col(df: pd.DataFrame, name: str) -> pd.Series:
    """Read a numeric column, non-finite values as NaN (all NaN when it is absent)."""
    if name not in df.columns:
        return pd.Series(np.nan, index=df.index, dtype=float)
    v = pd.to_numeric(df[name], errors="coerce").astype(float)
    return v.where(np.isfinite(v))


def block_ranks(df: pd.DataFrame) -> pd.Series:
    """Rank each row's total among the rows of its (scenario, seed) block (1 = best)."""
    return df.groupby(["scenario", "seed"], sort=False)["total"].rank(
        method="average", ascending=True
    )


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


# --------------------------------------------------------------------------- summary
def _summary_inputs(df: pd.DataFrame) -> pd.DataFrame:
    """Add the helper columns ``_feasible``, ``_objective``, ... that the summary averages."""
    df["_feasible"] = _feasible_col(df)
    df["_certified"] = _certified_col(df)
    feasible = df["_feasible"] == 1.0
    df["_objective"] = _num_col(df, "objective").where(feasible)
    df["_feasible_total"] = df["total"].where(feasible)
    df["_etf"] = _num_col(df, "evals_to_feasible")
    df["_rank"] = block_ranks(df)
    return df


def _per_scenario_summary(df: pd.DataFrame) -> pd.DataFrame:
    """One row per (agent, scenario), with F1 points awarded per scenario."""
    g = df.groupby(["agent", "scenario"], sort=False)
    per = pd.DataFrame(
        {
            "mean": g["total"].mean(),
            "sd": g["total"].std(ddof=1),
            "median": g["total"].median(),
            "feasible_rate": g["_feasible"].mean(),
            "certified_rate": g["_certified"].mean(),
            "mean_objective_feasible": g["_objective"].mean(),
            "best_feasible_total": g["_feasible_total"].min(),
            "median_evals_to_feasible": g["_etf"].median(),
            "mean_rank": g["_rank"].mean(),
            "n_runs": g["total"].count().astype(int),
        }
    ).reset_index()
    per["f1_points"] = 0.0
    for idx in per.groupby("scenario", sort=False).groups.values():
        pts = _f1_points(per.loc[idx, "median"])
        per.loc[idx, "f1_points"] = pts.to_numpy()
    return per


def _overall_summary(df: pd.DataFrame, per: pd.DataFrame) -> pd.DataFrame:
    """Compute the ``"ALL"`` row of every agent (see :func:`summarize`)."""
    ga = df.groupby("agent", sort=False)
    pa = per.groupby("agent", sort=False)
    agg = pd.DataFrame(
        {
            "mean": pa["mean"].mean(),
            "sd": pa["mean"].std(ddof=1),
            "median": pa["median"].median(),
            "feasible_rate": ga["_feasible"].mean(),
            "certified_rate": ga["_certified"].mean(),
            "mean_objective_feasible": ga["_objective"].mean(),
            "best_feasible_total": np.nan,
            "median_evals_to_feasible": ga["_etf"].median(),
            "mean_rank": ga["_rank"].mean(),
            "f1_points": pa["f1_points"].sum(),
            "n_runs": ga["total"].count().astype(int),
        }
    ).reset_index()
    agg["scenario"] = ALL
    return agg


def summarize(results: pd.DataFrame) -> pd.DataFrame:
    """Per-(agent, scenario) summary of final totals.

    Parameters
    ----------
    results : pandas.DataFrame
        One row per agent x scenario x seed with at least ``agent``,
        ``scenario``, ``seed``, ``total`` (final best cost, lower is better)
        and, optionally, ``feasible``, ``objective`` and ``evals_to_feasible``.
        Non-finite totals count as missing runs.

    Returns
    -------
    pandas.DataFrame
        Columns :data:`SUMMARY_COLUMNS` (always all of them; a column computed
        from an optional results column that is absent is NaN):
        ``mean``, ``sd`` (``ddof=1``; NaN for one run), ``median`` of the totals;
        ``feasible_rate`` (fraction of runs with ``feasible`` true);
        ``certified_rate`` (fraction with ``certified`` true: the flown check
        of SPEC §4 holds, the path keeps every constraint all along the curve);
        ``mean_objective_feasible`` (mean ``objective`` J over the feasible
        runs); ``best_feasible_total`` (smallest finite total among the
        feasible runs); ``median_evals_to_feasible`` (over the runs that
        reached a feasible path); ``mean_rank`` (the agent's rank among the
        agents of each (scenario, seed) block, average ties, 1 = best, averaged
        over its blocks); ``f1_points`` (CHeSC Formula-1: agents ranked by
        median total per scenario, 10, 8, 6, 5, 4, 3, 2, 1 points to the first
        eight, tied agents share the average of their places' points);
        ``n_runs``.

        Each agent also gets a ``scenario == "ALL"`` row: ``mean`` is the mean
        of its per-scenario means, ``sd`` the sd of those means, ``median`` the
        median of its per-scenario medians, ``mean_rank`` its mean rank over
        all its blocks, ``f1_points`` the sum over scenarios, the feasibility
        columns and ``n_runs`` over all its runs; ``best_feasible_total`` is NaN
        there (totals of different scenarios do not compare).

        Rows are ordered by scenario (first appearance, ``"ALL"`` last), then
        mean rank, then agent name.
    """
    df = check_results(results)
    if df.empty:
        return pd.DataFrame(
            {
                c: pd.Series(dtype=object if c in ("agent", "scenario") else float)
                for c in SUMMARY_COLUMNS
            }
        )
    df = _summary_inputs(df)
    per = _per_scenario_summary(df)
    out = pd.concat([per, _overall_summary(df, per)], ignore_index=True)
    order = {s: i for i, s in enumerate([*unique(df["scenario"]), ALL])}
    out["_order"] = out["scenario"].map(order)
    out = out.sort_values(["_order", "mean_rank", "agent"], na_position="last", kind="mergesort")
    out = out[list(SUMMARY_COLUMNS)].reset_index(drop=True)
    out["n_runs"] = out["n_runs"].astype(int)
    return out


def infeasibility(results: pd.DataFrame) -> pd.DataFrame:
    """Per agent, why its final best paths are infeasible.

    Parameters
    ----------
    results : pandas.DataFrame
        As for :func:`summarize`; the shares need the raw terms ``f1..f4``
        (a path violates constraint Cq iff ``fq > 0``, SPEC §4).

    Returns
    -------
    pandas.DataFrame
        One row per agent with columns :data:`INFEASIBILITY_COLUMNS`:
        ``n_runs`` (rows of the agent, all scenarios); ``feasible_rate`` (as in
        :func:`summarize`'s ``"ALL"`` row); ``certified_rate`` (likewise);
        ``c1_collision`` .. ``c4_threats``:
        the share of *all* the agent's runs (with a finite ``f_q``) whose final
        best path violates that constraint, NaN without the column (a run can
        violate several, so the shares need not add up to ``1 - feasible_rate``);
        ``feasible_not_certified`` (the share feasible at the constraint samples
        whose flown check fails: they graze a constraint between samples; NaN
        without a ``certified`` column); ``n_reached_feasible`` (runs with an
        ``evals_to_feasible``; NaN without the column),
        ``median_evals_to_feasible`` and ``mean_evals_to_feasible`` over those
        runs; ``mean_rank`` (as in :func:`summarize`).  Sorted by feasible rate
        (highest first), then mean rank, then agent.
    """
    df = check_results(results)
    if df.empty:
        return pd.DataFrame(
            {c: pd.Series(dtype=object if c == "agent" else float) for c in INFEASIBILITY_COLUMNS}
        )
    df["_feasible"] = _feasible_col(df)
    df["_certified"] = _certified_col(df)
    df["_fnc"] = (
        ((df["_feasible"] == 1.0) & (df["_certified"] == 0.0))
        .astype(float)
        .where(df["_certified"].notna())
    )
    df["_rank"] = block_ranks(df)
    df["_etf"] = _num_col(df, "evals_to_feasible")
    cols: dict[str, pd.Series] = {}
    for key, raw, _ in CONSTRAINTS:
        v = _num_col(df, raw)
        df[key] = (v > 0.0).astype(float).where(v.notna())
    g = df.groupby("agent", sort=False)
    cols["n_runs"] = g.size().astype(int)
    cols["feasible_rate"] = g["_feasible"].mean()
    cols["certified_rate"] = g["_certified"].mean()
    for key, _, _ in CONSTRAINTS:
        cols[key] = g[key].mean()
    cols["feasible_not_certified"] = g["_fnc"].mean()
    cols["n_reached_feasible"] = (
        g["_etf"].count().astype(float)
        if "evals_to_feasible" in df.columns
        else pd.Series(np.nan, index=cols["n_runs"].index)
    )
    cols["median_evals_to_feasible"] = g["_etf"].median()
    cols["mean_evals_to_feasible"] = g["_etf"].mean()
    cols["mean_rank"] = g["_rank"].mean()
    out = pd.DataFrame(cols).reset_index()
    out["_neg_feasible"] = -out["feasible_rate"]
    out = out.sort_values(
        ["_neg_feasible", "mean_rank", "agent"], na_position="last", kind="mergesort"
    )
    out = out[list(INFEASIBILITY_COLUMNS)].reset_index(drop=True)
    out["n_runs"] = out["n_runs"].astype(int)
    return out
