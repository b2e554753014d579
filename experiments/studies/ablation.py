"""The learned-selector ablation of issue 12: which lever of ``UAVPathWide-v0`` helps.

Each *variant* is a training configuration: the full design (``UAVPathWide-v0``
on the instance stream, ``log_best`` reward, every lever on, episodes starting
from the straight line as the ``CMA-ES`` agent's do) with one lever
changed, plus the paper's ``UAVPath-v0`` design (:data:`VARIANTS`).  Every
variant is trained with each of ``seeds`` (short runs, ``steps`` PPO steps;
the ``best/`` checkpoint by the in-run validation score), then all models
are run on the validation set at ``budget`` evaluations,
``eval_seeds`` seeds each, next to reference agents (GR-AM, CMA-ES by
default), through :func:`experiments.runs.evaluation.evaluate`.

The table ranks every run in its (scenario, seed) block among all runs of
the block (totals order feasibility first, so a feasible run always ranks
above an infeasible one); a variant's mean rank averages the runs of all its
training seeds.  Trainings already finished in ``out/runs`` are kept
(``model.zip`` and the same ``config.yaml``), so an interrupted ablation
resumes where it stopped.

Outputs in ``out``: ``runs/<variant>-s<seed>/`` (training runs),
``eval/`` (an ``eval.py`` report), ``ablation.csv`` and ``ablation.md``
(the table), ``ablation.json`` (config, wall times, versions).  With
``eval_budget`` another budget than the training's (the trainings of the same
``out`` are kept), the comparison's files get the suffix ``-b<eval_budget>``:
``eval-b5000/``, ``ablation-b5000.csv``, ``.md`` and ``.json``.
"""

from __future__ import annotations

import json
import math
import shutil
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from tqdm.auto import tqdm

from agents.registry import agent_label
from experiments.report.stats import block_ranks
from experiments.runs.config import from_mapping, merge_mappings, parse_overrides, to_mapping
from experiments.runs.evaluation import EvalConfig, evaluate
from experiments.runs.pool import run_pool
from experiments.runs.provenance import package_versions
from experiments.runs.train_config import TrainConfig
from experiments.runs.training import train
from uavpath_env.model.atomic import atomic_write_text
from uavpath_env.model.datasets import data_path

__all__ = [
    "AblationConfig",
    "BASE",
    "LONG_STEPS",
    "XLONG_STEPS",
    "DESIGNS_24",
    "VALIDATION_HALVES",
    "VARIANTS",
    "PPO_PROBE_24",
    "JOINT_24",
    "LR_SCHEDULES_24",
    "ablation_table",
    "ranked_runs",
    "run_ablation",
]

#: The full design every variant starts from (TrainConfig fields).
BASE: dict[str, Any] = {
    "env": "UAVPathWide-v0",
    "scenarios": "stream",
    "reward": "log_best",
    "wide": {"start": "line"},
    "eval_episodes": 8,
    "progress": False,
}
#: The refine step (``sigma0``, a share of the box) of the ``-tuned`` designs: REFINE's
#: tuned step when they were defined (issue 24's first and second tunings), kept as a
#: number so that a later tuning cannot change a trained design (the fourth gave
#: REFINE 0.03; ``agents.tuned.TUNED_PARAMS``).
DESIGN_REFINE_SIGMA0 = 0.05

#: Variant name -> the TrainConfig fields it changes from :data:`BASE` (a
#: ``total_timesteps`` of its own wins over the study's ``steps``).
VARIANTS: dict[str, dict[str, Any]] = {
    "full": {},
    "no-acceptance": {"wide": {"acceptance_control": False}},
    "no-intensity": {"wide": {"intensity_control": False}},
    "no-refine": {"wide": {"refine": False}},
    "no-stream": {"scenarios": ""},
    "reward-new_best": {"reward": "new_best"},
    "no-extra-obs": {"wide": {"extra_obs": False}},
    "start-random": {"wide": {"start": "random"}},
    "UAVPath-v0": {"env": "UAVPath-v0", "wide": {}},
    # issue 24: moves that compose with refinement, trained on generated and real terrain
    # (``mixed_stream``) with the scale-free observation features.
    "mixed": {"scenarios": "mixed_stream", "wide": {"scale_free_obs": True}},
    "mixed-no-scale-free": {"scenarios": "mixed_stream"},
    "compose": {
        "scenarios": "mixed_stream",
        "wide": {"refine_carry": "recentre", "aimed_refine": True, "scale_free_obs": True},
    },
    "dac": {
        "scenarios": "mixed_stream",
        "wide": {
            "refine_carry": "recentre",
            "sigma_control": True,
            "acceptance_control": False,
            "intensity_control": False,
            "scale_free_obs": True,
        },
    },
    "compose-dac": {
        "scenarios": "mixed_stream",
        "wide": {
            "refine_carry": "recentre",
            "aimed_refine": True,
            "sigma_control": True,
            "scale_free_obs": True,
        },
    },
    # ``mixed`` with the refine move at REFINE's tuned step size (docs/baselines.md);
    # ``mixed-long`` and ``mixed-tuned-long`` (added below) train three times as long.
    "mixed-tuned": {
        "scenarios": "mixed_stream",
        "wide": {"scale_free_obs": True, "refine_sigma0": DESIGN_REFINE_SIGMA0},
    },
    "portfolio": {
        "scenarios": "mixed_stream",
        "wide": {
            "refine_carry": "recentre",
            "greedy_move": True,
            "intensity_control": False,
            "scale_free_obs": True,
        },
    },
}
#: Training steps of the ``-long`` designs (three times the study's 60,000).
LONG_STEPS = 180_000
#: Training steps of ``mixed-tuned-xlong`` (six times the study's 60,000).
XLONG_STEPS = 360_000
for _name in ("mixed", "mixed-tuned"):
    VARIANTS[f"{_name}-long"] = {**VARIANTS[_name], "total_timesteps": LONG_STEPS}
del _name
VARIANTS["mixed-tuned-xlong"] = {**VARIANTS["mixed-tuned"], "total_timesteps": XLONG_STEPS}
# The composing designs with what made ``mixed-tuned-long`` work: the tuned refine
# step and three times the training.
for _name in ("compose", "dac"):
    _v = VARIANTS[_name]
    VARIANTS[f"{_name}-tuned-long"] = {
        **_v,
        "wide": {**_v["wide"], "refine_sigma0": DESIGN_REFINE_SIGMA0},
        "total_timesteps": LONG_STEPS,
    }
del _name, _v
#: The PPO hyperparameter probe of issue 24: ``mixed-tuned-long`` (180,000 steps)
#: with one field of :class:`~experiments.runs.train_config.PPOConfig` changed
#: from its default (learning rate 3e-4, hidden layers [64, 64], 256 steps per
#: env per rollout, entropy coefficient 0.01).
PPO_PROBE_24: dict[str, dict[str, Any]] = {
    "mixed-tuned-long-lr1e-4": {"learning_rate": 1e-4},
    "mixed-tuned-long-net256": {"net_arch": [256, 256]},
    "mixed-tuned-long-rollout4k": {"n_steps": 1024},
    "mixed-tuned-long-ent0": {"ent_coef": 0.0},
}
for _name, _ppo in PPO_PROBE_24.items():
    VARIANTS[_name] = {**VARIANTS["mixed-tuned-long"], "ppo": dict(_ppo)}
del _name, _ppo
#: The probe's closest setting at the length of the shipped design: no entropy
#: bonus, 360,000 steps (``mixed-tuned-xlong`` with ``ent_coef`` 0).
VARIANTS["mixed-tuned-xlong-ent0"] = {
    **VARIANTS["mixed-tuned-xlong"],
    "ppo": dict(PPO_PROBE_24["mixed-tuned-long-ent0"]),
}
#: Learning-rate schedules (issue 24): ``mixed-tuned-long`` (180,000 steps) with
#: the rate decayed linearly to 0 over the training, from the default 3e-4
#: (``-lrlin``, mean rate 1.5e-4) and from 1e-3 (``-lr1e-3lin``, mean 5e-4).
LR_SCHEDULES_24: dict[str, dict[str, Any]] = {
    "mixed-tuned-long-lrlin": {"lr_schedule": "linear"},
    "mixed-tuned-long-lr1e-3lin": {"lr_schedule": "linear", "learning_rate": 1e-3},
}
for _name, _ppo in LR_SCHEDULES_24.items():
    VARIANTS[_name] = {**VARIANTS["mixed-tuned-long"], "ppo": dict(_ppo)}
del _name, _ppo
#: The better schedule at the length of the shipped design: 360,000 steps
#: (``mixed-tuned-xlong`` with the rate decayed linearly from 1e-3 to 0).
VARIANTS["mixed-tuned-xlong-lr1e-3lin"] = {
    **VARIANTS["mixed-tuned-xlong"],
    "ppo": dict(LR_SCHEDULES_24["mixed-tuned-long-lr1e-3lin"]),
}
#: Joint changes on the best 180,000-step recipe (``mixed-tuned-long-lr1e-3lin``):
#: ``-masked`` trains sb3-contrib's MaskablePPO with the env's action masks (a
#: heuristic that cannot act, or refine without an interior point, gets
#: probability 0; another algorithm), ``-ent0`` adds the probe's no-entropy-bonus
#: setting to the schedule (the two best one-field changes together).
JOINT_24: dict[str, dict[str, Any]] = {
    "mixed-tuned-long-lr1e-3lin-masked": {"masks": True},
    "mixed-tuned-long-lr1e-3lin-ent0": {"ppo": dict(PPO_PROBE_24["mixed-tuned-long-ent0"])},
}
for _name, _change in JOINT_24.items():
    _v = VARIANTS["mixed-tuned-long-lr1e-3lin"]
    VARIANTS[_name] = {**_v, **_change, "ppo": {**_v["ppo"], **_change.get("ppo", {})}}
del _name, _change, _v
#: IPOP restarts in the refine move (issue 24's evidence: on the generated test set
#: CMA-ES's IPOP restarts lead at 5,000 evaluations, and the policy's refine only
#: restarts locally): the best 180,000-step recipe with ``wide.restart_move``.
VARIANTS["mixed-tuned-long-lr1e-3lin-restart"] = {
    **VARIANTS["mixed-tuned-long-lr1e-3lin"],
    "wide": {**VARIANTS["mixed-tuned-long-lr1e-3lin"]["wide"], "restart_move": True},
}
#: The shipped recipe (``mixed-tuned-long-lr1e-3lin-ent0``) with the strategy carried
#: across accepted heuristic moves (``wide.refine_carry="recentre"``, nothing else
#: changed): issue 24's evidence says CMA-ES and REFINE, the leaders of the generated
#: test set, run one strategy for a whole episode, while the shipped policy's refine
#: starts a new one (same step size, fresh covariance) after every accepted heuristic
#: move; ``compose`` carried the strategy too, but together with the aimed refine move.
VARIANTS["mixed-tuned-long-lr1e-3lin-ent0-carry"] = {
    **VARIANTS["mixed-tuned-long-lr1e-3lin-ent0"],
    "wide": {**VARIANTS["mixed-tuned-long-lr1e-3lin-ent0"]["wide"], "refine_carry": "recentre"},
}
#: The shipped recipe trained at both headline budgets: two of its four training
#: envs at 1,000 evaluations an episode, two at 5,000 (``train_budgets``; the
#: in-run validation stays at 1,000).  The shipped models were trained at 1,000
#: only and trail CMA-ES most on the generated sets at 5,000.
VARIANTS["mixed-tuned-long-lr1e-3lin-ent0-budgets"] = {
    **VARIANTS["mixed-tuned-long-lr1e-3lin-ent0"],
    "train_budgets": [1000, 5000],
}
#: The shipped recipe (trained at both budgets) with three real-terrain crops in
#: four training resets instead of one in two (``real_share`` 0.75): every policy
#: ranks lowest on the real-terrain halves, and the shipped model is below the one
#: it replaced on the real-terrain test half; the training share of real terrain
#: had been 0.5 in every issue-24 design.
VARIANTS["mixed-tuned-long-lr1e-3lin-ent0-budgets-real75"] = {
    **VARIANTS["mixed-tuned-long-lr1e-3lin-ent0-budgets"],
    "real_share": 0.75,
}
#: The other direction, one real-terrain crop in four training resets (``real_share``
#: 0.25): ``-real75`` ranked below the shipped recipe on all three validation halves,
#: the real-terrain one included.
VARIANTS["mixed-tuned-long-lr1e-3lin-ent0-budgets-real25"] = {
    **VARIANTS["mixed-tuned-long-lr1e-3lin-ent0-budgets"],
    "real_share": 0.25,
}
#: The shipped recipe (trained at both budgets) with the step-size component of
#: dynamic algorithm configuration (``wide.sigma_control``: a factor 0.5, 1 or 2 on
#: the strategy's step before each refine, as in DACBench's CMA-ES step-size
#: benchmark, where a learned step-size control beats CSA): the shipped policy
#: refines at almost every step, so the step size of its strategy is the one
#: setting of what it does most that it cannot choose.  ``dac`` gave the policy
#: the same control on the 60,000-step issue-12 recipe, with acceptance and
#: intensity fixed; here nothing else of the shipped recipe changes.
VARIANTS["mixed-tuned-long-lr1e-3lin-ent0-budgets-sigma"] = {
    **VARIANTS["mixed-tuned-long-lr1e-3lin-ent0-budgets"],
    "wide": {**VARIANTS["mixed-tuned-long-lr1e-3lin-ent0-budgets"]["wide"], "sigma_control": True},
}
#: Refine-only dynamic algorithm configuration (issue 24's "the policy sets CMA-ES's
#: step size or restarts"): the shipped recipe (trained at both budgets) with the
#: twelve heuristics taken out of the move component (``wide.heuristic_moves``
#: false) and step-size control on.  The shipped policy refines at almost every
#: step, and ``-sigma``, which added step-size control beside the heuristics,
#: pulled its policies off refinement instead of teaching them to tune it; here
#: every step is a refine, whose acceptance, generations and step size the policy
#: sets.  Its constant action (refine, IE, 1 generation, factor 1) is REFINE's.
VARIANTS["mixed-tuned-long-lr1e-3lin-ent0-budgets-refine-dac"] = {
    **VARIANTS["mixed-tuned-long-lr1e-3lin-ent0-budgets"],
    "wide": {
        **VARIANTS["mixed-tuned-long-lr1e-3lin-ent0-budgets"]["wide"],
        "heuristic_moves": False,
        "sigma_control": True,
    },
}
#: The refine-only design with restarts too (``wide.restart_move``: a second move,
#: an IPOP restart at the start step size with twice the population): the retuned
#: CMA-ES, which leads the generated sets at 5,000 evaluations, runs IPOP restarts.
VARIANTS["mixed-tuned-long-lr1e-3lin-ent0-budgets-refine-dac-restart"] = {
    **VARIANTS["mixed-tuned-long-lr1e-3lin-ent0-budgets-refine-dac"],
    "wide": {
        **VARIANTS["mixed-tuned-long-lr1e-3lin-ent0-budgets-refine-dac"]["wide"],
        "restart_move": True,
    },
}
#: The refine-only design with aimed refinement as a second move (``wide.aimed_refine``:
#: a CMA-ES on the costliest interior point and its neighbours, the violating
#: segment's points while the path is infeasible) and the whole-path strategy
#: carried across it (``wide.refine_carry`` "recentre": after an accepted aimed step
#: its mean moves to the new path, step size and covariance kept), so the two
#: refinements compose instead of the aimed one restarting the other.
VARIANTS["mixed-tuned-long-lr1e-3lin-ent0-budgets-refine-dac-aimed"] = {
    **VARIANTS["mixed-tuned-long-lr1e-3lin-ent0-budgets-refine-dac"],
    "wide": {
        **VARIANTS["mixed-tuned-long-lr1e-3lin-ent0-budgets-refine-dac"]["wide"],
        "aimed_refine": True,
        "refine_carry": "recentre",
    },
}
#: The refine-only design with the refine strategy at the retuned CMA-ES's settings
#: (start step 0.03 of the box, population 16; agents/tuned.py), trained on half the
#: steps, so on about as many cost evaluations as ``-refine-dac`` (each generation
#: costs twice as many): the retuned CMA-ES leads the generated sets at 5,000
#: evaluations and ``-refine-dac`` is the policy design closest to it there; its
#: constant action (refine, IE, 1 generation, factor 1) is then that CMA-ES's
#: strategy without its restarts, so the question is whether learned acceptance,
#: generations and step size add to the best 5,000-evaluation baseline, as in
#: DACBench's CMA-ES step-size benchmark.
VARIANTS["mixed-tuned-long-lr1e-3lin-ent0-budgets-refine-dac-cma"] = {
    **VARIANTS["mixed-tuned-long-lr1e-3lin-ent0-budgets-refine-dac"],
    "wide": {
        **VARIANTS["mixed-tuned-long-lr1e-3lin-ent0-budgets-refine-dac"]["wide"],
        "refine_sigma0": 0.03,
        "refine_popsize": 16,
    },
    "total_timesteps": LONG_STEPS // 2,
}
#: The issue-24 designs of docs/learned_selector.md (``compose``, ``dac`` and
#: ``portfolio`` substantive, ``mixed`` their common ground, ``mixed-no-scale-free``
#: its ablation of the scale-free entries; ``compose-dac`` is defined but was left
#: out of the final comparison).
DESIGNS_24 = ("compose", "dac", "portfolio", "mixed", "mixed-no-scale-free")
#: The validation halves of the three-set headline (issue 23), by shipped-set name.
VALIDATION_HALVES = ("validation", "validation_los", "real_validation")


@dataclass
class AblationConfig:
    """What :func:`run_ablation` runs.

    :param variants: names of :data:`VARIANTS` (default: all).
    :param seeds: training seeds per variant.
    :param more_seeds: further training seeds for some variants (e.g. ``{"full": [2]}``).
    :param steps: PPO steps per training.
    :param eval_freq: steps between in-run validations (``best/`` selection).
    :param budget: cost evaluations per episode, in training and evaluation.
    :param eval_budget: the comparison's budget when it is not ``budget`` (0: ``budget``).
    :param eval_seeds: seeds per validation scenario in the final comparison.
    :param references: non-learned agents run beside the models.
    :param scenarios: the comparison's scenario set (``""``: the shipped validation set),
        or several, comma-separated (``"validation,validation_los,real_validation"``:
        :data:`VALIDATION_HALVES`); ranks are then taken within (set, scenario, seed).
    :param workers: trainings (and evaluation processes) at once.
    :param out: output folder.
    :param train: further TrainConfig fields for every variant (e.g. ``{"ppo": {...}}``).
    """

    variants: list[str] = field(default_factory=lambda: list(VARIANTS))
    seeds: list[int] = field(default_factory=lambda: [0, 1, 2])
    more_seeds: dict[str, list[int]] = field(default_factory=dict)
    steps: int = 200_000
    eval_freq: int = 50_000
    budget: int = 1000
    eval_budget: int = 0
    eval_seeds: int = 5
    references: list[str] = field(default_factory=lambda: ["GR-AM", "CMA-ES"])
    scenarios: str = ""
    workers: int = 2
    out: str = "reports/ablation"
    train: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        bad = [v for v in self.variants if v not in VARIANTS]
        if bad or not self.variants:
            raise ValueError(f"variants: unknown {bad or '(none)'}; valid: {list(VARIANTS)}")
        if not self.seeds or any(not isinstance(s, int) or s < 0 for s in self.seeds):
            raise ValueError(f"seeds must be non-negative integers, got {self.seeds!r}")
        for v, extra in self.more_seeds.items():
            if v not in self.variants or any(not isinstance(s, int) or s < 0 for s in extra):
                raise ValueError(
                    f"more_seeds: {v!r}: must name a variant of this run and list "
                    f"non-negative integers, got {extra!r}"
                )
        for name in ("steps", "eval_freq", "budget", "eval_seeds", "workers"):
            v = getattr(self, name)
            if not isinstance(v, int) or isinstance(v, bool) or v <= 0:
                raise ValueError(f"{name} must be a positive integer, got {v!r}")
        eb = self.eval_budget
        if not isinstance(eb, int) or isinstance(eb, bool) or eb < 0:
            raise ValueError(f"eval_budget must be a non-negative integer, got {eb!r}")

    def suffix(self) -> str:
        """``""``, or ``"-b<eval_budget>"`` for a comparison at another budget than ``budget``."""
        return "" if self.eval_budget in (0, self.budget) else f"-b{self.eval_budget}"


def train_config(cfg: AblationConfig, variant: str, seed: int) -> Any:
    """The :class:`~experiments.runs.train_config.TrainConfig` of one (variant, seed) training."""
    data = merge_mappings(merge_mappings(BASE, cfg.train), VARIANTS[variant])
    data.update(
        seed=seed,
        total_timesteps=VARIANTS[variant].get("total_timesteps", cfg.steps),
        eval_freq=cfg.eval_freq,
        checkpoint_freq=cfg.eval_freq,
        budget=cfg.budget,
        run_dir=str(Path(cfg.out) / "runs" / f"{variant}-s{seed}"),
    )
    return from_mapping(TrainConfig, data)


def _finished(tc: Any) -> bool:

    run = Path(tc.run_dir)
    if not (run / "model.zip").is_file() or not (run / "config.yaml").is_file():
        return False
    saved = yaml.safe_load((run / "config.yaml").read_text(encoding="utf-8"))
    try:  # fields added since the run was saved take their defaults
        saved = to_mapping(from_mapping(TrainConfig, saved))
    except (TypeError, ValueError):
        return False
    return bool(saved == to_mapping(tc))


def _train_one(tc: Any) -> tuple[str, float]:
    """Train one configuration (a worker); returns its run dir and wall seconds."""
    run = Path(tc.run_dir)
    if run.exists():  # an unfinished run of an interrupted ablation: start it again
        shutil.rmtree(run)
    t0 = time.perf_counter()
    train(tc)
    return tc.run_dir, time.perf_counter() - t0


def run_ablation(cfg: AblationConfig, *, command: list[str] | None = None) -> Path:
    """Train every (variant, seed), evaluate them all, write the table; returns ``ablation.md``."""
    out = Path(cfg.out)
    out.mkdir(parents=True, exist_ok=True)
    jobs = [
        (v, s, train_config(cfg, v, s))
        for v in cfg.variants
        for s in sorted(set(cfg.seeds) | set(cfg.more_seeds.get(v, [])))
    ]
    todo = [i for i, (_, _, tc) in enumerate(jobs) if not _finished(tc)]
    walls: dict[str, float] = {}
    sfx = cfg.suffix()
    meta_path = out / f"ablation{sfx}.json"
    for m in (out / "ablation.json", meta_path):  # the trainings' times, then this comparison's
        if m.is_file():
            walls.update(json.loads(m.read_text(encoding="utf-8")).get("train_seconds", {}))
    bar = tqdm(total=len(jobs), initial=len(jobs) - len(todo), desc="trainings", unit="run")

    def done(i: int, res: tuple[str, float]) -> None:
        walls[f"{jobs[i][0]}-s{jobs[i][1]}"] = res[1]
        bar.update(1)
        _write_meta(meta_path, cfg, walls, command, package_versions())

    try:
        run_pool(_train_one, [tc for _, _, tc in jobs], cfg.workers, on_done=done, todo=todo)
    finally:
        bar.close()
    specs = [f"PPO:{tc.run_dir}" for _, _, tc in jobs]
    import pandas as pd

    sets = [x.strip() for x in cfg.scenarios.split(",") if x.strip()] or [str(_validation_file())]
    frames = []
    for name in sets:
        sub = out / f"eval{sfx}"
        sub = sub if len(sets) == 1 else sub / Path(name).stem
        ecfg = EvalConfig(
            agents=specs + list(cfg.references),
            scenarios=name,
            seeds=cfg.eval_seeds,
            budget=cfg.eval_budget or cfg.budget,
            n_jobs=cfg.workers,
            out=str(sub),
            title=f"learned-selector ablation: {Path(name).stem}",
        )
        evaluate(ecfg, command=command)
        got = pd.read_csv(sub / "results.csv")
        if len(sets) > 1:
            got["scenario"] = Path(name).stem + "/" + got["scenario"].astype(str)
        frames.append(got)
    df = pd.concat(frames, ignore_index=True)
    if len(sets) > 1:
        atomic_write_text(out / f"eval{sfx}" / "results.csv", df.to_csv(index=False))
    labels = {_label(tc.run_dir): (v, s) for v, s, tc in jobs}
    table = ablation_table(df, labels, walls)
    atomic_write_text(out / f"ablation{sfx}.csv", table.to_csv(index=False))
    md = ablation_markdown(table, cfg)
    atomic_write_text(out / f"ablation{sfx}.md", md)
    _write_meta(meta_path, cfg, walls, command, package_versions())
    return out / f"ablation{sfx}.md"


def _validation_file() -> Path:

    return data_path("scenarios", "validation.yaml")


def _label(run_dir: str) -> str:

    return agent_label(f"PPO:{run_dir}")


def ranked_runs(df: Any, labels: dict[str, tuple[str, int]]) -> Any:
    """``df`` with ``rank`` (:func:`~experiments.report.stats.block_ranks`), ``variant``, ``tseed``.

    :param df: ``results.csv`` rows.
    :param labels: result label of each model -> (variant, training seed); any
        other agent is its own variant with training seed -1.
    """
    d = df.assign(rank=block_ranks(df))
    d["variant"] = [labels.get(a, (a, -1))[0] for a in d["agent"]]
    d["tseed"] = [labels.get(a, (a, -1))[1] for a in d["agent"]]
    return d


def ablation_table(df: Any, labels: dict[str, tuple[str, int]], walls: dict[str, float]) -> Any:
    """One row per variant (and per reference agent) from an evaluation's results.

    :param df: ``results.csv`` rows (``agent``, ``scenario``, ``seed``, ``total``,
        ``feasible``, ``objective``).
    :param labels: result label of each model -> (variant, training seed).
    :param walls: ``"<variant>-s<seed>"`` -> training wall seconds.
    :returns: a DataFrame with ``variant``, ``seeds``, ``mean_rank`` (over the
        variant's runs; ranks within (scenario, seed) blocks of all runs),
        ``rank_sd_seeds`` (spread of the per-seed mean ranks), ``feasible``
        (fraction), ``mean_J`` (objective of the feasible runs),
        ``train_minutes`` (mean per training), sorted by mean rank.
    """
    import pandas as pd

    d = ranked_runs(df, labels)
    rows = []
    for v, g in d.groupby("variant", sort=False):
        per_seed = g.groupby("tseed")["rank"].mean()
        feas = g["feasible"].astype(bool)
        mins = [walls[k] / 60 for k in walls if k.rsplit("-s", 1)[0] == v]
        rows.append(
            {
                "variant": v,
                "seeds": int((per_seed.index >= 0).sum()),
                "mean_rank": float(g["rank"].mean()),
                "rank_sd_seeds": float(per_seed.std(ddof=1)) if len(per_seed) > 1 else np.nan,
                "feasible": float(feas.mean()),
                "mean_J": float(g.loc[feas, "objective"].mean()) if feas.any() else np.nan,
                "train_minutes": float(np.mean(mins)) if mins else np.nan,
            }
        )
    return pd.DataFrame(rows).sort_values("mean_rank").reset_index(drop=True)


def ablation_markdown(table: Any, cfg: AblationConfig) -> str:
    """The table of :func:`ablation_table` as markdown, under a one-line protocol.

    The line names the sets, seeds, budget and each variant's PPO steps.
    """
    # a variant's own ``total_timesteps`` wins over the study's ``steps`` (train_config)
    lengths = "; ".join(
        f"{v} {VARIANTS[v].get('total_timesteps', cfg.steps):,}" for v in cfg.variants
    )
    lines = [
        f"Validation set(s) {cfg.scenarios or 'validation'}, {cfg.eval_seeds} seeds, "
        f"{cfg.eval_budget or cfg.budget} evaluations; "
        f"PPO steps a training: {lengths}; "
        f"seeds {cfg.seeds} (more: {cfg.more_seeds or 'none'}); "
        "ranks within "
        "(scenario, seed) blocks of all runs.",
        "",
        "| variant | training seeds | mean rank | sd over seeds | feasible | mean J (feasible) "
        "| minutes / training |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in table.itertuples():
        sd = "" if math.isnan(r.rank_sd_seeds) else f"{r.rank_sd_seeds:.2f}"
        mins = "" if math.isnan(r.train_minutes) else f"{r.train_minutes:.1f}"
        seeds = str(r.seeds) if r.seeds else "(reference)"
        lines.append(
            f"| {r.variant} | {seeds} | {r.mean_rank:.2f} | {sd} | {100 * r.feasible:.0f} % "
            f"| {r.mean_J:.5f} | {mins} |"
        )
    return "\n".join(lines) + "\n"


def _write_meta(
    path: Path,
    cfg: AblationConfig,
    walls: dict[str, float],
    command: list[str] | None,
    versions: dict[str, str],
) -> None:
    data = {
        "config": to_mapping(cfg),
        "train_seconds": walls,
        "command": command,
        "versions": versions,
    }
    atomic_write_text(path, json.dumps(data, indent=2))


def config_from_args(items: list[str]) -> AblationConfig:
    """An :class:`AblationConfig` from ``key=value`` overrides (``ValueError`` on bad input)."""
    return from_mapping(AblationConfig, parse_overrides(items))
