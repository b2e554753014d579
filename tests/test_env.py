"""The ``UAVPath-v0`` Gymnasium environment (SPEC §8).

Checkers without warnings, exact repeatability by seed, rewards tied to the
best cost, the acceptance criteria, the evaluation budget and lookahead,
scenario selection and input validation.  Rollouts are small.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import uavpath_env as ue
from uavpath_env.envs.env import ACCEPTANCE, OBS_NAMES, REWARDS, UAVPathEnv
from uavpath_env.search.heuristics import N_HEURISTICS, can_act

BENCH_FILE = ue.data_path("scenarios", "benchmark.yaml")
STEP_KEYS = {
    "action",
    "acted",
    "op",
    "accepted",
    "improved",
    "delta",
    "cost",
    "best_cost",
    "evaluations",
    "step_evaluations",
    "feasible",
    "raw",
    "normalized",
    "n_control_points",
}
RESET_KEYS = {
    "cost",
    "best_cost",
    "evaluations",
    "feasible",
    "raw",
    "normalized",
    "n_control_points",
    "scenario",
}

VARIANTS = {
    "default": {},
    "AM": {"acceptance": "AM"},
    "OI": {"acceptance": "OI"},
    "IE": {"acceptance": "IE"},
    "set-file": {"scenario": str(BENCH_FILE)},
    "set-path": {"scenario": BENCH_FILE},
    "random": {"scenario": "random"},
    "budget": {"budget": 40},
    "log_best": {"reward": "log_best", "n_control_points": 4},
    "current_improvement": {"reward": "current_improvement", "acceptance": "AM"},
    "rgb_array": {"render_mode": "rgb_array"},
}


def rollout(env: gym.Env, seed: int, steps: int, action_seed: int | None = None):
    """Seeded reset, then random actions from a seeded generator."""
    rng = np.random.default_rng(seed if action_seed is None else action_seed)
    obs, info = env.reset(seed=seed)
    out = {
        "obs": [obs],
        "rew": [],
        "cost": [info["cost"]],
        "best": [info["best_cost"]],
        "acts": [],
        "n": [info["n_control_points"]],
    }
    for _ in range(steps):
        a = int(rng.integers(N_HEURISTICS))
        obs, r, term, trunc, info = env.step(a)
        out["obs"].append(obs)
        out["rew"].append(r)
        out["cost"].append(info["cost"])
        out["best"].append(info["best_cost"])
        out["acts"].append(a)
        out["n"].append(info["n_control_points"])
        if term or trunc:
            break
    return out


# ----------------------------------------------------------------------------
# checkers, registration, rendering
# ----------------------------------------------------------------------------


@pytest.mark.parametrize("kwargs", VARIANTS.values(), ids=VARIANTS.keys())
def test_gymnasium_check_env_without_warnings(kwargs):
    env = gym.make("UAVPath-v0", **kwargs)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gym_check_env(env.unwrapped)


@pytest.mark.parametrize("kwargs", VARIANTS.values(), ids=VARIANTS.keys())
def test_sb3_check_env_without_warnings(kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_check_env(UAVPathEnv(**kwargs), warn=True)


@pytest.mark.slow  # a long end-to-end check: make test-slow
def test_check_env_round_robin():
    env = gym.make(
        "UAVPath-v0", scenario=ue.benchmark_scenarios(), scenario_selection="round_robin"
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        gym_check_env(env.unwrapped)


def test_registered_after_import():
    assert "UAVPath-v0" in gym.registry
    env = gym.make("UAVPath-v0")
    assert env.spec.max_episode_steps == 1000
    assert isinstance(env.unwrapped, UAVPathEnv)
    assert env.action_space == gym.spaces.Discrete(12)
    obs, info = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    assert obs.shape == (len(OBS_NAMES),) and obs.dtype == np.float32
    assert RESET_KEYS <= set(info)
    assert np.isfinite(env.observation_space.low).all()
    assert np.isfinite(env.observation_space.high).all()


def test_render_rgb_array():
    env = UAVPathEnv(render_mode="rgb_array")
    env.reset(seed=0)
    env.step(1)
    img = env.render()
    assert isinstance(img, np.ndarray) and img.dtype == np.uint8
    assert img.ndim == 3 and img.shape[2] == 3 and img.shape[0] > 0 and img.shape[1] > 0


# ----------------------------------------------------------------------------
# repeatability
# ----------------------------------------------------------------------------


def test_fixed_seed_rollout_repeats_exactly():
    a = rollout(gym.make("UAVPath-v0"), seed=3, steps=200)
    b = rollout(gym.make("UAVPath-v0"), seed=3, steps=200)
    assert len(a["rew"]) == len(b["rew"]) == 200
    for key in ("rew", "cost", "best", "n"):
        assert a[key] == b[key], key
    for oa, ob in zip(a["obs"], b["obs"]):
        np.testing.assert_array_equal(oa, ob)
    # same env object, reseeded: the same again
    env = gym.make("UAVPath-v0")
    rollout(env, seed=11, steps=30)
    c = rollout(env, seed=3, steps=200)
    assert c["cost"] == a["cost"] and c["rew"] == a["rew"]

    d = rollout(gym.make("UAVPath-v0"), seed=4, steps=200, action_seed=3)
    assert d["acts"] == a["acts"]
    assert d["cost"] != a["cost"]
    assert not np.array_equal(d["obs"][0], a["obs"][0])


def test_random_scenarios_repeat_by_seed():
    env = UAVPathEnv("random")
    env.reset(seed=5)
    h1, src1 = env.scenario.terrain.heights.copy(), env.scenario.source.copy()
    env.reset(seed=6)
    h2 = env.scenario.terrain.heights.copy()
    env.reset(seed=5)
    np.testing.assert_array_equal(env.scenario.terrain.heights, h1)
    np.testing.assert_array_equal(env.scenario.source, src1)
    assert h1.shape != h2.shape or not np.array_equal(h1, h2)


# ----------------------------------------------------------------------------
# rewards, observations, info, trace
# ----------------------------------------------------------------------------


@pytest.mark.parametrize("acceptance", ACCEPTANCE)
@pytest.mark.parametrize("reward", REWARDS)
def test_return_tracks_best_and_trace(acceptance, reward):
    env = UAVPathEnv(acceptance=acceptance, reward=reward, budget=120)
    rng = np.random.default_rng(1)
    obs, info = env.reset(seed=2)
    assert env.observation_space.contains(obs)
    assert RESET_KEYS <= set(info)
    initial = env.initial_cost
    assert info["cost"] == info["best_cost"] == initial
    assert env.trace == [initial] and env.evaluations == 1
    total, steps = 0.0, 0
    while True:
        obs, r, term, trunc, info = env.step(int(rng.integers(N_HEURISTICS)))
        steps += 1
        total += r
        assert env.observation_space.contains(obs), obs
        assert STEP_KEYS <= set(info)
        assert not term
        assert math.isfinite(r)
        if reward == "best_improvement":
            assert r >= 0.0
        assert len(env.trace) == env.evaluations == info["evaluations"]
        assert info["best_cost"] == env.best_cost == min(env.trace)
        assert info["cost"] == env.current_cost
        if trunc:
            break
        assert steps < 1000
    assert env.evaluations == 120
    tr = np.array(env.trace)
    assert (np.diff(tr) <= 0.0).all()
    assert tr[0] == initial and tr[-1] == env.best_cost
    best = env.best_cost
    assert best <= initial
    if reward == "best_improvement":
        assert abs(total - (1.0 - best / initial)) <= 1e-12
    elif reward == "log_best":
        assert abs(total - math.log(initial / best)) <= 1e-12
    elif reward == "new_best":  # one evaluation a step: each strict drop of the trace is a step
        assert total == 5.0 * int(np.sum(np.diff(tr) < 0.0))
    else:
        assert abs(total - (initial - env.current_cost) / initial) <= 1e-12
    # best cost and points agree with an independent evaluation (the search model's:
    # the episode's costs keep the search margins, SPEC §4)
    cm = ue.search_model(env.scenario)
    assert cm.evaluate(env.best_control_points).total == best
    assert cm.evaluate(env.current.points).total == env.current_cost


def test_observation_entries():
    env = UAVPathEnv(acceptance="IE", budget=60)
    obs, _ = env.reset(seed=0)
    rng = np.random.default_rng(0)
    idx = {name: i for i, name in enumerate(OBS_NAMES)}
    while True:
        a = int(rng.integers(N_HEURISTICS))
        obs, _, _, trunc, info = env.step(a)
        # terms 1, 2, 4 may exceed 1 in feasibility_first (over M0); the observation clips at 1
        want = np.minimum(info["normalized"], 1.0)
        np.testing.assert_allclose(obs[0:6], want, rtol=1e-6, atol=1e-7)
        onehot = obs[idx["last_K1"] : idx["last_K1"] + 12]
        assert onehot.sum() == 1.0 and onehot[a] == 1.0
        assert obs[idx["accepted"]] == float(info["accepted"])
        assert obs[idx["feasible"]] == float(info["feasible"])
        assert obs[idx["budget_used"]] == np.float32(env.evaluations / 60)
        assert obs[idx["best_rel"]] == np.float32(env.best_cost / env.initial_cost)
        if trunc:
            break


def reference_observation(env: UAVPathEnv, stats: dict, info: dict | None) -> np.ndarray:
    """The documented observation table, computed naively from the env's public state.

    ``stats`` carries the test's own per-heuristic EMAs and stall count,
    updated here from the step ``info`` (``None`` at reset).
    """
    if info is None:
        stats.update(succ=np.zeros(12), gain=np.zeros(12), stall=0, best=env.best_cost)
        last, delta, accepted = -1, 0.0, False
        improved_best = False
    else:
        last, delta, accepted = info["action"], info["delta"], info["accepted"]
        improved_best = env.best_cost < stats["best"]
        stats["stall"] = 0 if improved_best else stats["stall"] + 1
        stats["best"] = env.best_cost
        if info["acted"]:
            a = last
            stats["succ"][a] += 0.1 * (float(info["improved"]) - stats["succ"][a])
            stats["gain"][a] += 0.1 * (-delta / env.initial_cost - stats["gain"][a])
    scale = env.initial_cost
    vscale = float(np.sum(env.scenario.weights[:4]))
    cur, best = env.current.cost, env.best.cost
    if env.budget is not None:
        used = env.evaluations / env.budget
    else:
        used = env.steps / env.max_steps
    onehot = [1.0 if h == last else 0.0 for h in range(12)]
    vals = [
        *(min(v, 1.0) for v in cur.normalized),
        *(min(v, 1.0) for v in best.normalized),
        min(cur.total / scale, 2.0),
        min(best.total / scale, 1.0),
        min(max(delta / scale, -1.0), 1.0),
        float(accepted),
        float(improved_best),
        min(math.log1p(stats["stall"]) / math.log1p(1000.0), 1.0),
        min(used, 1.0),
        min(env.current.n / env.context.n_cap, 1.0),
        float(cur.feasible),
        min(cur.violation / vscale, 1.0),
        min(best.violation / vscale, 1.0),
        float(best.feasible),
        *onehot,
        *stats["succ"],
        *np.clip(stats["gain"], -1.0, 1.0),
    ]
    assert len(vals) == len(OBS_NAMES)
    return np.array(vals, dtype=np.float32)


@pytest.mark.parametrize("acceptance", ACCEPTANCE)
@pytest.mark.parametrize("budget", [150, None])
def test_observation_matches_the_documented_table(acceptance, budget):
    """Every entry of every observation against a naive recomputation (bit for bit)."""
    if budget is None:
        env = gym.make(
            "UAVPath-v0",
            scenario=str(BENCH_FILE),
            acceptance=acceptance,
            max_episode_steps=150,
            max_steps=150,
        ).unwrapped
        assert env.max_steps == 150
    else:
        env = UAVPathEnv(BENCH_FILE, acceptance=acceptance, budget=budget)
    stats: dict = {}
    rng = np.random.default_rng(3)
    for episode in range(2):
        obs, _ = env.reset(seed=episode)
        np.testing.assert_array_equal(obs, reference_observation(env, stats, None))
        for t in range(150):
            if t % 17 == 3:
                env.lookahead()  # several evaluations in one step
            obs, _, _, trunc, info = env.step(int(rng.integers(N_HEURISTICS)))
            np.testing.assert_array_equal(obs, reference_observation(env, stats, info))
            if trunc:
                break


# ----------------------------------------------------------------------------
# acceptance
# ----------------------------------------------------------------------------


@pytest.mark.parametrize("acceptance", ACCEPTANCE)
def test_acceptance_criteria(acceptance):
    counts = {"accepted": 0, "rejected": 0, "not_acted": 0}
    for seed in range(3):
        env = UAVPathEnv(ue.benchmark_scenarios(), acceptance=acceptance, n_control_points=3)
        env.reset(seed=seed)
        rng = np.random.default_rng(seed)
        for _ in range(80):
            prev_cost = env.current_cost
            prev_pts = env.current.points.copy()
            prev_evals = env.evaluations
            _, _, _, _, info = env.step(int(rng.integers(N_HEURISTICS)))
            acted, acc, delta = info["acted"], info["accepted"], info["delta"]
            if acceptance == "OI":
                assert acc == (acted and delta < 0.0)
            elif acceptance == "IE":
                assert acc == (acted and delta <= 0.0)
            else:
                assert acc == acted
            assert info["improved"] == (acted and delta < 0.0)
            if not acted:
                counts["not_acted"] += 1
                assert delta == 0.0 and info["step_evaluations"] == 0
                assert env.evaluations == prev_evals
            else:
                assert info["step_evaluations"] == 1 and env.evaluations == prev_evals + 1
            if acc:
                counts["accepted"] += 1
                assert abs(info["cost"] - (prev_cost + delta)) <= 1e-12
            else:
                counts["rejected"] += 1
                assert info["cost"] == prev_cost == env.current_cost
                np.testing.assert_array_equal(env.current.points, prev_pts)
    assert counts["accepted"] > 0 and counts["rejected"] > 0
    if acceptance != "AM":
        assert counts["rejected"] > counts["not_acted"]


@pytest.mark.parametrize("acceptance", ACCEPTANCE)
def test_acceptance_on_a_plateau(acceptance):
    """Flat ground, collision weight only: every path costs 0, so delta == 0 each step.

    IE accepts every acting move, OI none, AM every acting move.
    """
    flat = ue.Terrain(np.zeros((16, 16)))
    s = ue.Scenario(
        terrain=flat,
        source=(1.0, 1.0, 10.0),
        destination=(14.0, 14.0, 10.0),
        weights=(1.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        name="plateau",
    )
    env = UAVPathEnv(s, acceptance=acceptance, n_control_points=4)
    env.reset(seed=0)
    assert env.initial_cost == 0.0
    rng = np.random.default_rng(0)
    n_acted = 0
    for _ in range(40):
        pts = env.current.points
        _, r, _, _, info = env.step(int(rng.integers(N_HEURISTICS)))
        assert info["delta"] == 0.0 and r == 0.0
        n_acted += info["acted"]
        assert info["accepted"] == (info["acted"] and acceptance != "OI")
        if not info["accepted"]:
            assert env.current.points is pts
    assert n_acted > 20


# ----------------------------------------------------------------------------
# budget and lookahead
# ----------------------------------------------------------------------------


@pytest.mark.parametrize("budget", [1, 2, 25])
def test_budget_truncation(budget):
    env = UAVPathEnv(budget=budget, acceptance="AM")
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(3 * budget + 5):
        obs, _, term, trunc, info = env.step(int(rng.integers(N_HEURISTICS)))
        assert not term
        assert info["evaluations"] == env.evaluations <= budget
        assert trunc == (env.evaluations >= budget)
        assert obs[OBS_NAMES.index("budget_used")] == np.float32(env.evaluations / budget)
        if trunc:
            break
    assert trunc and env.evaluations == budget
    # after the budget is spent a step changes nothing and costs nothing
    before = env.current_cost
    _, r, term, trunc, info = env.step(1)
    assert trunc and not term and r == 0.0 and not info["acted"]
    assert env.evaluations == budget and env.current_cost == before


def test_lookahead_then_step_argmin():
    env = UAVPathEnv(acceptance="IE", budget=500)
    env.reset(seed=1)
    cm = ue.search_model(env.scenario)
    accepted = 0
    for _ in range(15):
        masks = env.action_masks()
        ev0 = env.evaluations
        vals = env.lookahead()
        assert vals.shape == (12,) and vals.dtype == np.float64
        assert env.evaluations - ev0 == int(masks.sum())
        assert np.isinf(vals[~masks]).all() and np.isfinite(vals[masks]).all()
        # a second look costs nothing and sees the same candidates
        np.testing.assert_array_equal(env.lookahead(), vals)
        np.testing.assert_array_equal(env.lookahead([3, 0]), vals[[3, 0]])
        assert env.evaluations - ev0 == int(masks.sum())
        a = int(np.argmin(vals))
        prev = env.current_cost
        _, _, _, _, info = env.step(a)
        assert env.evaluations - ev0 == int(masks.sum())
        assert info["step_evaluations"] == int(masks.sum())
        assert len(env.trace) == env.evaluations
        assert info["accepted"] == (vals[a] <= prev)
        if info["accepted"]:
            accepted += 1
            assert info["cost"] == vals[a]
            # the current path is that very candidate, not a fresh draw
            assert cm.evaluate(env.current.points).total == vals[a]
        else:
            assert info["cost"] == prev
    assert accepted > 0
    assert env.best_cost == min(env.trace)


def test_lookahead_skips_heuristics_that_cannot_act():
    env = UAVPathEnv(n_control_points=2, budget=100)
    env.reset(seed=4)
    masks = env.action_masks()
    assert masks.sum() == 8
    vals = env.lookahead()
    assert env.evaluations == 1 + 8
    assert np.isinf(vals[[0, 2, 6, 8]]).all() and np.isfinite(vals[masks]).all()
    cur = env.current
    _, _, _, _, info = env.step(0)  # looked ahead, cannot act
    assert not info["acted"] and env.current is cur
    assert info["step_evaluations"] == 8 and env.evaluations == 9 == len(env.trace)


def test_lookahead_respects_budget():
    env = UAVPathEnv(budget=6, n_control_points=5)
    env.reset(seed=0)
    masks = env.action_masks()
    assert masks.all()
    vals = env.lookahead()
    assert env.evaluations == 6
    assert np.isfinite(vals[:5]).all() and np.isinf(vals[5:]).all()
    # a step on a not-evaluated action: nothing left, no evaluation
    _, _, term, trunc, info = env.step(11)
    assert trunc and not term and not info["acted"] and env.evaluations == 6
    env.reset(seed=0)
    vals = env.lookahead()
    _, _, _, trunc, info = env.step(int(np.argmin(vals)))
    assert trunc and info["acted"] and env.evaluations == 6
    assert np.isinf(env.lookahead()).all() and env.evaluations == 6


def test_lookahead_before_reset_raises():
    with pytest.raises(RuntimeError):
        UAVPathEnv().lookahead()
    with pytest.raises(RuntimeError):
        UAVPathEnv().step(0)


# ----------------------------------------------------------------------------
# action masks
# ----------------------------------------------------------------------------


def test_action_masks_and_non_acting_steps():
    env = UAVPathEnv(n_control_points=2, acceptance="AM")
    _, info = env.reset(seed=0)
    assert info["n_control_points"] == 2
    m = env.action_masks()
    assert m.shape == (12,) and m.dtype == np.bool_
    # update / delete need an interior point
    expect = np.ones(12, bool)
    expect[[0, 2, 6, 8]] = False
    np.testing.assert_array_equal(m, expect)
    cur = env.current
    for a in (0, 2, 6, 8):
        ev = env.evaluations
        _, r, _, _, info = env.step(a)
        assert not info["acted"] and not info["accepted"] and info["op"] == "none"
        assert env.current is cur and env.evaluations == ev and r == 0.0
    rng = np.random.default_rng(0)
    for _ in range(60):
        m = env.action_masks()
        np.testing.assert_array_equal(
            m, [can_act(a, env.current.n, env.context) for a in range(12)]
        )
        a = int(rng.integers(12))
        _, _, _, _, info = env.step(a)
        assert info["acted"] == m[a]


# ----------------------------------------------------------------------------
# scenario selection
# ----------------------------------------------------------------------------


def test_round_robin_in_order():
    bench = ue.benchmark_scenarios()
    env = UAVPathEnv(bench, scenario_selection="round_robin")
    names = [env.reset(seed=0 if i == 0 else None)[1]["scenario"] for i in range(9)]
    assert names == [*bench.names, *bench.names, bench.names[0]]
    assert env.scenarios is bench
    # a seeded reset restarts the cycle, so the same seed gives the same episode
    assert env.reset(seed=5)[1]["scenario"] == bench.names[0]


def test_random_selection_repeats_by_seed():
    def names(seed):
        env = UAVPathEnv(BENCH_FILE)
        first = env.reset(seed=seed)[1]["scenario"]
        return [first] + [env.reset()[1]["scenario"] for _ in range(11)]

    a, b, c = names(0), names(0), names(1)
    assert a == b
    assert a != c
    assert len(set(a) | set(c)) > 1


def test_scenario_id_option():
    env = UAVPathEnv(ue.benchmark_scenarios())
    for name in ("C-rough", "A-smooth", "D-rough"):
        _, info = env.reset(seed=0, options={"scenario_id": name})
        assert info["scenario"] == name == env.scenario.name
    _, info = env.reset(seed=0, options={"scenario_id": 1})
    assert info["scenario"] == "B-smooth"
    with pytest.raises(ValueError, match="nope"):
        env.reset(options={"scenario_id": "nope"})
    with pytest.raises(ValueError):
        env.reset(options={"scenario_id": 4})
    with pytest.raises(ValueError):
        UAVPathEnv("random").reset(options={"scenario_id": "A-smooth"})


def test_single_scenario_and_sequence():
    s = ue.benchmark_scenarios()[2]
    env = UAVPathEnv(s)
    assert env.reset(seed=0)[1]["scenario"] == s.name
    assert env.scenario is s
    env = UAVPathEnv(list(ue.benchmark_scenarios())[:2], scenario_selection="round_robin")
    assert [env.reset()[1]["scenario"] for _ in range(3)] == ["A-smooth", "B-smooth", "A-smooth"]


def test_empty_scenario_set():
    with pytest.raises(ValueError):
        ue.ScenarioSet([])
    with pytest.raises(ValueError):
        UAVPathEnv([])


def test_scenario_file_from_tmp(tmp_path: Path):
    bench = ue.benchmark_scenarios()
    p = tmp_path / "two.yaml"
    ue.ScenarioSet([bench[1], bench[3]], name="two").to_file(p)
    env = UAVPathEnv(p, scenario_selection="round_robin")
    assert [env.reset()[1]["scenario"] for _ in range(2)] == ["B-smooth", "D-rough"]
    env.step(0)


# ----------------------------------------------------------------------------
# validation
# ----------------------------------------------------------------------------


@pytest.mark.parametrize("action", [12, -1, 1.5, "a", None, 100])
def test_bad_action(action):
    env = UAVPathEnv()
    env.reset(seed=0)
    ev = env.evaluations
    with pytest.raises(ValueError, match="action"):
        env.step(action)
    with pytest.raises(ValueError, match="action"):
        env.lookahead([action])
    assert env.evaluations == ev


def test_numpy_integer_actions():
    env = UAVPathEnv()
    env.reset(seed=0)
    for a in (np.int64(3), np.int32(7), np.array(1)):
        _, _, _, _, info = env.step(a)
        assert info["action"] == int(a)


@pytest.mark.parametrize(
    ("kw", "valid"),
    [
        ({"acceptance": "XX"}, ACCEPTANCE),
        ({"acceptance": "am"}, ACCEPTANCE),
        ({"reward": "best"}, REWARDS),
        ({"scenario_selection": "cyclic"}, ("random", "round_robin")),
    ],
)
def test_unknown_names(kw, valid):
    with pytest.raises(ValueError) as exc:
        UAVPathEnv(**kw)
    msg = str(exc.value)
    for v in valid:
        assert v in msg, (v, msg)
    assert str(next(iter(kw.values()))) in msg


@pytest.mark.parametrize(
    "kw",
    [
        {"budget": 0},
        {"budget": -3},
        {"budget": 2.5},
        {"budget": "10"},
        {"n_control_points": 1},
        {"n_control_points": 0},
        {"n_control_points": "five"},
        {"n_control_points": 3.0},
        {"render_mode": "human"},
        {"scenario": 42},
        {"max_steps": 0},
        {"max_steps": 1.5},
        {"max_steps": True},
    ],
)
def test_bad_constructor_arguments(kw):
    with pytest.raises(ValueError, match=next(iter(kw)).split("_")[0]):
        UAVPathEnv(**kw)


def test_budget_used_without_a_budget_counts_steps_against_max_steps():
    env = UAVPathEnv(max_steps=200)
    env.reset(seed=0)
    i = OBS_NAMES.index("budget_used")
    for t in range(1, 251):
        obs, *_ = env.step(t % N_HEURISTICS)
        assert obs[i] == np.float32(min(t / 200, 1.0))
    assert gym.make("UAVPath-v0").unwrapped.max_steps == 1000  # the registered TimeLimit


def test_docstring_table_is_the_observation_layout():
    """The table in UAVPathEnv's docstring names every entry of OBS_NAMES, with its bounds."""
    import re

    from uavpath_env.envs.observation import OBS_HIGH, OBS_LOW, OBS_SIZE

    rows = re.findall(
        r"^\s+(\d+)(?:–(\d+))?\s+(\S+)\s+(-?\d+)\s+(-?\d+)\s", UAVPathEnv.__doc__, re.M
    )
    covered = []
    for a, b, name, lo, hi in rows:
        idx = range(int(a), int(b or a) + 1)
        covered += list(idx)
        for i in idx:
            assert float(OBS_LOW[i]) == float(lo) and float(OBS_HIGH[i]) == float(hi), name
        first = OBS_NAMES[int(a)]
        assert first.startswith(name.split("..")[0].rstrip("0123456789_")[:6]), (name, first)
    assert covered == list(range(OBS_SIZE)) == list(range(len(OBS_NAMES)))


def test_render_html_is_a_self_contained_3d_page():
    env = UAVPathEnv(render_mode="html", budget=50)
    env.reset(seed=0)
    for a in range(6):
        env.step(a)
    page = env.render()
    assert isinstance(page, str) and "<html>" in page[:100].lower()
    assert "plotly" in page and env.scenario.name in page
    assert '"name":"current: path"' in page and '"name":"best: path"' in page
    with pytest.raises(ValueError, match="render_mode"):
        UAVPathEnv(render_mode="human")
