"""Reproduce the paper's Table 4 and Tables 5–7 and print them as Markdown.

Run from the repository root (each step writes an ``eval.py`` report folder):

    .venv/bin/python tools/paper_tables.py table4 --out reports/table4
    .venv/bin/python tools/paper_tables.py table567 --out reports/table567
    .venv/bin/python tools/paper_tables.py table3 --out reports/table3-weighted
    .venv/bin/python tools/paper_tables.py table3 --constraints feasibility_first
    .venv/bin/python tools/paper_tables.py table2 --out reports/table2

``table4``: the 21 selector x acceptance combinations on the four benchmark
terrains, 30 seeds, 1,000 iterations each (the paper's protocol), next to the
paper's normalized mean costs.  ``table567``: the paper's GA, SCF-IE, RCF-IE
and the reference GA on the same terrains, 30 runs each at an equal budget
of cost evaluations, with one-way ANOVA and Tukey HSD per terrain type.
``table3``: the paper's full Table 3 factorial (terrain x weights x mission x
21 hyper-heuristics x 30, 15,120 runs), Table 4 averaged over it and the
ANOVA of the total (``experiments.studies.designs``, ``experiments.studies.design_report``).
``table2``: the GA's 648 settings x 4 terrains x 30 at 1,000 generations
(77,760 runs), the best settings beside the paper's and the ANOVA.  Both
resume when run again with the same ``--out``, and take ``--backend ray``.
``--from-results results.csv`` formats an existing run instead of running.
The Markdown is also written to ``<out>/<table>.md``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from experiments.studies.design_report import PAPER_T4, T4_ORDER

ORDER = list(T4_ORDER)
__all__ = ["ORDER", "PAPER_T4", "TERRAINS", "main", "table4", "table567"]
TERRAINS = ["A-smooth", "B-smooth", "C-rough", "D-rough"]


def _run(
    agents: list[str],
    out: str,
    seeds: int,
    budget: int,
    mode: str,
    jobs: int,
    constraints: str = "weighted",
    agent_params: dict[str, dict[str, Any]] | None = None,
) -> Path:
    """Run the agents on the benchmark set; the paper's tables use the paper's cost
    (``constraints="weighted"``, set as an override: benchmark.yaml keeps the default)."""
    from experiments.runs.evaluation import EvalConfig, evaluate
    from uavpath_env.model.datasets import data_path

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
        agent_params=agent_params or {},
        tuned=False,  # the paper's tables: the paper's settings
    )
    return evaluate(cfg, command=sys.argv).results_csv


def table4(csv: Path) -> str:
    """Markdown: our mean final cost per terrain with rank, the paper's value beside it."""
    import pandas as pd

    from experiments.studies.design_report import table4_markdown

    return table4_markdown(pd.read_csv(csv))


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


def _ga_params(text: str) -> dict[str, Any]:
    """``"population=100,crossover=one-point"`` -> GAConfig fields (YAML-typed values)."""
    import yaml

    out: dict[str, Any] = {}
    for item in filter(None, (t.strip() for t in text.split(","))):
        if "=" not in item:
            raise ValueError(f"--ga-params: expected key=value, got {item!r}")
        k, v = item.split("=", 1)
        out[k.strip()] = yaml.safe_load(v)
    return out


def _write(out: Path, name: str, text: str) -> None:
    from uavpath_env.model.atomic import atomic_write_text

    out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(out / f"{name}.md", text + "\n")


def _timing(csv: Path, name: str) -> None:
    """Print the sweep's wall time and load (from its run.json), one line to stderr."""
    import json
    import os

    try:
        meta = json.loads((csv.parent / "run.json").read_text())
        wall = float(meta["wall_seconds"])
        runs = int(meta["runs"])
    except (OSError, ValueError, KeyError, TypeError):
        return
    load = ", ".join(f"{v:.2f}" for v in os.getloadavg())
    print(
        f"{name}: {runs} runs in {wall:.0f} s ({runs / max(wall, 1e-9):.1f} runs/s; "
        f"{os.cpu_count()} CPUs, load average now {load})",
        file=sys.stderr,
    )


def _main(args: argparse.Namespace) -> int:
    if args.table in ("table3", "table2") and not args.from_results:
        from experiments.studies.anova import require_statsmodels

        require_statsmodels()  # before a long sweep, not after it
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
    elif args.table == "table567":
        params = {"GA": _ga_params(args.ga_params)} if args.ga_params else {}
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
                params,
            )
        )
        print(table567(csv))
    elif args.table == "table3":
        import pandas as pd

        from experiments.studies.design_report import table3_markdown
        from experiments.studies.designs import run_table3

        out = Path(args.out or f"reports/table3-{args.constraints}")
        csv = (
            Path(args.from_results)
            if args.from_results
            else run_table3(
                out,
                seeds=args.seeds,
                budget=args.budget or 1000,
                constraints=args.constraints,
                jobs=args.jobs,
                backend=args.backend,
                ray_address=args.ray_address,
            )
        )
        _timing(csv, "table3")
        text = table3_markdown(pd.read_csv(csv), args.constraints)
        _write(out if not args.from_results else csv.parent, "table3", text)
        print(text)
    else:
        import pandas as pd

        from experiments.studies.design_report import table2_markdown
        from experiments.studies.designs import run_table2

        out = Path(args.out or "reports/table2")
        csv = (
            Path(args.from_results)
            if args.from_results
            else run_table2(
                out,
                seeds=args.seeds,
                generations=args.budget or 1000,
                constraints=args.constraints,
                jobs=args.jobs,
                backend=args.backend,
                ray_address=args.ray_address,
            )
        )
        _timing(csv, "table2")
        text = table2_markdown(pd.read_csv(csv))
        _write(out if not args.from_results else csv.parent, "table2", text)
        print(text)
    return 0


def main(argv: list[str] | None = None) -> int:
    """Parse the command line and make one table; bad input: one line, exit 2."""
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("table", choices=["table4", "table567", "table3", "table2"])
    ap.add_argument("--out", default="")
    ap.add_argument("--seeds", type=int, default=30)
    ap.add_argument(
        "--budget",
        type=int,
        default=0,
        help="table4/table3: iterations (1000); table567: evaluations (5000); "
        "table2: generations (1000)",
    )
    ap.add_argument("--jobs", type=int, default=0)
    ap.add_argument("--from-results", default="")
    ap.add_argument(
        "--constraints",
        default="weighted",
        choices=["weighted", "feasibility_first"],
        help="cost mode (SPEC §4); the paper's tables use its weighted sum",
    )
    ap.add_argument(
        "--backend",
        default="processes",
        choices=["processes", "ray"],
        help="table3/table2: a local process pool or Ray",
    )
    ap.add_argument("--ray-address", default="", help="with --backend ray: '' local, 'auto' ...")
    ap.add_argument(
        "--ga-params",
        default="",
        help="table567: the paper's GA with these settings, e.g. "
        "'population=100,crossover=one-point,mutation_point=random'",
    )
    args = ap.parse_args(argv)
    if args.seeds <= 0 or args.budget < 0 or args.jobs < 0:
        print("error: --seeds must be > 0, --budget and --jobs >= 0", file=sys.stderr)
        return 2
    if args.from_results and not Path(args.from_results).is_file():
        print(f"error: --from-results: no such file {args.from_results}", file=sys.stderr)
        return 2
    try:
        return _main(args)
    except KeyboardInterrupt:
        print("interrupted: run the same command again to resume", file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 - one line, exit 2 (UAVPATH_DEBUG=1: traceback)
        import os

        if os.environ.get("UAVPATH_DEBUG"):
            raise
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
