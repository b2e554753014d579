"""Tests of experiments.report's figures and files: plots, Markdown, HTML, summary.csv."""

from __future__ import annotations

import json
import math
import re
import struct
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from test_report_stats import (
    AGENTS,
    SCENARIOS,
    _degenerate_cases,
    _ff_synthetic,
    _old_format,
    _synthetic,
)

import uavpath_env as ue
from experiments import report
from experiments.report import plots

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _png_size(path: Path) -> tuple[int, int]:
    head = Path(path).read_bytes()[:24]
    assert head[:8] == PNG_MAGIC
    return struct.unpack(">II", head[16:24])


# --------------------------------------------------------------------------- plots and files
def test_convergence_plot_pads_ragged_traces(tmp_path):
    rng = np.random.default_rng(2)
    traces = {}
    for a in AGENTS[:3]:
        for seed in range(4):
            n = int(rng.integers(20, 60))
            traces[(a, "A-smooth", seed)] = np.minimum.accumulate(
                100.0 * np.exp(-np.arange(n) / 8.0) + rng.random(n)
            )
    traces[("PPO-IE", "other", 0)] = np.array([5.0])  # another scenario: ignored
    out = report.convergence_plot(
        traces, "A-smooth", ["PPO-IE", "SR-IE", "RCF-AM", "ABSENT"], tmp_path / "c.png", budget=80
    )
    assert out.stat().st_size > 10_000 and _png_size(out)[0] > 400
    assert plots._pad(np.array([3.0, 2.0]), 4).tolist() == [3.0, 2.0, 2.0, 2.0]
    assert plots._pad(np.arange(10.0), 3).tolist() == [0.0, 1.0, 2.0]


def test_boxplot_height_scales_with_agents(tmp_path):
    rng = np.random.default_rng(3)
    names = (
        [
            f"{s}-{a}"
            for s in ("SR", "RD", "RPD", "GR", "SCF", "RCF", "OCF")
            for a in ("AM", "OI", "IE")
        ]
        + [f"FIXED-K{i}" for i in range(1, 13)]
        + ["GA", "REF-GA", "PPO-IE", "PPO-AM", "PPO-OI", "PPO-X", "PPO-Y"]
    )
    df = pd.DataFrame(
        [
            {"agent": a, "scenario": "s", "seed": k, "total": rng.random() + i}
            for i, a in enumerate(names)
            for k in range(5)
        ]
    )
    small = report.boxplot(
        df[df["agent"].isin(names[:4])], "s", tmp_path / "small.png", focus=["PPO-IE"]
    )
    big = report.boxplot(df, "s", tmp_path / "big.png", focus=["PPO-IE", "PPO-AM"])
    assert len(names) == 40
    assert _png_size(big)[1] > 2.5 * _png_size(small)[1]
    assert big.stat().st_size > 20_000


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    df = _synthetic()
    rng = np.random.default_rng(5)
    traces = {}
    for r in df.itertuples(index=False):
        n = int(rng.integers(30, 51))
        start = 10.0 * r.total
        traces[(r.agent, r.scenario, r.seed)] = np.minimum.accumulate(
            np.concatenate([[start], np.linspace(start, r.total, n - 1)])
        )
    bench = ue.benchmark_scenarios()
    scen = bench.get("A-smooth")
    cp = ue.initial_path(scen, 5, np.random.default_rng(0))
    out = tmp_path_factory.mktemp("report")
    paths = report.write_report(
        df,
        traces,
        out,
        scenarios=bench,
        best_paths={"A-smooth": ("PPO-IE", 2, cp)},
        focus=["PPO-IE"],
        title="test report",
        config={"budget": 50, "seeds": 5, "agents": list(AGENTS)},
        curve_agents=2,
    )
    return df, out, paths


def test_write_report_writes_all_files(written):
    df, out, paths = written
    for p in (paths.markdown, paths.html, paths.summary_csv, paths.statistics_json):
        assert p.is_file() and p.parent == out
    assert (out / "plots").is_dir()
    names = {p.name for p in paths.plots}
    assert names == {
        "boxplot_A-smooth.png",
        "boxplot_C-rough.png",
        "convergence_A-smooth.png",
        "convergence_C-rough.png",
        "best_path_A-smooth.png",
    }
    for p in paths.plots:
        assert p.is_file() and p.parent == out / "plots"
        w, h = _png_size(p)
        assert w > 300 and h > 200 and p.stat().st_size > 10_000
    assert not [p for p in out.rglob("*") if p.name.startswith(".") or p.suffix == ".tmp"]
    summ = pd.read_csv(paths.summary_csv)
    pd.testing.assert_frame_equal(summ, report.summarize(df), check_dtype=False)
    json.loads(paths.statistics_json.read_text())


def test_report_markdown_content(written):
    df, _, paths = written
    md = paths.markdown.read_text()
    assert md.startswith("# test report")
    assert "```yaml" in md and "budget: 50" in md
    for name in [*AGENTS, *SCENARIOS]:
        assert name in md
    for heading in ("## Overall", "## Statistics", "Friedman", "Holm", "Tukey HSD"):
        assert heading in md
    assert re.search(
        r"PPO-IE mean \S+ vs best classic (SR-IE|RCF-AM) \S+: one-sided "
        r"Wilcoxon p = \S+ over 10 blocks \u2014 (not )?significantly lower",
        md,
    )
    for link in re.findall(r"!\[[^\]]*\]\(([^)]+)\)", md):
        assert not Path(link).is_absolute() and (paths.markdown.parent / link).is_file()
    assert len(re.findall(r"!\[", md)) == len(paths.plots)


def test_report_html_is_well_formed(written):
    _, out, paths = written
    page = paths.html.read_text()
    assert page.startswith("<!DOCTYPE html>")
    assert page.rstrip().endswith("</html>")
    assert "<style>" in page and "<table>" in page
    assert page.count("<table>") == page.count("</table>")
    assert page.count("<tr>") == page.count("</tr>")
    srcs = re.findall(r'<img src="([^"]+)"', page)
    assert sorted(srcs) == sorted(f"plots/{p.name}" for p in paths.plots)
    for src in srcs:
        assert (out / src).is_file()
    for name in AGENTS:
        assert name in page
    assert "<strong>Headline:</strong>" in page


@pytest.mark.parametrize("case", ["one_seed", "two_agents", "identical", "empty"])
def test_write_report_degenerate(tmp_path, case):
    df = _degenerate_cases()[case]
    cp = np.array([[8.0, 10.0, 40.0], [60.0, 60.0, 45.0], [118.0, 120.0, 45.0]])
    paths = report.write_report(
        df, {}, tmp_path, focus=["PPO-IE"], best_paths={"A-smooth": ("PPO-IE", 0, cp)}
    )  # no scenarios
    md = paths.markdown.read_text()
    assert "No convergence traces" in md or case == "empty"
    assert "n/a" in md
    assert all(p.name.startswith("boxplot_") for p in paths.plots)
    assert paths.html.read_text().startswith("<!DOCTYPE html>")
    assert not [p for p in tmp_path.rglob("*") if p.suffix == ".tmp"]


# ----------------------------------------------------------------- feasibility in the report
def _table_after(md: str, heading: str) -> tuple[list[str], dict[str, list[str]]]:
    """Header and rows (keyed by the agent cell, star removed) of the first table after
    ``heading``."""
    lines = md[md.index(heading) :].splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("|"))
    table = []
    for line in lines[start:]:
        if not line.startswith("|"):
            break
        table.append([c.strip() for c in line.strip("|").split("|")])
    header, rows = table[0], table[2:]
    col = header.index("agent")
    return header, {r[col].replace(" \u2605", ""): r for r in rows}


@pytest.fixture(scope="module")
def written_ff(tmp_path_factory):
    df = _ff_synthetic()
    bench = ue.benchmark_scenarios()
    scen = bench.get("A-smooth")
    # straight through the benchmark's sphere threat, mid-band over the ground
    t = np.linspace(0.0, 1.0, 7)[:, None]
    centre = np.asarray(scen.threats[0].centre, dtype=float)
    cp = scen.source + t * (scen.destination - scen.source)
    cp[3] = centre
    out = tmp_path_factory.mktemp("report_ff")
    paths = report.write_report(
        df,
        {},
        out,
        scenarios=bench,
        best_paths={"A-smooth": ("PPO-IE", 2, cp)},
        focus=["PPO-IE"],
        title="ff report",
    )
    return df, out, paths, scen, cp


def test_report_why_infeasible_table(written_ff):
    df, _, paths, _, _ = written_ff
    md = paths.markdown.read_text()
    assert "## Why infeasible" in md
    header, rows = _table_after(md, "## Why infeasible")
    assert header == [
        "agent",
        "feasible",
        "certified",
        "C1 collision",
        "C2 clearance",
        "C3 curvature",
        "C4 threats",
        "feasible but not certified",
        "reached feasible",
        "evals to feasible (median)",
        "(mean)",
        "runs",
    ]
    assert set(rows) == set(AGENTS)
    for a in AGENTS:
        sub = df[df["agent"] == a]
        row = rows[a]
        assert row[1] == f"{100 * sub['feasible'].mean():.0f}%"
        assert row[2] == f"{100 * sub['certified'].mean():.0f}%"
        for q in range(4):
            known = sub[f"f{q + 1}"].dropna()
            assert row[3 + q] == f"{100 * (known > 0).mean():.0f}%", (a, q)
        fnc = (sub["feasible"] & ~sub["certified"]).mean()
        assert row[7] == f"{100 * fnc:.0f}%"
        etf = sub["evals_to_feasible"].dropna()
        assert row[8] == f"{len(etf)} of {len(sub)}"
        assert row[9] == (f"{etf.median():.0f}" if len(etf) else "n/a")
        assert row[11] == str(len(sub))
    assert rows["FIXED-K1"][9] == "n/a"  # never feasible


def test_report_summary_tables_show_feasibility(written_ff):
    df, _, paths, _, _ = written_ff
    md = paths.markdown.read_text()
    header, rows = _table_after(md, "## Overall")
    assert header[:6] == ["#", "agent", "mean rank", "feasible", "certified", "mean J (feasible)"]
    for a in AGENTS:
        sub = df[df["agent"] == a]
        feas = sub[sub["feasible"]]
        assert rows[a][3] == f"{100 * sub['feasible'].mean():.0f}%"
        assert rows[a][4] == f"{100 * sub['certified'].mean():.0f}%"
        assert rows[a][5] == (f"{feas['objective'].mean():.4g}" if len(feas) else "n/a")
    for scen in SCENARIOS:
        header, rows = _table_after(md, f"### {scen}")
        assert {"feasible", "certified", "mean J (feasible)", "best feasible total"} <= set(header)
        for a in AGENTS:
            sub = df[(df["agent"] == a) & (df["scenario"] == scen)]
            feas = sub[sub["feasible"]]
            r = dict(zip(header, rows[a]))
            assert r["feasible"] == f"{100 * sub['feasible'].mean():.0f}%"
            assert r["certified"] == f"{100 * sub['certified'].mean():.0f}%"
            assert r["best feasible total"] == (
                f"{feas['total'].min():.4g}" if len(feas) else "n/a"
            )
    header, rows = _table_after(md, "### C-rough")
    r = dict(zip(header, rows["FIXED-K1"]))
    assert r["feasible"] == "0%" and r["mean J (feasible)"] == r["best feasible total"] == "n/a"
    page = paths.html.read_text()
    assert "<h2>Why infeasible</h2>" in page and "mean J (feasible)" in page
    assert page.count("<table>") == page.count("</table>")


def test_report_prose_is_feasibility_first(written_ff, tmp_path):
    df, _, paths, _, _ = written_ff
    md = paths.markdown.read_text()
    intro = md.split("\n\n")[1]
    assert "constraints `feasibility_first`" in intro
    assert "Means of totals mix" in intro and "feasible rate first" in intro
    assert "any feasible run beats any infeasible one" in md
    weighted = report.write_report(df, {}, tmp_path, config={"constraints": "weighted"})
    text = weighted.markdown.read_text().split("\n\n")[1]
    assert "constraints `weighted`" in text and "Means of totals mix" not in text


def test_report_summary_csv_best_feasible_total(written_ff):
    df, _, paths, _, _ = written_ff
    summ = pd.read_csv(paths.summary_csv)
    assert list(summ.columns) == list(report.SUMMARY_COLUMNS)
    for row in summ.itertuples(index=False):
        if row.scenario == "ALL":
            continue
        best = None
        for r in df.itertuples(index=False):
            if (
                r.agent == row.agent
                and r.scenario == row.scenario
                and r.feasible
                and np.isfinite(r.total)
                and (best is None or r.total < best)
            ):
                best = r.total
        if best is None:
            assert math.isnan(row.best_feasible_total)
        else:
            assert row.best_feasible_total == pytest.approx(best, rel=1e-15)


def test_report_best_path_says_why_infeasible(written_ff):
    from uavpath_env.views import render

    _, out, paths, scen, cp = written_ff
    v = render.violations(scen, cp)
    assert not v.feasible and "C4 threats" in v.failed
    md = paths.markdown.read_text()
    assert f"best path (PPO-IE, seed 2), {v.summary}; red crosses" in md
    png = out / "plots" / "best_path_A-smooth.png"
    assert png in paths.plots
    w, h = _png_size(png)
    assert w > 1.5 * h  # plan view and clearance profile side by side


def test_old_format_results_still_report(tmp_path):
    old = _old_format(_ff_synthetic())
    paths = report.write_report(old, {}, tmp_path, focus=["PPO-IE"])
    md = paths.markdown.read_text()
    _, rows = _table_after(md, "## Why infeasible")
    for a in AGENTS:
        assert rows[a][8] == rows[a][9] == rows[a][10] == "n/a"  # no evals_to_feasible
        assert rows[a][3].endswith("%")  # f1..f4 are there
        assert rows[a][2] == rows[a][7] == "n/a"  # no certified column
    _, rows = _table_after(md, "## Overall")
    assert all(r[5] == "n/a" for r in rows.values())  # no objective column
    summ = pd.read_csv(paths.summary_csv)
    assert list(summ.columns) == list(report.SUMMARY_COLUMNS)
    assert summ["mean_objective_feasible"].isna().all()
    # the oldest tables: no feasibility columns at all
    bare = old[["agent", "scenario", "seed", "total"]]
    md = report.write_report(bare, {}, tmp_path / "bare").markdown.read_text()
    _, rows = _table_after(md, "## Why infeasible")
    assert all(set(r[1:11]) == {"n/a"} for r in rows.values())
