"""One design table from several ablation studies' evaluations.

Two runs of :mod:`experiments.studies.ablation` with the same validation
sets, evaluation seeds, budget and reference agents (each with its own
``out``) evaluate their own models next to the same references.  An agent's
run on a (scenario, seed) is deterministic, so the references' rows of the
two evaluations are the same; :func:`union_results` checks that they are
(``total`` and ``feasible`` equal, row for row) and keeps one copy, and
:func:`union_table` ranks every run within its (scenario, seed) block of the
union, as one study of all the models would have.

Per-set columns: the mean rank of a design's runs on each validation set
(the part of ``scenario`` before ``/``), and the certified share (the flown
check, SPEC §4) per set.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

import numpy as np

from experiments.studies.ablation import ablation_table, ranked_runs

__all__ = ["model_labels", "study_results", "union_results", "union_table"]

_MODEL = re.compile(r"^PPO\[(?P<variant>.+)-s(?P<seed>\d+)\]$")
_KEY = ["agent", "scenario", "seed"]


def model_labels(agents: Any) -> dict[str, tuple[str, int]]:
    """``"PPO[<variant>-s<seed>]"`` labels of trained models -> ``(variant, seed)``."""
    out = {}
    for a in agents:
        m = _MODEL.match(str(a))
        if m:
            out[str(a)] = (m.group("variant"), int(m.group("seed")))
    return out


def union_results(frames: list[Any]) -> Any:
    """The rows of several ``results.csv`` frames, each (agent, scenario, seed) once.

    :raises ValueError: a row present in two frames with another ``total`` or
        ``feasible`` (the evaluations were not of the same protocol), or frames
        whose (scenario, seed) blocks differ.
    """
    import pandas as pd

    if not frames:
        raise ValueError("results: no evaluations given")
    blocks = [set(map(tuple, f[["scenario", "seed"]].drop_duplicates().to_numpy())) for f in frames]
    if any(b != blocks[0] for b in blocks[1:]):
        raise ValueError("results: the evaluations cover different (scenario, seed) blocks")
    df = pd.concat(frames, ignore_index=True)
    dup = df[df.duplicated(_KEY, keep=False)]
    for key, g in dup.groupby(_KEY):
        if g["total"].nunique() > 1 or g["feasible"].nunique() > 1:
            raise ValueError(
                f"results: {key} differs between the evaluations "
                f"(totals {sorted(g['total'].tolist())}): not the same protocol"
            )
    return df.drop_duplicates(_KEY).reset_index(drop=True)


def study_results(
    outs: list[Path], eval_dir: str = "eval", exclude: tuple[str, ...] | list[str] = ()
) -> list[Any]:
    """The ``<eval_dir>/results.csv`` frames of the studies in ``outs``, ``exclude`` left out.

    :raises ValueError: a study without that file, or an ``exclude`` label that
        no study has.
    """
    import pandas as pd

    frames = []
    for out in outs:
        f = Path(out) / eval_dir / "results.csv"
        if not f.is_file():
            raise ValueError(f"outs: {f} not found (run the ablation first)")
        frames.append(pd.read_csv(f))
    missing = [a for a in exclude if not any((f["agent"] == a).any() for f in frames)]
    if missing:
        raise ValueError(f"exclude: no study has the agents {missing}")
    return [f[~f["agent"].isin(list(exclude))] for f in frames]


def union_table(
    outs: list[Path], eval_dir: str = "eval", exclude: tuple[str, ...] | list[str] = ()
) -> Any:
    """The design table of the ablation studies in ``outs`` (their ``<eval_dir>/results.csv``).

    ``eval_dir``: ``"eval"``, the comparison at the training budget, or
    ``"eval-b<budget>"``, one at another budget
    (:attr:`~experiments.studies.ablation.AblationConfig.eval_budget`).
    ``exclude``: agent labels left out of every study before the union (a
    reference whose settings changed between the studies, or a label that
    names another model in a later study, as ``PPO`` after a new
    ``ppo-default`` shipped).

    :raises ValueError: an ``exclude`` label that no study has.

    :returns: :func:`experiments.studies.ablation.ablation_table`'s columns
        (``variant``, ``seeds``, ``mean_rank``, ``rank_sd_seeds``,
        ``feasible``, ``mean_J``, ``train_minutes``) plus ``rank_<set>`` and
        ``certified_<set>`` for each validation set, sorted by mean rank.
    """
    walls: dict[str, float] = {}
    for out in outs:
        meta = Path(out) / "ablation.json"
        if meta.is_file():
            walls.update(json.loads(meta.read_text(encoding="utf-8")).get("train_seconds", {}))
    df = union_results(study_results(outs, eval_dir, exclude))
    labels = model_labels(df["agent"].unique())
    table = ablation_table(df, labels, walls)
    d = ranked_runs(df, labels)
    d["set"] = d["scenario"].astype(str).str.split("/").str[0]
    for name, g in d.groupby("set"):
        ranks = g.groupby("variant")["rank"].mean()
        cert = g.groupby("variant")["certified"].mean()
        table[f"rank_{name}"] = table["variant"].map(ranks).astype(np.float64)
        table[f"certified_{name}"] = table["variant"].map(cert).astype(np.float64)
    return table
