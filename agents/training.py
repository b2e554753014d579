"""Training a PPO heuristic selector on UAVPath-v0 (stable-baselines3).

:func:`train` is what ``train.py`` calls.  A run directory holds::

    config.yaml        the resolved TrainConfig
    run.json           seed, command line, package versions, start/end times
    model.zip          the final policy            vecnormalize.pkl  its statistics
    best/model.zip     best policy on validation   best/vecnormalize.pkl
    checkpoints/       latest checkpoint (model, statistics, state.json)
    tb/                TensorBoard logs
    evaluations.csv    validation results over training

Every file is written atomically (temporary file, then rename); Ctrl-C or a
kill loses at most the steps since the last checkpoint, and ``--resume RUN``
continues from it.
"""

from __future__ import annotations

import csv
import json
import os
import platform
import shutil
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from agents.config import load_config, to_mapping
from uavpath_env.atomic import atomic_save, atomic_write_text
from uavpath_env.datasets import data_path

__all__ = ["PPOConfig", "TrainConfig", "TrainResult", "make_vec_env", "new_model",
           "package_versions", "train"]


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


@dataclass
class TrainConfig:
    """Everything a training run needs; saved as ``config.yaml`` in the run directory.

    :param scenarios: training scenario-set file (default: the shipped train set).
    :param validation: validation scenario-set file ("" for none).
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
        if self.ppo.batch_size > self.ppo.n_steps * self.n_envs:
            raise ValueError(f"ppo.batch_size ({self.ppo.batch_size}) must be <= ppo.n_steps x "
                             f"n_envs ({self.ppo.n_steps * self.n_envs})")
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
        return Path(self.validation) if self.validation else data_path("scenarios",
                                                                       "validation.yaml")


@dataclass
class TrainResult:
    """Where a run's outputs are and how long it took."""

    run_dir: Path
    model_path: Path
    timesteps: int
    wall_seconds: float
    interrupted: bool


def package_versions() -> dict[str, str]:
    """Versions of Python and of the packages a run depends on."""
    import importlib.metadata as md

    out = {"python": platform.python_version(), "platform": platform.platform()}
    for name in ("uavpath", "numpy", "scipy", "numba", "gymnasium", "stable-baselines3",
                 "sb3-contrib", "torch"):
        try:
            out[name] = md.version(name)
        except md.PackageNotFoundError:
            out[name] = "not installed"
    return out


def make_vec_env(scenario_file: Path, n_envs: int, seed: int, *, acceptance: str = "IE",
                 reward: str = "best_improvement", budget: int = 1000,
                 n_control_points: int | str = "auto", subprocess: bool = False,
                 selection: str = "random") -> Any:
    """``n_envs`` UAVPath envs (Monitor-wrapped) over a scenario set, seeded ``seed + i``."""
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    from uavpath_env.env import UAVPathEnv
    from uavpath_env.scenario import load_scenario_set

    sset = load_scenario_set(scenario_file)

    def factory(i: int) -> Callable[[], Any]:
        def make() -> Any:
            import gymnasium as gym

            env = UAVPathEnv(sset, acceptance=acceptance, reward=reward, budget=budget,
                             n_control_points=n_control_points, scenario_selection=selection)
            env = gym.wrappers.TimeLimit(env, max_episode_steps=budget)
            env = Monitor(env)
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


def _save_bundle(model: Any, venv: Any, folder: Path, normalize: bool) -> None:
    atomic_save(folder / "model.zip", model.save)
    if normalize:
        atomic_save(folder / "vecnormalize.pkl", venv.save)


def _make_callback(cfg: TrainConfig, run_dir: Path, val_file: Path | None, total: int) -> Any:
    """Progress bar, periodic checkpoints and validation, bundled in one SB3 callback."""
    from stable_baselines3.common.callbacks import BaseCallback
    from tqdm.auto import tqdm

    class Cb(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.last_ckpt = 0
            self.last_eval = 0
            self.best = np.inf
            self.pbar: Any = None

        def _on_training_start(self) -> None:
            self.last_ckpt = self.last_eval = self.model.num_timesteps
            if cfg.progress:
                self.pbar = tqdm(total=total, initial=self.model.num_timesteps,
                                 desc="train PPO", unit="step", dynamic_ncols=True)
            state = run_dir / "checkpoints" / "state.json"
            if state.is_file():
                self.best = json.loads(state.read_text()).get("best_validation", np.inf)

        def _on_step(self) -> bool:
            t = self.model.num_timesteps
            if self.pbar is not None:
                self.pbar.update(t - self.pbar.n)
            if cfg.eval_freq and val_file is not None and t - self.last_eval >= cfg.eval_freq:
                self.last_eval = t
                self.validate(t)
            if t - self.last_ckpt >= cfg.checkpoint_freq:
                self.last_ckpt = t
                save_checkpoint(self.model, run_dir, cfg, self.best)
            return True

        def validate(self, t: int, phase: str = "periodic") -> None:
            score = validate(self.model, cfg, val_file)  # type: ignore[arg-type]
            self.logger.record("validation/mean_best_cost", score)
            row = {"timesteps": t, "mean_best_cost": score, "phase": phase}
            path = run_dir / "evaluations.csv"
            new = not path.exists()
            with open(path, "a", newline="") as f:
                w = csv.DictWriter(f, fieldnames=list(row))
                if new:
                    w.writeheader()
                w.writerow(row)
            if score < self.best:
                self.best = score
                _save_bundle(self.model, self.model.get_env(), run_dir / "best",
                             cfg.normalize)

        def _on_training_end(self) -> None:
            if self.pbar is not None:
                self.pbar.close()

    return Cb()


def validate(model: Any, cfg: TrainConfig, val_file: Path) -> float:
    """Mean final best total cost of the policy on the validation set (lower is better).

    Runs ``cfg.eval_episodes`` episodes cycling over the validation set
    with frozen observation statistics; env seeds ``10_000 + i``; actions
    sampled from the policy with ``numpy.random.default_rng(i)`` (as
    :class:`agents.ppo.PPOSelector` does).
    """
    from agents.ppo import policy_probabilities
    from uavpath_env.env import UAVPathEnv
    from uavpath_env.scenario import load_scenario_set

    sset = load_scenario_set(val_file)
    venv = model.get_env()
    env = UAVPathEnv(sset, acceptance=cfg.acceptance, reward=cfg.reward, budget=cfg.budget,
                     n_control_points=cfg.n_control_points)
    finals = []
    for i in range(cfg.eval_episodes):
        rng = np.random.default_rng(i)
        obs, _ = env.reset(seed=10_000 + i, options={"scenario_id": i % len(sset)})
        done = False
        while not done:
            o = venv.normalize_obs(obs) if cfg.normalize else obs
            p = policy_probabilities(model, o, env.action_masks() if cfg.masks else None)
            obs, _, term, trunc, _ = env.step(int(rng.choice(p.size, p=p)))
            done = term or trunc or env.steps >= 20 * cfg.budget
        finals.append(env.best_cost)
    return float(np.mean(finals))


def save_checkpoint(model: Any, run_dir: Path, cfg: TrainConfig, best: float) -> None:
    """Write the latest checkpoint (model, statistics, state.json) atomically."""
    ck = run_dir / "checkpoints"
    _save_bundle(model, model.get_env(), ck, cfg.normalize)
    atomic_write_text(ck / "state.json", json.dumps(
        {"timesteps": int(model.num_timesteps), "best_validation": best,
         "time": time.strftime("%Y-%m-%dT%H:%M:%S")}, indent=2))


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
    return _algorithm(cfg)("MlpPolicy", venv, learning_rate=p.learning_rate,
                           n_steps=p.n_steps, batch_size=p.batch_size, n_epochs=p.n_epochs,
                           gamma=p.gamma, gae_lambda=p.gae_lambda, clip_range=p.clip_range,
                           ent_coef=p.ent_coef, vf_coef=p.vf_coef,
                           max_grad_norm=p.max_grad_norm,
                           policy_kwargs={"net_arch": list(p.net_arch)}, seed=cfg.seed,
                           device="cpu", tensorboard_log=tensorboard_log, verbose=0)


def train(cfg: TrainConfig | None = None, *, resume: str | os.PathLike[str] | None = None,
          command: list[str] | None = None) -> TrainResult:
    """Train (or resume) a PPO selector; see the module docstring for the outputs.

    :param cfg: the configuration.  When resuming, ``None`` means the run's
        own ``config.yaml``; a given ``cfg`` is used as it is (build it with
        ``load_config(TrainConfig, run_dir / "config.yaml", overrides)`` to
        change e.g. ``total_timesteps`` of the run), except ``run_dir``.
    :param resume: a run directory to continue from its latest checkpoint.
    :param command: the command line to record (default ``sys.argv``).
    """
    import torch
    from stable_baselines3.common.vec_env import VecNormalize

    t0 = time.time()
    if resume is not None:
        run_dir = Path(resume)
        if not (run_dir / "config.yaml").is_file():
            raise ValueError(f"--resume: {run_dir} is not a run directory (no config.yaml)")
        if cfg is None:
            cfg = load_config(TrainConfig, run_dir / "config.yaml")
    else:
        cfg = cfg or TrainConfig()
        run_dir = _new_run_dir(cfg)
        if (run_dir / "checkpoints" / "state.json").exists():
            raise ValueError(f"run_dir {run_dir} already holds a run; use --resume")
    run_dir.mkdir(parents=True, exist_ok=True)
    cfg.run_dir = str(run_dir)
    import yaml

    atomic_write_text(run_dir / "config.yaml", yaml.safe_dump(to_mapping(cfg), sort_keys=False))
    meta = {"seed": cfg.seed, "command": command if command is not None else sys.argv,
            "versions": package_versions(), "started": time.strftime("%Y-%m-%dT%H:%M:%S"),
            "resumed": resume is not None}
    atomic_write_text(run_dir / "run.json", json.dumps(meta, indent=2))

    torch.set_num_threads(1)
    train_file, val_file = cfg.scenario_file(), cfg.validation_file()
    venv = make_vec_env(train_file, cfg.n_envs, cfg.seed, acceptance=cfg.acceptance,
                        reward=cfg.reward, budget=cfg.budget,
                        n_control_points=cfg.n_control_points, subprocess=cfg.subprocess)
    ck = run_dir / "checkpoints"
    if resume is not None and (ck / "model.zip").is_file():
        if cfg.normalize:
            venv = VecNormalize.load(str(ck / "vecnormalize.pkl"), venv)
            venv.training = True
        model = _algorithm(cfg).load(ck / "model.zip", env=venv, device="cpu",
                              tensorboard_log=str(run_dir / "tb"))
    else:
        model = new_model(cfg, venv, tensorboard_log=str(run_dir / "tb"))
        venv = model.get_env()  # the VecNormalize around it, saved with the model
    remaining = max(0, cfg.total_timesteps - model.num_timesteps)
    cb = _make_callback(cfg, run_dir, val_file, cfg.total_timesteps)
    interrupted = False
    try:
        if remaining:
            model.learn(total_timesteps=remaining, callback=cb, reset_num_timesteps=False,
                        tb_log_name="ppo")
    except KeyboardInterrupt:
        interrupted = True
        print(f"\ninterrupted at {model.num_timesteps} steps; checkpoint saved in {ck}",
              file=sys.stderr)
    finally:
        save_checkpoint(model, run_dir, cfg, cb.best)
    if not interrupted:
        if cfg.eval_freq and val_file is not None and remaining:
            # the final policy (after the last update), whatever the schedule validated
            cb.validate(model.num_timesteps, phase="final")
        _save_bundle(model, venv, run_dir, cfg.normalize)
        if not (run_dir / "best" / "model.zip").exists():
            (run_dir / "best").mkdir(exist_ok=True)
            for name in ("model.zip", "vecnormalize.pkl"):
                if (run_dir / name).exists():
                    shutil.copy2(run_dir / name, run_dir / "best" / name)
    venv.close()
    meta.update({"finished": time.strftime("%Y-%m-%dT%H:%M:%S"),
                 "timesteps": int(model.num_timesteps), "interrupted": interrupted,
                 "wall_seconds": time.time() - t0})
    atomic_write_text(run_dir / "run.json", json.dumps(meta, indent=2))
    return TrainResult(run_dir, run_dir / "model.zip", int(model.num_timesteps),
                       time.time() - t0, interrupted)
