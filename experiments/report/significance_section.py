"""The report's "Statistics" section: the tests of :mod:`.significance` as prose and tables.

Friedman test, the best agent against every other agent, the focus agents
against the classic hyper-heuristics (with the headline sentence), and the
per-scenario ANOVA and Tukey HSD, each as :class:`~experiments.report.document.Block`
lists.  Like :mod:`.significance`, it imports no matplotlib.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import pandas as pd

from experiments.report.document import Block
from experiments.report.stats import format_number, format_p, format_percent

__all__ = ["significance_blocks"]

_TEST_HEADER = ("agent", "agent mean", "median diff", "W", "p", "p (Holm)")
_TEST_ALIGN = "lrrrrrl"


def _test_table(tests: Sequence[Mapping[str, Any]], alpha: float) -> Block:
    rows = []
    for t in tests:
        lead = [t["agent"], format_number(t.get("mean_b")), format_number(t.get("median_diff"))]
        if t.get("status") != "ok":
            rows.append([*lead, "n/a", "n/a", "n/a", f"n/a: {t.get('reason')}"])
            continue
        sig = "yes" if t.get("significant") else "no"
        note = t.get("note", "")
        rows.append(
            [
                *lead,
                format_number(t.get("statistic")),
                format_p(t.get("pvalue")),
                format_p(t.get("p_holm")),
                sig + (f" ({note})" if note else ""),
            ]
        )
    return Block(
        "table", header=[*_TEST_HEADER, f"significant at {alpha:g}"], rows=rows, align=_TEST_ALIGN
    )


def _feasibility_of(overall: pd.DataFrame, agent: str) -> str:
    """Say ``"feasible 80%, mean J 0.123"`` from the summary's ``"ALL"`` rows."""
    if agent not in overall.index:
        return "feasible n/a, mean J n/a"
    row = overall.loc[agent]
    return (
        f"feasible {format_percent(row['feasible_rate'])}, "
        f"mean J {format_number(row['mean_objective_feasible'])}"
    )


def _stats_intro_blocks(st: Mapping[str, Any], mode: str | None) -> list[Block]:
    if mode == "weighted":
        order = "lower total is better."
    else:
        order = (
            "lower total is better"
            + (" and, under `feasibility_first`" if mode != "feasibility_first" else "")
            + ", any feasible run beats any infeasible one. The Friedman and Wilcoxon "
            "signed-rank tests work on ranks, so they respect that order; the means in the "
            "tables (and the ANOVA and Tukey HSD, which compare means) mix the feasible "
            "range with the infeasible one and are only a rough guide."
        )
    B = [Block("h", "Statistics", 2)]
    B.append(
        Block(
            "p",
            (
                f"Blocks are (scenario, seed) pairs: {st['n_blocks']} in all, "
                f"{st['n_complete_blocks']} complete (every agent has a finite total), "
                f"{st['n_dropped_blocks']} incomplete block(s) dropped from the paired tests. "
                f"Significance level \u03b1 = {st['alpha']:g}; " + order
            ),
        )
    )
    if st.get("n_nonfinite_totals"):
        B.append(
            Block(
                "p", f"{st['n_nonfinite_totals']} non-finite total(s) were treated as missing runs."
            )
        )
    if st.get("n_duplicate_rows_averaged"):
        B.append(
            Block(
                "p",
                f"{st['n_duplicate_rows_averaged']} duplicate agent/scenario/seed "
                "row(s) were averaged for the paired tests.",
            )
        )
    return B


def _friedman_blocks(st: Mapping[str, Any]) -> list[Block]:
    B = [Block("h", "Friedman test", 3)]
    fr = st["friedman"]
    if fr["status"] != "ok":
        return [*B, Block("p", f"Friedman test: n/a ({fr['reason']}).")]
    B.append(
        Block(
            "p",
            (
                f"Friedman test over {fr['n_agents']} agents and {fr['n_blocks']} complete blocks: "
                f"\u03c7\u00b2 = {format_number(fr['statistic'])}, p = {format_p(fr['pvalue'])} "
                "\u2014 "
                + (
                    "the agents differ significantly."
                    if fr["pvalue"] < st["alpha"]
                    else "no significant difference between the agents."
                )
            ),
        )
    )
    return B


def _best_vs_others_blocks(st: Mapping[str, Any], overall: pd.DataFrame) -> list[Block]:
    B = [Block("h", "Best agent against every other agent", 3)]
    bvo = st["best_vs_others"]
    if bvo["status"] != "ok":
        return [*B, Block("p", f"n/a ({bvo['reason']}).")]
    best = bvo["best"]
    B.append(
        Block(
            "p",
            (
                f"Best agent by mean rank: **{best}** (mean rank "
                f"{format_number(st['mean_ranks'].get(best), 3)}, "
                f"{_feasibility_of(overall, best)}, mean "
                f"total {format_number(st['mean_totals'].get(best))}). Two-sided Wilcoxon "
                f"signed-rank tests paired on {bvo['n_blocks']} blocks, Holm-corrected; "
                f"median diff = median of "
                f"({best} \u2212 agent)."
            ),
        )
    )
    B.append(_test_table(bvo["tests"], st["alpha"]))
    return B


def _focus_agent_blocks(
    st: Mapping[str, Any], overall: pd.DataFrame, f: str, fo: Mapping[str, Any]
) -> list[Block]:
    B = [Block("h", f, 4)]
    if fo["status"] != "ok":
        return [*B, Block("p", f"{f}: n/a ({fo['reason']}).")]
    ranks = st["mean_ranks"]
    B.append(Block("p", "**Headline:** " + fo["one_sided"]["sentence"]))
    bc = fo["best_classic"]
    B.append(
        Block(
            "p",
            (
                f"Beside it: {f} mean rank {format_number(ranks.get(f), 3)}, "
                f"{_feasibility_of(overall, f)}; {bc} mean rank "
                f"{format_number(ranks.get(bc), 3)}, {_feasibility_of(overall, bc)} "
                f"(best classic = lowest mean total over the complete blocks)."
            ),
        )
    )
    B.append(
        Block(
            "p",
            (
                f"Two-sided Wilcoxon signed-rank tests of {f} against each classic agent, paired "
                f"on {fo['n_blocks']} blocks, Holm-corrected; median diff = median of "
                f"({f} \u2212 agent)."
            ),
        )
    )
    B.append(_test_table(fo["vs_classic"], st["alpha"]))
    return B


def _focus_blocks(st: Mapping[str, Any], overall: pd.DataFrame) -> list[Block]:
    B = [Block("h", "Focus agents against the classic hyper-heuristics", 3)]
    if not st["focus"]:
        B.append(Block("p", "No focus agents were given."))
    for f, fo in st["focus"].items():
        B.extend(_focus_agent_blocks(st, overall, f, fo))
    return B


def _anova_blocks(st: Mapping[str, Any], scen_order: Sequence[str]) -> list[Block]:
    rows = []
    for scen in scen_order:
        an = st["per_scenario"][scen]["anova"]
        if an["status"] == "ok":
            rows.append(
                [
                    scen,
                    format_number(an["F"]),
                    f"{an['df_between']}, {an['df_within']}",
                    format_p(an["pvalue"]),
                ]
            )
        else:
            rows.append([scen, "n/a", "n/a", f"n/a: {an['reason']}"])
    return [
        Block("h", "Per-scenario one-way ANOVA and Tukey HSD", 3),
        Block("table", header=["scenario", "F", "df", "p"], rows=rows, align="lrrl"),
    ]


def _tukey_blocks(st: Mapping[str, Any], scen: str) -> list[Block]:
    tk = st["per_scenario"][scen]["tukey"]
    B = [Block("h", f"Tukey HSD \u2014 {scen}", 4)]
    if tk["status"] != "ok":
        return [*B, Block("p", f"n/a ({tk['reason']}).")]
    B.append(
        Block(
            "p",
            (
                f"Pairs involving {', '.join(tk['reference'])}; "
                f"mean diff = mean(a) \u2212 mean(b), "
                f"{100 * tk['confidence_level']:.0f}% family-wise confidence interval."
            ),
        )
    )
    B.append(
        Block(
            "table",
            header=["a", "b", "mean diff", "95% CI", "p"],
            rows=[
                [
                    p["a"],
                    p["b"],
                    format_number(p["mean_diff"]),
                    f"[{format_number(p['ci_low'])}, {format_number(p['ci_high'])}]",
                    format_p(p["pvalue"]),
                ]
                for p in tk["pairs"]
            ],
            align="llrrr",
        )
    )
    return B


def significance_blocks(
    st: Mapping[str, Any], scen_order: Sequence[str], mode: str | None, overall: pd.DataFrame
) -> list[Block]:
    """Build the report's "Statistics" section.

    Parameters
    ----------
    st : mapping
        The :func:`~experiments.report.significance.compare_agents` dict.
    scen_order : sequence of str
        The scenarios, in report order.
    mode : str or None
        The constraints mode (``"feasibility_first"``, ``"weighted"``,
        ``"mixed"`` or ``None``), which decides how the prose reads the totals.
    overall : pandas.DataFrame
        The ``"ALL"`` rows of :func:`~experiments.report.stats.summarize`,
        indexed by agent.

    Returns
    -------
    list of Block
        The section.
    """
    B = _stats_intro_blocks(st, mode)
    B += _friedman_blocks(st)
    B += _best_vs_others_blocks(st, overall)
    B += _focus_blocks(st, overall)
    B += _anova_blocks(st, scen_order)
    for scen in scen_order:
        B += _tukey_blocks(st, scen)
    return B
