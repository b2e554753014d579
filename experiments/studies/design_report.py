"""Markdown analyses of the paper's designs (:mod:`experiments.studies.designs`).

- :func:`table3_markdown`: Table 4 as the paper reports it, from the Table 3
  design (each cell the mean final total of one method on one terrain over
  the 3 weight presets x 2 missions x 30 replications: the paper's "normalized
  average cost values of HH cases at the end of the generation of 1000", read
  as the average over every run of the cell's method and terrain), next to
  the paper's values, and the ANOVA of the total cost (``weighted`` mode), or
  in ``feasibility_first`` mode the feasible rate (χ² per factor, logistic
  regression) and an ANOVA of ``J`` over the feasible runs.
- :func:`table2_markdown`: Table 2's best GA settings, the paper's choice
  beside them, the main effects and their ANOVA.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy import stats

from experiments.report.stats import block_ranks
from experiments.studies.anova import anova_markdown, chi2_by_factor, fit, fit_summary
from experiments.studies.designs import GA_FACTORS, PAPER_GA_SETTING, TERRAINS, design_factors

__all__ = ["PAPER_T4", "T4_ORDER", "table2_markdown", "table3_markdown", "table4_markdown"]

#: Table 4's rows, in the paper's order.
T4_ORDER = [
    f"{s}-{a}" for s in ("SR", "RD", "RPD", "GR", "SCF", "RCF", "OCF") for a in ("OI", "AM", "IE")
]
# The paper's Table 4 (normalized average cost after 1000 iterations), columns A B C D.
PAPER_T4 = np.array(
    [
        [0.050866, 0.113197, 0.051072, 0.066495],
        [0.357393, 0.550951, 0.341367, 0.403325],
        [0.047180, 0.168060, 0.113349, 0.113527],
        [0.045310, 0.132330, 0.220417, 0.075613],
        [0.345818, 0.546300, 0.379887, 0.437596],
        [0.077422, 0.160925, 0.082062, 0.061243],
        [0.056459, 0.094894, 0.124165, 0.061691],
        [0.389912, 0.537905, 0.347339, 0.470409],
        [0.072452, 0.139177, 0.108926, 0.116994],
        [0.190661, 0.393703, 0.373611, 0.332378],
        [0.244594, 0.297539, 0.362993, 0.245191],
        [0.364430, 0.353737, 0.342888, 0.262177],
        [0.077666, 0.227836, 0.190976, 0.092692],
        [0.188607, 0.220226, 0.190458, 0.222814],
        [0.039236, 0.188039, 0.243409, 0.131056],
        [0.090062, 0.154903, 0.099861, 0.203870],
        [0.388654, 0.310685, 0.460876, 0.389910],
        [0.063940, 0.094581, 0.049109, 0.058953],
        [0.115617, 0.213261, 0.220292, 0.190607],
        [0.236298, 0.338874, 0.318568, 0.167330],
        [0.098018, 0.198870, 0.186435, 0.228415],
    ]
)
_T3_FACTORS = ["terrain", "weights", "mission", "selector", "acceptance"]
_MAIN5 = " + ".join(f"C({f})" for f in _T3_FACTORS)


def table4_markdown(df: Any, column: str = "scenario", value: str = "total") -> str:
    """Table 4: mean ``value`` per method and terrain (``column``) with ranks, the paper's beside.

    Followed by the Spearman rank correlation with the paper per terrain and
    the means by acceptance and by selector.
    """
    import pandas as pd

    terrains = list(TERRAINS)
    mean = df.pivot_table(index="agent", columns=column, values=value, aggfunc="mean")
    mean = mean.reindex(index=T4_ORDER, columns=terrains)
    rank = mean.rank()
    paper = pd.DataFrame(PAPER_T4, index=T4_ORDER, columns=terrains)
    prank = paper.rank()
    lines = [
        "| method | "
        + " | ".join(f"{t} ours (rank) | {t[0]} paper (rank)" for t in terrains)
        + " |",
        "|---" * (1 + 2 * len(terrains)) + "|",
    ]
    for a in T4_ORDER:
        cells = [
            f"{mean.loc[a, t]:.5f} ({int(rank.loc[a, t])}) | {paper.loc[a, t]:.4f} "
            f"({int(prank.loc[a, t])})"
            for t in terrains
        ]
        lines.append(f"| {a} | " + " | ".join(cells) + " |")
    rho = [stats.spearmanr(mean[t], paper[t]).statistic for t in terrains]
    lines.append("")
    lines.append(
        "Spearman rank correlation with the paper per terrain: "
        + ", ".join(f"{t} {r:+.2f}" for t, r in zip(terrains, rho))
    )
    by_acc = {
        acc: float(mean.loc[[a for a in T4_ORDER if a.endswith(acc)]].to_numpy().mean())
        for acc in ("AM", "OI", "IE")
    }
    by_sel = {
        sel: float(mean.loc[[a for a in T4_ORDER if a.startswith(sel + "-")]].to_numpy().mean())
        for sel in ("SR", "RD", "RPD", "GR", "SCF", "RCF", "OCF")
    }
    lines.append(
        "Mean over selectors and terrains by acceptance: "
        + ", ".join(f"{k} {v:.5f}" for k, v in by_acc.items())
    )
    ranked = sorted(by_sel.items(), key=lambda kv: kv[1])
    lines.append(
        "Mean over acceptances and terrains by selector: "
        + ", ".join(f"{k} {v:.5f}" for k, v in ranked)
    )
    best = mean.mean(axis=1).sort_values()
    lines.append(
        "Best five overall (mean over terrains): "
        + ", ".join(f"{a} {v:.5f}" for a, v in best.head(5).items())
    )
    return "\n".join(lines)


def _spearman_line(df: Any, label: str) -> str:

    mean = df.pivot_table(index="agent", columns="terrain", values="total", aggfunc="mean")
    mean = mean.reindex(index=T4_ORDER, columns=list(TERRAINS))
    rho = [stats.spearmanr(mean[t], PAPER_T4[:, k]).statistic for k, t in enumerate(TERRAINS)]
    return f"- {label}: " + ", ".join(f"{t[0]} {r:+.2f}" for t, r in zip(TERRAINS, rho))


def _level_means(df: Any, factors: list[str], value: str) -> str:
    lines = ["| factor | level: mean " + value + " (runs) |", "|---|---|"]
    for f in factors:
        g = df.groupby(f)[value].agg(["mean", "size"]).sort_values("mean")
        lines.append(
            f"| {f} | "
            + ", ".join(f"{lvl}: {m:.5g} ({int(n)})" for lvl, (m, n) in g.iterrows())
            + " |"
        )
    return "\n".join(lines)


def _summary_line(label: str, result: Any) -> str:
    s = fit_summary(result)
    return (
        f"| {label} | {int(s['df_model'])} | {s['r2']:.4f} | {s['adj_r2']:.4f} | "
        f"{s['pred_r2']:.4f} |"
    )


def table3_markdown(df: Any, constraints: str = "weighted") -> str:
    """Table 4 from the Table 3 design, then its ANOVA (see the module docstring)."""
    d = design_factors(df)
    d["terrain_col"] = d["terrain"]
    out = [
        f"## Table 3 design ({constraints}): {len(d)} runs",
        "",
        "### Table 4 from the full design",
        "",
        "Each cell: mean final total over the 3 weight presets x 2 missions x "
        f"{d['seed'].nunique()} replications of the method on the terrain.",
        "",
        table4_markdown(d.rename(columns={"scenario": "design_scenario"}), column="terrain"),
        "",
        "Spearman rank correlation with the paper's Table 4, by subset of the design:",
        "",
    ]
    for m in sorted(d["mission"].unique()):
        out.append(_spearman_line(d[d["mission"] == m], f"mission {m}"))
    for w in sorted(d["weights"].unique()):
        out.append(_spearman_line(d[d["weights"] == w], f"weights {w}"))
    out += ["", "### Factor level means", "", _level_means(d, _T3_FACTORS, "total"), ""]
    if constraints == "weighted":
        out += _table3_anova_weighted(d)
    else:
        out += _table3_feasibility(d)
    return "\n".join(out)


def _anova_models(d: Any, value: str, what: str) -> list[str]:
    """The four models' fit summary, then the main-effects and two-way ANOVA tables."""
    paper3 = fit(d, f"{value} ~ C(terrain) + C(weights) + C(mission)")
    cells = fit(d, f"{value} ~ C(terrain) * C(weights) * C(mission)")
    main5 = fit(d, f"{value} ~ {_MAIN5}")
    two = fit(d, f"{value} ~ ({_MAIN5}) ** 2")
    return [
        f"### ANOVA of {what}",
        "",
        "| model | model df | R² | adjusted R² | predicted R² (PRESS) |",
        "|---|---|---|---|---|",
        _summary_line("paper's main effects: terrain + weights + mission", paper3),
        _summary_line("terrain x weights x mission, all interactions (the 24 cells)", cells),
        _summary_line("all five main effects", main5),
        _summary_line("five main effects and all two-way interactions", two),
        "",
        "Paper: predicted R² 0.922, adjusted R² 0.920 (terrain, weights and mission the main "
        "effects).",
        "",
        anova_markdown(main5, "All five main effects"),
        "",
        anova_markdown(two, "Main effects and two-way interactions"),
        "",
    ]


def _table3_anova_weighted(d: Any) -> list[str]:
    return _anova_models(d, "total", "the total cost")


def _logit_lines(d: Any) -> list[str]:
    try:
        import statsmodels.formula.api as smf

        dd = d.assign(feas=d["feasible"].astype(bool).astype(float))
        lg = smf.logit(f"feas ~ {_MAIN5}", data=dd).fit(disp=0, maxiter=200)
        return [
            "Logistic regression of feasible on the five main effects: "
            f"McFadden pseudo-R² = {lg.prsquared:.4f}, LR test p = {lg.llr_pvalue:.3g}, "
            f"converged = {bool(lg.mle_retvals.get('converged', False))}.",
            "",
        ]
    except Exception as exc:  # noqa: BLE001 - separation etc.: the χ² table stands
        return [f"Logistic regression not fitted: {type(exc).__name__}: {exc}", ""]


def _table3_feasibility(d: Any) -> list[str]:
    out = [
        "### Feasible rate (χ² test of independence per factor)",
        "",
        "| factor | χ² | df | p | feasible rate per level |",
        "|---|---|---|---|---|",
    ]
    tab = chi2_by_factor(d, "feasible", _T3_FACTORS)
    for _, r in tab.iterrows():
        rates = ", ".join(f"{k}: {v:.3f}" for k, v in sorted(r["levels"].items()))
        out.append(f"| {r['factor']} | {r['chi2']:.1f} | {r['dof']} | {r['p']:.3g} | {rates} |")
    out.append("")
    out.append(f"Overall feasible rate: {d['feasible'].astype(bool).mean():.3f} of {len(d)} runs.")
    out.append("")
    rate = float(d["feasible"].astype(bool).mean())
    if rate in (0.0, 1.0):
        out += [f"Every run is {'feasible' if rate else 'infeasible'}: no logistic regression.", ""]
    else:
        out += _logit_lines(d)
    feas = d[d["feasible"].astype(bool)]
    if len(feas) > 50 and feas[_T3_FACTORS].nunique().min() > 1:
        out += [
            f"### J (the objective) over the {len(feas)} feasible runs: level means",
            "",
            _level_means(feas, _T3_FACTORS, "objective"),
            "",
            *_anova_models(feas, "objective", f"J over the {len(feas)} feasible runs"),
        ]
    else:
        out += ["Too few feasible runs (or a factor with one level) for an ANOVA of J.", ""]
    return out


def _setting_label(row: Any) -> str:
    return (
        f"pop {int(row['population'])}, cx {row['crossover_rate']:.1f} {row['crossover']}, "
        f"mut {row['mutation_rate']:.2f} {row['mutation']} ({row['mutation_point']})"
    )


def table2_markdown(df: Any) -> str:
    """Table 2: best settings, the paper's choice beside them, main effects and ANOVA."""
    factors = list(GA_FACTORS)
    n_set = df["setting"].nunique()
    per = df.groupby(["setting", *factors], as_index=False)["total"].mean()
    # rank of each setting on each terrain (by its mean there), averaged over terrains
    tmean = df.groupby(["setting", "scenario"])["total"].mean().unstack("scenario")
    mean_rank = tmean.rank(axis=0).mean(axis=1)
    per["mean_rank"] = per["setting"].map(mean_rank)
    per["feasible"] = per["setting"].map(df.groupby("setting")["feasible"].mean())
    per = per.sort_values("total").reset_index(drop=True)
    per["rank"] = np.arange(1, len(per) + 1)
    mask = np.ones(len(per), dtype=bool)
    for k, v in PAPER_GA_SETTING.items():
        mask &= per[k].to_numpy() == v if not isinstance(v, float) else np.isclose(per[k], v)
    out = [
        f"## Table 2 design: {len(df)} GA runs ({n_set} settings x "
        f"{df['scenario'].nunique()} terrains x {df['seed'].nunique()} replications, "
        f"{int(df['generations'].max())} generations)",
        "",
        "### Best settings (mean final total over all terrains and replications)",
        "",
        "| rank | setting | mean total | mean rank over terrains | feasible rate |",
        "|---|---|---|---|---|",
    ]
    show = list(range(min(10, len(per))))
    if mask.any():
        j = int(np.flatnonzero(mask)[0])
        if j not in show:
            show.append(j)
    for i in show:
        r = per.iloc[i]
        tag = " **(paper's choice)**" if mask[i] else ""
        out.append(
            f"| {int(r['rank'])} | {_setting_label(r)}{tag} | {r['total']:.5f} | "
            f"{r['mean_rank']:.1f} | {r['feasible']:.3f} |"
        )
    out.append("")
    best = per.iloc[0]
    by_rank = per.sort_values("mean_rank").iloc[0]
    out.append(f"Best by mean total: {_setting_label(best)}.")
    out.append(f"Best by mean rank over terrains: {_setting_label(by_rank)}.")
    if mask.any():
        pj = per[mask].iloc[0]
        a = df[df["setting"] == int(best["setting"])].sort_values(["scenario", "seed"])
        b = df[df["setting"] == int(pj["setting"])].sort_values(["scenario", "seed"])
        if len(a) == len(b) and len(a) > 1 and int(best["setting"]) != int(pj["setting"]):
            t = stats.ttest_rel(a["total"].to_numpy(), b["total"].to_numpy())
            w = stats.wilcoxon(a["total"].to_numpy(), b["total"].to_numpy())
            out.append(
                f"Paper's choice: rank {int(pj['rank'])} of {n_set} (mean {pj['total']:.5f}); "
                f"best vs paper's choice over the same {len(a)} (terrain, seed) runs: "
                f"paired t p = {t.pvalue:.3g}, Wilcoxon p = {w.pvalue:.3g}."
            )
        else:
            out.append(f"Paper's choice: rank {int(pj['rank'])} of {n_set}.")
    out.append("")
    out.append("### Best setting per terrain")
    out.append("")
    out.append("| terrain | best setting | mean total | paper's choice mean (rank) |")
    out.append("|---|---|---|---|")
    for t in tmean.columns:
        col = tmean[t].sort_values()
        s_best = int(col.index[0])
        row = per[per["setting"] == s_best].iloc[0]
        if mask.any():
            ps = int(per[mask].iloc[0]["setting"])
            pr = int(col.rank()[ps])
            ptxt = f"{col[ps]:.5f} ({pr})"
        else:
            ptxt = "n/a"
        out.append(f"| {t} | {_setting_label(row)} | {col.iloc[0]:.5f} | {ptxt} |")
    out += ["", "### Main effects (level means over everything else)", ""]
    out.append(_level_means(df, [*factors, "scenario"], "total"))
    out.append("")
    main = " + ".join(f"C({f})" for f in ["scenario", *factors])
    res = fit(df.assign(**{f: df[f].astype(str) for f in factors}), f"total ~ {main}")
    out.append(anova_markdown(res, "ANOVA of the total cost, main effects"))
    out.append("")
    res_r = fit(
        df.assign(
            r=block_ranks(df),
            **{f: df[f].astype(str) for f in factors},
        ),
        f"r ~ {main}",
    )
    out.append(
        anova_markdown(res_r, "ANOVA of the rank within each (terrain, seed) block, main effects")
    )
    return "\n".join(out)
