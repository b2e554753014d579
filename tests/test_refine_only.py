"""Issue 24: ``heuristic_moves=False``, the refine-only move component of ``UAVPathWide-v0``.

The reference is the full env: the same seed and the same refine-family
moves, passed by their env indices there, must give the same episode bit for
bit (observations, rewards, costs), since the option only narrows what the
agent can choose.
"""

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from agents.episode import run_episode
from agents.refine import RefineOnly
from experiments.runs.train_config import TrainConfig, WideConfig, env_kwargs
from uavpath_env.envs.wide_env import AIMED, REFINE, UAVPathWideEnv


def _family(env: UAVPathWideEnv) -> list[int]:
    """The full env's move indices of the refine family, in the option's order."""
    return [
        REFINE,
        *([AIMED] if env.aimed_refine else []),
        *([env.restart_index] if env.restart_move else []),
    ]


@pytest.mark.parametrize(
    "opts, nvec",
    [
        ({}, [1, 4, 4]),
        ({"sigma_control": True}, [1, 4, 4, 3]),
        ({"restart_move": True, "sigma_control": True}, [2, 4, 4, 3]),
        ({"aimed_refine": True, "restart_move": True}, [3, 4, 4]),
        (
            {"restart_move": True, "acceptance_control": False, "intensity_control": False},
            [2, 1, 1],
        ),
    ],
)
def test_spaces_masks_and_check_env(opts, nvec):
    env = UAVPathWideEnv("C-rough", budget=200, start="line", heuristic_moves=False, **opts)
    assert env.action_space.nvec.tolist() == nvec
    full = UAVPathWideEnv("C-rough", budget=200, start="line", **opts)
    assert list(env.moves) == _family(full)
    assert list(full.moves) == list(range(int(full.action_space.nvec[0])))
    env.reset(seed=3)
    full.reset(seed=3)
    m, fm = env.action_masks(), full.action_masks()
    assert m.shape == (sum(nvec),)
    assert m[: nvec[0]].tolist() == fm[_family(full)].tolist()
    assert m[nvec[0] :].tolist() == fm[int(full.nvec[0]) :].tolist()
    check_env(env, skip_render_check=True)


@pytest.mark.parametrize("restart", [False, True])
def test_same_episode_as_the_full_env_with_the_same_moves(restart):
    """Random refine-family actions: refine-only and full env agree bit for bit."""
    kw = dict(budget=1500, start="line", sigma_control=True, restart_move=restart)
    env = UAVPathWideEnv("stream", heuristic_moves=False, **kw)
    full = UAVPathWideEnv("stream", **kw)
    family = _family(full)
    rng = np.random.default_rng(7)
    o1, _ = env.reset(seed=21)
    o2, _ = full.reset(seed=21)
    assert np.array_equal(o1, o2)
    ops = set()
    for _ in range(400):
        a = [int(rng.integers(n)) for n in env.action_space.nvec]
        b = [family[a[0]], *a[1:]]
        o1, r1, _, t1, i1 = env.step(a)
        o2, r2, _, t2, i2 = full.step(b)
        assert np.array_equal(o1, o2) and r1 == r2 and t1 == t2
        assert tuple(i1["action"]) == tuple(a) and tuple(i2["action"]) == tuple(b)
        assert i1["op"] == i2["op"] and i1["cost"] == i2["cost"]
        ops.add(i1["op"])
        if t1:
            break
    assert t1, "the episode should reach its budget"
    assert env.best.cost.total == full.best.cost.total
    assert ("refine-restart" in ops) == restart and "refine" in ops


def test_a_constant_refine_is_the_refine_baseline_episode():
    """(0, IE, k=1) on the refine-only env is REFINE's action (12, IE, k=1) on the full env."""
    env = UAVPathWideEnv("C-rough", budget=400, start="line", heuristic_moves=False)
    full = UAVPathWideEnv("C-rough", budget=400, start="line")
    env.reset(seed=5)
    full.reset(seed=5)
    done = False
    while not done:
        _, _, _, done, _ = env.step([0, 0, 0])
        full.step([REFINE, 0, 0])
    assert env.trace == full.trace and env.evaluations == full.evaluations == 400


def test_bad_options_and_actions_name_the_field():
    with pytest.raises(ValueError, match="heuristic_moves"):
        UAVPathWideEnv(heuristic_moves=False, refine=False)
    with pytest.raises(ValueError, match="heuristic_moves"):
        UAVPathWideEnv(heuristic_moves=False, greedy_move=True)
    with pytest.raises(ValueError, match="heuristic_moves"):
        UAVPathWideEnv(heuristic_moves="no")
    env = UAVPathWideEnv("C-rough", budget=100, heuristic_moves=False)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action must be 3 integers"):
        env.step([REFINE, 0, 0])  # the env index, not the position in the family


def test_wide_config_carries_and_checks_heuristic_moves():
    cfg = TrainConfig(env="UAVPathWide-v0", wide=WideConfig(heuristic_moves=False))
    assert env_kwargs(cfg)["heuristic_moves"] is False
    assert env_kwargs(TrainConfig(env="UAVPathWide-v0"))["heuristic_moves"] is True
    with pytest.raises(ValueError, match="wide.heuristic_moves"):
        WideConfig(heuristic_moves=0)
    with pytest.raises(ValueError, match="wide.heuristic_moves"):
        WideConfig(heuristic_moves=False, refine=False)
    with pytest.raises(ValueError, match="wide.heuristic_moves"):
        WideConfig(heuristic_moves=False, greedy_move=True)


class _RandomRefineFamily(RefineOnly):
    """Random (position, level, k, factor) on the refine-only env: what a trained policy sends."""

    def make_env(self, scenario, **kwargs):
        return UAVPathWideEnv(
            scenario,
            start="line",
            heuristic_moves=False,
            sigma_control=True,
            restart_move=True,
            **kwargs,
        )

    def predict(self, observation=None, state=None, episode_start=None, deterministic=False):
        a = np.array([self.rng.integers(n) for n in self.env.action_space.nvec], dtype=np.int64)
        self.sent.append(a)
        return a, None


def test_an_episode_records_the_actions_as_sent():
    """run_episode records the refine-only env's actions (flat MultiDiscrete index) as sent."""
    agent = _RandomRefineFamily()
    agent.sent = []
    res = run_episode(agent, "C-rough", 3, budget=300, record_actions=True)
    nvec = (2, 4, 4, 3)
    assert len(res.actions) == len(agent.sent) > 0
    assert list(res.actions) == [int(np.ravel_multi_index(a, nvec)) for a in agent.sent]
