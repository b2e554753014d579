"""PPO training speed on UAVPath-v0 against a null env with the same spaces.

Both runs use the project's training setup (``agents.training``: PPO
``MlpPolicy``, the default ``PPOConfig``, ``VecNormalize``, ``DummyVecEnv`` of
``--envs`` envs, one torch thread) for the same number of steps, in the same
process, alternating a few times; the null env returns a constant observation
and reward at once, so the difference is what UAVPath-v0 adds.

Two PPO settings are measured: the project's training defaults
(``agents.training.PPOConfig``: 256-step rollouts, batch 256) and
stable-baselines3's own PPO defaults (2048-step rollouts, batch 64), whose
update costs about 0.6 ms per step — the figure the target was set against.

Run: ``.venv/bin/python benchmarks/bench_train.py`` (target: the env adds <= 25 %).
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

from agents.training import PPOConfig
from uavpath_env.env import UAVPathEnv


class NullEnv(gym.Env):
    """Same spaces as UAVPath-v0; every step returns at once."""

    def __init__(self, episode: int = 1000) -> None:
        ref = UAVPathEnv()
        self.observation_space = ref.observation_space
        self.action_space = ref.action_space
        self.episode = episode
        self._obs = np.zeros(self.observation_space.shape, np.float32)
        self._t = 0

    def reset(self, *, seed=None, options=None):  # noqa: ANN001, ANN201
        super().reset(seed=seed)
        self._t = 0
        return self._obs.copy(), {}

    def step(self, action):  # noqa: ANN001, ANN201
        self._t += 1
        return self._obs.copy(), 0.0, False, self._t >= self.episode, {}


def steps_per_second(make_env, n_envs: int, steps: int, seed: int = 0,  # noqa: ANN001
                     sb3_defaults: bool = False) -> float:
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    torch.set_num_threads(1)
    venv = VecNormalize(DummyVecEnv([make_env for _ in range(n_envs)]))
    venv.seed(seed)
    if sb3_defaults:
        model = PPO("MlpPolicy", venv, seed=seed, device="cpu", verbose=0)
    else:
        p = PPOConfig()
        model = PPO("MlpPolicy", venv, learning_rate=p.learning_rate, n_steps=p.n_steps,
                    batch_size=p.batch_size, n_epochs=p.n_epochs, gamma=p.gamma,
                    policy_kwargs={"net_arch": list(p.net_arch)}, seed=seed, device="cpu",
                    verbose=0)
    t0 = time.perf_counter()
    model.learn(total_timesteps=steps)
    dt = time.perf_counter() - t0
    venv.close()
    return model.num_timesteps / dt


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=20_480, help="training steps per measurement")
    ap.add_argument("--envs", type=int, default=4, help="environments in the DummyVecEnv")
    ap.add_argument("--repeats", type=int, default=2, help="alternating measurements")
    args = ap.parse_args(argv)

    def uav() -> gym.Env:
        return gym.wrappers.TimeLimit(UAVPathEnv(budget=1000), 1000)

    def null() -> gym.Env:
        return NullEnv()

    steps_per_second(null, args.envs, 2048)  # warm-up (torch, numba)
    steps_per_second(uav, args.envs, 2048)
    for label, sb3 in (("project PPOConfig (n_steps 256, batch 256)", False),
                       ("stable-baselines3 PPO defaults (n_steps 2048, batch 64)", True)):
        u, z = [], []
        for r in range(args.repeats):
            z.append(steps_per_second(null, args.envs, args.steps, seed=r, sb3_defaults=sb3))
            u.append(steps_per_second(uav, args.envs, args.steps, seed=r, sb3_defaults=sb3))
        su, sz = max(u), max(z)
        print(f"PPO training with {label}, {args.envs} envs, {args.steps} steps, "
              f"best of {args.repeats}")
        print(f"  null env    : {sz:8,.0f} steps/s  ({1e6 / sz:6.0f} us/step)")
        print(f"  UAVPath-v0  : {su:8,.0f} steps/s  ({1e6 / su:6.0f} us/step)")
        print(f"  UAVPath-v0 adds {100 * (sz / su - 1):5.1f} % to the time per step "
              "(target <= 25 %)")


if __name__ == "__main__":
    main()
