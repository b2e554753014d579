"""Simulated-annealing acceptance ``SA`` and the ``classic+`` agents (issue 12, item 1a)."""

from __future__ import annotations

import copy
import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env

import uavpath_env as ue
from agents import (
    ACCEPTANCE,
    CLASSIC_AGENTS,
    CLASSIC_PLUS_AGENTS,
    SELECTOR_NAMES,
    make_agent,
    run_agent,
)
from agents.registry import expand_agents
from experiments.runs.jobs import RESULT_COLUMNS, run_job
from uavpath_env.envs.env import UAVPathEnv
from uavpath_env.search import acceptance


def _last_draw(gen: np.random.Generator) -> float:
    """The value of the generator's last ``random()`` (PCG64 stepped back by one)."""
    g = copy.deepcopy(gen)
    g.bit_generator.advance(-1)
    return float(g.random())


def _naive_t(t0: float, p: float) -> float:
    w = acceptance.SA_WARMUP
    x = min(1.0, max(0.0, (p - w) / (1.0 - w)))
    return t0 * acceptance.SA_END_RATIO**x


@pytest.mark.parametrize("scenario,seed", [("A-smooth", 1), ("D-rough", 4)])
def test_sa_matches_a_naive_reference(scenario, seed):
    budget = 400
    env = UAVPathEnv(scenario, acceptance="SA", budget=budget)
    env.reset(seed=seed)
    acts = np.random.default_rng(99).integers(0, 12, size=5 * budget)
    warm_deltas: list[float] = []
    t0: float | None = None
    n_prob = n_acc = n_rej = 0
    for a in acts:
        _, _, _, trunc, info = env.step(int(a))
        if info["acted"]:
            d = info["delta"]
            p = info["evaluations"] / budget
            warm = p <= acceptance.SA_WARMUP or (
                len(warm_deltas) < acceptance.SA_MIN_WORSE and p <= acceptance.SA_WARMUP_MAX
            )
            if d <= 0.0:
                assert info["accepted"]
            elif t0 is None and warm:
                warm_deltas.append(d)
                assert info["accepted"]
            else:
                if t0 is None:
                    t0 = (sum(warm_deltas) / len(warm_deltas)) / math.log(2.0)
                t = _naive_t(t0, p)
                u = _last_draw(env.np_random)
                prob = math.exp(-d / t) if t > 0 else 0.0
                assert info["accepted"] == (u < prob), (p, d, t, u)
                n_prob += 1
                n_acc += info["accepted"]
                n_rej += not info["accepted"]
        if trunc:
            break
    assert t0 is not None and t0 == pytest.approx(env._sa_t0, rel=0, abs=0)
    assert len(warm_deltas) >= 1
    # the probabilistic branch was exercised both ways
    assert n_prob > 20 and n_acc > 0 and n_rej > 0


def test_sa_one_draw_per_worsening_candidate():
    """Exactly one generator draw per worsening candidate after the warm-up, none else."""
    env = UAVPathEnv("C-rough", acceptance="SA", budget=200)
    env.reset(seed=3)
    acts = np.random.default_rng(7).integers(0, 12, size=120)
    drew = 0
    for a in acts:
        twin = copy.deepcopy(env)
        twin._sa_accept = lambda delta: True  # same step, no SA draw
        _, _, _, trunc, info = env.step(int(a))
        twin.step(int(a))
        expected = int(info["acted"] and info["delta"] > 0 and env._sa_t0 is not None)
        twin.np_random.bit_generator.advance(expected)
        # (advance() clears PCG64's buffered 32-bit half; the 128-bit state is what counts)
        st, tw = env.np_random.bit_generator.state, twin.np_random.bit_generator.state
        assert st["state"] == tw["state"]
        drew += expected
        if trunc:
            break
    assert drew > 10


def test_sa_warm_up_accepts_like_am():
    env = UAVPathEnv("C-rough", acceptance="SA", budget=200)
    ref = UAVPathEnv("C-rough", acceptance="AM", budget=200)
    env.reset(seed=3)
    ref.reset(seed=3)
    for _ in range(5):  # within the warm-up (<= 4 evaluations, or < 5 worsenings)
        assert env.step(6)[4]["cost"] == ref.step(6)[4]["cost"]


def test_sa_repeats_exactly_by_seed():
    a = run_agent("GR-SA", "C-rough", 2, budget=300)
    b = run_agent("GR-SA", "C-rough", 2, budget=300)
    c = run_agent("GR-SA", "C-rough", 5, budget=300)
    np.testing.assert_array_equal(a.trace, b.trace)
    np.testing.assert_array_equal(a.best_points, b.best_points)
    assert a.actions.tolist() == b.actions.tolist()
    assert not np.array_equal(a.trace, c.trace)
    assert a.evaluations == 300 and len(a.trace) == 300


def test_sa_without_budget_counts_steps():
    r = run_agent("SR-SA", "A-smooth", 0, budget=None, max_steps=150)
    assert r.steps == 150
    assert np.all(np.diff(r.trace) <= 0)


# AM/OI/IE runs in the paper's weighted model, pinned from d3a2881 (the commit before the
# constraint samples of SPEC §4, which leave the weighted model bit for bit as it was),
# budget 400, seed 3: best total, sum of the trace, evaluations, steps, evals_to_feasible.
PINS = [
    ("SR-AM", "A-smooth", 0.009872213576060714, 4.793134462773456, 400, 399, None),
    ("GR-OI", "C-rough", 0.00488284533711989, 3.9063506467278413, 400, 34, 1),
    ("SCF-IE", "B-smooth", 0.015455457497991444, 6.86879132774715, 400, 399, 40),
    ("RPD-AM", "D-rough", 0.004863140640323523, 3.3203975804969623, 400, 399, 20),
    ("OCF-OI", "A-smooth", 0.00749274101073826, 4.221444303063658, 400, 399, 163),
]


@pytest.mark.parametrize("name,scen,best,tsum,evals,steps,etf", PINS)
def test_paper_acceptances_bit_for_bit(name, scen, best, tsum, evals, steps, etf):
    s = ue.benchmark_scenarios().get(scen).with_(constraints="weighted")
    r = run_agent(name, s, 3, budget=400)
    assert r.best_total == best
    assert float(np.sum(r.trace)) == tsum
    assert (r.evaluations, r.steps, r.evals_to_feasible) == (evals, steps, etf)


def test_paper_tuple_and_groups_unchanged():
    assert ACCEPTANCE == acceptance.ACCEPTANCE == ("AM", "OI", "IE")
    assert acceptance.ACCEPTANCE_PLUS == ("AM", "OI", "IE", "SA")
    assert len(CLASSIC_AGENTS) == 21 and not any(a.endswith("-SA") for a in CLASSIC_AGENTS)
    assert CLASSIC_PLUS_AGENTS == tuple(f"{s}-SA" for s in SELECTOR_NAMES)
    assert CLASSIC_PLUS_AGENTS[0] == "SR-SA" and CLASSIC_PLUS_AGENTS[-1] == "OCF-SA"
    assert expand_agents(["classic+"]) == list(CLASSIC_PLUS_AGENTS)
    assert expand_agents(["classic"]) == list(CLASSIC_AGENTS)


@pytest.mark.parametrize("name", ["ocf-sa", "GR-SA", "FIXED-K1-SA"])
def test_sa_names_resolve(name):
    a = make_agent(name)
    assert a.acceptance == "SA"
    assert a.name.endswith("-SA")


def test_sa_env_checks_and_observation():
    env = UAVPathEnv("A-smooth", acceptance="SA", budget=100)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (60,) and env.observation_space.shape == (60,)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env = gym.make("UAVPath-v0", scenario="A-smooth", acceptance="SA", budget=100)
        gym_check_env(env.unwrapped)
    with pytest.raises(ValueError, match="acceptance"):
        UAVPathEnv("A-smooth", acceptance="XX")
    with pytest.raises(ValueError, match="acceptance"):
        make_agent("SR-XX")


def test_sa_temperature_schedule():
    w = acceptance.SA_WARMUP
    assert acceptance.sa_temperature(2.0, w) == 2.0
    assert acceptance.sa_temperature(2.0, 0.0) == 2.0
    assert acceptance.sa_temperature(2.0, 1.0) == pytest.approx(2.0 * acceptance.SA_END_RATIO)
    ts = [acceptance.sa_temperature(1.0, p) for p in np.linspace(w, 1.0, 11)]
    assert all(a > b for a, b in zip(ts, ts[1:]))


def test_run_job_row_for_sa_agent():
    s = ue.benchmark_scenarios().get("A-smooth")
    opts = {"budget": 100, "budget_mode": "evaluations"}
    row, trace, pts = run_job(("SR-SA", "", "A-smooth", 0, opts), scenario=s)
    assert set(RESULT_COLUMNS) <= set(row)
    assert row["agent"] == "SR-SA" and row["evaluations"] == 100 and len(trace) == 100
