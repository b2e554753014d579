"""Issue 24: ``restart_move``, IPOP restarts of the refinement in ``UAVPathWide-v0``."""

import cma
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from experiments.runs.train_config import TrainConfig, WideConfig, env_kwargs
from uavpath_env.envs.observation import OBS_SIZE
from uavpath_env.envs.scale_free import SCALE_FREE_NAMES
from uavpath_env.envs.wide_env import (
    EXTRA_OBS_NAMES,
    MAX_POPSIZE,
    REFINE,
    UAVPathWideEnv,
)
from uavpath_env.search.heuristics import N_HEURISTICS

RESTART = N_HEURISTICS + 1  # the last move with only restart_move on


class Starts:
    """Records the step size and population of every CMA-ES the env builds."""

    def __init__(self, mp: pytest.MonkeyPatch) -> None:
        self.calls: list[tuple[float, int]] = []
        orig = cma.CMAEvolutionStrategy.__init__
        rec = self

        def init(es, x0, sigma0, inopts=None, **kw):
            rec.calls.append((float(sigma0), int((inopts or {})["popsize"])))
            return orig(es, x0, sigma0, inopts, **kw)

        mp.setattr(cma.CMAEvolutionStrategy, "__init__", init)


def test_check_env_spaces_names_and_masks():
    check_env(UAVPathWideEnv(budget=200, restart_move=True), skip_render_check=True)
    env = UAVPathWideEnv(budget=100, restart_move=True, scale_free_obs=True)
    assert env.action_space.nvec.tolist() == [14, 4, 4] and env.restart_index == RESTART
    names = env.obs_names
    n_extra = len(EXTRA_OBS_NAMES)
    assert names[OBS_SIZE + n_extra : OBS_SIZE + n_extra + 2] == (
        "last_restart",
        "refine_pop_level",
    )
    assert names[-len(SCALE_FREE_NAMES) :] == SCALE_FREE_NAMES
    env.reset(seed=0)
    m = env.action_masks()
    assert m.shape == (14 + 4 + 4,) and m[REFINE] and m[RESTART]
    # with the greedy move too, the restart stays last and greedy keeps its index
    both = UAVPathWideEnv(budget=100, restart_move=True, greedy_move=True)
    assert (both.greedy_index, both.restart_index) == (N_HEURISTICS + 1, N_HEURISTICS + 2)
    assert UAVPathWideEnv(budget=100).restart_index == -1
    with pytest.raises(ValueError, match="restart_move"):
        UAVPathWideEnv(refine=False, restart_move=True)
    with pytest.raises(ValueError, match="restart_move"):
        UAVPathWideEnv(restart_move="yes")


def test_each_restart_doubles_the_population_at_the_start_step(monkeypatch):
    """A restart builds a new strategy at ``refine_sigma0`` with twice the last population;
    later refine steps go on with it; the pop-level entry counts the doublings."""
    starts = Starts(monkeypatch)
    env = UAVPathWideEnv("C-rough", budget=5000, start="line", restart_move=True)
    level = env.obs_names.index("refine_pop_level")
    last = env.obs_names.index("last_restart")
    env.reset(seed=3)
    for _ in range(5):
        env.step([REFINE, 0, 1])  # 2 generations of 8
    assert starts.calls == [(0.075, 8)]
    evals = [env.evaluations]
    for doublings in (1, 2, 3):
        obs, _, _, _, info = env.step([RESTART, 0, 0])
        assert info["op"] == "refine-restart"
        assert info["step_evaluations"] == 8 * 2**doublings
        assert starts.calls[-1] == (0.075, 8 * 2**doublings)
        assert obs[level] == pytest.approx(doublings / 8) and obs[last] == 1.0
        evals.append(env.evaluations)
    es = env._es
    obs, _, _, _, info = env.step([REFINE, 0, 1])  # goes on with the restarted strategy
    assert env._es is es and info["step_evaluations"] == 2 * 64 and obs[last] == 0.0
    assert len(starts.calls) == 4
    env.reset(seed=3)  # a new episode starts at the configured population again
    _, _, _, _, info = env.step([REFINE, 0, 0])
    assert info["step_evaluations"] == 8 and starts.calls[-1] == (0.075, 8)


def test_the_population_stops_doubling_at_the_bound_and_the_budget_cuts_a_step():
    env = UAVPathWideEnv(
        "C-rough", budget=3000, start="line", restart_move=True, refine_popsize=300
    )
    env.reset(seed=1)
    env.step([RESTART, 0, 0])  # 600
    _, _, _, _, info = env.step([RESTART, 0, 0])  # 1200 -> MAX_POPSIZE
    assert info["step_evaluations"] == MAX_POPSIZE
    _, _, _, trunc, info = env.step([RESTART, 0, 0])  # still MAX_POPSIZE
    assert info["step_evaluations"] == MAX_POPSIZE and not trunc
    left = 3000 - env.evaluations
    assert 0 < left < MAX_POPSIZE
    _, _, _, trunc, info = env.step([RESTART, 0, 0])  # cut where the budget ends
    assert info["step_evaluations"] == left and trunc and env.evaluations == 3000


@pytest.mark.parametrize("restart_move, expect", [(True, "ipop"), (False, "local")])
def test_a_stopped_strategy_restarts_ipop_only_with_the_option(monkeypatch, restart_move, expect):
    """``es.stop()``: with the option a new strategy at ``refine_sigma0`` with twice the
    population; without it (the default, REFINE's behaviour) the old step size, same population."""
    starts = Starts(monkeypatch)
    env = UAVPathWideEnv("C-rough", budget=5000, start="line", restart_move=restart_move)
    env.reset(seed=5)
    for _ in range(6):
        env.step([REFINE, 0, 2])  # 4 generations a step, sigma adapts
    old_sigma = float(env._es.sigma)
    assert old_sigma != pytest.approx(0.075)
    stopped = env._es
    monkeypatch.setattr(cma.CMAEvolutionStrategy, "stop", lambda es, *a, **k: es is stopped)
    env.step([REFINE, 0, 0])  # the strategy has stopped: this step restarts it
    assert len(starts.calls) == 2
    if expect == "ipop":
        assert starts.calls[1] == (0.075, 16)
    else:
        assert starts.calls[1][1] == 8 and starts.calls[1][0] < 0.075


def test_same_seed_same_episode_with_restarts():
    def run(seed):
        env = UAVPathWideEnv("stream", budget=900, restart_move=True, start="line")
        rng = np.random.default_rng(11)
        obs, _ = env.reset(seed=seed)
        out = [obs]
        for _ in range(200):
            a = [int(rng.integers(n)) for n in env.action_space.nvec]
            obs, r, _, trunc, _ = env.step(a)
            out.append(np.append(obs, r))
            if trunc:
                break
        return np.concatenate(out), env.best.cost.total

    a, b = run(4), run(4)
    assert np.array_equal(a[0], b[0]) and a[1] == b[1]
    c = run(5)[0]
    m = min(len(a[0]), len(c))
    assert not np.array_equal(c[:m], a[0][:m])  # another seed, another episode


def test_wide_config_carries_and_checks_restart_move():
    kw = env_kwargs(TrainConfig(env="UAVPathWide-v0", wide=WideConfig(restart_move=True)))
    assert kw["restart_move"] is True
    assert env_kwargs(TrainConfig(env="UAVPathWide-v0"))["restart_move"] is False
    with pytest.raises(ValueError, match="wide.restart_move"):
        WideConfig(restart_move=1)
    with pytest.raises(ValueError, match="wide.restart_move"):
        WideConfig(refine=False, restart_move=True)


def test_a_restart_without_an_interior_point_does_nothing():
    """Masked out, and if taken anyway: no evaluation, and the population stays."""
    env = UAVPathWideEnv("C-rough", budget=100, restart_move=True, n_control_points=2)
    env.reset(seed=0)
    assert env.current.n == 2 and not env.action_masks()[RESTART]
    obs, _, _, _, info = env.step([RESTART, 0, 0])
    assert (info["op"], info["step_evaluations"], info["acted"]) == ("none", 0, False)
    assert obs[env.obs_names.index("refine_pop_level")] == 0.0
