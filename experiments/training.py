"""Training a PPO heuristic selector on UAVPath-v0 (stable-baselines3).

:func:`train` is what ``train.py`` calls.  A run directory holds::

    config.yaml        the resolved TrainConfig
    run.json           seed, the original command line, package versions, start/end
                       times, and one entry per resume ("resumes")
    model.zip          the final policy            vecnormalize.pkl  its statistics
    best/model.zip     best policy on validation   best/vecnormalize.pkl
    best/validation.json   its validation score and step count
    checkpoints/       latest checkpoint (model, statistics, state.json)
    tb/                TensorBoard logs
    evaluations.csv    validation results over training

Every file is written atomically (temporary file, then rename), one file at a
time: ``best/`` and ``checkpoints/`` hold two or three files written one after
the other, so a kill between them can leave ``best/model.zip`` newer than
``best/validation.json`` (a resume re-validates nothing; the next better score
replaces both).  Ctrl-C or a kill loses at most the steps since the last
checkpoint, and ``--resume RUN`` continues from it.

Which steps count: PPO collects rollouts of ``n_steps x n_envs`` steps and
updates the policy after each.  A checkpoint is taken at a rollout boundary
and an interruption saves the step count of the last completed rollout (the
steps of an unfinished rollout are discarded and collected again on resume),
so a resumed run ends at the same step count as an uninterrupted one: the
first rollout boundary at or after ``total_timesteps``.

Safety: the whole configuration (scenario files, the env, the model, the run
directory) is checked before anything is written; a resume may change only
:data:`RESUME_OVERRIDABLE` and refuses anything else; non-finite weights
(a diverged run) are never written over a checkpoint or ``best/``; ``best/``
is replaced only by a strictly better validation score.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
import os
import shutil
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from experiments.config import load_config, to_mapping
from experiments.provenance import package_versions
from uavpath_env.atomic import (
    atomic_save,
    atomic_write_text,
    check_output_dir,
    prepare_output_dir,
)
from uavpath_env.datasets import data_path

__all__ = [
    "PPOConfig",
    "RESUME_OVERRIDABLE",
    "TrainConfig",
    "TrainResult",
    "make_vec_env",
    "new_model",
    "resume_conflicts",
    "train",
]

#: The fields a resume may change (the rest describe the model, the env or the
#: validation scores ``best/`` is compared on, and must stay as saved).
RESUME_OVERRIDABLE = ("total_timesteps", "eval_freq", "checkpoint_freq", "progress", "subprocess")


@dataclass
class PPOConfig:
    """Hyperparameters passed to ``stable_baselines3.PPO`` (see its docs)."""

    learning_rate: float = 3e-4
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
            v = getattr(self, name)
            if (
                isinstance(v, bool)
                or not isinstance(v, (int, float))
                or not math.isfinite(v)
                or not ok(float(v))
            ):
                raise ValueError(f"ppo.{name} must be {want}, got {v!r}")

        def integer(name: str, lo: int) -> None:
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < lo:
                raise ValueError(f"ppo.{name} must be an integer >= {lo}, got {v!r}")

        number("learning_rate", lambda v: v > 0, "> 0")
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
            or any(isinstance(h, bool) or not isinstance(h, int) or h < 1 for h in arch)
        ):
            raise ValueError(
                f"ppo.net_arch must be a list of positive integers (hidden layer "
                f"sizes), got {arch!r}"
            )


@dataclass
class TrainConfig:
    """Everything a training run needs; saved as ``config.yaml`` in the run directory.

    :param scenarios: training scenario-set file (default: the shipped train set).
    :param validation: validation scenario-set file (``""``: the shipped
        validation set; ``"none"``: no validation).
    :param total_timesteps: environment steps to train for.
    :param n_envs: parallel environments.
    :param subprocess: ``SubprocVecEnv`` instead of ``DummyVecEnv``.
    :param seed: seed of everything (envs, PPO, torch).
    :param masks: train ``sb3_contrib.MaskablePPO`` with the env's action masks.
    :param acceptance: acceptance criterion of the env (AM, OI, IE).
    :param reward: reward name of the env.
    :param budget: cost evaluations per episode.
    :param n_control_points: initial control points or "auto".
    :param normalize: wrap in ``VecNormalize`` (observations; rewards for training only).
    :param eval_freq: steps between validation evaluations (0: never).
    :param eval_episodes: validation episodes per evaluation (one per scenario, cycled).
    :param checkpoint_freq: steps between checkpoints.
    :param run_dir: run directory ("" -> ``runs/<env>_<algo>_seed<seed>_<timestamp>``).
    :param progress: show a progress bar.
    :param ppo: PPO hyperparameters.
    """

    scenarios: str = ""
    validation: str = ""
    total_timesteps: int = 50_000
    n_envs: int = 4
    subprocess: bool = False
    seed: int = 0
    masks: bool = False
    acceptance: str = "IE"
    reward: str = "best_improvement"
    budget: int = 1000
    n_control_points: int | str = "auto"
    normalize: bool = True
    eval_freq: int = 10_000
    eval_episodes: int = 12
    checkpoint_freq: int = 10_000
    run_dir: str = ""
    progress: bool = True
    ppo: PPOConfig = field(default_factory=PPOConfig)

    def __post_init__(self) -> None:
        for name in ("total_timesteps", "n_envs", "budget", "eval_episodes", "checkpoint_freq"):
            if getattr(self, name) <= 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")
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
        from uavpath_env.env import ACCEPTANCE, REWARDS

        if self.acceptance not in ACCEPTANCE:
            raise ValueError(f"acceptance must be one of {ACCEPTANCE}, got {self.acceptance!r}")
        if self.reward not in REWARDS:
            raise ValueError(f"reward must be one of {REWARDS}, got {self.reward!r}")

    def scenario_file(self) -> Path:
        """The training set file."""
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


def make_vec_env(
    scenario_file: Any,
    n_envs: int,
    seed: int,
    *,
    acceptance: str = "IE",
    reward: str = "best_improvement",
    budget: int = 1000,
    n_control_points: int | str = "auto",
    subprocess: bool = False,
    selection: str = "random",
) -> Any:
    """``n_envs`` UAVPath envs (Monitor-wrapped) over a scenario set, seeded ``seed + i``.

    ``scenario_file`` is a scenario-set file or a loaded :class:`ScenarioSet`.
    """
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    from uavpath_env.env import UAVPathEnv
    from uavpath_env.scenario import ScenarioSet, load_scenario_set

    sset = (
        scenario_file
        if isinstance(scenario_file, ScenarioSet)
        else load_scenario_set(scenario_file)
    )

    def factory(i: int) -> Callable[[], Any]:
        def make() -> Any:
            import gymnasium as gym

            base = UAVPathEnv(
                sset,
                acceptance=acceptance,
                reward=reward,
                budget=budget,
                n_control_points=n_control_points,
                scenario_selection=selection,
            )
            env = Monitor(gym.wrappers.TimeLimit(base, max_episode_steps=budget))
            env.reset(seed=seed + i)
            return env

        return make

    fns = [factory(i) for i in range(n_envs)]
    venv = SubprocVecEnv(fns) if subprocess and n_envs > 1 else DummyVecEnv(fns)
    venv.seed(seed)
    return venv


def _new_run_dir(cfg: TrainConfig) -> Path:
    if cfg.run_dir:
        return Path(cfg.run_dir)
    algo = "maskppo" if cfg.masks else "ppo"
    stamp = time.strftime("%Y%m%d-%H%M%S")
    return Path("runs") / f"UAVPath-v0_{algo}_seed{cfg.seed}_{stamp}"


def _finite(model: Any) -> bool:
    """Whether every weight of the policy (and the observation statistics) is finite."""
    import torch

    if not all(bool(torch.isfinite(t).all()) for t in model.policy.state_dict().values()):
        return False
    rms = getattr(model.get_env(), "obs_rms", None)
    if rms is not None and not (np.isfinite(rms.mean).all() and np.isfinite(rms.var).all()):
        return False
    return True


class _Diverged(ValueError):
    """Training produced non-finite weights; nothing was written over the checkpoint."""


def _save_bundle(model: Any, venv: Any, folder: Path, normalize: bool) -> None:
    if not _finite(model):
        raise _Diverged(f"non-finite weights at step {model.num_timesteps}; {folder} not written")
    atomic_save(folder / "model.zip", model.save)
    if normalize:
        atomic_save(folder / "vecnormalize.pkl", venv.save)


def _json_number(x: float) -> float | None:
    """``x`` for JSON: ``None`` (null) for inf or NaN, which JSON cannot hold."""
    return float(x) if x is not None and math.isfinite(x) else None


def _read_json(path: Path) -> dict[str, Any]:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def _best_so_far(run_dir: Path) -> float:
    """The validation score of ``best/`` (``best/validation.json``, else state.json), or inf."""
    for path, key in (
        (run_dir / "best" / "validation.json", "mean_best_cost"),
        (run_dir / "checkpoints" / "state.json", "best_validation"),
    ):
        v = _read_json(path).get(key)
        if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v):
            return float(v)
    return math.inf


def _write_state(run_dir: Path, timesteps: int, best: float) -> None:
    atomic_write_text(
        run_dir / "checkpoints" / "state.json",
        json.dumps(
            {
                "timesteps": int(timesteps),
                "best_validation": _json_number(best),
                "time": time.strftime("%Y-%m-%dT%H:%M:%S"),
            },
            indent=2,
        ),
    )


@contextlib.contextmanager
def _sigint_deferred() -> Iterator[None]:
    """Let a validation finish (and be recorded) when Ctrl-C arrives during it.

    The first SIGINT is held until the block ends, then raised as
    ``KeyboardInterrupt``; a second one interrupts at once.  Outside the main
    thread, or with a handler other than Python's default, nothing changes.
    """
    if (
        threading.current_thread() is not threading.main_thread()
        or signal.getsignal(signal.SIGINT) is not signal.default_int_handler
    ):
        yield
        return
    pending: list[int] = []

    def handler(signum: int, frame: Any) -> None:
        if pending:
            raise KeyboardInterrupt
        pending.append(signum)
        print(
            "\ninterrupt: finishing the validation in progress (Ctrl-C again to stop now)",
            file=sys.stderr,
        )

    signal.signal(signal.SIGINT, handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    if pending:
        raise KeyboardInterrupt


def _make_callback(
    cfg: TrainConfig,
    run_dir: Path,
    val_set: Any,
    total: int,
    on_validation: Callable[[int, float, str], None] | None = None,
) -> Any:
    """Progress bar, periodic checkpoints and validation, bundled in one SB3 callback.

    Checkpoints are taken at rollout boundaries (:attr:`boundary` is the step
    count of the last one): there the weights are those after every update of
    the steps counted.  ``on_validation(timesteps, score, phase)`` is called
    after each validation is recorded (``best/`` included).
    """
    from stable_baselines3.common.callbacks import BaseCallback
    from tqdm.auto import tqdm

    class Cb(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.last_ckpt = 0
            self.last_eval = 0
            self.best = _best_so_far(run_dir)
            self.boundary: int | None = None
            self.collecting = False
            self.pbar: Any = None

        def _on_training_start(self) -> None:
            self.last_ckpt = self.last_eval = self.model.num_timesteps
            self.boundary = self.model.num_timesteps
            if cfg.progress:
                self.pbar = tqdm(
                    total=total,
                    initial=self.model.num_timesteps,
                    desc="train PPO",
                    unit="step",
                    dynamic_ncols=True,
                )

        def _on_rollout_start(self) -> None:
            t = self.boundary = self.model.num_timesteps
            self.collecting = True
            if t - self.last_ckpt >= cfg.checkpoint_freq:
                self.last_ckpt = t
                save_checkpoint(self.model, run_dir, cfg, self.best)

        def _on_rollout_end(self) -> None:
            # the rollout is complete: its steps count, whatever happens in the update
            self.collecting = False
            self.boundary = self.model.num_timesteps

        def _on_step(self) -> bool:
            t = self.model.num_timesteps
            if self.pbar is not None:
                self.pbar.update(t - self.pbar.n)
            if cfg.eval_freq and val_set is not None and t - self.last_eval >= cfg.eval_freq:
                self.last_eval = t
                self.validate(t)
            return True

        def validate(self, t: int, phase: str = "periodic") -> None:
            with _sigint_deferred():
                score = validate(self.model, cfg, val_set)
                self.logger.record("validation/mean_best_cost", score)
                row = {"timesteps": t, "mean_best_cost": score, "phase": phase}
                path = run_dir / "evaluations.csv"
                old = path.read_text(encoding="utf-8") if path.is_file() else ""
                buf = io.StringIO()
                w = csv.DictWriter(buf, fieldnames=list(row), lineterminator="\n")
                if not old:
                    w.writeheader()
                w.writerow(row)
                atomic_write_text(path, old + buf.getvalue())
                if math.isfinite(score) and score < self.best:
                    _save_bundle(self.model, self.model.get_env(), run_dir / "best", cfg.normalize)
                    self.best = score
                    atomic_write_text(
                        run_dir / "best" / "validation.json",
                        json.dumps(
                            {"mean_best_cost": score, "timesteps": int(t), "phase": phase}, indent=2
                        ),
                    )
                    state = _read_json(run_dir / "checkpoints" / "state.json")
                    if "timesteps" in state:  # keep state.json in step with best/
                        _write_state(run_dir, state["timesteps"], score)
                if on_validation is not None:  # e.g. Ray Tune's report (experiments.tune)
                    on_validation(int(t), float(score), phase)

        def _on_training_end(self) -> None:
            if self.pbar is not None:
                self.pbar.close()

    return Cb()


def validate(model: Any, cfg: TrainConfig, val_file: Any) -> float:
    """Mean final best total cost of the policy on the validation set (lower is better).

    Runs ``cfg.eval_episodes`` episodes cycling over the validation set (a
    file or a loaded :class:`ScenarioSet`) with frozen observation
    statistics; env seeds ``10_000 + i``; actions sampled from the policy
    with ``numpy.random.default_rng(i)`` (as :class:`agents.ppo.PPOSelector` does).
    """
    from agents.ppo import policy_probabilities
    from uavpath_env.env import UAVPathEnv
    from uavpath_env.scenario import ScenarioSet, load_scenario_set

    sset = val_file if isinstance(val_file, ScenarioSet) else load_scenario_set(val_file)
    venv = model.get_env()
    env = UAVPathEnv(
        sset,
        acceptance=cfg.acceptance,
        reward=cfg.reward,
        budget=cfg.budget,
        n_control_points=cfg.n_control_points,
    )
    finals = []
    for i in range(cfg.eval_episodes):
        rng = np.random.default_rng(i)
        obs, _ = env.reset(seed=10_000 + i, options={"scenario_id": i % len(sset)})
        done = False
        while not done:
            o = venv.normalize_obs(obs) if cfg.normalize else obs
            p = policy_probabilities(model, o, env.action_masks() if cfg.masks else None)
            if not np.isfinite(p).all():
                raise _Diverged(f"non-finite policy at step {model.num_timesteps}")
            obs, _, term, trunc, _ = env.step(int(rng.choice(p.size, p=p)))
            done = term or trunc or env.steps >= 20 * cfg.budget
        finals.append(env.best_cost)
    return float(np.mean(finals))


def save_checkpoint(
    model: Any, run_dir: Path, cfg: TrainConfig, best: float, timesteps: int | None = None
) -> None:
    """Write the latest checkpoint (model, statistics, state.json) atomically.

    ``timesteps`` (default the model's count) is the step count saved with it.
    Non-finite weights raise ``ValueError`` and write nothing.
    """
    ck = run_dir / "checkpoints"
    saved = int(model.num_timesteps)
    if timesteps is not None:
        model.num_timesteps = int(timesteps)
    try:
        _save_bundle(model, model.get_env(), ck, cfg.normalize)
    finally:
        model.num_timesteps = saved
    _write_state(run_dir, model.num_timesteps if timesteps is None else timesteps, best)


def _algorithm(cfg: TrainConfig) -> Any:
    if cfg.masks:
        from sb3_contrib import MaskablePPO

        return MaskablePPO
    from stable_baselines3 import PPO

    return PPO


def new_model(cfg: TrainConfig, venv: Any, *, tensorboard_log: str | None = None) -> Any:
    """A fresh PPO (MaskablePPO with ``cfg.masks``) on ``venv`` as :func:`train` builds it.

    ``venv`` is wrapped in ``VecNormalize`` (observations and rewards) when
    ``cfg.normalize``; the model runs on the CPU with ``cfg.ppo`` and ``cfg.seed``.
    """
    from stable_baselines3.common.vec_env import VecNormalize

    if cfg.normalize:
        venv = VecNormalize(venv, norm_obs=True, norm_reward=True, gamma=cfg.ppo.gamma)
    p = cfg.ppo
    return _algorithm(cfg)(
        "MlpPolicy",
        venv,
        learning_rate=p.learning_rate,
        n_steps=p.n_steps,
        batch_size=p.batch_size,
        n_epochs=p.n_epochs,
        gamma=p.gamma,
        gae_lambda=p.gae_lambda,
        clip_range=p.clip_range,
        ent_coef=p.ent_coef,
        vf_coef=p.vf_coef,
        max_grad_norm=p.max_grad_norm,
        policy_kwargs={"net_arch": list(p.net_arch)},
        seed=cfg.seed,
        device="cpu",
        tensorboard_log=tensorboard_log,
        verbose=0,
    )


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


def _load_sets(cfg: TrainConfig) -> tuple[Any, Any]:
    from uavpath_env.scenario import load_scenario_set

    train_file, val_file = cfg.scenario_file(), cfg.validation_file()
    try:
        tset = load_scenario_set(train_file)
    except ValueError as exc:
        raise ValueError(f"scenarios: {exc}") from exc
    vset = None
    if val_file is not None:
        try:
            vset = load_scenario_set(val_file)
        except ValueError as exc:
            raise ValueError(f"validation: {exc}") from exc
    return tset, vset


def train(
    cfg: TrainConfig | None = None,
    *,
    resume: str | os.PathLike[str] | None = None,
    command: list[str] | None = None,
    on_validation: Callable[[int, float, str], None] | None = None,
) -> TrainResult:
    """Train (or resume) a PPO selector; see the module docstring for the outputs.

    :param cfg: the configuration.  When resuming, ``None`` means the run's
        own ``config.yaml``; a given ``cfg`` may differ from it only in
        :data:`RESUME_OVERRIDABLE` (and ``run_dir``, which is the resumed
        directory): any other difference raises ``ValueError`` before
        anything is written.  Build it with ``load_config(TrainConfig,
        run_dir / "config.yaml", overrides)``.
    :param resume: a run directory to continue from its latest checkpoint
        (a run stopped before its first checkpoint starts again from step 0,
        with a note on stderr).
    :param command: the command line to record (default ``sys.argv``).
    :param on_validation: called as ``on_validation(timesteps, mean_best_cost, phase)``
        after each validation is recorded (``phase``: ``"periodic"`` or ``"final"``);
        the Ray Tune sweep (:mod:`experiments.tune`) reports through it.

    Everything (the config, the scenario files, the env, the model or the
    checkpoint, the run directory) is checked before anything is written.
    A run that diverges (non-finite weights) raises ``ValueError`` and leaves
    the last checkpoint and ``best/`` as they were.
    """
    import torch
    from stable_baselines3.common.vec_env import VecNormalize

    t0 = time.time()
    command = list(command if command is not None else sys.argv)
    has_ckpt = False
    if resume is not None:
        run_dir = Path(resume)
        if not (run_dir / "config.yaml").is_file():
            raise ValueError(f"--resume: {run_dir} is not a run directory (no config.yaml)")
        try:
            saved = load_config(TrainConfig, run_dir / "config.yaml")
        except ValueError as exc:
            raise ValueError(f"--resume: {run_dir / 'config.yaml'}: {exc}") from exc
        if cfg is None:
            cfg = saved
        else:
            conflicts = resume_conflicts(saved, cfg)
            if conflicts:
                raise ValueError(
                    f"--resume {run_dir}: cannot change {', '.join(conflicts)}: "
                    "the checkpoint was made with the saved values; a resume may "
                    f"change only {', '.join(RESUME_OVERRIDABLE)}"
                )
        ck = run_dir / "checkpoints"
        has_ckpt = (ck / "model.zip").is_file()
        if has_ckpt and cfg.normalize and not (ck / "vecnormalize.pkl").is_file():
            raise ValueError(f"--resume: {ck} has model.zip but no vecnormalize.pkl")
    else:
        cfg = cfg or TrainConfig()
        run_dir = _new_run_dir(cfg)
        ck = run_dir / "checkpoints"
        if (
            (ck / "state.json").exists()
            or (ck / "model.zip").exists()
            or (run_dir / "config.yaml").exists()
        ):
            raise ValueError(
                f"run_dir {run_dir} already holds a run; use --resume {run_dir} "
                "(or another run_dir)"
            )
    check_output_dir(run_dir, "--resume" if resume is not None else "run_dir")
    tset, vset = _load_sets(cfg)

    torch.set_num_threads(1)
    from uavpath_env.env import UAVPathEnv

    if vset is not None:  # the validation env's arguments, checked now
        UAVPathEnv(
            vset,
            acceptance=cfg.acceptance,
            reward=cfg.reward,
            budget=cfg.budget,
            n_control_points=cfg.n_control_points,
        ).close()
    venv = make_vec_env(
        tset,
        cfg.n_envs,
        cfg.seed,
        acceptance=cfg.acceptance,
        reward=cfg.reward,
        budget=cfg.budget,
        n_control_points=cfg.n_control_points,
        subprocess=cfg.subprocess,
    )
    try:
        if has_ckpt:
            try:
                if cfg.normalize:
                    venv = VecNormalize.load(str(ck / "vecnormalize.pkl"), venv)
                    venv.training = True
                model = _algorithm(cfg).load(
                    ck / "model.zip", env=venv, device="cpu", tensorboard_log=str(run_dir / "tb")
                )
            except Exception as exc:  # noqa: BLE001 - a broken checkpoint is bad input
                first = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
                raise ValueError(f"--resume: cannot load the checkpoint in {ck}: {first}") from exc
        else:
            model = new_model(cfg, venv, tensorboard_log=str(run_dir / "tb"))
            venv = model.get_env()  # the VecNormalize around it, saved with the model
        prepare_output_dir(run_dir, "--resume" if resume is not None else "run_dir")
    except BaseException:
        venv.close()
        raise

    # ---- everything checked: from here on the run directory is written
    if resume is not None and not has_ckpt:
        print(
            f"note: {run_dir} has no checkpoint (it stopped before its first one); training "
            "starts again from step 0",
            file=sys.stderr,
        )
    cfg.run_dir = str(run_dir)
    import yaml

    atomic_write_text(run_dir / "config.yaml", yaml.safe_dump(to_mapping(cfg), sort_keys=False))
    now = time.strftime("%Y-%m-%dT%H:%M:%S")
    old_meta = _read_json(run_dir / "run.json") if resume is not None else {}
    if old_meta.get("command") is not None:
        meta = old_meta
        meta["resumed"] = True
        meta.setdefault("resumes", []).append(
            {
                "command": command,
                "started": now,
                "from_timesteps": int(model.num_timesteps),
                "versions": package_versions(),
            }
        )
        for key in ("finished", "interrupted", "wall_seconds"):
            meta.pop(key, None)
    else:
        meta = {
            "seed": cfg.seed,
            "command": command,
            "versions": package_versions(),
            "started": now,
            "resumed": resume is not None,
            "resumes": [],
        }
    atomic_write_text(run_dir / "run.json", json.dumps(meta, indent=2))

    remaining = max(0, cfg.total_timesteps - model.num_timesteps)
    cb = _make_callback(cfg, run_dir, vset, cfg.total_timesteps, on_validation)
    interrupted = False
    counted = int(model.num_timesteps)  # the steps that count (see the module docstring)
    try:
        try:
            if remaining:
                model.learn(
                    total_timesteps=remaining,
                    callback=cb,
                    reset_num_timesteps=False,
                    tb_log_name="ppo",
                )
            counted = int(model.num_timesteps)
        except KeyboardInterrupt:
            interrupted = True
            counted = int(model.num_timesteps)
            if cb.collecting and cb.boundary is not None:
                counted = cb.boundary  # the unfinished rollout is collected again on resume
        except ValueError:
            # torch's distribution check on NaN logits, a NaN validation, ...
            if _finite(model):
                raise
        if not _finite(model):
            last = _read_json(ck / "state.json").get("timesteps")
            raise _Diverged(
                f"training diverged: non-finite weights by step {model.num_timesteps}; the last "
                f"checkpoint ({'none' if last is None else f'{last} steps'}) and best/ were "
                "kept; try a lower ppo.learning_rate or ppo.max_grad_norm"
            )
        save_checkpoint(model, run_dir, cfg, cb.best, counted)
        if interrupted:
            print(
                f"\ninterrupted at {model.num_timesteps} steps; checkpoint saved in {ck} at "
                f"{counted} steps (the steps of completed rollouts)",
                file=sys.stderr,
            )
        else:
            if cfg.eval_freq and vset is not None and remaining:
                # the final policy (after the last update), whatever the schedule validated
                try:
                    cb.validate(model.num_timesteps, phase="final")
                except KeyboardInterrupt:
                    interrupted = True
            if not interrupted:
                _save_bundle(model, venv, run_dir, cfg.normalize)
                if not (run_dir / "best" / "model.zip").exists():
                    (run_dir / "best").mkdir(exist_ok=True)
                    for name in ("model.zip", "vecnormalize.pkl"):
                        if (run_dir / name).exists():
                            shutil.copy2(run_dir / name, run_dir / "best" / name)
    finally:
        venv.close()
    meta.update(
        {
            "finished": time.strftime("%Y-%m-%dT%H:%M:%S"),
            "timesteps": counted,
            "interrupted": interrupted,
            "wall_seconds": time.time() - t0,
        }
    )
    atomic_write_text(run_dir / "run.json", json.dumps(meta, indent=2))
    return TrainResult(run_dir, run_dir / "model.zip", counted, time.time() - t0, interrupted)
