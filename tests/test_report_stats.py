"""Tests of experiments.report's numbers: summaries against naive references, tests against scipy.

Nothing here needs matplotlib: ``experiments.report`` imports its plotting modules
only when a plotting name is used.
"""

from __future__ import annotations

import json
import math
import statistics as pystats
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy import stats as sps

from experiments import report

AGENTS = ("PPO-IE", "SR-IE", "RCF-AM", "FIXED-K1")
SCENARIOS = ("A-smooth", "C-rough")
SEEDS = range(5)


def _synthetic(seed: int = 0) -> pd.DataFrame:
    """4 agents x 2 scenarios x 5 seeds; order PPO-IE < SR-IE < RCF-AM < FIXED-K1 on
    average, with overlaps, and on C-rough seed 3 an exact tie of SR-IE and RCF-AM."""
    rng = np.random.default_rng(seed)
    base = {"PPO-IE": 1.00, "SR-IE": 1.05, "RCF-AM": 1.10, "FIXED-K1": 1.40}
    rows = []
    for si, scen in enumerate(SCENARIOS):
        for seed_ in SEEDS:
            for a in AGENTS:
                total = base[a] * (1 + si) * (1.0 + 0.06 * rng.standard_normal())
                rows.append(
                    {
                        "agent": a,
                        "scenario": scen,
                        "seed": seed_,
                        "total": total,
                        "feasible": bool(rng.random() > 0.3),
                        "evaluations": 100,
                        "steps": 50,
                        "wall_seconds": 0.1,
                        **{f"n{k}": 0.1 for k in range(1, 7)},
                        **{f"f{k}": 1.0 for k in range(1, 7)},
                    }
                )
    df = pd.DataFrame(rows)
    tie = (df["scenario"] == "C-rough") & (df["seed"] == 3)
    df.loc[tie & (df["agent"] == "RCF-AM"), "total"] = float(
        df.loc[tie & (df["agent"] == "SR-IE"), "total"].iloc[0]
    )
    return df


# --------------------------------------------------------------------------- naive references
def _naive_ranks(values: dict[str, float]) -> dict[str, float]:
    """Average ranks, 1 = lowest value, by counting."""
    out = {}
    for a, v in values.items():
        below = sum(1 for w in values.values() if w < v)
        equal = sum(1 for w in values.values() if w == v)
        out[a] = below + (equal + 1) / 2.0
    return out


def _naive_f1(medians: dict[str, float]) -> dict[str, float]:
    table = [10, 8, 6, 5, 4, 3, 2, 1]
    order = sorted(medians, key=lambda a: medians[a])
    out: dict[str, float] = {}
    i = 0
    while i < len(order):
        j = i
        while j + 1 < len(order) and medians[order[j + 1]] == medians[order[i]]:
            j += 1
        pts = [table[p] if p < len(table) else 0 for p in range(i, j + 1)]
        for a in order[i : j + 1]:
            out[a] = sum(pts) / len(pts)
        i = j + 1
    return out


def _naive_summary(df: pd.DataFrame) -> dict[tuple[str, str], dict[str, float]]:
    recs = df.to_dict("records")
    ranks: dict[tuple[str, str], list[float]] = {}
    for scen in SCENARIOS:
        for seed in SEEDS:
            block = {
                r["agent"]: r["total"] for r in recs if r["scenario"] == scen and r["seed"] == seed
            }
            for a, rk in _naive_ranks(block).items():
                ranks.setdefault((a, scen), []).append(rk)
    out = {}
    for scen in SCENARIOS:
        meds = {}
        for a in AGENTS:
            vals = [r["total"] for r in recs if r["agent"] == a and r["scenario"] == scen]
            feas = [r["feasible"] for r in recs if r["agent"] == a and r["scenario"] == scen]
            meds[a] = pystats.median(vals)
            out[(a, scen)] = {
                "mean": sum(vals) / len(vals),
                "sd": pystats.stdev(vals),
                "median": meds[a],
                "feasible_rate": sum(feas) / len(feas),
                "mean_rank": sum(ranks[(a, scen)]) / len(ranks[(a, scen)]),
                "n_runs": len(vals),
            }
        for a, pts in _naive_f1(meds).items():
            out[(a, scen)]["f1_points"] = pts
    for a in AGENTS:
        per = [out[(a, s)] for s in SCENARIOS]
        all_ranks = [rk for s in SCENARIOS for rk in ranks[(a, s)]]
        feas = [r["feasible"] for r in recs if r["agent"] == a]
        out[(a, "ALL")] = {
            "mean": sum(p["mean"] for p in per) / len(per),
            "mean_rank": sum(all_ranks) / len(all_ranks),
            "f1_points": sum(p["f1_points"] for p in per),
            "feasible_rate": sum(feas) / len(feas),
            "n_runs": sum(p["n_runs"] for p in per),
        }
    return out


# --------------------------------------------------------------------------- summarize
def test_summarize_matches_naive_reference():
    df = _synthetic()
    summ = report.summarize(df)
    assert list(summ.columns) == list(report.SUMMARY_COLUMNS)
    assert len(summ) == len(AGENTS) * (len(SCENARIOS) + 1)
    ref = _naive_summary(df)
    for row in summ.itertuples(index=False):
        want = ref[(row.agent, row.scenario)]
        for key, val in want.items():
            assert getattr(row, key) == pytest.approx(val, rel=1e-12, abs=1e-12), (
                row.agent,
                row.scenario,
                key,
            )
    # the tie on C-rough seed 3 gave SR-IE and RCF-AM rank 2.5 there
    c = summ[summ["scenario"] == "C-rough"].set_index("agent")
    assert (c["mean_rank"] * len(SEEDS)).round(6).mod(1).isin([0.0, 0.5]).all()
    # rows: scenarios in order of appearance, ALL last, sorted by mean rank within
    assert list(dict.fromkeys(summ["scenario"])) == [*SCENARIOS, "ALL"]
    for _, g in summ.groupby("scenario"):
        assert g["mean_rank"].is_monotonic_increasing


def test_block_ranks_match_a_naive_loop():
    """report.stats.block_ranks, every table's ranks: 1 = lowest total of a block, ties shared."""
    rng = np.random.default_rng(11)
    rows = [
        {"agent": a, "scenario": f"set/s{k}", "seed": seed, "total": float(rng.integers(0, 4))}
        for k in range(3)
        for seed in (0, 1)
        for a in ("A", "B", "C", "D")
    ]
    df = pd.DataFrame(rows).sample(frac=1.0, random_state=3)  # block order must not matter
    got = report.stats.block_ranks(df)
    assert got.index.equals(df.index)
    for i, row in df.iterrows():
        block = df[(df.scenario == row.scenario) & (df.seed == row.seed)]["total"]
        lower, equal = int((block < row.total).sum()), int((block == row.total).sum())
        assert got[i] == lower + (equal + 1) / 2


def test_f1_points_share_ties():
    df = pd.DataFrame(
        {
            "agent": [f"a{i}" for i in range(10)],
            "scenario": "s",
            "seed": 0,
            "total": [1.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 7.0, 9.0],
        }
    )
    pts = report.summarize(df).query("scenario == 's'").set_index("agent")["f1_points"]
    assert pts["a0"] == pts["a1"] == 9.0  # (10 + 8) / 2
    assert pts["a2"] == 6.0
    assert pts["a7"] == pts["a8"] == 0.5  # places 8 and 9: (1 + 0) / 2
    assert pts["a9"] == 0.0
    assert pts.sum() == sum(report.F1_POINTS)


def test_summarize_rejects_missing_columns():
    with pytest.raises(ValueError, match="total"):
        report.summarize(pd.DataFrame({"agent": ["a"], "scenario": ["s"], "seed": [0]}))


# --------------------------------------------------------------------------- feasibility
J_MAX = 1.0  # w5 + w6 of the synthetic weights below


def _ff_synthetic(seed: int = 7) -> pd.DataFrame:
    """New-format results in feasibility_first mode: raw terms decide feasibility,
    total = J if feasible else J_max + 1 + V, evals_to_feasible only for feasible runs.

    FIXED-K1 is never feasible on C-rough; PPO-IE always is on A-smooth; one f2 and one
    total are missing."""
    rng = np.random.default_rng(seed)
    p_bad = {"PPO-IE": 0.05, "SR-IE": 0.15, "RCF-AM": 0.25, "FIXED-K1": 0.35}  # per term
    rows = []
    for scen in SCENARIOS:
        for seed_ in SEEDS:
            for a in AGENTS:
                f = [float(rng.random() < p_bad[a]) * rng.integers(1, 5) for _ in range(4)]
                if a == "FIXED-K1" and scen == "C-rough" and not any(f):
                    f[1] = 2.0
                if a == "PPO-IE" and scen == "A-smooth":
                    f = [0.0] * 4
                feasible = not any(f)
                v = 0.0 if feasible else 0.01 * sum(f) + 0.05 * rng.random()
                j = 0.3 + 0.4 * rng.random()
                rows.append(
                    {
                        "agent": a,
                        "scenario": scen,
                        "seed": seed_,
                        "total": j if feasible else J_MAX + 1.0 + v,
                        "feasible": feasible,
                        "violation": v,
                        "objective": j,
                        "evals_to_feasible": float(rng.integers(1, 900)) if feasible else np.nan,
                        "evaluations": 1000,
                        "steps": 500,
                        "wall_seconds": 0.1,
                        **{f"f{k + 1}": f[k] for k in range(4)},
                        "f5": 100.0,
                        "f6": 3.0,
                        **{f"n{k}": 0.1 for k in range(1, 7)},
                    }
                )
    df = pd.DataFrame(rows)
    df.loc[3, "f2"] = np.nan
    df.loc[6, "total"] = np.nan
    # the flown check: certified only where feasible, 80 % of those (its own draws)
    df["certified"] = df["feasible"] & (np.random.default_rng(seed + 1).random(len(df)) < 0.8)
    return df


def _old_format(df: pd.DataFrame) -> pd.DataFrame:
    return df.drop(columns=["violation", "objective", "evals_to_feasible", "certified"])


def test_infeasibility_matches_naive_recomputation():
    df = _ff_synthetic()
    inf = report.infeasibility(df)
    assert list(inf.columns) == list(report.INFEASIBILITY_COLUMNS)
    assert sorted(inf["agent"]) == sorted(AGENTS)
    recs = df.to_dict("records")
    for row in inf.itertuples(index=False):
        mine = [r for r in recs if r["agent"] == row.agent]
        assert row.n_runs == len(mine) == len(SCENARIOS) * len(SEEDS)
        assert row.feasible_rate == pytest.approx(sum(r["feasible"] for r in mine) / len(mine))
        assert row.certified_rate == pytest.approx(sum(r["certified"] for r in mine) / len(mine))
        fnc = sum(r["feasible"] and not r["certified"] for r in mine) / len(mine)
        assert row.feasible_not_certified == pytest.approx(fnc)
        for q, col in enumerate(("c1_collision", "c2_clearance", "c3_curvature", "c4_threats")):
            known = [r[f"f{q + 1}"] for r in mine if not math.isnan(r[f"f{q + 1}"])]
            want = sum(1 for v in known if v > 0) / len(known)
            assert getattr(row, col) == pytest.approx(want, abs=1e-12), (row.agent, col)
        reached = [r["evals_to_feasible"] for r in mine if not math.isnan(r["evals_to_feasible"])]
        assert row.n_reached_feasible == len(reached)
        if reached:
            assert row.median_evals_to_feasible == pytest.approx(pystats.median(reached))
            assert row.mean_evals_to_feasible == pytest.approx(sum(reached) / len(reached))
        else:  # FIXED-K1 never gets there
            assert row.agent == "FIXED-K1" and row.feasible_rate == 0.0
            assert math.isnan(row.median_evals_to_feasible)
            assert math.isnan(row.mean_evals_to_feasible)
    # the f2 gap shrinks that agent's denominator only for C2
    gap = df.loc[3, "agent"]
    assert inf.set_index("agent").loc[gap, "c2_clearance"] * 9 == pytest.approx(
        sum(1 for r in recs if r["agent"] == gap and r["f2"] > 0)
    )
    # highest feasible rate first
    assert inf["feasible_rate"].is_monotonic_decreasing


def test_summary_feasibility_columns_match_naive_loop():
    df = _ff_synthetic()
    summ = report.summarize(df)
    assert list(summ.columns) == list(report.SUMMARY_COLUMNS)
    for col in ("best_feasible_total", "mean_objective_feasible", "median_evals_to_feasible"):
        assert col in report.SUMMARY_COLUMNS
    recs = df.to_dict("records")
    seen_nan = False
    for row in summ.itertuples(index=False):
        mine = [
            r
            for r in recs
            if r["agent"] == row.agent and (row.scenario == "ALL" or r["scenario"] == row.scenario)
        ]
        best = math.inf
        for r in mine:
            if r["feasible"] and math.isfinite(r["total"]) and r["total"] < best:
                best = r["total"]
        objs = [r["objective"] for r in mine if r["feasible"]]
        etf = [r["evals_to_feasible"] for r in mine if not math.isnan(r["evals_to_feasible"])]
        if row.scenario == "ALL":
            assert math.isnan(row.best_feasible_total)
        elif best == math.inf:
            assert math.isnan(row.best_feasible_total)
            seen_nan = True
        else:
            assert row.best_feasible_total == best
            assert best <= J_MAX  # feasibility first: a feasible total is J
        if objs:
            assert row.mean_objective_feasible == pytest.approx(sum(objs) / len(objs))
            assert row.median_evals_to_feasible == pytest.approx(pystats.median(etf))
        else:
            assert math.isnan(row.mean_objective_feasible)
            assert math.isnan(row.median_evals_to_feasible)
    assert seen_nan  # FIXED-K1 on C-rough
    fk = summ[(summ["agent"] == "FIXED-K1") & (summ["scenario"] == "C-rough")].iloc[0]
    assert fk.feasible_rate == 0.0 and math.isnan(fk.mean_objective_feasible)


def test_old_format_results_still_summarize():
    old = _old_format(_ff_synthetic())
    summ = report.summarize(old)
    assert list(summ.columns) == list(report.SUMMARY_COLUMNS)
    assert summ["mean_objective_feasible"].isna().all()
    assert summ["median_evals_to_feasible"].isna().all()
    assert summ["best_feasible_total"].notna().any()  # needs only feasible and total
    inf = report.infeasibility(old)
    assert inf["n_reached_feasible"].isna().all() and inf["c4_threats"].notna().all()
    bare = old[["agent", "scenario", "seed", "total"]]
    inf = report.infeasibility(bare)
    assert inf[["feasible_rate", "c1_collision", "c4_threats"]].isna().all().all()
    assert report.summarize(bare)["best_feasible_total"].isna().all()


def test_feasible_strings_from_csv(tmp_path):
    df = _ff_synthetic()
    df["feasible"] = df["feasible"].astype(object)
    df.loc[0, "feasible"] = np.nan  # an object column: "True"/"False"/"" after a CSV trip
    df.to_csv(tmp_path / "r.csv", index=False)
    back = pd.read_csv(tmp_path / "r.csv")
    back["feasible"] = back["feasible"].astype(str).replace("nan", "")
    pd.testing.assert_frame_equal(report.summarize(back), report.summarize(df), check_dtype=False)


# --------------------------------------------------------------------------- tests
def test_holm_against_hand_computation():
    # sorted: 0.005*4 = 0.02, 0.01*3 = 0.03, 0.03*2 = 0.06, 0.04*1 = 0.04 -> running max 0.06
    assert report.holm([0.01, 0.04, 0.03, 0.005]) == pytest.approx([0.03, 0.06, 0.06, 0.02])
    assert report.holm([0.5, 0.6]) == pytest.approx([1.0, 1.0])  # clipped, monotone
    assert report.holm([0.02, None, float("nan"), 0.04]) == [
        pytest.approx(0.04),
        None,
        None,
        pytest.approx(0.04),
    ]
    assert report.holm([]) == []


def test_compare_agents_match_scipy():
    df = _synthetic()
    st = report.compare_agents(df, focus=["PPO-IE"])
    json.dumps(st, allow_nan=False)  # plain, JSON-serialisable, no NaN
    wide = df.pivot_table(index=["scenario", "seed"], columns="agent", values="total")
    fr = sps.friedmanchisquare(*[wide[a].to_numpy() for a in AGENTS])
    assert st["friedman"]["status"] == "ok"
    assert st["friedman"]["pvalue"] == pytest.approx(fr.pvalue, rel=1e-12)
    assert st["friedman"]["statistic"] == pytest.approx(fr.statistic, rel=1e-12)
    assert st["n_complete_blocks"] == 10 and st["n_dropped_blocks"] == 0

    ranks = wide.rank(axis=1).mean()
    assert st["best_agent"] == ranks.idxmin() == "PPO-IE"
    tests = {t["agent"]: t for t in st["best_vs_others"]["tests"]}
    assert set(tests) == set(AGENTS) - {"PPO-IE"}
    raw = {a: sps.wilcoxon(wide["PPO-IE"], wide[a], zero_method="zsplit").pvalue for a in tests}
    adj = report.holm(list(raw.values()))
    for (a, p), pa in zip(raw.items(), adj):
        assert tests[a]["pvalue"] == pytest.approx(p, rel=1e-12)
        assert tests[a]["p_holm"] == pytest.approx(pa, rel=1e-12)

    fo = st["focus"]["PPO-IE"]
    classic = [a for a in AGENTS if report.is_classic(a)]
    assert {t["agent"] for t in fo["vs_classic"]} == set(classic) == {"SR-IE", "RCF-AM"}
    assert fo["best_classic"] == min(classic, key=lambda a: wide[a].mean())
    one = sps.wilcoxon(
        wide["PPO-IE"], wide[fo["best_classic"]], zero_method="zsplit", alternative="less"
    )
    assert fo["one_sided"]["pvalue"] == pytest.approx(one.pvalue, rel=1e-12)
    sentence = fo["one_sided"]["sentence"]
    assert sentence.startswith(f"PPO-IE mean {wide['PPO-IE'].mean():.4g} vs best classic")
    assert "one-sided Wilcoxon p = " in sentence and "lower" in sentence

    for scen in SCENARIOS:
        sub = df[df["scenario"] == scen]
        groups = [sub.loc[sub["agent"] == a, "total"].to_numpy() for a in AGENTS]
        an = st["per_scenario"][scen]["anova"]
        f = sps.f_oneway(*groups)
        assert an["F"] == pytest.approx(f.statistic, rel=1e-10)
        assert an["pvalue"] == pytest.approx(f.pvalue, rel=1e-10)
        tk = st["per_scenario"][scen]["tukey"]
        ref = sps.tukey_hsd(*groups)
        ci = ref.confidence_interval(0.95)
        assert tk["reference"] == ["PPO-IE"] and len(tk["pairs"]) == len(AGENTS) - 1
        for pair in tk["pairs"]:
            i, j = AGENTS.index(pair["a"]), AGENTS.index(pair["b"])
            assert pair["mean_diff"] == pytest.approx(ref.statistic[i, j], rel=1e-10)
            assert pair["ci_low"] == pytest.approx(ci.low[i, j], rel=1e-8)
            assert pair["ci_high"] == pytest.approx(ci.high[i, j], rel=1e-8)
            assert pair["pvalue"] == pytest.approx(ref.pvalue[i, j], rel=1e-6, abs=1e-12)


def test_tukey_pairs_unequal_sizes_match_scipy():
    rng = np.random.default_rng(4)
    groups = [rng.normal(m, 1.0, size=n) for m, n in ((0.0, 5), (0.7, 8), (1.5, 3), (0.2, 6))]
    ref = sps.tukey_hsd(*groups)
    ci = ref.confidence_interval(0.9)
    pairs = [(0, 1), (2, 0), (3, 2)]
    diff, lo, hi, p = report.tukey_pairs(groups, pairs, confidence_level=0.9)
    for k, (i, j) in enumerate(pairs):
        assert diff[k] == pytest.approx(ref.statistic[i, j], rel=1e-12)
        assert lo[k] == pytest.approx(ci.low[i, j], rel=1e-8)
        assert hi[k] == pytest.approx(ci.high[i, j], rel=1e-8)
        assert p[k] == pytest.approx(ref.pvalue[i, j], rel=1e-8)


def test_compare_agents_without_focus_use_best_agent_and_drop_incomplete_blocks():
    df = _synthetic()
    df = df[~((df["agent"] == "FIXED-K1") & (df["seed"] == 0))]  # 2 incomplete blocks
    st = report.compare_agents(df)
    assert st["n_blocks"] == 10 and st["n_complete_blocks"] == 8 and st["n_dropped_blocks"] == 2
    assert st["friedman"]["n_blocks"] == 8
    assert st["focus"] == {}
    for scen in SCENARIOS:
        best = report.summarize(df).query("scenario == @scen").iloc[0]["agent"]
        assert st["per_scenario"][scen]["tukey"]["reference"] == [best]


def _degenerate_cases() -> dict[str, pd.DataFrame]:
    df = _synthetic()
    one_seed = df[df["seed"] == 0]
    two_agents = df[df["agent"].isin(["PPO-IE", "SR-IE"])]
    identical = df.assign(total=1.0)
    one_agent = df[df["agent"] == "SR-IE"]
    one_run = df[(df["seed"] == 0) & (df["scenario"] == "A-smooth")]
    with_nan = df.copy()
    with_nan.loc[0, "total"] = np.nan
    with_nan.loc[1, "total"] = np.inf
    empty = df.iloc[:0]
    return {
        "one_seed": one_seed,
        "two_agents": two_agents,
        "identical": identical,
        "one_agent": one_agent,
        "one_run": one_run,
        "nan_inf": with_nan,
        "empty": empty,
    }


@pytest.mark.parametrize("case", list(_degenerate_cases()))
def test_degenerate_inputs_do_not_raise(case):
    df = _degenerate_cases()[case]
    summ = report.summarize(df)
    st = report.compare_agents(df, focus=["PPO-IE", "NOT-AN-AGENT"])
    text = json.dumps(st, allow_nan=False)
    assert "NaN" not in text and "Infinity" not in text
    assert st["focus"]["NOT-AN-AGENT"]["status"] == "n/a"
    for part in [st["friedman"], st["best_vs_others"], *st["focus"].values()]:
        assert part["status"] in ("ok", "n/a")
        if part["status"] == "n/a":
            assert part["reason"]
    if case == "two_agents":
        assert st["friedman"]["status"] == "n/a" and "3 agents" in st["friedman"]["reason"]
    if case == "identical":
        assert st["friedman"]["status"] == "n/a"
        assert all(t["pvalue"] == 1.0 for t in st["best_vs_others"]["tests"])
        assert all(v["anova"]["status"] == "n/a" for v in st["per_scenario"].values())
        assert (summ.loc[summ["scenario"] != "ALL", "mean_rank"] == 2.5).all()
    if case == "one_seed":
        assert all(v["tukey"]["status"] == "n/a" for v in st["per_scenario"].values())
    if case == "nan_inf":
        assert st["n_nonfinite_totals"] == 2 and st["n_dropped_blocks"] == 1
    if case == "empty":
        assert summ.empty and st["best_agent"] is None


# --------------------------------------------------------------------------- no matplotlib
_NO_MPL = """
import sys
sys.modules["matplotlib"] = None  # any import of matplotlib now fails
import pandas as pd
from experiments import report
from experiments.report import significance, stats
df = pd.DataFrame({"agent": ["SR-IE", "GR-AM", "FIXED-K1"] * 4, "scenario": "s",
                   "seed": [0, 0, 0, 1, 1, 1, 2, 2, 2, 3, 3, 3],
                   "total": [1.0, 2.0, 3.0, 1.5, 2.5, 3.5, 1.2, 2.2, 3.2, 1.1, 2.1, 3.1]})
assert len(stats.summarize(df)) == 6 and len(report.infeasibility(df)) == 3
assert significance.compare_agents(df)["friedman"]["status"] == "ok"
try:
    report.boxplot
except ImportError:
    print("ok")
"""


def test_stats_work_without_matplotlib():
    root = Path(__file__).resolve().parents[1]
    done = subprocess.run(
        [sys.executable, "-c", _NO_MPL], cwd=root, capture_output=True, text=True, timeout=120
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "ok"


def test_statistics_name_is_gone():
    # renamed to compare_agents: it shadowed the standard library's statistics module
    assert not hasattr(report, "statistics")
    assert "compare_agents" in report.__all__ and "write_report" in report.__all__
