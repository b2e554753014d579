"""Significance tests of an evaluation's agents on their final totals.

The input is the results table of :mod:`experiments.report.stats`; lower
total is better.  Like that module, this one imports no matplotlib.

Functions
---------
compare_agents
    Friedman test, Holm-corrected Wilcoxon signed-rank tests (best agent vs
    the others; each focus agent vs the classic hyper-heuristics, with the
    one-sided "focus < best classic" headline), per-scenario one-way ANOVA
    and Tukey HSD.  Returns plain JSON-serialisable dicts; degenerate input
    gives ``"status": "n/a"`` with a reason instead of an exception.
holm
    Holm step-down adjustment of p-values.
tukey_pairs
    Tukey HSD for selected pairs of samples.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd
from scipy import stats as sps

from experiments.report.stats import (
    block_ranks,
    check_results,
    finite,
    format_number,
    format_p,
    is_classic,
    na,
    summarize,
    unique,
)

__all__ = ["compare_agents", "holm", "tukey_pairs"]


def holm(pvalues: Sequence[float | None]) -> list[float | None]:
    """Holm step-down adjusted p-values.

    Sort the ``m`` valid p-values ascending, multiply the ``i``-th (0-based)
    by ``m - i``, take the running maximum and clip at 1.  ``None`` or NaN
    entries are not counted in ``m`` and stay ``None``.

    Parameters
    ----------
    pvalues : sequence of float or None
        Raw p-values in any order.

    Returns
    -------
    list of float or None
        Adjusted p-values in the input order.
    """
    vals = [finite(p) for p in pvalues]
    present = {i: v for i, v in enumerate(vals) if v is not None}
    out: list[float | None] = [None] * len(vals)
    m = len(present)
    order = sorted(present, key=present.__getitem__)
    running = 0.0
    for rank, i in enumerate(order):
        adj = min(1.0, (m - rank) * present[i])
        running = max(running, adj)
        out[i] = running
    return out


def _quiet(fn, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with np.errstate(all="ignore"):
            return fn(*args, **kwargs)


def _wilcoxon(a: np.ndarray, b: np.ndarray, alternative: str = "two-sided") -> dict[str, Any]:
    """Paired Wilcoxon signed-rank test of ``a - b`` (``zero_method="zsplit"``)."""
    n = int(a.size)
    res: dict[str, Any] = {
        "n": n,
        "mean_a": finite(np.mean(a)) if n else None,
        "mean_b": finite(np.mean(b)) if n else None,
        "median_diff": finite(np.median(a - b)) if n else None,
    }
    if n == 0:
        return {**res, **na("no complete blocks")}
    d = a - b
    if np.all(d == 0):
        return {
            **res,
            "status": "ok",
            "statistic": 0.0,
            "pvalue": 1.0,
            "note": "all paired differences are zero",
        }
    try:
        r = _quiet(sps.wilcoxon, a, b, zero_method="zsplit", alternative=alternative)
    except ValueError:
        try:
            r = _quiet(
                sps.wilcoxon, a, b, zero_method="zsplit", alternative=alternative, method="approx"
            )
        except ValueError as exc:
            return {**res, **na(f"wilcoxon failed: {exc}")}
    p = finite(r.pvalue)
    if p is None:
        return {**res, **na("wilcoxon gave a non-finite p-value")}
    return {**res, "status": "ok", "statistic": finite(r.statistic), "pvalue": p}


def _holm_tests(tests: list[dict[str, Any]], alpha: float) -> list[dict[str, Any]]:
    adj = holm([t.get("pvalue") if t.get("status") == "ok" else None for t in tests])
    for t, p in zip(tests, adj):
        t["p_holm"] = p
        t["significant"] = None if p is None else bool(p < alpha)
    return tests


def _pairwise(
    wide: pd.DataFrame, ref: str, others: Sequence[str], alpha: float
) -> list[dict[str, Any]]:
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
        return na(f"needs at least 3 agents, got {k}", **base)
    if n < 2:
        return na(f"needs at least 2 complete blocks, got {n}", **base)
    x = wide.to_numpy(dtype=float)
    if np.all(x == x[:, :1]):
        return na("all agents tie in every block", **base)
    try:
        r = _quiet(sps.friedmanchisquare, *[x[:, j] for j in range(k)])
    except ValueError as exc:
        return na(f"friedmanchisquare failed: {exc}", **base)
    stat, p = finite(r.statistic), finite(r.pvalue)
    if stat is None or p is None:
        return na("friedmanchisquare gave a non-finite result", **base)
    return {"status": "ok", "statistic": stat, "pvalue": p, **base}


def tukey_pairs(
    samples: Sequence[np.ndarray], pairs: Sequence[tuple[int, int]], confidence_level: float = 0.95
) -> tuple[np.ndarray, ...]:
    """Tukey HSD (Tukey-Kramer) for selected pairs of samples.

    The same computation as :func:`scipy.stats.tukey_hsd` (``equal_var=True``)
    and its ``confidence_interval``, evaluated only for ``pairs``: scipy
    integrates the studentized-range distribution for all ``k (k - 1) / 2``
    pairs, which takes about half a minute for 40 agents, while a report
    needs only the pairs of a few reference agents.

    Parameters
    ----------
    samples : sequence of numpy.ndarray
        ``k`` 1-D arrays, each with at least two values.
    pairs : sequence of (int, int)
        ``(i, j)`` indices into ``samples``.
    confidence_level : float
        Of the family-wise confidence intervals.

    Returns
    -------
    tuple of numpy.ndarray
        ``(mean_diff, ci_low, ci_high, pvalue)``, each a ``(len(pairs),)``
        float array; ``mean_diff`` is ``mean(samples[i]) - mean(samples[j])``.

    Raises
    ------
    ValueError
        For fewer than two samples, a sample with fewer than two values, or
        no residual degrees of freedom.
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
        pval = (
            sps.studentized_range.sf(np.abs(diff) / stand_err, k, df) if len(pairs) else np.empty(0)
        )
        radius = sps.studentized_range.ppf(confidence_level, k, df) * stand_err
    return diff, diff - radius, diff + radius, np.asarray(pval, dtype=np.float64)


def _anova(arrays: Sequence[np.ndarray], within: float) -> dict[str, Any]:
    """One-way ANOVA of ``arrays`` (``within``: their within-group sum of squares)."""
    df_b, df_w = len(arrays) - 1, int(sum(v.size for v in arrays)) - len(arrays)
    if df_w < 1:
        return na("no within-group degrees of freedom (one run per agent)")
    if within == 0.0:
        return na("zero within-group variance (F undefined or infinite)")
    try:
        r = _quiet(sps.f_oneway, *arrays)
    except ValueError as exc:
        return na(f"f_oneway failed: {exc}")
    f, p = finite(r.statistic), finite(r.pvalue)
    if f is None or p is None:
        return na("f_oneway gave a non-finite result")
    return {"status": "ok", "F": f, "pvalue": p, "df_between": df_b, "df_within": df_w}


def _tukey(
    names: Sequence[str], arrays: Sequence[np.ndarray], refs: Sequence[str], within: float
) -> dict[str, Any]:
    """Tukey HSD of every pair that involves a reference agent."""
    refs = [r for r in refs if r in names]
    if not refs:
        return na("no reference agent has runs in this scenario")
    if min(v.size for v in arrays) < 2:
        return na("every agent needs at least 2 runs", reference=refs)
    if within == 0.0:
        return na("zero within-group variance", reference=refs)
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
        return na(f"Tukey HSD failed: {exc}", reference=refs)
    pairs = [
        {
            "a": names[i],
            "b": names[j],
            "mean_diff": finite(d),
            "ci_low": finite(lo),
            "ci_high": finite(hi),
            "pvalue": finite(p),
        }
        for (i, j), d, lo, hi, p in zip(pairs_ij, diff, low, high, pval)
    ]
    return {"status": "ok", "reference": refs, "confidence_level": 0.95, "pairs": pairs}


def _anova_tukey(groups: dict[str, np.ndarray], refs: Sequence[str]) -> dict[str, Any]:
    names = [a for a, v in groups.items() if v.size > 0]
    arrays = [groups[a] for a in names]
    out: dict[str, Any] = {"n_agents": len(names), "n_runs": int(sum(v.size for v in arrays))}
    if len(names) < 2:
        out["anova"] = na(f"needs at least 2 agents with runs, got {len(names)}")
        out["tukey"] = na(out["anova"]["reason"])
        return out
    within = sum(float(np.sum((v - v.mean()) ** 2)) for v in arrays)
    out["anova"] = _anova(arrays, within)
    out["tukey"] = _tukey(names, arrays, refs, within)
    return out


def _blocks(df: pd.DataFrame, agents: Sequence[str]) -> tuple[pd.DataFrame, dict[str, int]]:
    """Tabulate totals per (scenario, seed) x agent, complete blocks only, and count."""
    valid = df.dropna(subset=["total"])
    wide = (
        (
            valid.pivot_table(
                index=["scenario", "seed"],
                columns="agent",
                values="total",
                aggfunc="mean",
                sort=False,
            ).reindex(columns=agents)
        )
        if len(valid)
        else pd.DataFrame(columns=agents)
    )
    complete = wide.dropna(axis=0, how="any")
    counts = {
        "n_blocks": int(len(wide)),
        "n_complete_blocks": int(len(complete)),
        "n_dropped_blocks": int(len(wide) - len(complete)),
        "n_nonfinite_totals": int(len(df) - len(valid)),
        "n_duplicate_rows_averaged": int(valid.duplicated(["agent", "scenario", "seed"]).sum()),
    }
    return complete, counts


def _ranks_and_means(
    valid: pd.DataFrame, complete: pd.DataFrame, agents: Sequence[str]
) -> tuple[pd.Series, pd.Series]:
    """Mean rank and mean total per agent, over the complete blocks when there are any."""
    if len(complete) and len(agents):
        ranks = complete.rank(axis=1, method="average", ascending=True).mean(axis=0)
        return ranks, complete.mean(axis=0)
    if not len(valid):
        return pd.Series(dtype=float), pd.Series(dtype=float)
    ranks = block_ranks(valid).groupby(valid["agent"]).mean().reindex(agents)
    return ranks, valid.groupby("agent")["total"].mean().reindex(agents)


def _best_vs_others(
    best: str | None, agents: Sequence[str], complete: pd.DataFrame, alpha: float
) -> dict[str, Any]:
    if best is None:
        return na("no agent has a finite total")
    if len(agents) < 2:
        return na("only one agent", best=best)
    if len(complete) == 0:
        return na("no complete blocks", best=best)
    others = [a for a in agents if a != best]
    return {
        "status": "ok",
        "best": best,
        "n_blocks": int(len(complete)),
        "tests": _pairwise(complete, best, others, alpha),
    }


def _focus_tests(
    f: str, agents: Sequence[str], complete: pd.DataFrame, means: pd.Series, alpha: float
) -> dict[str, Any]:
    """Focus agent ``f`` against every classic agent and, one-sided, the best classic."""
    if f not in agents:
        return na("agent not in results")
    rivals = [c for c in agents if is_classic(c) and c != f]
    if not rivals:
        return na("no classic agent in results")
    if len(complete) == 0:
        return na("no complete blocks")
    best_classic = min(rivals, key=lambda c: (means[c], c))
    one = _wilcoxon(
        complete[f].to_numpy(dtype=float),
        complete[best_classic].to_numpy(dtype=float),
        alternative="less",
    )
    one["alternative"] = "less"
    if one["status"] == "ok":
        one["significant"] = bool(one["pvalue"] < alpha)
    one["sentence"] = _headline(f, best_classic, one, alpha)
    return {
        "status": "ok",
        "best_classic": best_classic,
        "n_blocks": int(len(complete)),
        "vs_classic": _pairwise(complete, f, rivals, alpha),
        "one_sided": one,
    }


def _per_scenario(df: pd.DataFrame, agents: Sequence[str], focus: Sequence[str]) -> dict[str, Any]:
    """ANOVA and Tukey HSD per scenario; references: the focus agents, else the best."""
    valid = df.dropna(subset=["total"])
    summ = summarize(df) if len(df) else None
    out: dict[str, Any] = {}
    for scen in unique(df["scenario"]):
        sub = valid[valid["scenario"] == scen]
        groups = {a: sub.loc[sub["agent"] == a, "total"].to_numpy(dtype=float) for a in agents}
        if focus:
            refs = [f for f in focus if f in agents]
        elif summ is not None:
            srow = summ[(summ["scenario"] == scen)].dropna(subset=["mean_rank"])
            refs = [str(srow.iloc[0]["agent"])] if len(srow) else []
        else:  # no rows, so no scenarios either: not reached
            refs = []
        out[scen] = _anova_tukey(groups, refs)
    return out


def compare_agents(
    results: pd.DataFrame, focus: Sequence[str] = (), *, alpha: float = 0.05
) -> dict:
    """Significance tests on the final totals (lower is better).

    Blocks are (scenario, seed) pairs; the block tests use only complete
    blocks (every agent has a finite total there); how many were dropped is
    recorded.

    Parameters
    ----------
    results : pandas.DataFrame
        As for :func:`summarize`.
    focus : sequence of str
        Agents to compare against the classic hyper-heuristics (e.g. the PPO
        ones); names not in ``results`` are reported n/a.
    alpha : float
        Significance level of the ``significant`` flags and the headline sentence.

    Returns
    -------
    dict
        JSON-serialisable (floats or ``None``, never NaN), with keys
        ``agents``, ``alpha``, ``focus_agents``, ``n_blocks``,
        ``n_complete_blocks``, ``n_dropped_blocks``, ``n_nonfinite_totals``,
        ``n_duplicate_rows_averaged``, ``mean_ranks`` and ``mean_totals``
        (agent -> value over the complete blocks), ``best_agent``;
        ``friedman``: ``scipy.stats.friedmanchisquare`` over all agents;
        ``best_vs_others``: two-sided Wilcoxon signed-rank tests (paired on
        blocks, ``zero_method="zsplit"``; all-zero differences give p = 1) of
        the best agent against every other agent, Holm-corrected;
        ``focus``: per focus agent the same tests against every classic agent
        (``vs_classic``), the ``best_classic`` (lowest mean total over the
        complete blocks) and the one-sided test "focus < best classic"
        (``one_sided``, with a plain ``sentence``);
        ``per_scenario``: per scenario the one-way ANOVA across agents
        (``scipy.stats.f_oneway``) and Tukey HSD (:func:`tukey_pairs`) of the
        pairs involving the focus agents (without focus: the scenario's best
        agent by mean rank) with mean difference ``a - b``, 95 % CI and p.

        Any part that cannot be computed is ``{"status": "n/a", "reason": ...}``.
    """
    df = check_results(results)
    focus = [str(f) for f in focus]
    agents = unique(df["agent"])
    out: dict[str, Any] = {"agents": agents, "alpha": float(alpha), "focus_agents": focus}
    complete, counts = _blocks(df, agents)
    out.update(counts)
    ranks, means = _ranks_and_means(df.dropna(subset=["total"]), complete, agents)
    out["mean_ranks"] = {a: finite(ranks.get(a)) for a in agents}
    out["mean_totals"] = {a: finite(means.get(a)) for a in agents}
    ranked = sorted(
        (a for a in agents if finite(ranks.get(a)) is not None),
        key=lambda a: (ranks[a], finite(means.get(a)) or math.inf, a),
    )
    best = ranked[0] if ranked else None
    out["best_agent"] = best
    out["friedman"] = _friedman(complete)
    out["best_vs_others"] = _best_vs_others(best, agents, complete, alpha)
    out["focus"] = {f: _focus_tests(f, agents, complete, means, alpha) for f in focus}
    out["per_scenario"] = _per_scenario(df, agents, focus)
    return out


def _headline(focus: str, classic: str, one: Mapping[str, Any], alpha: float) -> str:
    """One plain sentence: focus mean vs best classic mean and the one-sided p."""
    head = (
        f"{focus} mean {format_number(one.get('mean_a'))} vs best classic {classic} "
        f"{format_number(one.get('mean_b'))}"
    )
    if one.get("status") != "ok":
        return f"{head}: one-sided Wilcoxon test n/a ({one.get('reason')})."
    verdict = "significantly lower" if one["pvalue"] < alpha else "not significantly lower"
    return (
        f"{head}: one-sided Wilcoxon p = {format_p(one['pvalue'])} over {one['n']} blocks "
        f"\u2014 {verdict} (\u03b1 = {alpha:g})."
    )
