"""One agent against another, block by block: the rule a model is shipped by (issue 24).

Ranks (:func:`experiments.report.stats.block_ranks`, which every table of the
project ranks by): every run ranked by ``total`` within its (scenario, seed) block
among all the runs of the evaluation (ties share the mean rank; lower is better).
:func:`paired_comparison` counts the blocks where ``agent`` ranks better and worse
than ``against`` and gives the one-sided Wilcoxon signed-rank p of "``agent`` ranks
lower" (``scipy.stats.wilcoxon``, ``alternative="less"``, its default zero handling),
on one evaluation or on the blocks of several pooled (e.g. the comparisons at 1,000
and at 5,000 evaluations).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy.stats import wilcoxon

from experiments.report.stats import block_ranks

__all__ = ["paired_comparison"]


def paired_comparison(frames: list[Any], agent: str, against: str) -> dict[str, Any]:
    """``agent`` against ``against`` over the blocks of each frame in ``frames``, pooled.

    Each frame is one evaluation (its rows ranked within their blocks on their
    own); the pairs of every frame's blocks are then pooled.

    :raises ValueError: ``frames`` empty, or an agent missing from a frame or
        not run on every block of it.
    :returns: ``blocks``, ``rank`` and ``rank_against`` (mean ranks), ``better``,
        ``worse`` and ``ties`` (block counts), ``p_less`` (NaN when every block
        ties), and ``certified`` / ``certified_against`` (shares of runs).
    """
    if not frames:
        raise ValueError("frames: no evaluations given")
    a_all, b_all, ca, cb = [], [], [], []
    for i, df in enumerate(frames):
        r = df.assign(rank=block_ranks(df))
        nblocks = r.groupby(["scenario", "seed"]).ngroups
        for name in (agent, against):
            got = r[r["agent"] == name]
            if len(got) != nblocks or got[["scenario", "seed"]].duplicated().any():
                raise ValueError(
                    f"frames[{i}]: agent {name!r} has {len(got)} runs for {nblocks} blocks"
                )
        a = r[r["agent"] == agent].set_index(["scenario", "seed"]).sort_index()
        b = r[r["agent"] == against].set_index(["scenario", "seed"]).sort_index()
        a_all.append(a["rank"].to_numpy(float))
        b_all.append(b["rank"].to_numpy(float))
        ca.append(a["certified"].to_numpy(float))
        cb.append(b["certified"].to_numpy(float))
    x, y = np.concatenate(a_all), np.concatenate(b_all)
    d = x - y
    p = math.nan if not np.any(d != 0) else float(wilcoxon(x, y, alternative="less").pvalue)
    return {
        "agent": agent,
        "against": against,
        "blocks": int(len(d)),
        "rank": float(x.mean()),
        "rank_against": float(y.mean()),
        "better": int(np.sum(d < 0)),
        "worse": int(np.sum(d > 0)),
        "ties": int(np.sum(d == 0)),
        "p_less": p,
        "certified": float(np.concatenate(ca).mean()),
        "certified_against": float(np.concatenate(cb).mean()),
    }
