"""Reproduce the paper's Table 4 and Tables 5–7 and print them as Markdown.

Run from the repository root (each step writes an ``eval.py`` report folder):

    .venv/bin/python tools/paper_tables.py table4 --out reports/table4
    .venv/bin/python tools/paper_tables.py table567 --out reports/table567

``table4``: the 21 selector x acceptance combinations on the four benchmark
terrains, 30 seeds, 1,000 iterations each (the paper's protocol), next to the
paper's normalized mean costs.  ``table567``: the paper's GA, SCF-IE, RCF-IE
and the reference GA on the same terrains, 30 runs each at an equal budget
of cost evaluations, with one-way ANOVA and Tukey HSD per terrain type.
``--from-results results.csv`` formats an existing run instead of running.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ORDER = [
    "SR-OI",
    "SR-AM",
    "SR-IE",
    "RD-OI",
    "RD-AM",
    "RD-IE",
    "RPD-OI",
    "RPD-AM",
    "RPD-IE",
    "GR-OI",
    "GR-AM",
    "GR-IE",
    "SCF-OI",
    "SCF-AM",
    "SCF-IE",
    "RCF-OI",
    "RCF-AM",
    "RCF-IE",
    "OCF-OI",
    "OCF-AM",
    "OCF-IE",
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
TERRAINS = ["A-smooth", "B-smooth", "C-rough", "D-rough"]


def _run(
    agents: list[str],
    out: str,
    seeds: int,
    budget: int,
    mode: str,
    jobs: int,
    constraints: str = "weighted",
) -> Path:
    """Run the agents on the benchmark set; the paper's tables use the paper's cost
    (``constraints="weighted"``, set as an override: benchmark.yaml keeps the default)."""
    from experiments.evaluation import EvalConfig, evaluate
    from uavpath_env.datasets import data_path

    cfg = EvalConfig(
        agents=agents,
        scenarios=str(data_path("scenarios", "benchmark.yaml")),
        seeds=seeds,
        budget=budget,
        budget_mode=mode,
        n_jobs=jobs,
        out=out,
        title=f"paper tables: {' '.join(agents[:4])}...",
        constraints=constraints,
    )
    return evaluate(cfg, command=sys.argv).results_csv


def table4(csv: Path) -> str:
    """Markdown: our mean final cost per terrain with rank, the paper's value beside it."""
    import pandas as pd
    from scipy import stats

    df = pd.read_csv(csv)
    mean = df.pivot_table(index="agent", columns="scenario", values="total", aggfunc="mean")
    mean = mean.reindex(index=ORDER, columns=TERRAINS)
    rank = mean.rank()
    paper = pd.DataFrame(PAPER_T4, index=ORDER, columns=TERRAINS)
    prank = paper.rank()
    lines = [
        "| method | "
        + " | ".join(f"{t} ours (rank) | {t[0]} paper (rank)" for t in TERRAINS)
        + " |",
        "|---" * (1 + 2 * len(TERRAINS)) + "|",
    ]
    for a in ORDER:
        cells = [
            f"{mean.loc[a, t]:.5f} ({int(rank.loc[a, t])}) | {paper.loc[a, t]:.4f} "
            f"({int(prank.loc[a, t])})"
            for t in TERRAINS
        ]
        lines.append(f"| {a} | " + " | ".join(cells) + " |")
    rho = [stats.spearmanr(mean[t], paper[t]).statistic for t in TERRAINS]
    lines.append("")
    lines.append(
        "Spearman rank correlation with the paper per terrain: "
        + ", ".join(f"{t} {r:+.2f}" for t, r in zip(TERRAINS, rho))
    )
    by_acc = {
        acc: float(mean.loc[[a for a in ORDER if a.endswith(acc)]].to_numpy().mean())
        for acc in ("AM", "OI", "IE")
    }
    by_sel = {
        sel: float(mean.loc[[a for a in ORDER if a.startswith(sel + "-")]].to_numpy().mean())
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


def table567(csv: Path) -> str:
    """Markdown: Table 5 (mean, sd per terrain) and the ANOVA/Tukey of Tables 6–7."""
    import pandas as pd
    from scipy import stats

    df = pd.read_csv(csv)
    algos = [a for a in ["GA", "SCF-IE", "RCF-IE", "REF-GA"] if a in set(df["agent"])]
    out = [
        "| terrain | " + " | ".join(f"{a} mean ± sd" for a in algos) + " |",
        "|---" * (1 + len(algos)) + "|",
    ]
    for t in TERRAINS:
        d = df[df["scenario"] == t]
        out.append(
            f"| {t} | "
            + " | ".join(
                f"{d[d.agent == a].total.mean():.5f} ± {d[d.agent == a].total.std():.5f}"
                for a in algos
            )
            + " |"
        )
    out.append("")
    for kind in ("smooth", "rough"):
        d = df[df["scenario"].str.endswith(kind)]
        groups = [d[d.agent == a].total.to_numpy() for a in algos]
        f, p = stats.f_oneway(*groups)
        tk = stats.tukey_hsd(*groups)
        order = sorted(algos, key=lambda a: d[d.agent == a].total.mean())
        out.append(
            f"**{kind} terrains** (both, 30 runs each): one-way ANOVA F = {f:.2f}, "
            f"p = {p:.2g}; ordering by mean: {' < '.join(order)}"
        )
        out.append("")
        out.append("| pair | mean difference | 95 % CI | Tukey p |")
        out.append("|---|---|---|---|")
        ci = tk.confidence_interval()
        for i in range(len(algos)):
            for j in range(i + 1, len(algos)):
                out.append(
                    f"| {algos[i]} − {algos[j]} | {tk.statistic[i, j]:+.5f} | "
                    f"[{ci.low[i, j]:+.5f}, {ci.high[i, j]:+.5f}] | {tk.pvalue[i, j]:.2g} |"
                )
        out.append("")
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("table", choices=["table4", "table567"])
    ap.add_argument("--out", default="")
    ap.add_argument("--seeds", type=int, default=30)
    ap.add_argument(
        "--budget",
        type=int,
        default=0,
        help="table4: iterations (1000); table567: evaluations (5000)",
    )
    ap.add_argument("--jobs", type=int, default=0)
    ap.add_argument("--from-results", default="")
    ap.add_argument(
        "--constraints",
        default="weighted",
        choices=["weighted", "feasibility_first"],
        help="cost mode (SPEC §4); the paper's tables use its weighted sum",
    )
    args = ap.parse_args(argv)
    if args.table == "table4":
        csv = (
            Path(args.from_results)
            if args.from_results
            else _run(
                ORDER,
                args.out or "reports/table4",
                args.seeds,
                args.budget or 1000,
                "iterations",
                args.jobs,
                args.constraints,
            )
        )
        print(table4(csv))
    else:
        csv = (
            Path(args.from_results)
            if args.from_results
            else _run(
                ["GA", "SCF-IE", "RCF-IE", "REF-GA"],
                args.out or "reports/table567",
                args.seeds,
                args.budget or 5000,
                "evaluations",
                args.jobs,
                args.constraints,
            )
        )
        print(table567(csv))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
