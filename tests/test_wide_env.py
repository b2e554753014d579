"""UAVPathWide-v0 (issue 12): the widened action set, the instance stream, new_best."""

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import uavpath_env as ue
from uavpath_env.envs.env import UAVPathEnv
from uavpath_env.envs.observation import OBS_SIZE
from uavpath_env.envs.wide_env import (
    ACCEPT_LEVELS,
    EXTRA_OBS_NAMES,
    INTENSITIES,
    REFINE,
    UAVPathWideEnv,
)
from uavpath_env.model.generators import INSTANCE_SIZES, random_instance
from uavpath_env.search.heuristics import N_HEURISTICS, propose_evaluate

LEVERS = [
    {},
    {"refine": False},
    {"acceptance_control": False, "acceptance": "AM"},
    {"intensity_control": False},
    {"extra_obs": False},
    {"start": "line"},
]


@pytest.mark.parametrize("opts", LEVERS, ids=lambda o: ",".join(o) or "full")
def test_both_check_envs_pass(opts):
    check_env(UAVPathWideEnv(budget=200, **opts), skip_render_check=True)
    sb3_check_env(UAVPathWideEnv(budget=200, **opts), warn=False)


def test_registered_and_spaces():
    env = gym.make("UAVPathWide-v0", budget=100)
    assert env.spec.max_episode_steps == 1000
    assert env.action_space.nvec.tolist() == [13, 4, 4]
    assert env.observation_space.shape == (OBS_SIZE + len(EXTRA_OBS_NAMES),)
    narrow = UAVPathWideEnv(refine=False, acceptance_control=False, intensity_control=False)
    assert narrow.action_space.nvec.tolist() == [12, 1, 1]
    assert UAVPathWideEnv(extra_obs=False).observation_space.shape == (OBS_SIZE,)


def _episode(env, seed, rng_seed, interfere=False):
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(rng_seed)
    out = [obs]
    while True:
        if interfere:
            np.random.seed(123)  # noqa: NPY002 - the env must not depend on the global state
            np.random.random(7)  # noqa: NPY002
        obs, r, term, trunc, info = env.step(_draw(env, rng))
        assert env.observation_space.contains(obs), obs
        out.append(obs)
        if trunc:
            return np.array(out), np.array(env.trace), env.best_control_points


def _draw(env, rng):
    return np.array([rng.integers(n) for n in env.action_space.nvec])


def test_same_seed_same_episode_independent_of_global_numpy_state():
    a = _episode(UAVPathWideEnv("C-rough", budget=400), 3, 9)
    b = _episode(UAVPathWideEnv("C-rough", budget=400), 3, 9, interfere=True)
    for x, y in zip(a, b, strict=True):
        assert np.array_equal(x, y)
    c = _episode(UAVPathWideEnv("C-rough", budget=400), 4, 9)
    assert not np.array_equal(a[1], c[1])


@pytest.mark.parametrize("start", ["random", "line"])
def test_budget_trace_and_best_are_exact(start):
    env = UAVPathWideEnv("A-smooth", budget=333, start=start)
    env.reset(seed=1)
    rng = np.random.default_rng(2)
    while True:
        before = env.evaluations
        _, _, _, trunc, info = env.step(_draw(env, rng))
        assert env.evaluations - before == info["step_evaluations"]
        assert env.evaluations <= 333
        assert len(env.trace) == env.evaluations
        if trunc:
            break
    assert env.evaluations == 333
    tr = np.array(env.trace)
    assert (np.diff(tr) <= 0).all() and tr[-1] == env.best_cost == tr.min()
    cm = ue.search_model(env.scenario)  # the episode's costs keep the search margins
    assert cm.evaluate(env.best_control_points).total == env.best_cost
    assert cm.evaluate(env.current.points).total == env.current_cost


def test_line_start_is_the_straight_line():
    from uavpath_env.search.pathbox import PathBox

    env = UAVPathWideEnv("B-smooth", start="line")
    env.reset(seed=0)
    s = env.scenario
    want = PathBox(s, env.current.n).start("terrain")
    assert np.array_equal(env.current.points, want)


@pytest.mark.parametrize("k_index", range(len(INTENSITIES)))
def test_intensity_is_the_best_of_k_candidates(k_index):
    """The step's candidate is the minimum over k applications (naive re-run on a copy)."""
    env = UAVPathWideEnv("D-rough", budget=10_000)
    env.reset(seed=5)
    for _ in range(3):  # move away from the initial path first
        env.step([0, 3, 0])
    k = INTENSITIES[k_index]
    cur = env.current
    rng = env.np_random.__class__(env.np_random.bit_generator.__class__())
    rng.bit_generator.state = env.np_random.bit_generator.state
    totals = []
    for _ in range(k):
        op, pts, res, pen = propose_evaluate(4, cur, env.context, rng)
        totals.append(float(res[12]))
    _, _, _, _, info = env.step([4, 3, k_index])  # K5, accept all: the candidate becomes current
    assert info["step_evaluations"] == k
    assert env.current_cost == min(totals)


def test_acceptance_levels():
    env = UAVPathWideEnv("A-smooth", budget=600)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    while True:  # IE: the current path never gets worse
        prev = env.current_cost
        _, _, _, trunc, info = env.step([int(rng.integers(13)), 0, 0])
        assert env.current_cost <= prev
        if info["acted"]:
            assert info["accepted"] == (info["delta"] <= 0)
        if trunc:
            break
    env.reset(seed=0)
    for _ in range(50):  # AM: every candidate is taken
        _, _, _, _, info = env.step([int(rng.integers(12)), 3, 0])
        assert info["accepted"] == info["acted"]
    env.reset(seed=0)
    worse = []
    for _ in range(300):  # SA-high accepts some worse candidates, not all
        _, _, _, _, info = env.step([int(rng.integers(12)), 2, 0])
        if info["acted"] and info["delta"] > 0:
            worse.append(info["accepted"])
    assert 0 < sum(worse) < len(worse)


def test_fixed_acceptance_when_the_lever_is_off():
    env = UAVPathWideEnv("A-smooth", acceptance_control=False, acceptance="AM", budget=200)
    env.reset(seed=0)
    for _ in range(30):
        _, _, _, _, info = env.step([6, 0, 0])
        assert info["accepted"] == info["acted"]
        assert info["acceptance_level"] == "AM"


def test_refine_keeps_its_strategy_until_another_move_changes_the_path():
    env = UAVPathWideEnv("C-rough", budget=5000)
    env.reset(seed=2)
    env.step([REFINE, 0, 0])
    es = env._es
    assert es is not None
    for _ in range(5):
        _, _, _, _, info = env.step([REFINE, 0, 1])
        assert info["op"] == "refine" and info["step_evaluations"] == 2 * 8
        assert env._es is es
    # an accepted heuristic move: the next refine restarts from the new path
    while True:
        _, _, _, _, info = env.step([6, 3, 0])
        if info["accepted"]:
            break
    moved = env.current.points
    env.step([REFINE, 0, 0])
    assert env._es is not es
    assert np.allclose(env._es_box.decode(env._es.x0), moved)


def test_refine_improves_a_random_path():
    env = UAVPathWideEnv("B-smooth", budget=800)
    env.reset(seed=0)
    first = env.current_cost
    while True:
        _, _, _, trunc, _ = env.step([REFINE, 0, 3])
        if trunc:
            break
    assert env.best_cost < 0.7 * first


@pytest.mark.parametrize(
    "bad", [[13, 0, 0], [0, 4, 0], [0, 0, 4], [0, 0], 3, [0.5, 0, 0], "K1", [-1, 0, 0]]
)
def test_bad_actions_raise_value_error(bad):
    env = UAVPathWideEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action"):
        env.step(bad)


def test_no_lookahead_and_block_masks():
    env = UAVPathWideEnv()
    env.reset(seed=0)
    with pytest.raises(RuntimeError, match="lookahead"):
        env.lookahead()
    m = env.action_masks()
    assert m.shape == (13 + 4 + 4,) and m[REFINE] and m[13:].all()
    assert np.array_equal(m[:N_HEURISTICS], UAVPathEnv.action_masks(env))


@pytest.mark.parametrize("bad", [{"refine": "yes"}, {"start": "straight"}, {"extra_obs": 1}])
def test_bad_options_raise_value_error_naming_them(bad):
    with pytest.raises(ValueError, match=next(iter(bad))):
        UAVPathWideEnv(**bad)


def test_extra_observation_entries():
    env = UAVPathWideEnv("A-smooth", budget=500)
    obs, _ = env.reset(seed=0)
    x = dict(zip(EXTRA_OBS_NAMES, obs[OBS_SIZE:], strict=True))
    assert x["last_refine"] == 0 and x["refine_sigma"] == 0
    obs, *_ = env.step([REFINE, 2, 1])
    x = dict(zip(EXTRA_OBS_NAMES, obs[OBS_SIZE:], strict=True))
    assert x["last_refine"] == 1 and x["last_accept_SA-high"] == 1 and x["last_k2"] == 1
    assert 0 < x["refine_sigma"] <= 1
    assert sum(x[f"last_accept_{a}"] for a in ACCEPT_LEVELS) == 1
    assert obs[OBS_SIZE - 36 : OBS_SIZE - 24].sum() == 0  # no heuristic one-hot after refine
    obs, *_ = env.step([2, 0, 0])
    assert obs[OBS_SIZE + 0] == 0


# ------------------------------------------------------------- instance stream
def test_stream_is_reproducible_and_varied():
    env = UAVPathEnv("stream", budget=10)
    names = []
    for seed in (0, 0, 1):
        _, info = env.reset(seed=seed)
        names.append(info["scenario"])
    assert names[0] == names[1] != names[2]
    env.reset(seed=7)
    seen = {env.reset()[1]["scenario"] for _ in range(6)}
    assert len(seen) == 6
    with pytest.raises(ValueError, match="stream"):
        env.reset(options={"scenario_id": 0})


def test_random_instance_draws_in_its_ranges_and_passes_endpoint_tests():
    kinds, shapes, sizes, threats = set(), set(), set(), set()
    for seed in range(24):
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # an endpoint failing its own tests would warn
            s = random_instance(np.random.default_rng(seed))
        kinds.add(s.name.split("-")[1])
        sizes.add(s.terrain.shape[0])
        threats.add(len(s.threats))
        shapes.update(t.shape for t in s.threats)
        assert 3.0 <= s.d_min <= 8.0 and 25.0 <= s.d_max - s.d_min <= 45.0
        a = random_instance(np.random.default_rng(seed))
        assert a.name == s.name and np.array_equal(a.source, s.source)
    assert kinds == {"smooth", "rough"} and sizes == set(INSTANCE_SIZES)
    assert threats <= {1, 2, 3} and len(threats) >= 2 and shapes == {"sphere", "cylinder"}


def test_new_best_reward_counts_new_bests():
    env = UAVPathWideEnv("A-smooth", reward="new_best", budget=300)
    env.reset(seed=0)
    rng = np.random.default_rng(1)
    total, news = 0.0, 0
    while True:
        prev = env.best_cost
        _, r, _, trunc, _ = env.step(_draw(env, rng))
        total += r
        news += env.best_cost < prev
        if trunc:
            break
    assert news > 0 and total == 5.0 * news
