"""PPO training speed on UAVPath-v0 against a null env with the same spaces.

Both sides are built the way ``train.py`` builds its training run
(``experiments.runs.training``): ``DummyVecEnv`` of ``--envs`` envs, each wrapped in
``TimeLimit`` (the episode budget) and ``Monitor``, ``VecNormalize``, PPO
``MlpPolicy`` from :func:`experiments.runs.training.new_model` with the default
``TrainConfig`` (one torch thread).  The UAVPath side is
:func:`experiments.runs.training.make_training_envs` over the shipped training set (16
scenarios); the null env returns a constant observation and reward at once.
So the difference is what UAVPath-v0 itself adds.  The two are measured for
the same number of steps, in the same process, alternating ``--repeats``
times; the best of each is kept.

Two PPO settings are measured: the project's training defaults
(``experiments.runs.training.PPOConfig``: 256-step rollouts, batch 256; the target is
set on this one) and stable-baselines3's own PPO defaults (2048-step
rollouts, batch 64), whose update is heavier.

Run: ``.venv/bin/python benchmarks/bench_train.py`` (target: the env adds <= 25 %).
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

from experiments.runs.training import TrainConfig, make_training_envs, new_model
from uavpath_env.envs.env import UAVPathEnv


class NullEnv(gym.Env):
    """Same spaces as UAVPath-v0; every step returns at once (``TimeLimit`` ends episodes)."""

    def __init__(self) -> None:
        ref = UAVPathEnv()
        self.observation_space = ref.observation_space
        self.action_space = ref.action_space
        self._obs = np.zeros(self.observation_space.shape, np.float32)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        return self._obs.copy(), {}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        return self._obs.copy(), 0.0, False, False, {}


def null_vec_env(n_envs: int, seed: int, budget: int) -> Any:
    """``n_envs`` null envs in the wrappers of ``experiments.runs.training.make_training_envs``."""
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv

    def make() -> gym.Env:
        return Monitor(gym.wrappers.TimeLimit(NullEnv(), max_episode_steps=budget))

    venv = DummyVecEnv([make for _ in range(n_envs)])
    venv.seed(seed)
    return venv


def steps_per_second(
    make_venv: Callable[[int], Any],
    cfg: TrainConfig,
    steps: int,
    seed: int = 0,
    sb3_defaults: bool = False,
) -> float:
    """Training steps per second of one ``model.learn(steps)`` on ``make_venv(seed)``."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    torch.set_num_threads(1)
    venv = make_venv(seed)
    if sb3_defaults:
        model = PPO("MlpPolicy", VecNormalize(venv), seed=seed, device="cpu", verbose=0)
    else:
        model = new_model(dataclasses.replace(cfg, seed=seed), venv)
    t0 = time.perf_counter()
    model.learn(total_timesteps=steps)
    dt = time.perf_counter() - t0
    model.get_env().close()
    return model.num_timesteps / dt


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=20_480, help="training steps per measurement")
    ap.add_argument(
        "--envs",
        type=int,
        default=TrainConfig().n_envs,
        help="environments in the DummyVecEnv (default: TrainConfig's)",
    )
    ap.add_argument("--repeats", type=int, default=3, help="alternating measurements")
    args = ap.parse_args(argv)
    cfg = TrainConfig(n_envs=args.envs, progress=False)
    train_file = cfg.scenario_file()

    def uav(seed: int) -> Any:
        return make_training_envs(
            train_file,
            cfg.n_envs,
            seed,
            acceptance=cfg.acceptance,
            reward=cfg.reward,
            budget=cfg.budget,
            n_control_points=cfg.n_control_points,
        )

    def null(seed: int) -> Any:
        return null_vec_env(cfg.n_envs, seed, cfg.budget)

    steps_per_second(null, cfg, 2048)  # warm-up (torch, numba, scenario caches)
    steps_per_second(uav, cfg, 2048)
    for label, sb3 in (
        ("project PPOConfig (n_steps 256, batch 256)", False),
        ("stable-baselines3 PPO defaults (n_steps 2048, batch 64)", True),
    ):
        u, z = [], []
        for r in range(args.repeats):
            z.append(steps_per_second(null, cfg, args.steps, seed=r, sb3_defaults=sb3))
            u.append(steps_per_second(uav, cfg, args.steps, seed=r, sb3_defaults=sb3))
        su, sz = max(u), max(z)
        print(
            f"PPO training with {label}, {cfg.n_envs} envs, {args.steps} steps, "
            f"best of {args.repeats}"
        )
        print(f"  null env    : {sz:8,.0f} steps/s  ({1e6 / sz:6.0f} us/step)")
        print(f"  UAVPath-v0  : {su:8,.0f} steps/s  ({1e6 / su:6.0f} us/step)")
        print(
            f"  UAVPath-v0 adds {100 * (sz / su - 1):5.1f} % to the time per step (target <= 25 %)"
        )


if __name__ == "__main__":
    main()
