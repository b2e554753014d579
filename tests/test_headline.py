"""The three-set headline and the baseline tuning (issue 23): tables against naive references."""

from __future__ import annotations

import itertools
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import stats

from agents.registry import make_agent
from agents.tuned import TUNED_PARAMS, tuned_params
from experiments.report.headline import (
    headline_markdown,
    headline_rows,
    overview_markdown,
    target_rows,
    targets_markdown,
)
from experiments.runs.evaluation import EvalConfig, agent_settings
from experiments.studies import tuning
from experiments.studies.headline import HEADLINE_SETS, run_headline, tables_from
from uavpath_env.model.datasets import data_path
from uavpath_env.model.scenario_io import load_scenario_set

ROOT = Path(__file__).resolve().parent.parent


def _results(rng, agents=("A", "B", "C"), scenarios=("s1", "s2"), seeds=4):
    rows = []
    for a, s, k in itertools.product(agents, scenarios, range(seeds)):
        feas = bool(rng.random() < 0.8)
        obj = float(rng.random())
        rows.append(
            {
                "agent": a,
                "scenario": s,
                "seed": k,
                "objective": obj,
                "total": obj + (0.0 if feas else 1.2),
                "feasible": feas,
                "certified": feas and bool(rng.random() < 0.9),
            }
        )
    return pd.DataFrame(rows)


def _naive_rows(df):
    ranks = {}
    for (_s, _k), g in df.groupby(["scenario", "seed"]):
        for a, r in zip(g["agent"], stats.rankdata(g["total"]), strict=True):
            ranks.setdefault(a, []).append(r)
    return {a: float(np.mean(v)) for a, v in ranks.items()}


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**31 - 1), st.integers(2, 5), st.integers(2, 6))
def test_headline_rows_match_a_naive_computation(seed, n_agents, seeds):
    rng = np.random.default_rng(seed)
    agents = [f"a{i}" for i in range(n_agents)]
    df = _results(rng, agents=agents, seeds=seeds)
    tab = headline_rows(df).set_index("agent")
    naive = _naive_rows(df)
    for a in agents:
        assert tab.loc[a, "mean_rank"] == pytest.approx(naive[a])
        sub = df[df.agent == a]
        assert tab.loc[a, "feasible"] == pytest.approx(sub.feasible.mean())
        assert tab.loc[a, "certified"] == pytest.approx(sub.certified.mean())
    # ranks in a block sum to n (n + 1) / 2, so the mean ranks do too
    assert tab["mean_rank"].sum() == pytest.approx(n_agents * (n_agents + 1) / 2)
    assert list(tab["mean_rank"]) == sorted(tab["mean_rank"])


def test_headline_p_by_hand():
    """B below A in all 8 blocks: the exact one-sided signed-rank p is 2 ** -8."""
    rows = []
    for k in range(8):
        for a, t in (("A", 1.0 + k), ("B", 0.5 + k - 0.01 * k)):
            rows.append(
                {
                    "agent": a,
                    "scenario": "s",
                    "seed": k,
                    "objective": t,
                    "total": t,
                    "feasible": True,
                    "certified": True,
                }
            )
    tab = headline_rows(pd.DataFrame(rows)).set_index("agent")
    assert tab.index[0] == "B"
    assert tab.loc["A", "p_vs_best"] == pytest.approx(2.0**-8)
    assert tab.loc["A", "mean_rank"] == 2.0 and tab.loc["B", "mean_rank"] == 1.0


def test_headline_p_is_the_one_sided_wilcoxon_against_the_best():
    rng = np.random.default_rng(3)
    df = _results(rng, seeds=10)
    df.loc[df.agent == "B", "total"] -= 0.5  # B best
    tab = headline_rows(df).set_index("agent")
    assert tab.index[0] == "B" and np.isnan(tab.loc["B", "p_vs_best"])
    wide = df.pivot_table(index=["scenario", "seed"], columns="agent", values="total")
    for a in ("A", "C"):
        ref = stats.wilcoxon(wide["B"], wide[a], zero_method="zsplit", alternative="less").pvalue
        assert tab.loc[a, "p_vs_best"] == pytest.approx(ref)
        assert tab.loc[a, "p_vs_best"] < 0.05
    # Holm over the two comparisons: the smaller p doubled, the larger kept, monotone
    ps = sorted(tab.loc[["A", "C"], "p_vs_best"])
    want = sorted([min(1.0, 2 * ps[0]), max(min(1.0, 2 * ps[0]), ps[1])])
    assert sorted(tab.loc[["A", "C"], "p_holm"]) == pytest.approx(want)


def test_headline_markdown_shows_top_rows_and_the_focus_agents():
    df = _results(np.random.default_rng(1), agents=[f"x{i}" for i in range(8)])
    md = headline_markdown(df, "t", top=2, always=["x7"])
    body = [
        ln
        for ln in md.splitlines()
        if ln.startswith("| ") and "agent" not in ln and "---" not in ln
    ]
    assert len(body) == 3 and any("| x7 |" in ln for ln in body)
    ov = overview_markdown({("s", 1000): df, ("t", 5000): df}, ["x0", "nobody"])
    assert "s @ 1,000" in ov and "| nobody | — | — |" in ov


def test_tuned_settings_are_valid_agents_and_reach_the_evaluation():
    shipped = json.loads((ROOT / "docs" / "tuning" / "tuned.json").read_text())
    assert TUNED_PARAMS == shipped  # the settings are the recorded search's winners
    for name in TUNED_PARAMS:
        make_agent(name, **tuned_params(name))  # raises on a bad setting
        got = tuned_params(name)
        got.setdefault("env_options", {})["x"] = 1
        assert "x" not in TUNED_PARAMS[name].get("env_options", {})  # a copy
    got = agent_settings(["GR-SA", "CMA-ES"], {"GR-SA": {"env_options": {"sa_accept0": 0.3}}}, True)
    want_sa = {**tuned_params("GR-SA").get("env_options", {}), "sa_accept0": 0.3}
    assert got["GR-SA"]["env_options"] == want_sa
    assert agent_settings(["CMA-ES"], {}, False) == {}
    assert EvalConfig().tuned is True


def test_tuning_spaces_have_as_many_configurations_as_the_policy_search_and_no_test_data():
    for fam, (agents, space) in tuning.SPACES.items():
        assert len(space) >= 32, fam  # issue 24: more than the policy search (28, then 29)
        assert len({lab for lab, _ in space}) == len(space), f"{fam}: duplicate labels"
        for _, params in space:  # every configuration builds (raises on a bad setting)
            for a in agents[:2]:
                make_agent(a, **json.loads(json.dumps(params)))
    jobs, tags = tuning._jobs(["GR-AM"], {"GR-AM": [0]}, [tuning.TUNING_SEED], [100, 200])
    names = {j[2] for j in jobs}
    test_names = {
        s.name
        for stem in HEADLINE_SETS
        for s in load_scenario_set(data_path("scenarios", f"{stem}.yaml"))
    }
    assert names and not names & test_names
    assert all("christmas" not in n for n in names)
    assert {j[3] for j in jobs} == {tuning.TUNING_SEED}
    assert {j[4]["budget"] for j in jobs} == {100, 200}
    assert {t[2] for t in tags} == {100, 200}
    assert all(t[2] == j[4]["budget"] for t, j in zip(tags, jobs, strict=True))


def test_tuning_score_ranks_certified_runs_first():
    rows = []
    for seed in range(3):
        rows += [
            {
                "family": "F",
                "config": 0,
                "agent": "A",
                "scenario": "s",
                "seed": seed,
                "budget": 10,
                "total": 0.1,
                "feasible": True,
                "certified": False,
            },
            {
                "family": "F",
                "config": 1,
                "agent": "A",
                "scenario": "s",
                "seed": seed,
                "budget": 10,
                "total": 0.5,
                "feasible": True,
                "certified": True,
            },
        ]
    sc = tuning.score(pd.DataFrame(rows)).set_index("config")
    assert sc.loc[1, "mean_rank"] == 1.0 and sc.loc[0, "mean_rank"] == 2.0
    assert sc.loc[1, "certified"] == 1.0 and sc.loc[0, "certified"] == 0.0


@settings(max_examples=40, deadline=None)
@given(st.lists(st.integers(0, 3), min_size=6, max_size=6), st.integers(1, 5))
def test_tuning_finalists_leave_out_repeats(kind, k):
    """Configurations with the same runs as a better-placed one are not finalists."""
    rows = []
    for c in range(6):  # configuration c runs as strategy kind[c]
        for scen, seed, budget in itertools.product(("a", "b"), (0, 1), (10, 20)):
            h = (kind[c] * 7 + {"a": 0, "b": 1}[scen] * 3 + seed * 5 + budget) % 11
            rows.append(
                {
                    "family": "F",
                    "config": c,
                    "agent": "A",
                    "scenario": scen,
                    "seed": seed,
                    "budget": budget,
                    "total": 0.1 + h / 10,
                    "feasible": True,
                    "certified": True,
                }
            )
    df = pd.DataFrame(rows)
    chosen, same = tuning.finalists(df, k)
    sc = tuning.score(df).sort_values(["mean_rank", "config"])
    order = [int(c) for c in sc["config"]]
    want, seen = [], {}  # naive: walk the ranking, one configuration per strategy
    for c in order:
        if kind[c] in seen:
            assert same[("F", c)] == seen[kind[c]]
        else:
            seen[kind[c]] = c
            if len(want) < k:
                want.append(c)
    assert chosen == {"F": want}
    assert len(same) == 6 - len(set(kind))


def test_tune_end_to_end_small(tmp_path, monkeypatch):
    space = [
        ("sigma0=0.05", {"sigma0": 0.05}),
        ("sigma0=0.2", {"sigma0": 0.2}),
        ("sigma0=0.1", {"sigma0": 0.1}),
    ]
    monkeypatch.setattr(tuning, "SPACES", {"CMA-ES": (("CMA-ES",), space)})
    monkeypatch.setattr(tuning, "VALIDATION_SETS", ("validation",))
    monkeypatch.setattr(tuning, "FINALISTS", 2)
    monkeypatch.setattr(tuning, "SCREEN_SEEDS", 1)
    winners = tuning.tune(tmp_path, ["CMA-ES"], seeds=2, n_jobs=1, progress=False, budgets=(40, 80))
    res = pd.read_csv(tmp_path / "results.csv")
    r1, r2 = res[res["round"] == 1], res[res["round"] == 2]
    # round 1: every configuration at both budgets with the first seed
    assert r1["config"].nunique() == 3
    assert set(r1["budget"]) == {40, 80} and set(r1["seed"]) == {tuning.TUNING_SEED}
    n_scen = len(load_scenario_set(data_path("scenarios", "validation.yaml")))
    assert len(r1) == 3 * 2 * n_scen
    # round 2: the two best of round 1 (naive mean rank over its blocks), the other seed
    rank = r1.assign(key=r1["total"] + (~r1["certified"].astype(bool)) * tuning.UNCERTIFIED_OFFSET)
    rank["rank"] = rank.groupby(["scenario", "seed", "budget"])["key"].rank()
    want_fin = set(rank.groupby("config")["rank"].mean().nsmallest(2).index)
    assert set(r2["config"]) == want_fin
    assert set(r2["budget"]) == {40, 80} and set(r2["seed"]) == {tuning.TUNING_SEED + 1}
    # the winner: best mean rank among the finalists over both rounds' blocks
    fin = res[res["config"].isin(want_fin)].copy()
    fin["key"] = fin["total"] + (~fin["certified"].astype(bool)) * tuning.UNCERTIFIED_OFFSET
    fin["rank"] = fin.groupby(["scenario", "seed", "budget"])["key"].rank()
    best = fin.groupby("config")["rank"].mean().idxmin()
    assert winners["CMA-ES"] == space[int(best)][1]
    scores = pd.read_csv(tmp_path / "scores.csv")
    r2s = scores[scores["round"] == 2].sort_values("mean_rank")
    assert int(r2s.iloc[0]["config"]) == int(best)
    assert json.loads((tmp_path / "tuned.json").read_text()) == winners
    summary = (tmp_path / "summary.md").read_text()
    assert f"Winner: `{space[int(best)][0]}`." in summary
    assert "Round 1: every configuration, seed 1000, budgets 40 + 80; " in summary
    assert "the best 2 of each family, the rest of seeds 1000-1001;" in summary
    cfg = yaml.safe_load((tmp_path / "config.yaml").read_text())
    assert cfg["screen_seeds"] == 1 and cfg["finalists"] == 2 and cfg["budgets"] == [40, 80]
    # one seed only: the screen is the whole search, the winner among its finalists
    w1 = tuning.tune(
        tmp_path / "one", ["CMA-ES"], seeds=1, n_jobs=1, progress=False, budgets=(40, 80)
    )
    one = pd.read_csv(tmp_path / "one" / "results.csv")
    assert set(one["round"]) == {1}
    pd.testing.assert_series_equal(one["total"], r1["total"].reset_index(drop=True))  # by seed
    fin1 = rank[rank["config"].isin(want_fin)].copy()
    fin1["rank"] = fin1.groupby(["scenario", "seed", "budget"])["key"].rank()
    assert w1["CMA-ES"] == space[int(fin1.groupby("config")["rank"].mean().idxmin())][1]


def test_run_headline_small(tmp_path):
    path = run_headline(
        tmp_path,
        agents=["GR-AM", "SR-IE"],
        sets=["test", "real_test"],
        budgets=[30],
        seeds=2,
        n_jobs=1,
        progress=False,
        report=False,
    )
    text = path.read_text()
    for s in ("test", "real_test"):
        df = pd.read_csv(tmp_path / f"{s}-30" / "results.csv")
        assert len(df) == 2 * 2 * len(load_scenario_set(data_path("scenarios", f"{s}.yaml")))
        naive = _naive_rows(df)
        cert = df.groupby("agent")["certified"].mean()
        best = min(naive, key=lambda a: (naive[a], -cert[a]))  # ties: more certified first
        assert f"best: {best})" in text
        assert f"{naive['GR-AM']:.2f}" in text
    assert "## real_test at 30 evaluations" in text
    meta = json.loads((tmp_path / "headline.json").read_text())
    assert meta["sets"] == ["test", "real_test"] and meta["seeds"] == 2
    assert meta["settings"]["GR-AM"] == json.loads(json.dumps(tuned_params("GR-AM")))
    (tmp_path / "headline.md").unlink()
    assert tables_from(tmp_path).read_text() == text  # rebuilt from the folders alone


def test_run_headline_names_a_bad_set(tmp_path):
    with pytest.raises(ValueError, match="no_such"):
        run_headline(tmp_path, sets=["no_such"], budgets=[10], seeds=1)


@pytest.mark.parametrize(
    ("kw", "field"),
    [
        ({"budgets": [1000, -5]}, "budgets"),
        ({"budgets": []}, "budgets"),
        ({"budgets": [10, 10]}, "distinct"),
        ({"seeds": 0}, "seeds"),
        ({"sets": []}, "sets"),
        ({"agents": ["GR-AM", "NOBODY"]}, "NOBODY"),
    ],
)
def test_run_headline_checks_everything_before_running(tmp_path, kw, field):
    out = tmp_path / "h"
    with pytest.raises(ValueError, match=field):
        run_headline(out, **{"budgets": [10], "seeds": 1, **kw})
    assert not out.exists()  # nothing was run or written


def test_env_options_reach_learned_agents_and_refine_settings_only_refine():
    a = make_agent("PPO", env_options={"feasible_moves": False})
    assert a.env_options == {"feasible_moves": False}
    assert make_agent("PPO").env_options == {}  # the shared policy is not changed
    with pytest.raises(ValueError, match="REFINE"):
        make_agent("GR-AM", env_options={"refine_popsize": 8})
    with pytest.raises(ValueError, match="REFINE"):
        EvalConfig(agent_params={"GR-AM": {"env_options": {"refine_sigma0": 0.1}}})
    assert (
        make_agent("REFINE", env_options={"refine_popsize": 12}).env_options["refine_popsize"] == 12
    )


def test_eval_takes_a_shipped_set_by_name(tmp_path):
    assert EvalConfig(scenarios="real_test").scenario_file() == data_path(
        "scenarios", "real_test.yaml"
    )
    with pytest.raises(ValueError, match="no_such_set"):
        EvalConfig(scenarios="no_such_set").scenario_file()
    f = tmp_path / "mine.yaml"
    f.write_text("x")
    assert EvalConfig(scenarios=str(f)).scenario_file() == f


def _block_rows(totals, certified=None):
    """Rows of one scenario: ``totals[agent]`` lists the total of each seed."""
    rows = []
    for a, ts in totals.items():
        for k, t in enumerate(ts):
            rows.append(
                {
                    "agent": a,
                    "scenario": "s",
                    "seed": k,
                    "objective": t,
                    "total": t,
                    "feasible": True,
                    "certified": True if certified is None else certified[a][k],
                }
            )
    return pd.DataFrame(rows)


def test_targets_by_hand():
    """PPO below B in all 8 blocks (p = 2 ** -8): met; with a lower certified rate not."""
    ppo = [1.0 + k for k in range(8)]
    df = _block_rows(
        {"PPO": ppo, "B": [t + 0.5 for t in ppo], "C": [t + 1.0 for t in ppo]},
    )
    t = target_rows({("x", 1000): df}, "PPO").iloc[0]
    assert t.place == 1 and t.rival == "B" and t.p == pytest.approx(2.0**-8) and t.met
    cert = {"PPO": [k > 0 for k in range(8)], "B": [True] * 8, "C": [True] * 8}
    df2 = _block_rows({"PPO": ppo, "B": [t + 0.5 for t in ppo], "C": [t + 1.0 for t in ppo]}, cert)
    t2 = target_rows({("x", 1000): df2}, "PPO").iloc[0]
    assert t2.certified == pytest.approx(7 / 8) and not t2.met
    # second place: the rival is the leader, and the target is not met
    df3 = _block_rows({"PPO": ppo, "B": [t - 0.5 for t in ppo]})
    t3 = target_rows({("x", 5000): df3}, "PPO").iloc[0]
    assert t3.place == 2 and t3.rival == "B" and t3.p == pytest.approx(1.0) and not t3.met
    md = targets_markdown({("x", 1000): df, ("x", 5000): df3}, "PPO")
    assert "| x @ 1,000 | 1 |" in md and md.count("| yes |") == 1 and md.count("| no |") == 1


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**31 - 1))
def test_targets_match_the_headline_rows(seed):
    rng = np.random.default_rng(seed)
    df = _results(rng, agents=("PPO", "B", "C"), seeds=8)
    t = target_rows({("x", 1000): df}, "PPO").iloc[0]
    tab = headline_rows(df)
    order = list(tab["agent"])
    assert t.place == order.index("PPO") + 1
    assert t.rival == next(a for a in order if a != "PPO")
    wide = df.pivot_table(index=["scenario", "seed"], columns="agent", values="total")
    if not np.array_equal(wide["PPO"], wide[t.rival]):
        ref = stats.wilcoxon(
            wide["PPO"], wide[t.rival], zero_method="zsplit", alternative="less"
        ).pvalue
        assert t.p == pytest.approx(ref)
    if t.place == 1:  # the headline's own p of the runner-up is the same test
        assert t.p == pytest.approx(tab.set_index("agent").loc[t.rival, "p_vs_best"])


def test_every_shipped_policy_is_a_headline_agent_and_shown_in_the_overview():
    """Issue 24: shipping a policy keeps the previous ones in the headline and its overview."""
    from agents.ppo import SHIPPED_POLICIES
    from agents.registry import expand_agents
    from experiments.studies.headline import FOCUS, HEADLINE_AGENTS

    agents = expand_agents(list(HEADLINE_AGENTS))
    assert set(SHIPPED_POLICIES) <= set(agents)
    assert set(SHIPPED_POLICIES) <= set(FOCUS) <= set(agents)
