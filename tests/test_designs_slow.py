"""End to end: a 1-replication slice of each paper design (``make test-slow``)."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest
from tool_loader import load_tool

pytest.importorskip("statsmodels")
pytestmark = pytest.mark.slow

KEY = ["agent", "scenario", "seed"]


def test_table3_one_replication(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The whole Table 3 design at one replication, with Table 4 and the ANOVA."""
    tool = load_tool("paper_tables")
    assert tool.main(["table3", "--seeds", "1", "--jobs", "2", "--out", str(tmp_path / "t3")]) == 0
    df = pd.read_csv(tmp_path / "t3" / "results.csv")
    assert len(df) == 4 * 3 * 2 * 21
    text = (tmp_path / "t3" / "table3.md").read_text()
    assert "predicted R² (PRESS)" in text and "Spearman" in text
    # the W3 / shortest-path cells are the benchmark scenarios: table4's rows bit for bit
    assert tool.main(["table4", "--seeds", "1", "--jobs", "2", "--out", str(tmp_path / "t4")]) == 0
    t4 = pd.read_csv(tmp_path / "t4" / "results.csv")
    sp = df[df.scenario.str.endswith(".W3.SP")].assign(scenario=lambda d: d.scenario.str[:-6])
    m = t4.merge(sp, on=KEY, suffixes=("", "_3"))
    assert len(m) == len(t4) == 84
    for c in ["total", "violation", "objective", "evaluations", "steps", "f6"]:
        assert (m[c] == m[f"{c}_3"]).all(), c
    capsys.readouterr()


def test_table3_feasibility_first_one_replication(tmp_path: Path) -> None:
    tool = load_tool("paper_tables")
    out = tmp_path / "ff"
    args = ["table3", "--seeds", "1", "--constraints", "feasibility_first", "--out", str(out)]
    assert tool.main(args) == 0
    text = (out / "table3.md").read_text()
    assert "Feasible rate" in text and "over the" in text


def test_table2_one_replication(tmp_path: Path) -> None:
    """All 648 GA settings on the four terrains, one replication, 1,000 generations."""
    tool = load_tool("paper_tables")
    assert tool.main(["table2", "--seeds", "1", "--jobs", "2", "--out", str(tmp_path / "t2")]) == 0
    df = pd.read_csv(tmp_path / "t2" / "results.csv")
    assert len(df) == 648 * 4
    assert (df.generations == 1000).all()
    pop_plus = df.population + 2 * 1000
    assert (
        df.evaluations[df.mutation_point == "random"] == pop_plus[df.mutation_point == "random"]
    ).all()
    assert (df.evaluations >= pop_plus).all()
    assert "paper's choice" in (tmp_path / "t2" / "table2.md").read_text()


def test_ray_backend_gives_the_same_rows(tmp_path: Path) -> None:
    pytest.importorskip("ray")
    from experiments.studies.designs import run_table2, run_table3

    kw3 = dict(seeds=1, agents=["SR-IE", "GR-AM"], terrains=("C-rough",), jobs=2, progress=False)
    a = pd.read_csv(run_table3(tmp_path / "p3", **kw3))
    b = pd.read_csv(run_table3(tmp_path / "r3", backend="ray", **kw3))
    cols = ["total", "evaluations", "steps"]
    pd.testing.assert_frame_equal(
        a.sort_values(KEY)[KEY + cols].reset_index(drop=True),
        b.sort_values(KEY)[KEY + cols].reset_index(drop=True),
    )
    kw2 = dict(seeds=2, generations=20, settings=[1, 300], jobs=2, progress=False)
    c = pd.read_csv(run_table2(tmp_path / "p2", **kw2)).drop(columns="wall_seconds")
    d = pd.read_csv(run_table2(tmp_path / "r2", backend="ray", **kw2)).drop(columns="wall_seconds")
    k = ["setting", "scenario", "seed"]
    pd.testing.assert_frame_equal(
        c.sort_values(k).reset_index(drop=True), d.sort_values(k).reset_index(drop=True)
    )
