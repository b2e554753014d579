"""The README's headline tables from an eval.py results folder.

Usage::

    python tools/headline.py reports/headline [--pairs PPO:CMA-ES,PPO:REFINE,...]
        [--agents PPO,REFINE,CMA-ES,GR-AM,PPO-12] [--top 8]

Prints, in Markdown: the top agents by mean rank over the (scenario, seed)
blocks (with feasible and certified rates and the mean J of the feasible
runs), the paired one-sided Wilcoxon signed-rank tests ``A < B`` over the
blocks (final totals; the two-sided p beside), and the per-scenario rows of
the named agents (feasible rate, certified rate, mean J of the feasible runs,
mean rank).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import stats

from experiments.report.stats import block_ranks, flag_column


def load(folder: str) -> pd.DataFrame:
    df = pd.read_csv(Path(folder) / "results.csv")
    df["feasible"] = flag_column(df["feasible"])
    df["certified"] = flag_column(df["certified"]) if "certified" in df else np.nan
    df["rank"] = block_ranks(df)
    return df


def overall(df: pd.DataFrame, top: int, extra: list[str]) -> str:
    g = df.groupby("agent")
    tab = pd.DataFrame(
        {
            "rank": g["rank"].mean(),
            "feasible": g["feasible"].mean(),
            "certified": g["certified"].mean(),
            "J": df[df["feasible"]].groupby("agent")["objective"].mean(),
        }
    ).sort_values("rank")
    n = df["agent"].nunique()
    rows = [
        f"| # | agent | mean rank (of {n}) | feasible | certified | mean J (feasible runs) |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    order = list(tab.index)
    shown = order[:top] + [a for a in extra if a in tab.index and a not in order[:top]]
    for a in shown:
        r = tab.loc[a]
        rows.append(
            f"| {order.index(a) + 1} | {a} | {r['rank']:.2f} | {100 * r['feasible']:.0f} % | "
            f"{100 * r['certified']:.0f} % | {r['J']:.5f} |"
        )
    return "\n".join(rows)


def wilcoxon(df: pd.DataFrame, pairs: list[tuple[str, str]]) -> str:
    wide = df.pivot_table(index=["scenario", "seed"], columns="agent", values="total")
    rows = ["| test | one-sided p | two-sided p |", "| --- | --- | --- |"]
    for a, b in pairs:
        if a not in wide or b not in wide:
            continue
        x, y = wide[a].to_numpy(), wide[b].to_numpy()
        ok = np.isfinite(x) & np.isfinite(y)
        one = stats.wilcoxon(x[ok], y[ok], zero_method="zsplit", alternative="less").pvalue
        two = stats.wilcoxon(x[ok], y[ok], zero_method="zsplit").pvalue
        rows.append(f"| {a} < {b} | {one:.3g} | {two:.3g} |")
    return "\n".join(rows)


def per_scenario(df: pd.DataFrame, agents: list[str]) -> str:
    agents = [a for a in agents if a in set(df["agent"])]
    rows = ["| scenario | " + " | ".join(agents) + " |", "| --- |" + " --- |" * len(agents)]
    for scen, g in df.groupby("scenario", sort=False):
        cells = []
        for a in agents:
            sub = g[g["agent"] == a]
            feas = sub[sub["feasible"]]
            cells.append(
                f"{100 * sub['feasible'].mean():.0f} % / {100 * sub['certified'].mean():.0f} %, "
                f"{feas['objective'].mean():.5f}, {sub['rank'].mean():.1f}"
            )
        rows.append(f"| {scen} | " + " | ".join(cells) + " |")
    return "\n".join(rows)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder")
    ap.add_argument(
        "--pairs",
        default="PPO:CMA-ES,PPO:REFINE,REFINE:CMA-ES,CMA-ES:REFINE,PPO:GR-AM,PPO-12:GR-AM",
    )
    ap.add_argument("--agents", default="PPO,REFINE,CMA-ES,GR-AM,PPO-12")
    ap.add_argument("--extra", default="GA,REF-GA,DE,FIXED-K1,SCF-IE,RCF-IE,PPO-12")
    ap.add_argument("--top", type=int, default=8)
    args = ap.parse_args(argv)
    df = load(args.folder)
    pairs = [tuple(p.split(":")) for p in args.pairs.split(",") if ":" in p]
    print(overall(df, args.top, args.extra.split(",")))
    print()
    print(wilcoxon(df, pairs))  # type: ignore[arg-type]
    print()
    print("(per scenario: feasible / certified, mean J of the feasible runs, mean rank)")
    print(per_scenario(df, args.agents.split(",")))


if __name__ == "__main__":
    main()
