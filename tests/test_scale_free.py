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
    (x0, y0), (x1, y1) = s.source[:2], s.destination[:2]
    pad = 0.1 * float(np.hypot(x1 - x0, y1 - y0))
    # the nodes whose index lies in the padded box, clamped to the grid (by loops)
    hs = []
    for j in range(t.ny):
        for i in range(t.nx):
            ii = [
                min(max(int(v / t.cell_size), 0), t.nx - 1)
                for v in (min(x0, x1) - pad, max(x0, x1) + pad)
            ]
            jj = [
                min(max(int(v / t.cell_size), 0), t.ny - 1)
                for v in (min(y0, y1) - pad, max(y0, y1) + pad)
            ]
            if ii[0] <= i <= ii[1] and jj[0] <= j <= jj[1]:
                hs.append(t.heights[j, i])
    naive = max(hs) - min(hs)
    assert naive > 0 and corridor_relief(s) == pytest.approx(naive)
    w = s.d_max - s.d_min
    assert f["band_over_relief"] == pytest.approx(w / (w + naive), abs=1e-6)
    env.action_space.seed(0)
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
