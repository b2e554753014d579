"""experiments.studies.paired and tools/ablation_compare.py: block-by-block comparison."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from scipy.stats import wilcoxon
from tool_loader import load_tool

from experiments.report.stats import block_ranks
from experiments.studies.paired import paired_comparison

AGENTS = ["A", "B", "C"]


def results(rng: np.random.Generator, n_blocks: int = 12) -> pd.DataFrame:
    rows = []
    for k in range(n_blocks):
        for a in AGENTS:
            total = float(rng.integers(0, 3))  # ties happen
            rows.append(
                {
                    "agent": a,
                    "scenario": f"s/sc{k % 4}",
                    "seed": k // 4,
                    "total": total,
                    "certified": bool(rng.integers(0, 2)),
                }
            )
    return pd.DataFrame(rows).sample(frac=1.0, random_state=int(rng.integers(1000)))


def naive_ranks(df: pd.DataFrame, agent: str) -> list[float]:
    """1 + (runs below) + (other runs tied) / 2, block by block in (scenario, seed) order."""
    out = []
    for (_, _), g in sorted(df.groupby(["scenario", "seed"]), key=lambda kv: kv[0]):
        t = float(g.loc[g["agent"] == agent, "total"].iloc[0])
        below = int((g["total"] < t).sum())
        tied = int((g["total"] == t).sum()) - 1
        out.append(1 + below + tied / 2)
    return out


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_comparison_matches_a_naive_count_and_scipy(seed):
    rng = np.random.default_rng(seed)
    f1, f2 = results(rng), results(rng)
    got = paired_comparison([f1], "A", "B")
    x, y = naive_ranks(f1, "A"), naive_ranks(f1, "B")
    assert got["blocks"] == 12
    assert got["rank"] == pytest.approx(np.mean(x)) and got["rank_against"] == pytest.approx(
        np.mean(y)
    )
    assert got["better"] == sum(a < b for a, b in zip(x, y, strict=True))
    assert got["worse"] == sum(a > b for a, b in zip(x, y, strict=True))
    assert got["better"] + got["worse"] + got["ties"] == 12
    if got["better"] + got["worse"]:
        assert got["p_less"] == pytest.approx(wilcoxon(x, y, alternative="less").pvalue)
    assert got["certified"] == pytest.approx(f1.loc[f1.agent == "A", "certified"].mean())
    # pooled: each frame ranked on its own, then the pairs of both together
    pooled = paired_comparison([f1, f2], "A", "B")
    x2, y2 = x + naive_ranks(f2, "A"), y + naive_ranks(f2, "B")
    assert pooled["blocks"] == 24 and pooled["rank"] == pytest.approx(np.mean(x2))
    if pooled["better"] + pooled["worse"]:
        assert pooled["p_less"] == pytest.approx(wilcoxon(x2, y2, alternative="less").pvalue)


def test_a_clearly_better_agent_is_significant_and_the_reverse_is_not():
    rows = [
        {"agent": a, "scenario": f"s/{k}", "seed": 0, "total": t, "certified": True}
        for k in range(15)
        for a, t in (("A", 1.0 + 0.01 * k), ("B", 2.0 + 0.02 * k), ("C", 1.5))
    ]
    df = pd.DataFrame(rows)
    assert paired_comparison([df], "A", "B")["p_less"] < 0.001
    assert paired_comparison([df], "B", "A")["p_less"] > 0.99
    same = paired_comparison([df], "A", "A")
    assert same["ties"] == 15 and np.isnan(same["p_less"])
    assert block_ranks(df).groupby(df["agent"]).mean().to_dict() == {
        "A": 1.0,
        "B": 3.0,
        "C": 2.0,
    }


def test_missing_agent_or_run_names_the_frame():
    df = results(np.random.default_rng(5))
    with pytest.raises(ValueError, match=r"frames\[0\].*'Z'"):
        paired_comparison([df], "Z", "A")
    with pytest.raises(ValueError, match=r"frames\[1\].*'A'"):
        paired_comparison([df, df[~((df.agent == "A") & (df.seed == 0))]], "A", "B")
    with pytest.raises(ValueError, match="frames"):
        paired_comparison([], "A", "B")


def test_cli_pools_the_budgets_and_writes_json(tmp_path, capsys):
    rng = np.random.default_rng(7)
    f1, f2 = results(rng), results(rng)
    for ev, f in (("eval", f1), ("eval-b5000", f2)):
        (tmp_path / "S" / ev).mkdir(parents=True)
        f.to_csv(tmp_path / "S" / ev / "results.csv", index=False)
    out = tmp_path / "pick.json"
    argv = [str(tmp_path / "S"), "--eval", "eval", "eval-b5000", "--agent", "A"]
    assert load_tool("ablation_compare").main([*argv, "--against", "B", "--out", str(out)]) == 0
    lines = json.loads(out.read_text())
    assert [r["eval"] for r in lines] == ["eval", "eval-b5000", "pooled"]
    want = paired_comparison([f1, f2], "A", "B")
    assert lines[2]["blocks"] == 24 and lines[2]["better"] == want["better"]
    assert "pooled: A" in capsys.readouterr().out
    # excluding C changes the ranks (fewer runs a block), not the pair's order
    assert (
        load_tool("ablation_compare").main(
            [*argv, "--against", "B", "--exclude", "C", "--out", str(out)]
        )
        == 0
    )
    ex = json.loads(out.read_text())[2]
    assert (ex["better"], ex["worse"]) == (want["better"], want["worse"])


def test_cli_bad_input_one_line_exit_2(tmp_path, capsys):
    assert (
        load_tool("ablation_compare").main([str(tmp_path), "--agent", "A", "--against", "B"]) == 2
    )
    err = capsys.readouterr().err
    assert "not found" in err and "Traceback" not in err
    assert (
        load_tool("ablation_compare").main(
            [str(tmp_path), "--eval", "../x", "--agent", "A", "--against", "B"]
        )
        == 2
    )
    assert "--eval" in capsys.readouterr().err
