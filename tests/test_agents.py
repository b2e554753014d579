"""The heuristic selectors of agents/ (paper §5.2): the defining behaviour of each."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from agents import (
    CLASSIC_AGENTS,
    FIXED_AGENTS,
    SELECTOR_NAMES,
    FixedHeuristic,
    Greedy,
    RandomDescent,
    RandomPermutationDescent,
    RankedChoiceFunction,
    RouletteChoiceFunction,
    Selector,
    SimpleRandom,
    StraightChoiceFunction,
    make_agent,
    parse_agent_name,
)
from uavpath_env.envs.env import UAVPathEnv
from uavpath_env.search.heuristics import N_HEURISTICS

OBS = np.zeros(57, dtype=np.float32)


class StubEnv:
    """A toy env: fixed lookahead costs and masks, records every lookahead call."""

    def __init__(self, costs=None, mask=None):
        self.costs = (
            np.arange(N_HEURISTICS, dtype=float)[::-1].copy()
            if costs is None
            else np.asarray(costs, dtype=float)
        )
        self.mask = np.ones(N_HEURISTICS, bool) if mask is None else np.asarray(mask, bool)
        self.calls: list[list[int]] = []

    @property
    def unwrapped(self):
        return self

    def action_masks(self):
        return self.mask.copy()

    def lookahead(self, actions=None):
        acts = list(range(N_HEURISTICS)) if actions is None else [int(a) for a in actions]
        self.calls.append(acts)
        return self.costs[acts].copy()


def info(action, delta=0.0, improved=None, step_evaluations=1):
    return {
        "action": action,
        "delta": delta,
        "improved": (delta < 0) if improved is None else improved,
        "step_evaluations": step_evaluations,
    }


# ---------------------------------------------------------------- registry
def test_agent_lists():
    assert len(CLASSIC_AGENTS) == 21 and len(set(CLASSIC_AGENTS)) == 21
    assert CLASSIC_AGENTS[:4] == ("SR-OI", "SR-AM", "SR-IE", "RD-OI")
    assert CLASSIC_AGENTS[-1] == "OCF-IE"
    assert SELECTOR_NAMES == ("SR", "RD", "RPD", "GR", "SCF", "RCF", "OCF")
    assert FIXED_AGENTS == tuple(
        f"FIXED-{h}"
        for h in ("K1", "K2", "K3", "K4", "K5", "K6", "R1", "R2", "R3", "R4", "R5", "R6")
    )


@pytest.mark.parametrize("name", CLASSIC_AGENTS + FIXED_AGENTS + ("FIXED-K1-OI", "FIXED-R6-AM"))
def test_make_agent_round_trip(name):
    agent = make_agent(name.lower())
    assert agent.name == name
    sel, acc = parse_agent_name(name)
    assert agent.acceptance == acc and sel in name


def test_parse_agent_name():
    assert parse_agent_name("scf-ie") == ("SCF", "IE")
    assert parse_agent_name("FIXED-K1") == ("FIXED-K1", "IE")
    assert parse_agent_name("fixed-r3-am") == ("FIXED-R3", "AM")
    assert make_agent("FIXED-R3").action == 8


@pytest.mark.parametrize("bad", ["XX-IE", "SR-XX", "SR", "FIXED-K9", "FIXED-K1-ZZ", "", "GR-IE-OI"])
def test_unknown_name_lists_valid(bad):
    with pytest.raises(ValueError) as exc:
        make_agent(bad)
    msg = str(exc.value)
    for valid in ("SR", "RPD", "OCF", "AM", "OI", "IE", "K1", "R6"):
        assert valid in msg


# ---------------------------------------------------------------- one registry, one interface
EVERY_KIND = [
    "SCF-IE",
    "FIXED-K1",
    "GR-SA",
    "GA",
    "REF-GA",
    "CMA-ES",
    "DE",
    "REFINE",
    "PPO",
    "PPO-12",
    "PPO-WIDE",
    "PPO-MIXED",
    "PPO-TUNED-LONG",
    "PPO-XLONG",
    "PPO-ENT0",
]


@pytest.mark.parametrize("name", EVERY_KIND)
def test_make_agent_builds_every_kind_and_solve_runs(name):
    """Before: make_agent("PPO") raised "unknown selector 'PPO'" (eval.py special-cased it)."""
    from agents import run_agent
    from uavpath_env import benchmark_scenarios

    scen = benchmark_scenarios().get("A-smooth")
    agent = make_agent(name)
    r = agent.solve(scen, 3, budget=120)
    assert r.agent == agent.name and r.scenario == "A-smooth" and r.seed == 3
    assert 1 <= r.evaluations <= 120 and r.trace.shape == (r.trace.shape[0],)
    assert np.all(np.diff(r.trace) <= 0)  # the best total never rises
    if isinstance(agent, Selector):  # solve's episode: up to 20 steps an evaluation
        again = run_agent(name, scen, 3, budget=120, max_steps=2400, record_actions=False)
    else:
        again = run_agent(name, scen, 3, budget=120)
    assert again.agent == r.agent
    assert np.array_equal(again.trace, r.trace)  # one way to run, the same run


def test_policy_agents_share_the_model_not_the_state():
    a, b = make_agent("PPO"), make_agent("PPO")
    assert a is not b and a.model is b.model and a.name == "PPO"
    a.rng.random()
    assert a.rng.bit_generator.state != b.rng.bit_generator.state
    assert make_agent("ppo-12").name == "PPO-12"


def test_shipped_policies_run_on_the_env_they_were_trained_on():
    """Issue 24: ppo-default, ppo-ent0, ppo-xlong, ppo-tuned-long refine at REFINE's step 0.05.

    ppo-mixed and ppo-wide refine at the env's default, 0.075.
    """
    from uavpath_env import benchmark_scenarios

    scen = benchmark_scenarios().get("A-smooth")
    want = {
        "PPO": (0.05, 85),
        "PPO-TUNED-LONG": (0.05, 85),
        "PPO-XLONG": (0.05, 85),
        "PPO-ENT0": (0.05, 85),
        "PPO-MIXED": (0.075, 85),
        "PPO-WIDE": (0.075, 73),
    }
    for name, (sigma0, n_obs) in want.items():
        env = make_agent(name).make_env(scen, budget=100)
        assert env.refine_sigma0 == sigma0, name
        assert env.observation_space.shape == (n_obs,), name
        assert env.refine_popsize == 8


def test_run_agent_refuses_selector_options_for_a_solver():
    from agents import run_agent

    with pytest.raises(ValueError, match="initial_points"):
        run_agent("CMA-ES", "A-smooth", 0, budget=50, initial_points=np.zeros((5, 3)))
    with pytest.raises(ValueError, match="budget"):
        run_agent("GA", "A-smooth", 0)
    with pytest.raises(ValueError, match="agent"):
        run_agent(object(), "A-smooth", 0, budget=50)


def test_unknown_agent_message_comes_from_the_registry():
    from agents import expand_agents
    from agents.registry import GROUPS, REFINE_AGENTS

    with pytest.raises(ValueError) as exc:
        expand_agents(["NOPE"])
    msg = str(exc.value)
    for valid in ("CMA-ES", "REF-GA", *REFINE_AGENTS, "PPO-12", "PPO:<run dir", *GROUPS):
        assert valid in msg
    assert expand_agents(["ga", "GA", "ppo", "classic"])[:3] == ["GA", "REF-GA", "PPO"]


def test_bad_parameters():
    with pytest.raises(ValueError, match="proportion"):
        RankedChoiceFunction(proportion=0.0)
    with pytest.raises(ValueError, match="alpha"):
        StraightChoiceFunction(alpha=-1)
    with pytest.raises(ValueError, match="acceptance"):
        SimpleRandom("XX")


# ---------------------------------------------------------------- predict interface
@pytest.mark.parametrize("name", CLASSIC_AGENTS[2::3] + ("FIXED-K2",))
def test_predict_interface(name):
    agent = make_agent(name, rng=np.random.default_rng(0), env=StubEnv())
    a, state = agent.predict(OBS)
    assert isinstance(a, int) and 0 <= a < N_HEURISTICS and state is None
    batch, state = agent.predict(OBS[None, :], episode_start=np.array([True]))
    assert isinstance(batch, np.ndarray) and batch.shape == (1,) and state is None
    with pytest.raises(ValueError, match=r"\(1, d\)"):
        agent.predict(np.zeros((2, 57)))


@pytest.mark.parametrize("name", ["GR-IE", "RCF-IE"])
def test_lookahead_needs_env(name):
    with pytest.raises(RuntimeError, match="bind"):
        make_agent(name).predict(OBS)


@pytest.mark.parametrize("name", CLASSIC_AGENTS[2::3])
def test_deterministic_given_rng(name):
    def actions(seed):
        agent = make_agent(name, env=StubEnv())
        agent.reset(np.random.default_rng(seed))
        out = []
        for t in range(60):
            a, _ = agent.predict(OBS)
            agent.observe(info(a, delta=0.01 * np.sin(t + a)))
            out.append(a)
        return out

    assert actions(3) == actions(3)


# ---------------------------------------------------------------- selectors
def test_sr_uniform_and_masked():
    mask = np.ones(N_HEURISTICS, bool)
    mask[[2, 8]] = False
    agent = SimpleRandom(rng=np.random.default_rng(1))
    agent.bind(StubEnv(mask=mask))
    draws = np.array([agent.predict(OBS)[0] for _ in range(5000)])
    counts = np.bincount(draws, minlength=N_HEURISTICS)
    assert counts[2] == counts[8] == 0
    assert stats.chisquare(counts[mask]).pvalue > 1e-3


def test_rd_keeps_heuristic_while_it_improves():
    agent = RandomDescent(rng=np.random.default_rng(2))
    first, _ = agent.predict(OBS)
    for _ in range(10):
        agent.observe(info(first, delta=-0.01))
        assert agent.predict(OBS)[0] == first
    agent.observe(info(first, delta=0.02))
    second, _ = agent.predict(OBS)
    assert second != first
    agent.observe(info(second, delta=-0.001))
    assert agent.predict(OBS)[0] == second
    agent.observe(info(second, delta=0.0))  # equal is not an improvement
    assert agent.predict(OBS)[0] != second


def test_rpd_walks_the_permutation():
    agent = RandomPermutationDescent()
    agent.reset(np.random.default_rng(5))
    perm = agent.permutation.copy()
    assert sorted(perm.tolist()) == list(range(N_HEURISTICS))
    seen = []
    for _ in range(N_HEURISTICS):
        a, _ = agent.predict(OBS)
        seen.append(a)
        agent.observe(info(a, delta=0.01))
    assert seen == perm.tolist()  # all 12 exactly once, in permutation order
    a, _ = agent.predict(OBS)
    assert a == perm[0]  # cycles
    agent.observe(info(a, delta=-0.01))
    assert agent.predict(OBS)[0] == perm[0]  # kept while it improves


def test_gr_applies_best_candidate():
    costs = np.array([5, 4, 3, 2, 1.5, 9, 1.5, 8, 7, np.inf, 6, 6.0])
    env = StubEnv(costs=costs)
    agent = Greedy()
    agent.bind(env)
    a, _ = agent.predict(OBS)
    assert env.calls == [list(range(N_HEURISTICS))]
    assert a == 4  # argmin; the tie with 6 goes to the lower index
    mask = np.ones(N_HEURISTICS, bool)
    mask[[4, 6]] = False
    env.mask = mask
    a, _ = agent.predict(OBS)
    assert env.calls[-1] == [i for i in range(N_HEURISTICS) if mask[i]]
    assert a == 3


def test_scf_takes_argmax_of_choice_function():
    agent = StraightChoiceFunction(alpha=0.9, beta=0.1, delta=1e-3)
    rng = np.random.default_rng(7)
    agent.f1[:] = rng.normal(0, 0.01, N_HEURISTICS)
    agent.f2[:] = rng.normal(0, 0.01, (N_HEURISTICS, N_HEURISTICS))
    agent.last_action = 4
    agent.clock = 100
    agent.called[:] = rng.integers(0, 100, N_HEURISTICS)
    F = 0.9 * agent.f1 + 0.1 * agent.f2[4] + 1e-3 * (100 - agent.called)
    np.testing.assert_allclose(agent.scores(), F, rtol=0, atol=1e-15)
    assert agent.predict(OBS)[0] == int(np.argmax(F))
    agent.f1[7] = 1.0
    assert agent.predict(OBS)[0] == 7


def test_choice_function_updates():
    agent = StraightChoiceFunction(alpha=0.9, beta=0.1, delta=1e-3)
    agent.observe(info(3, delta=-0.02, step_evaluations=1))
    agent.observe(info(5, delta=0.01, step_evaluations=2))
    agent.observe(info(3, delta=-0.004, step_evaluations=0))  # counted as 1 evaluation
    assert agent.clock == 4 and agent.last_action == 3
    assert agent.f1[3] == pytest.approx(0.004 + 0.9 * 0.02)
    assert agent.f1[5] == pytest.approx(-0.01 / 2)
    assert agent.f2[3, 5] == pytest.approx((0.02 - 0.01) / 3)
    assert agent.f2[5, 3] == pytest.approx((-0.01 + 0.004) / 3)
    np.testing.assert_array_equal(agent.f3()[[3, 5, 0]], [0, 1, 4])
    agent.reset(np.random.default_rng(0))
    assert not agent.f1.any() and not agent.f2.any() and agent.clock == 0


def test_scf_first_round_tries_each_heuristic():
    agent = StraightChoiceFunction()
    seen = []
    for _ in range(N_HEURISTICS):
        a, _ = agent.predict(OBS)
        seen.append(a)
        agent.observe(info(a, delta=0.01))
    assert sorted(seen) == list(range(N_HEURISTICS))


@pytest.mark.parametrize("proportion, k", [(0.25, 3), (0.5, 6), (1.0, 12), (0.01, 1)])
def test_rcf_looks_ahead_top_ranked_only(proportion, k):
    costs = np.array([1.0, 0.5, 3, 4, 0.1, 6, 7, 8, 9, 10, 11, 12])
    env = StubEnv(costs=costs)
    agent = RankedChoiceFunction(proportion=proportion)
    agent.bind(env)
    agent.f1[:] = np.linspace(0.0, 0.011, N_HEURISTICS)  # ranking 11, 10, 9, ...
    ranked = list(range(N_HEURISTICS))[::-1]
    assert agent.ranking().tolist() == ranked
    a, _ = agent.predict(OBS)
    top = ranked[:k]
    assert env.calls == [top]
    assert a == top[int(np.argmin(costs[top]))]


def test_ocf_draws_in_proportion():
    agent = RouletteChoiceFunction(rng=np.random.default_rng(11))
    agent.f1[:] = np.linspace(-0.02, 0.02, N_HEURISTICS)
    p = agent.probabilities()
    F = agent.scores()
    w = F - F.min() + 0.01 * (F.max() - F.min())
    np.testing.assert_allclose(p, w / w.sum())
    n = 20000
    counts = np.bincount([agent.predict(OBS)[0] for _ in range(n)], minlength=N_HEURISTICS)
    assert stats.chisquare(counts, n * p).pvalue > 1e-3
    assert counts[-1] > counts[0] > 0


def test_ocf_uniform_when_equal_and_respects_masks():
    mask = np.ones(N_HEURISTICS, bool)
    mask[:3] = False
    agent = RouletteChoiceFunction(rng=np.random.default_rng(0))
    agent.bind(StubEnv(mask=mask))
    p = agent.probabilities()
    np.testing.assert_allclose(p, mask / mask.sum())


def test_fixed_always_same_action():
    agent = FixedHeuristic("R2", "OI")
    agent.bind(StubEnv(mask=np.zeros(N_HEURISTICS, bool)))
    assert agent.name == "FIXED-R2-OI"
    for _ in range(5):
        a, _ = agent.predict(OBS)
        assert a == 7
        agent.observe(info(a, delta=0.5))


# ---------------------------------------------------------------- real env
def test_gr_budget_and_choice_in_real_env():
    env = UAVPathEnv(None, acceptance="IE", n_control_points=6)
    env.reset(seed=3)
    agent = make_agent("GR-IE", env=env)
    agent.reset(np.random.default_rng(0))
    checked = 0
    for _ in range(15):
        masks_all = bool(env.action_masks().all())
        before = env.current_cost
        a, _ = agent.predict(OBS)
        _, _, _, _, step_info = env.step(a)
        agent.observe(step_info)
        costs = agent.last_costs
        assert step_info["action"] == int(agent.last_candidates[np.argmin(costs)])
        assert before + step_info["delta"] == pytest.approx(costs.min(), abs=1e-12)
        if masks_all:
            assert step_info["step_evaluations"] == 12
            checked += 1
    assert checked > 0


@pytest.mark.parametrize("name", ["SCF-IE", "GR-OI"])
def test_sb3_evaluate_policy(name):
    gym = pytest.importorskip("gymnasium")
    evaluation = pytest.importorskip("stable_baselines3.common.evaluation")
    import uavpath_env  # noqa: F401  (registers UAVPath-v0)

    env = gym.make("UAVPath-v0", max_episode_steps=20)
    agent = make_agent(name, env=env)
    mean, _ = evaluation.evaluate_policy(agent, env, n_eval_episodes=1, warn=False)
    assert 0.0 <= mean <= 1.0
