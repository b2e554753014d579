"""experiments.studies.ablation_union: the union of two studies ranks as one study would."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from tool_loader import load_tool

from experiments.studies.ablation_union import model_labels, union_results, union_table

AGENTS_A = ["PPO[a-s0]", "PPO[a-s1]", "REF", "CMA"]
AGENTS_B = ["PPO[b-s0]", "PPO[b-s1]", "REF", "CMA"]
BLOCKS = [
    (f"{s}/sc{i}", seed)
    for s in ("validation", "real_validation")
    for i in range(3)
    for seed in range(2)
]


def results(rng: np.random.Generator) -> pd.DataFrame:
    """Rows of every agent of both studies on every block; ties included."""
    rows = []
    for sc, seed in BLOCKS:
        for a in sorted(set(AGENTS_A) | set(AGENTS_B)):
            total = float(rng.integers(0, 4))  # small range: ties happen
            rows.append(
                {
                    "agent": a,
                    "scenario": sc,
                    "seed": seed,
                    "total": total,
                    "feasible": total < 3,
                    "objective": total / 10,
                    "certified": bool(rng.integers(0, 2)) and total < 3,
                }
            )
    return pd.DataFrame(rows)


def write_study(folder, df, agents, walls):
    (folder / "eval").mkdir(parents=True)
    df[df["agent"].isin(agents)].to_csv(folder / "eval" / "results.csv", index=False)
    (folder / "ablation.json").write_text(json.dumps({"train_seconds": walls}))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_union_ranks_as_one_study_against_a_naive_count(tmp_path, seed):
    full = results(np.random.default_rng(seed))
    write_study(tmp_path / "A", full, AGENTS_A, {"a-s0": 60.0, "a-s1": 120.0})
    write_study(tmp_path / "B", full, AGENTS_B, {"b-s0": 30.0, "b-s1": 30.0})
    t = union_table([tmp_path / "A", tmp_path / "B"]).set_index("variant")
    assert set(t.index) == {"a", "b", "REF", "CMA"}
    # naive: rank = 1 + (number below) + (ties - 1) / 2, per block
    naive: dict[str, list[float]] = {}
    per_set: dict[tuple[str, str], list[float]] = {}
    for (sc, _sd), g in full.groupby(["scenario", "seed"]):
        tot = dict(zip(g["agent"], g["total"], strict=True))
        for a, x in tot.items():
            below = sum(1 for y in tot.values() if y < x)
            ties = sum(1 for y in tot.values() if y == x)
            r = 1 + below + (ties - 1) / 2
            v = a[4] if a.startswith("PPO[") else a
            naive.setdefault(v, []).append(r)
            per_set.setdefault((v, sc.split("/")[0]), []).append(r)
    for v, rs in naive.items():
        assert t.loc[v, "mean_rank"] == pytest.approx(np.mean(rs))
    for (v, s), rs in per_set.items():
        assert t.loc[v, f"rank_{s}"] == pytest.approx(np.mean(rs))
    cert = full[full.agent.str.startswith("PPO[a") & full.scenario.str.startswith("real_")]
    assert t.loc["a", "certified_real_validation"] == pytest.approx(cert["certified"].mean())
    assert t.loc["a", "train_minutes"] == pytest.approx(1.5)
    assert t.loc["a", "seeds"] == 2 and t.loc["REF", "seeds"] == 0
    assert list(t["mean_rank"]) == sorted(t["mean_rank"])


def test_union_keeps_one_copy_of_the_shared_agents():
    full = results(np.random.default_rng(5))
    a, b = full[full.agent.isin(AGENTS_A)], full[full.agent.isin(AGENTS_B)]
    u = union_results([a, b])
    assert len(u) == len(full)
    assert sorted(map(tuple, u[["agent", "scenario", "seed"]].to_numpy())) == sorted(
        map(tuple, full[["agent", "scenario", "seed"]].to_numpy())
    )


def test_a_reference_that_differs_between_studies_is_refused():
    full = results(np.random.default_rng(3))
    a, b = full[full.agent.isin(AGENTS_A)].copy(), full[full.agent.isin(AGENTS_B)].copy()
    b.loc[b.agent == "REF", "total"] += 0.5
    with pytest.raises(ValueError, match="not the same protocol"):
        union_results([a, b])
    with pytest.raises(ValueError, match="different"):
        union_results([a, b[b.seed == 0]])
    with pytest.raises(ValueError, match="results"):
        union_results([])


def test_model_labels():
    got = model_labels(["PPO[mixed-tuned-long-s2]", "PPO", "CMA-ES", "PPO[x-s10]"])
    assert got == {"PPO[mixed-tuned-long-s2]": ("mixed-tuned-long", 2), "PPO[x-s10]": ("x", 10)}


def test_cli_writes_the_table_and_refuses_bad_input(tmp_path, capsys):
    tool = load_tool("ablation_union")
    full = results(np.random.default_rng(1))
    write_study(tmp_path / "A", full, AGENTS_A, {})
    write_study(tmp_path / "B", full, AGENTS_B, {})
    out = tmp_path / "t" / "union.csv"
    out.parent.mkdir()
    assert tool.main([str(tmp_path / "A"), str(tmp_path / "B"), "--out", str(out)]) == 0
    got = pd.read_csv(out)
    assert set(got["variant"]) == {"a", "b", "REF", "CMA"}
    assert "mean_rank" in capsys.readouterr().out
    assert tool.main([str(tmp_path / "nothing")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "results.csv" in err[0] and "Traceback" not in err[0]


def test_cli_reads_another_budgets_evaluations(tmp_path, capsys):
    """``--eval eval-b5000`` reads each study's ``eval-b5000/results.csv``, not ``eval/``."""
    tool = load_tool("ablation_union")
    full = results(np.random.default_rng(2))
    for name, agents in (("A", AGENTS_A), ("B", AGENTS_B)):
        write_study(tmp_path / name, full, agents, {})
        (tmp_path / name / "eval").rename(tmp_path / name / "eval-b5000")
    outs = [str(tmp_path / "A"), str(tmp_path / "B")]
    assert tool.main(outs) == 2  # no eval/ any more
    assert "eval" in capsys.readouterr().err
    out = tmp_path / "u.csv"
    assert tool.main([*outs, "--eval", "eval-b5000", "--out", str(out)]) == 0
    want = union_table([tmp_path / "A", tmp_path / "B"], eval_dir="eval-b5000")
    assert pd.read_csv(out)["mean_rank"].tolist() == pytest.approx(want["mean_rank"].tolist())
    assert tool.main([*outs, "--eval", "../x"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--eval" in err[0] and "Traceback" not in err[0]


def test_exclude_leaves_a_retuned_reference_out_of_every_study(tmp_path, capsys):
    """A reference with other totals in study B is refused, and unions once excluded."""
    full = results(np.random.default_rng(4))
    write_study(tmp_path / "A", full, AGENTS_A, {})
    b = full.copy()
    b.loc[b.agent == "REF", "total"] += 1.0  # REF retuned between the studies
    write_study(tmp_path / "B", b, AGENTS_B, {})
    outs = [tmp_path / "A", tmp_path / "B"]
    with pytest.raises(ValueError, match="not the same protocol"):
        union_table(outs)
    t = union_table(outs, exclude=["REF"]).set_index("variant")
    assert set(t.index) == {"a", "b", "CMA"}
    # the ranks are those of the union without REF, counted naively:
    # 1 + the runs below in the block + half the other runs level with it
    rest = full[full.agent != "REF"]
    cma = [
        1 + (blk.total < row.total).sum() + ((blk.total == row.total).sum() - 1) / 2
        for _, row in rest[rest.agent == "CMA"].iterrows()
        for blk in [rest[(rest.scenario == row.scenario) & (rest.seed == row.seed)]]
    ]
    assert t.loc["CMA", "mean_rank"] == pytest.approx(np.mean(cma))
    with pytest.raises(ValueError, match="exclude"):
        union_table(outs, exclude=["NOPE"])
    tool = load_tool("ablation_union")
    assert tool.main([str(o) for o in outs]) == 2
    capsys.readouterr()
    assert tool.main([*map(str, outs), "--exclude", "REF"]) == 0
    assert "CMA" in capsys.readouterr().out
