"""The three-set headline (issue 23): one table per (set, budget) of an evaluation's results.

Each table ranks every agent by its mean rank over the (scenario, seed)
blocks (the final total ranked within a block, 1 = best, ties averaged; an
infeasible total carries the SPEC §4 penalty, so feasible runs rank first),
with the one-sided Wilcoxon signed-rank p of "the best agent's totals are
lower than this agent's" over the paired blocks (``zero_method="zsplit"``)
and the same p Holm-adjusted over the table's comparisons (the best agent
is picked from the same data, so the raw p of any one row overstates the
evidence), the feasible and certified rates, and the mean objective ``J``
of the feasible runs.  Pure pandas and scipy (no matplotlib).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd
from scipy import stats as sps

from experiments.report.significance import holm
from experiments.report.stats import block_ranks, flag_column

__all__ = [
    "headline_markdown",
    "headline_rows",
    "overview_markdown",
    "target_rows",
    "targets_markdown",
]


def headline_rows(df: pd.DataFrame) -> pd.DataFrame:
    """One row per agent, best mean rank first.

    ``df``: ``results.csv`` columns ``agent``, ``scenario``, ``seed``,
    ``total``, ``objective``, ``feasible``, ``certified``.  Returns columns
    ``agent``, ``mean_rank``, ``p_vs_best`` (one-sided; NaN for the best
    itself or with fewer than 2 paired blocks), ``p_holm`` (Holm-adjusted
    over the rows), ``feasible``, ``certified``
    (fractions), ``mean_J`` (feasible runs; NaN if none) and ``blocks``.
    """
    d = df.copy()
    d["feasible"] = flag_column(d["feasible"])
    d["certified"] = flag_column(d["certified"])
    d["rank"] = block_ranks(d)
    g = d.groupby("agent")
    tab = pd.DataFrame(
        {
            "mean_rank": g["rank"].mean(),
            "feasible": g["feasible"].mean(),
            "certified": g["certified"].mean(),
            "mean_J": d[d["feasible"]].groupby("agent")["objective"].mean(),
            "blocks": g["rank"].size(),
        }
    )
    tab = tab.sort_values(["mean_rank", "certified"], ascending=[True, False])
    wide = d.pivot_table(index=["scenario", "seed"], columns="agent", values="total")
    best = tab.index[0]
    p = {}
    for a in tab.index:
        if a == best:
            p[a] = np.nan
            continue
        x, y = wide[best].to_numpy(), wide[a].to_numpy()
        ok = np.isfinite(x) & np.isfinite(y)
        if ok.sum() < 2 or np.all(x[ok] == y[ok]):
            p[a] = 1.0 if ok.sum() >= 2 else np.nan
            continue
        p[a] = float(sps.wilcoxon(x[ok], y[ok], zero_method="zsplit", alternative="less").pvalue)
    tab["p_vs_best"] = pd.Series(p)
    adj = holm([None if not np.isfinite(v) else v for v in tab["p_vs_best"]])
    tab["p_holm"] = [np.nan if v is None else float(v) for v in adj]
    return tab.reset_index()[
        ["agent", "mean_rank", "p_vs_best", "p_holm", "feasible", "certified", "mean_J", "blocks"]
    ]


def _p(x: float) -> str:
    if not np.isfinite(x):
        return "—"
    return f"{x:.2g}" if x >= 1e-3 else f"{x:.1e}"


def headline_markdown(
    df: pd.DataFrame, title: str, *, top: int | None = None, always: Sequence[str] = ()
) -> str:
    """A Markdown table of :func:`headline_rows` (``top`` rows, plus those of ``always``)."""
    tab = headline_rows(df)
    n = len(tab)
    keep = tab if top is None else tab[(tab.index < top) | tab["agent"].isin(list(always))]
    best = tab.iloc[0]["agent"]
    lines = [
        f"**{title}** ({df['scenario'].nunique()} scenarios x {df['seed'].nunique()} seeds; "
        f"best: {best})",
        "",
        f"| # | agent | mean rank (of {n}) | p ({best} < agent) | p (Holm) | feasible | "
        "certified | mean J (feasible) |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for i, r in keep.iterrows():
        j = "—" if not np.isfinite(r["mean_J"]) else f"{r['mean_J']:.5f}"
        lines.append(
            f"| {i + 1} | {r['agent']} | {r['mean_rank']:.2f} | {_p(r['p_vs_best'])} | "
            f"{_p(r['p_holm'])} | {100 * r['feasible']:.0f} % | {100 * r['certified']:.0f} % | "
            f"{j} |"
        )
    return "\n".join(lines)


def overview_markdown(
    results: Mapping[tuple[str, int], pd.DataFrame], agents: Sequence[str]
) -> str:
    """Mean rank of ``agents`` in every (set, budget), a column each: the target at a glance."""
    keys = list(results)
    head = "| agent | " + " | ".join(f"{s} @ {b:,}" for s, b in keys) + " |"
    lines = [head, "| --- |" + " --- |" * len(keys)]
    ranks = {k: headline_rows(v).set_index("agent") for k, v in results.items()}
    for a in agents:
        cells = []
        for k in keys:
            t = ranks[k]
            if a not in t.index:
                cells.append("—")
                continue
            pos = list(t.index).index(a) + 1
            cells.append(f"{t.loc[a, 'mean_rank']:.2f} (#{pos})")
        lines.append(f"| {a} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def target_rows(results: Mapping[tuple[str, int], pd.DataFrame], agent: str) -> pd.DataFrame:
    """Issue 24's targets for ``agent`` in every (set, budget): first, and by enough.

    For each table: ``agent``'s place and mean rank, the best *other* agent
    (``rival``: the next best when ``agent`` leads, else the leader), the
    one-sided Wilcoxon signed-rank p of "``agent``'s totals are lower than the
    rival's" over the paired (scenario, seed) blocks (``zero_method="zsplit"``),
    both certified rates, and ``met``: first, ``p < 0.05`` and certified at
    least the rival's.  Columns: ``set``, ``budget``, ``place``, ``mean_rank``,
    ``rival``, ``rival_rank``, ``p``, ``certified``, ``rival_certified``, ``met``.
    """
    rows = []
    for (s, b), df in results.items():
        tab = headline_rows(df).set_index("agent")
        if agent not in tab.index:
            continue
        order = list(tab.index)
        rival = next(a for a in order if a != agent)
        d = df.copy()
        wide = d.pivot_table(index=["scenario", "seed"], columns="agent", values="total")
        x, y = wide[agent].to_numpy(), wide[rival].to_numpy()
        ok = np.isfinite(x) & np.isfinite(y)
        if ok.sum() >= 2 and not np.all(x[ok] == y[ok]):
            p = float(sps.wilcoxon(x[ok], y[ok], zero_method="zsplit", alternative="less").pvalue)
        else:
            p = np.nan
        place = order.index(agent) + 1
        cert, rcert = float(tab.loc[agent, "certified"]), float(tab.loc[rival, "certified"])
        rows.append(
            {
                "set": s,
                "budget": int(b),
                "place": place,
                "mean_rank": float(tab.loc[agent, "mean_rank"]),
                "rival": rival,
                "rival_rank": float(tab.loc[rival, "mean_rank"]),
                "p": p,
                "certified": cert,
                "rival_certified": rcert,
                "met": bool(place == 1 and np.isfinite(p) and p < 0.05 and cert >= rcert),
            }
        )
    return pd.DataFrame(rows)


def targets_markdown(results: Mapping[tuple[str, int], pd.DataFrame], agent: str) -> str:
    """:func:`target_rows` as a Markdown table (one line per (set, budget))."""
    t = target_rows(results, agent)
    lines = [
        f"| set @ budget | {agent}: place | mean rank | best other agent (mean rank) | "
        f"p ({agent} < it) | certified: {agent} / it | target met |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in t.itertuples():
        lines.append(
            f"| {r.set} @ {r.budget:,} | {r.place} | {r.mean_rank:.2f} | {r.rival} "
            f"({r.rival_rank:.2f}) | {_p(r.p)} | {100 * r.certified:.0f} % / "
            f"{100 * r.rival_certified:.0f} % | {'yes' if r.met else 'no'} |"
        )
    return "\n".join(lines)
