"""Scale-free observation features (issue 24 groundwork): in [0, 1], the same at every scale."""

from __future__ import annotations

import numpy as np
import pytest

import uavpath_env as ue
from uavpath_env.envs.env import UAVPathEnv
from uavpath_env.envs.scale_free import (
    SCALE_FREE_NAMES,
    ScaleFreeObservation,
    corridor_relief,
    scale_free_features,
)
from uavpath_env.envs.wide_env import UAVPathWideEnv
from uavpath_env.model.datasets import data_path
from uavpath_env.model.scenario_io import load_scenario_set
from uavpath_env.model.threat import Threat


def _scaled(s, k):
    t = s.terrain
    return s.with_(
        terrain=ue.Terrain(t.heights * k, t.cell_size * k),
        source=s.source * k,
        destination=s.destination * k,
        threats=[
            Threat(centre=tuple(np.asarray(th.centre) * k), radius=th.radius * k, shape=th.shape)
            for th in s.threats
        ],
        observer=None if s.observer is None else s.observer * k,
        d_min=s.d_min * k,
        d_max=s.d_max * k,
        resolution=s.resolution * k,
    )


@pytest.mark.parametrize("name", ["mw-crater", "mw-flank-los", "lux-short"])
def test_features_are_the_same_at_twice_and_half_the_scale(name):
    s = load_scenario_set(data_path("scenarios", "real_validation.yaml")).get(name)
    feats = []
    for k in (1.0, 2.0, 0.5):
        env = ScaleFreeObservation(UAVPathEnv(_scaled(s, k), budget=200))
        obs, _ = env.reset(seed=7)
        rows = [obs[-len(SCALE_FREE_NAMES) :]]
        for a in (0, 3, 7, 11):
            obs, *_ = env.step(a)
            rows.append(obs[-len(SCALE_FREE_NAMES) :])
        feats.append(np.array(rows))
    np.testing.assert_allclose(feats[1], feats[0], atol=1e-6)
    np.testing.assert_allclose(feats[2], feats[0], atol=1e-6)


def test_features_in_range_and_match_a_naive_reading():
    s = load_scenario_set(data_path("scenarios", "real_validation.yaml")).get("lux-west-los")
    env = ScaleFreeObservation(UAVPathWideEnv(s, budget=300, start="line"))
    obs, _ = env.reset(seed=1)
    assert env.observation_space.contains(obs)
    f = dict(zip(SCALE_FREE_NAMES, obs[-len(SCALE_FREE_NAMES) :], strict=True))
    u = env.unwrapped
    assert f["budget_left"] == pytest.approx(1 - u.evaluations / 300, abs=1e-6)
    np.testing.assert_allclose(
        [f["viol_collision"], f["viol_clearance"], f["viol_curvature"], f["viol_threat"]],
        np.clip(u.current.cost.normalized[:4], 0.0, 1.0),  # the search model's may pass 1
        atol=1e-6,
    )
    t = s.terrain
    xs = [s.source[0], s.destination[0]]
    ys = [s.source[1], s.destination[1]]
    pad = (
        0.1 * s.straight_length_xy
        if hasattr(s, "straight_length_xy")
        else 0.1 * float(np.hypot(xs[1] - xs[0], ys[1] - ys[0]))
    )
    jj, ii = np.meshgrid(np.arange(t.ny), np.arange(t.nx), indexing="ij")
    inside = (
        (ii * t.cell_size >= min(xs) - pad - t.cell_size)
        & (ii * t.cell_size <= max(xs) + pad)
        & (jj * t.cell_size >= min(ys) - pad - t.cell_size)
        & (jj * t.cell_size <= max(ys) + pad)
    )
    naive = float(t.heights[inside].max() - t.heights[inside].min())
    assert corridor_relief(s) <= naive + 1e-9  # the corridor's nodes are a subset
    w = s.d_max - s.d_min
    assert f["band_over_relief"] == pytest.approx(w / (w + corridor_relief(s)), abs=1e-6)
    for _ in range(5):
        obs, *_ = env.step(env.action_space.sample())
        assert env.observation_space.contains(obs)
    assert scale_free_features(env).dtype == np.float32


def test_a_non_flat_observation_is_refused():
    import gymnasium as gym

    class Odd(gym.Env):
        observation_space = gym.spaces.Discrete(3)
        action_space = gym.spaces.Discrete(2)

    with pytest.raises(ValueError, match="env"):
        ScaleFreeObservation(Odd())
