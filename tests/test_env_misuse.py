"""Env misuse refused with a clear error (issue 11, item 7): each case was accepted or raised
an AttributeError before."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import uavpath_env  # noqa: F401  (registers UAVPath-v0)
from uavpath_env.envs.env import UAVPathEnv


@pytest.mark.parametrize(
    "action",
    [
        3.0,
        np.float32(2.0),
        np.float64(1.0),
        True,
        np.bool_(False),
        "3",
        None,
        12,
        -1,
        np.array([1.5]),
    ],
)
def test_non_integer_actions_are_refused(action):
    env = UAVPathEnv(budget=20)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action must be an integer in \\[0, 11\\]"):
        env.step(action)


@pytest.mark.parametrize("action", [3, np.int64(3), np.int32(3), np.array(3), np.array([3])])
def test_integer_actions_are_accepted(action):
    env = UAVPathEnv(budget=20)
    env.reset(seed=0)
    _, _, _, _, info = env.step(action)
    assert info["action"] == 3


@pytest.mark.parametrize("seed", [True, -1, 1.5, "0"])
def test_bad_reset_seeds_are_refused(seed):
    with pytest.raises(ValueError, match="seed"):
        UAVPathEnv().reset(seed=seed)


def test_calls_before_reset_say_so():
    env = UAVPathEnv()
    for call in (env.action_masks, lambda: env.step(0), env.lookahead):
        with pytest.raises(RuntimeError, match="reset"):
            call()


def test_scenario_lists_take_benchmark_names():
    env = gym.make("UAVPath-v0", scenario=["A-smooth", "C-rough"]).unwrapped
    assert env.scenarios.names == ["A-smooth", "C-rough"]
    env = UAVPathEnv(scenario="D-rough")
    assert env.scenarios.names == ["D-rough"]
    with pytest.raises(ValueError, match="scenario"):
        UAVPathEnv(scenario=["A-smooth", 3])
    with pytest.raises(ValueError, match="scenario"):
        UAVPathEnv(scenario="no-such-benchmark-or-file")
