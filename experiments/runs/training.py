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

The pieces: :mod:`experiments.runs.train_config` (:class:`TrainConfig`, importable
from here), :mod:`experiments.runs.callbacks` (the SB3 callbacks: progress,
rollout checkpoints, validation) and :mod:`experiments.runs.rundir` (the run
directory's files).
"""

from __future__ import annotations

import os
import shutil
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import yaml

from agents.ppo import action_nvec, policy_probabilities, sample_action
from experiments.runs.config import load_config, to_mapping
from experiments.runs.rundir import (
    Diverged,
    finish_meta,
    finite_weights,
    new_run_dir,
    read_json,
    save_bundle,
    start_meta,
)
from experiments.runs.rundir import save_checkpoint as save_checkpoint
from experiments.runs.train_config import (
    RESUME_OVERRIDABLE,
    TRAIN_STREAMS,
    PPOConfig,
    TrainConfig,
    TrainResult,
    WideConfig,
    env_kwargs,
    make_env,
    resume_conflicts,
)
from uavpath_env.envs.env import REAL_SHARE
from uavpath_env.model.atomic import atomic_write_text, check_output_dir, prepare_output_dir
from uavpath_env.model.scenario import ScenarioSet
from uavpath_env.model.scenario_io import load_scenario_set

__all__ = [
    "PPOConfig",
    "RESUME_OVERRIDABLE",
    "TrainConfig",
    "TrainResult",
    "WideConfig",
    "make_training_envs",
    "new_model",
    "ppo_learning_rate",
    "resume_conflicts",
    "train",
]


def make_training_envs(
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
    env_id: str = "UAVPath-v0",
    env_options: dict[str, Any] | None = None,
    budgets: Sequence[int] = (),
    real_share: float = REAL_SHARE,
) -> Any:
    """``n_envs`` UAVPath envs (Monitor-wrapped) over a scenario set, seeded ``seed + i``.

    ``scenario_file`` is a scenario-set file, a loaded :class:`ScenarioSet` or
    ``"stream"`` (a new seeded random scenario each reset:
    :func:`uavpath_env.model.generators.random_instance`; env ``i``'s stream is
    seeded ``seed + i``).  ``env_id`` is one of
    :data:`experiments.runs.train_config.ENVS`, ``env_options`` the wide env's options.
    ``budgets`` (non-empty): env ``i`` gets ``budgets[i % len(budgets)]``
    evaluations per episode instead of ``budget`` (its ``TimeLimit`` too).
    ``real_share`` is the envs' share of real-terrain crops with
    ``"mixed_stream"`` (:class:`uavpath_env.envs.env.UAVPathEnv`).
    """
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    sset: Any = (
        scenario_file
        if isinstance(scenario_file, ScenarioSet) or scenario_file in TRAIN_STREAMS
        else load_scenario_set(scenario_file)
    )

    def factory(i: int) -> Callable[[], Any]:
        b = int(budgets[i % len(budgets)]) if len(budgets) else budget

        def make() -> Any:

            base = make_env(
                env_id,
                sset,
                env_options,
                acceptance=acceptance,
                reward=reward,
                budget=b,
                n_control_points=n_control_points,
                scenario_selection=selection,
                real_share=real_share,
            )
            env = Monitor(gym.wrappers.TimeLimit(base, max_episode_steps=b))
            env.reset(seed=seed + i)
            return env

        return make

    fns = [factory(i) for i in range(n_envs)]
    venv = SubprocVecEnv(fns) if subprocess and n_envs > 1 else DummyVecEnv(fns)
    venv.seed(seed)
    return venv


def validate(model: Any, cfg: TrainConfig, val_file: Any) -> float:
    """Mean final best total cost of the policy on the validation set (lower is better).

    Runs ``cfg.eval_episodes`` episodes cycling over the validation set (a
    file or a loaded :class:`ScenarioSet`) with frozen observation
    statistics; env seeds ``10_000 + i``; actions sampled from the policy
    with ``numpy.random.default_rng(i)`` (as :class:`agents.ppo.PPOSelector` does).
    """
    sset = val_file if isinstance(val_file, ScenarioSet) else load_scenario_set(val_file)
    venv = model.get_env()
    env = make_env(cfg.env, sset, **env_kwargs(cfg))
    nvec = action_nvec(env.action_space)
    finals = []
    for i in range(cfg.eval_episodes):
        rng = np.random.default_rng(i)
        obs, _ = env.reset(seed=10_000 + i, options={"scenario_id": i % len(sset)})
        done = False
        while not done:
            o = venv.normalize_obs(obs) if cfg.normalize else obs
            p = policy_probabilities(model, o, env.action_masks() if cfg.masks else None)
            if not np.isfinite(p).all():
                raise Diverged(f"non-finite policy at step {model.num_timesteps}")
            obs, _, term, trunc, _ = env.step(sample_action(p, nvec, rng))
            done = term or trunc or env.steps >= 20 * cfg.budget
        finals.append(env.best_cost)
    return float(np.mean(finals))


def _algorithm(cfg: TrainConfig) -> Any:
    if cfg.masks:
        from sb3_contrib import MaskablePPO

        return MaskablePPO
    from stable_baselines3 import PPO

    return PPO


def ppo_learning_rate(p: PPOConfig) -> float | Callable[[float], float]:
    """What SB3's ``learning_rate`` gets for ``p``: a float, or a schedule of progress.

    A schedule maps SB3's ``progress_remaining`` (1 at the start of training,
    0 at its end) to a learning rate; ``"constant"`` passes the float itself,
    so constant-rate models are built exactly as before the option existed.
    """
    if p.lr_schedule == "linear":
        from stable_baselines3.common.utils import LinearSchedule

        return LinearSchedule(start=p.learning_rate, end=0.0, end_fraction=1.0)
    return p.learning_rate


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
        learning_rate=ppo_learning_rate(p),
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


def _load_sets(cfg: TrainConfig) -> tuple[Any, Any]:

    train_file, val_file = cfg.scenario_file(), cfg.validation_file()
    try:
        tset = train_file if train_file in TRAIN_STREAMS else load_scenario_set(train_file)
    except ValueError as exc:
        raise ValueError(f"scenarios: {exc}") from exc
    vset = None
    if val_file is not None:
        try:
            vset = load_scenario_set(val_file)
        except ValueError as exc:
            raise ValueError(f"validation: {exc}") from exc
    return tset, vset


def _resume_config(cfg: TrainConfig | None, run_dir: Path) -> tuple[TrainConfig, bool]:
    """The configuration a resume of ``run_dir`` runs with, and whether it has a checkpoint.

    ``cfg`` ``None`` means the saved ``config.yaml``; a given ``cfg`` may differ
    from it only in :data:`RESUME_OVERRIDABLE` (``ValueError`` otherwise).
    """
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
    return cfg, has_ckpt


def _fresh_run_dir(cfg: TrainConfig) -> Path:
    """The run directory of a new run; ``ValueError`` where it already holds one."""
    run_dir = new_run_dir(cfg)
    ck = run_dir / "checkpoints"
    if (
        (ck / "state.json").exists()
        or (ck / "model.zip").exists()
        or (run_dir / "config.yaml").exists()
    ):
        raise ValueError(
            f"run_dir {run_dir} already holds a run; use --resume {run_dir} (or another run_dir)"
        )
    return run_dir


def _prepare_model(
    cfg: TrainConfig, run_dir: Path, tset: Any, vset: Any, has_ckpt: bool, what: str
) -> tuple[Any, Any]:
    """The model (new, or loaded from the checkpoint) and its vec env, everything checked.

    The validation env's arguments are checked too, and the run directory is
    prepared last; on any error the envs are closed.
    """
    if vset is not None:  # the validation env's arguments, checked now
        make_env(cfg.env, vset, **env_kwargs(cfg)).close()
    venv = make_training_envs(
        tset,
        cfg.n_envs,
        cfg.seed,
        acceptance=cfg.acceptance,
        reward=cfg.reward,
        budget=cfg.budget,
        n_control_points=cfg.n_control_points,
        subprocess=cfg.subprocess,
        env_id=cfg.env,
        env_options=to_mapping(cfg.wide) if cfg.env == "UAVPathWide-v0" else None,
        budgets=cfg.train_budgets,
        real_share=cfg.real_share,
    )
    try:
        if has_ckpt:
            model, venv = _load_checkpoint(cfg, run_dir, venv)
        else:
            model = new_model(cfg, venv, tensorboard_log=str(run_dir / "tb"))
            venv = model.get_env()  # the VecNormalize around it, saved with the model
        prepare_output_dir(run_dir, what)
    except BaseException:
        venv.close()
        raise
    return model, venv


def _load_checkpoint(cfg: TrainConfig, run_dir: Path, venv: Any) -> tuple[Any, Any]:
    """The model and vec env (``VecNormalize`` restored) of ``run_dir/checkpoints``."""
    from stable_baselines3.common.vec_env import VecNormalize

    ck = run_dir / "checkpoints"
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
    return model, venv


def _start_run(
    cfg: TrainConfig,
    run_dir: Path,
    model: Any,
    command: list[str],
    resumed: bool,
    has_ckpt: bool,
) -> dict[str, Any]:
    """Write ``config.yaml`` and ``run.json`` (the first files of a run); ``run.json``'s mapping."""
    if resumed and not has_ckpt:
        print(
            f"note: {run_dir} has no checkpoint (it stopped before its first one); training "
            "starts again from step 0",
            file=sys.stderr,
        )
    cfg.run_dir = str(run_dir)
    atomic_write_text(run_dir / "config.yaml", yaml.safe_dump(to_mapping(cfg), sort_keys=False))
    return start_meta(run_dir, cfg, command, resumed, int(model.num_timesteps))


def _learn(model: Any, cb: Any, remaining: int, run_dir: Path) -> tuple[int, bool]:
    """Train ``remaining`` steps: ``(steps that count, interrupted)``.

    A Ctrl-C counts the steps up to the last completed rollout (see the
    module docstring).  Non-finite weights raise :class:`Diverged` (a
    ``ValueError``) naming the last checkpoint, which is kept.
    """
    interrupted = False
    counted = int(model.num_timesteps)  # the steps that count (see the module docstring)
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
        if finite_weights(model):
            raise
    if not finite_weights(model):
        last = read_json(run_dir / "checkpoints" / "state.json").get("timesteps")
        raise Diverged(
            f"training diverged: non-finite weights by step {model.num_timesteps}; the last "
            f"checkpoint ({'none' if last is None else f'{last} steps'}) and best/ were "
            "kept; try a lower ppo.learning_rate or ppo.max_grad_norm"
        )
    return counted, interrupted


def _finish(
    model: Any,
    venv: Any,
    cfg: TrainConfig,
    run_dir: Path,
    cb: Any,
    counted: int,
    interrupted: bool,
    final_validation: bool,
) -> bool:
    """After the checkpoint: the final validation and ``model.zip`` (and ``best/``).

    Returns whether the run ended interrupted (a Ctrl-C during the final
    validation counts; nothing more is then written).
    """
    if interrupted:
        print(
            f"\ninterrupted at {model.num_timesteps} steps; checkpoint saved in "
            f"{run_dir / 'checkpoints'} at {counted} steps (the steps of completed rollouts)",
            file=sys.stderr,
        )
        return True
    if final_validation:
        # the final policy (after the last update), whatever the schedule validated
        try:
            cb.validate(model.num_timesteps, phase="final")
        except KeyboardInterrupt:
            return True
    save_bundle(model, venv, run_dir, cfg.normalize)
    if not (run_dir / "best" / "model.zip").exists():
        (run_dir / "best").mkdir(exist_ok=True)
        for name in ("model.zip", "vecnormalize.pkl"):
            if (run_dir / name).exists():
                shutil.copy2(run_dir / name, run_dir / "best" / name)
    return False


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
        the Ray Tune sweep (:mod:`experiments.cluster.tune`) reports through it.

    Everything (the config, the scenario files, the env, the model or the
    checkpoint, the run directory) is checked before anything is written.
    A run that diverges (non-finite weights) raises ``ValueError`` and leaves
    the last checkpoint and ``best/`` as they were.
    """
    import torch

    t0 = time.time()
    command = list(command if command is not None else sys.argv)
    resumed = resume is not None
    what = "--resume" if resumed else "run_dir"
    if resume is not None:
        run_dir = Path(resume)
        cfg, has_ckpt = _resume_config(cfg, run_dir)
    else:
        cfg = cfg or TrainConfig()
        run_dir = _fresh_run_dir(cfg)
        has_ckpt = False
    check_output_dir(run_dir, what)
    tset, vset = _load_sets(cfg)
    torch.set_num_threads(1)
    model, venv = _prepare_model(cfg, run_dir, tset, vset, has_ckpt, what)

    # ---- everything checked: from here on the run directory is written
    meta = _start_run(cfg, run_dir, model, command, resumed, has_ckpt)
    remaining = max(0, cfg.total_timesteps - model.num_timesteps)
    from experiments.runs.callbacks import make_callbacks

    # validate is looked up at each call, so a replaced experiments.runs.training.validate counts
    cb = make_callbacks(cfg, run_dir, vset, lambda m: validate(m, cfg, vset), on_validation)
    try:
        counted, interrupted = _learn(model, cb, remaining, run_dir)
        save_checkpoint(model, run_dir, cfg, cb.best, counted)
        final_validation = bool(cfg.eval_freq and vset is not None and remaining)
        interrupted = _finish(model, venv, cfg, run_dir, cb, counted, interrupted, final_validation)
    finally:
        venv.close()
    finish_meta(run_dir, meta, counted, interrupted, t0)
    return TrainResult(run_dir, run_dir / "model.zip", counted, time.time() - t0, interrupted)
