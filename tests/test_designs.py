"""The paper's designs: ANOVA/PRESS against naive references, Table 2/3 set-up and resume."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from tool_loader import load_tool

from experiments.studies.anova import chi2_by_factor, fit, fit_summary, press
from experiments.studies.designs import (
    GA_FACTORS,
    GA_SETTINGS,
    PAPER_GA_SETTING,
    TABLE3_AGENTS,
    run_table2,
    table3_scenarios,
)

pytest.importorskip("statsmodels")


def _design(seed: int = 0, reps: int = 3) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    rows = []
    for a in ("a1", "a2", "a3"):
        for b in ("b1", "b2"):
            for _ in range(reps):
                y = {"a1": 0.0, "a2": 1.0, "a3": 3.0}[a] + (0.5 if b == "b2" else 0.0)
                rows.append({"A": a, "B": b, "y": y + rng.normal(0, 0.4)})
    return pd.DataFrame(rows)


def _matrix(df: pd.DataFrame) -> np.ndarray:
    return np.column_stack([np.ones(len(df)), df.A == "a2", df.A == "a3", df.B == "b2"]).astype(
        float
    )


def test_r2_matches_lstsq() -> None:
    df = _design()
    res = fit(df, "y ~ C(A) + C(B)")
    X, y = _matrix(df), df.y.to_numpy()
    beta, *_ = np.linalg.lstsq(X, y, rcond=None)
    sse = float(np.sum((y - X @ beta) ** 2))
    sst = float(np.sum((y - y.mean()) ** 2))
    s = fit_summary(res)
    assert s["r2"] == pytest.approx(1 - sse / sst, rel=1e-10)
    n, p = X.shape
    assert s["adj_r2"] == pytest.approx(1 - (sse / (n - p)) / (sst / (n - 1)), rel=1e-10)


def test_press_matches_leave_one_out_refits() -> None:
    df = _design(1)
    res = fit(df, "y ~ C(A) + C(B)")
    X, y = _matrix(df), df.y.to_numpy()
    naive = 0.0
    for i in range(len(y)):
        keep = np.arange(len(y)) != i
        beta, *_ = np.linalg.lstsq(X[keep], y[keep], rcond=None)
        naive += float((y[i] - X[i] @ beta) ** 2)
    assert press(res) == pytest.approx(naive, rel=1e-9)
    sst = float(np.sum((y - y.mean()) ** 2))
    assert fit_summary(res)["pred_r2"] == pytest.approx(1 - naive / sst, rel=1e-9)


def test_chi2_by_factor_matches_scipy() -> None:
    from scipy import stats

    df = pd.DataFrame({"f": ["x"] * 10 + ["y"] * 10, "ok": [1] * 8 + [0] * 2 + [1] * 3 + [0] * 7})
    row = chi2_by_factor(df, "ok", ["f"]).iloc[0]
    chi2, p, dof, _ = stats.chi2_contingency([[2, 8], [7, 3]])
    assert row["chi2"] == pytest.approx(chi2) and row["p"] == pytest.approx(p)
    assert row["levels"] == {"x": 0.8, "y": 0.3}


def test_ga_factorial_is_the_papers() -> None:
    assert len(GA_SETTINGS) == 648 == int(np.prod([len(v) for v in GA_FACTORS.values()]))
    assert PAPER_GA_SETTING in GA_SETTINGS
    assert len({tuple(s.items()) for s in GA_SETTINGS}) == 648
    assert len(TABLE3_AGENTS) == 21


def test_table3_scenarios() -> None:
    ss = table3_scenarios()
    assert len(ss) == 24
    for s in ss:
        terrain, preset, mission = s.name.split(".")
        assert s.constraints == "weighted"
        assert (s.weights[5] > 0) == (mission == "LOS")
        assert sum(s.weights) == pytest.approx(1.0)
    # W3 under the shortest-path mission is exactly the benchmark scenario (table4's rows)
    from uavpath_env.model.datasets import data_path
    from uavpath_env.model.scenario_io import load_scenario_set

    base = load_scenario_set(data_path("scenarios", "benchmark.yaml")).get("A-smooth")
    assert ss.get("A-smooth.W3.SP") == base.with_(name="A-smooth.W3.SP", constraints="weighted")


class _Stop(Exception):
    pass


def test_table2_resume_gives_the_same_rows(tmp_path: Path) -> None:
    kw = dict(
        seeds=2, generations=3, jobs=1, progress=False, settings=[0, 5], terrains=("A-smooth",)
    )
    full = pd.read_csv(run_table2(tmp_path / "full", **kw))
    assert len(full) == 4

    def stop_after_first(i: int) -> None:
        raise _Stop

    with pytest.raises(_Stop):
        run_table2(tmp_path / "cut", on_task=stop_after_first, **kw)
    partial = pd.read_csv(tmp_path / "cut" / "results.partial.csv")
    assert len(partial) == 2  # one task of two finished
    with open(tmp_path / "cut" / "results.partial.csv", "a") as fh:
        fh.write("0,50,0.7,one-po")  # a line cut by a kill: ignored
    again = pd.read_csv(run_table2(tmp_path / "cut", **kw))
    key = ["setting", "scenario", "seed"]
    a = full.sort_values(key).drop(columns="wall_seconds").reset_index(drop=True)
    b = again.sort_values(key).drop(columns="wall_seconds").reset_index(drop=True)
    pd.testing.assert_frame_equal(a, b)
    assert not (tmp_path / "cut" / "results.partial.csv").exists()


def test_cli_bad_input_exits_2(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    tool = load_tool("paper_tables")
    assert tool.main(["table2", "--seeds", "0"]) == 2
    assert tool.main(["table3", "--from-results", str(tmp_path / "none.csv")]) == 2
    assert tool.main(["table567", "--ga-params", "population", "--seeds", "1"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert all(line.startswith("error: ") for line in err) and len(err) == 3


def test_cli_missing_statsmodels_exits_2(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    tool = load_tool("paper_tables")
    monkeypatch.setitem(sys.modules, "statsmodels.formula.api", None)
    assert tool.main(["table3", "--seeds", "1", "--out", "/nonexistent/x"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: statsmodels is not installed") and "\n" not in err
