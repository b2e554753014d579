"""The configuration of a training run (:func:`experiments.runs.training.train`).

:class:`TrainConfig` (with its :class:`PPOConfig`) is what ``config.yaml`` in
a run directory holds, checked field by field when it is built;
:class:`TrainResult` is what a run returns; :func:`resume_conflicts` says
which fields a resume would change that it may not
(:data:`RESUME_OVERRIDABLE` are the ones it may).  Every name here is
importable from :mod:`experiments.runs.training` too.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from experiments.runs.config import to_mapping
from uavpath_env.envs.env import ACCEPTANCE, REAL_SHARE, REWARDS
from uavpath_env.envs.wide_env import (
    CARRY_MODES,
    ENV_IDS,
    REFINE_POPSIZE,
    REFINE_SIGMA0,
    STARTS,
    check_refine_settings,
    make_env,
)
from uavpath_env.model.datasets import data_path
from uavpath_env.model.validation import (
    MAX_BUDGET,
    MAX_JOBS,
    MAX_SEEDS,
    check_bool,
    check_choice,
    check_int,
    check_number,
    is_int,
)

__all__ = [
    "ENVS",
    "PPOConfig",
    "RESUME_OVERRIDABLE",
    "TrainConfig",
    "TrainResult",
    "WideConfig",
    "env_kwargs",
    "make_env",
    "resume_conflicts",
]

#: The envs a run can train on: the paper's design and the widened action set.
ENVS = ENV_IDS
#: ``scenarios`` value that trains on the instance stream instead of a set file.
STREAM = "stream"
#: Every ``scenarios`` value that trains on a stream: the generated one and
#: the real-terrain one (:func:`uavpath_env.model.real_stream.real_instance`)
#: and their even mix (issue 24).
TRAIN_STREAMS = (STREAM, "real_stream", "mixed_stream")

#: Values of :attr:`PPOConfig.lr_schedule`.
LR_SCHEDULES = ("constant", "linear")

#: The fields a resume may change (the rest describe the model, the env or the
#: validation scores ``best/`` is compared on, and must stay as saved).
RESUME_OVERRIDABLE = ("total_timesteps", "eval_freq", "checkpoint_freq", "progress", "subprocess")


@dataclass
class PPOConfig:
    """Hyperparameters passed to ``stable_baselines3.PPO`` (see its docs).

    ``lr_schedule`` is ``"constant"`` (``learning_rate`` throughout) or
    ``"linear"`` (``learning_rate`` times the fraction of ``total_timesteps``
    still to train: ``learning_rate`` at step 0, 0 at the end; SB3's
    ``LinearSchedule``, the RL zoo's ``lin_`` schedules).  The fraction is
    taken of the run's ``total_timesteps``, so a resume to the same total
    follows the same schedule; a resume that raises the total stretches what
    is left of it.
    """

    learning_rate: float = 3e-4
    lr_schedule: str = "constant"
    n_steps: int = 256
    batch_size: int = 256
    n_epochs: int = 10
    gamma: float = 0.99
    gae_lambda: float = 0.95
    clip_range: float = 0.2
    ent_coef: float = 0.01
    vf_coef: float = 0.5
    max_grad_norm: float = 0.5
    net_arch: list[int] = field(default_factory=lambda: [64, 64])

    def __post_init__(self) -> None:
        def number(name: str, ok: Callable[[float], bool], want: str) -> None:
            v = check_number(getattr(self, name), f"ppo.{name}", expected=want)
            if not ok(v):
                raise ValueError(f"ppo.{name} must be {want}, got {getattr(self, name)!r}")

        def integer(name: str, lo: int) -> None:
            check_int(getattr(self, name), f"ppo.{name}", low=lo)

        number("learning_rate", lambda v: v > 0, "> 0")
        if self.lr_schedule not in LR_SCHEDULES:
            raise ValueError(
                f"ppo.lr_schedule must be one of {list(LR_SCHEDULES)}, got {self.lr_schedule!r}"
            )
        integer("n_steps", 1)
        integer("batch_size", 2)  # SB3 normalizes advantages over a batch
        integer("n_epochs", 1)
        number("gamma", lambda v: 0 < v <= 1, "in (0, 1]")
        number("gae_lambda", lambda v: 0 <= v <= 1, "in [0, 1]")
        number("clip_range", lambda v: v > 0, "> 0")
        number("ent_coef", lambda v: v >= 0, ">= 0")
        number("vf_coef", lambda v: v >= 0, ">= 0")
        number("max_grad_norm", lambda v: v > 0, "> 0")
        arch = self.net_arch
        if (
            isinstance(arch, (str, bytes))
            or not isinstance(arch, (list, tuple))
            or not all(is_int(h) and h >= 1 for h in arch)
        ):
            raise ValueError(
                f"ppo.net_arch must be a list of positive integers (hidden layer "
                f"sizes), got {arch!r}"
            )


@dataclass
class WideConfig:
    """Options of ``UAVPathWide-v0`` (:class:`uavpath_env.envs.wide_env.UAVPathWideEnv`).

    Used only with ``env: UAVPathWide-v0``; each switch is one lever of the
    README's ablation.  ``refine_sigma0`` (a fraction of the box, ``(0, 1]``)
    and ``refine_popsize`` (``[2, 1000]``) are the refine move's CMA-ES start
    step size and population (defaults: the env's, 0.075 and 8; REFINE's
    tuned settings are 0.05 and 8).
    """

    refine: bool = True
    acceptance_control: bool = True
    intensity_control: bool = True
    extra_obs: bool = True
    start: str = "random"
    refine_carry: str = "restart"
    aimed_refine: bool = False
    sigma_control: bool = False
    scale_free_obs: bool = False
    greedy_move: bool = False
    restart_move: bool = False
    heuristic_moves: bool = True
    refine_sigma0: float = REFINE_SIGMA0
    refine_popsize: int = REFINE_POPSIZE

    def __post_init__(self) -> None:

        for name in (
            "refine",
            "acceptance_control",
            "intensity_control",
            "extra_obs",
            "aimed_refine",
            "sigma_control",
            "scale_free_obs",
            "greedy_move",
            "restart_move",
            "heuristic_moves",
        ):
            check_bool(getattr(self, name), f"wide.{name}")
        check_choice(self.start, "wide.start", STARTS)
        check_choice(self.refine_carry, "wide.refine_carry", CARRY_MODES)
        check_refine_settings(self.refine_sigma0, self.refine_popsize, prefix="wide.")
        needs_refine = (self.aimed_refine, self.sigma_control, self.greedy_move, self.restart_move)
        if any(needs_refine) and not self.refine:
            raise ValueError(
                "wide.aimed_refine, wide.sigma_control, wide.greedy_move and "
                "wide.restart_move need wide.refine: true"
            )
        if not self.heuristic_moves and (not self.refine or self.greedy_move):
            raise ValueError(
                "wide.heuristic_moves: false needs wide.refine: true and "
                "wide.greedy_move: false (the move component is the refine family only)"
            )


@dataclass
class TrainConfig:
    """Everything a training run needs; saved as ``config.yaml`` in the run directory.

    :param scenarios: training scenario-set file (default: the shipped train set),
        or ``"stream"``: a new seeded random scenario at every reset
        (:func:`uavpath_env.model.generators.random_instance`), or
        ``"real_stream"``: a seeded crop of a real-terrain validation-half
        model at every reset (:func:`uavpath_env.model.real_stream.real_instance`).
    :param env: ``"UAVPath-v0"`` (Discrete(12)) or ``"UAVPathWide-v0"``
        (:data:`ENVS`; options in ``wide``).
    :param validation: validation scenario-set file (``""``: the shipped
        validation set; ``"none"``: no validation).
    :param total_timesteps: environment steps to train for.
    :param n_envs: parallel environments.
    :param subprocess: ``SubprocVecEnv`` instead of ``DummyVecEnv``.
    :param seed: seed of everything (envs, PPO, torch).
    :param masks: train ``sb3_contrib.MaskablePPO`` with the env's action masks.
    :param acceptance: acceptance criterion of the env (AM, OI, IE).
    :param reward: reward name of the env.
    :param budget: cost evaluations per episode (in training and in the in-run
        validation).
    :param train_budgets: budgets of the training envs, cycled over them (env
        ``i`` gets ``train_budgets[i % len(train_budgets)]``, e.g. ``[1000,
        5000]`` with 4 envs: envs 0 and 2 at 1,000, 1 and 3 at 5,000); empty
        (the default): every training env has ``budget``.  The in-run
        validation keeps ``budget``.
    :param real_share: with ``scenarios: mixed_stream``, the probability that a
        training reset draws a real-terrain crop rather than a generated
        instance, in ``[0, 1]`` (default 0.5, the even mix;
        :class:`uavpath_env.envs.env.UAVPathEnv`'s ``real_share``).  Another
        value with other ``scenarios`` is refused.
    :param n_control_points: initial control points or "auto".
    :param normalize: wrap in ``VecNormalize`` (observations; rewards for training only).
    :param eval_freq: steps between validation evaluations (0: never).
    :param eval_episodes: validation episodes per evaluation (one per scenario, cycled).
    :param checkpoint_freq: steps between checkpoints.
    :param run_dir: run directory ("" -> ``runs/<env>_<algo>_seed<seed>_<timestamp>``).
    :param progress: show a progress bar.
    :param ppo: PPO hyperparameters.
    :param wide: ``UAVPathWide-v0``'s options (:class:`WideConfig`).
    """

    scenarios: str = ""
    env: str = "UAVPath-v0"
    validation: str = ""
    total_timesteps: int = 50_000
    n_envs: int = 4
    subprocess: bool = False
    seed: int = 0
    masks: bool = False
    acceptance: str = "IE"
    reward: str = "best_improvement"
    budget: int = 1000
    train_budgets: list[int] = field(default_factory=list)
    real_share: float = REAL_SHARE
    n_control_points: int | str = "auto"
    normalize: bool = True
    eval_freq: int = 10_000
    eval_episodes: int = 12
    checkpoint_freq: int = 10_000
    run_dir: str = ""
    progress: bool = True
    ppo: PPOConfig = field(default_factory=PPOConfig)
    wide: WideConfig = field(default_factory=WideConfig)

    def __post_init__(self) -> None:
        limits = {
            "total_timesteps": MAX_BUDGET,
            "n_envs": MAX_JOBS,
            "budget": MAX_BUDGET,
            "eval_episodes": MAX_SEEDS,
            "checkpoint_freq": MAX_BUDGET,
        }
        for name, high in limits.items():
            if getattr(self, name) <= 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")
            if getattr(self, name) > high:
                raise ValueError(f"{name} must be <= {high:,}, got {getattr(self, name)}")
        for i, b in enumerate(self.train_budgets):
            if isinstance(b, bool) or not isinstance(b, int) or not 0 < b <= MAX_BUDGET:
                raise ValueError(
                    f"train_budgets[{i}] must be an integer in [1, {MAX_BUDGET:,}], got {b!r}"
                )
        if len(self.train_budgets) > self.n_envs:
            raise ValueError(
                f"train_budgets has {len(self.train_budgets)} budgets for {self.n_envs} "
                "training envs (n_envs); give at most one per env"
            )
        self.real_share = check_number(self.real_share, "real_share", low=0.0, high=1.0)
        if self.real_share != REAL_SHARE and self.scenarios != "mixed_stream":
            raise ValueError(
                f"real_share applies to scenarios: mixed_stream only, got real_share="
                f"{self.real_share!r} with scenarios: {self.scenarios!r}"
            )
        if self.eval_freq < 0:
            raise ValueError(f"eval_freq must be >= 0, got {self.eval_freq}")
        if self.ppo.n_steps * self.n_envs < 2:
            raise ValueError(
                f"ppo.n_steps x n_envs must be >= 2, got {self.ppo.n_steps} x {self.n_envs}"
            )
        if self.ppo.batch_size > self.ppo.n_steps * self.n_envs:
            raise ValueError(
                f"ppo.batch_size ({self.ppo.batch_size}) must be <= ppo.n_steps x "
                f"n_envs ({self.ppo.n_steps * self.n_envs})"
            )

        if self.acceptance not in ACCEPTANCE:
            raise ValueError(f"acceptance must be one of {ACCEPTANCE}, got {self.acceptance!r}")
        if self.reward not in REWARDS:
            raise ValueError(f"reward must be one of {REWARDS}, got {self.reward!r}")
        if self.env not in ENVS:
            raise ValueError(f"env must be one of {ENVS}, got {self.env!r}")

    def scenario_file(self) -> Path | str:
        """The training set file, or a stream's name (:data:`TRAIN_STREAMS`)."""
        if self.scenarios in TRAIN_STREAMS:
            return self.scenarios
        return Path(self.scenarios) if self.scenarios else data_path("scenarios", "train.yaml")

    def validation_file(self) -> Path | None:
        """The validation set file, or None."""
        if self.validation == "none":
            return None
        return (
            Path(self.validation) if self.validation else data_path("scenarios", "validation.yaml")
        )


@dataclass
class TrainResult:
    """Where a run's outputs are and how long it took."""

    run_dir: Path
    model_path: Path
    timesteps: int
    wall_seconds: float
    interrupted: bool


def _flat(data: Any, prefix: str = "") -> dict[str, Any]:
    if not isinstance(data, dict):
        return {prefix[:-1]: data}
    out: dict[str, Any] = {}
    for k, v in data.items():
        out.update(_flat(v, f"{prefix}{k}.") if isinstance(v, dict) else {f"{prefix}{k}": v})
    return out


def resume_conflicts(saved: TrainConfig, cfg: TrainConfig) -> list[str]:
    """The fields (dotted) where ``cfg`` differs from ``saved`` and a resume cannot follow.

    All fields but :data:`RESUME_OVERRIDABLE` (and ``run_dir``) count.
    """
    a, b = _flat(to_mapping(saved)), _flat(to_mapping(cfg))
    return [
        f"{k} ({a.get(k)!r} -> {b.get(k)!r})"
        for k in sorted(a.keys() | b.keys())
        if k not in RESUME_OVERRIDABLE and k != "run_dir" and a.get(k) != b.get(k)
    ]


def env_kwargs(cfg: TrainConfig) -> dict[str, Any]:
    """The env keyword arguments a run's config gives (acceptance, reward, ...; wide options)."""
    kw: dict[str, Any] = {
        "acceptance": cfg.acceptance,
        "reward": cfg.reward,
        "budget": cfg.budget,
        "n_control_points": cfg.n_control_points,
    }
    if cfg.env == "UAVPathWide-v0":
        kw.update(to_mapping(cfg.wide))
    return kw
