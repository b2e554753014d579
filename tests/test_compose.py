"""Issue 24: moves that compose with refinement, step-size control, scale-free entries."""

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from hypothesis import given, settings
from hypothesis import strategies as st

from experiments.runs.train_config import TrainConfig, WideConfig
from uavpath_env.envs.env import UAVPathEnv
from uavpath_env.envs.observation import OBS_SIZE
from uavpath_env.envs.scale_free import SCALE_FREE_NAMES, scale_free_features
from uavpath_env.envs.wide_env import (
    AIMED,
    EXTRA_OBS_NAMES,
    REFINE,
    SIGMA_FACTORS,
    UAVPathWideEnv,
)
from uavpath_env.search.pathbox import PathBox
from uavpath_env.search.refine_state import (
    aim_window,
    arc_fractions,
    interior_weights,
    mapped_stds,
    window_coordinates,
)

ALL = {
    "refine_carry": "recentre",
    "aimed_refine": True,
    "sigma_control": True,
    "scale_free_obs": True,
}


# ---------------------------------------------------------------- the mapping
def _path(n, rng):
    p = np.cumsum(rng.uniform(0.5, 2.0, size=(n, 3)), axis=0)
    return p


@given(st.integers(3, 12), st.integers(0, 10_000))
@settings(max_examples=60, deadline=None)
def test_weights_of_the_same_path_are_the_identity(n, seed):
    p = _path(n, np.random.default_rng(seed))
    assert np.allclose(interior_weights(p, p), np.eye(n - 2))


@given(st.integers(3, 10), st.integers(0, 10_000), st.floats(0.05, 0.95))
@settings(max_examples=60, deadline=None)
def test_an_inserted_point_is_interpolated_from_its_neighbours(n, seed, t):
    """A point inserted on a chord gets its neighbours' weights (1 - t, t); others stay put."""
    p = _path(n, np.random.default_rng(seed))
    i = int(np.random.default_rng(seed + 1).integers(n - 1))  # chord i .. i+1
    q = np.insert(p, i + 1, (1 - t) * p[i] + t * p[i + 1], axis=0)
    w = interior_weights(p, q)  # (n - 1, n - 2)
    full = np.zeros((n - 1, n))
    full[:, 1:-1] = w
    # naive reference: the weights rebuild every new interior point's x, y
    recon = full @ p
    inner = q[1:-1]
    ends = np.isclose(full.sum(axis=1), 1.0)  # rows with no endpoint weight
    assert np.allclose(recon[ends, :2], inner[ends, :2], atol=1e-9)
    assert np.all(w >= -1e-12) and np.all(w.sum(axis=1) <= 1 + 1e-12)


def test_arc_fractions_and_degenerate_path():
    p = np.array([[0, 0, 0], [3, 4, 9], [6, 8, 1.0]])
    assert np.allclose(arc_fractions(p), [0, 0.5, 1])
    assert np.allclose(arc_fractions(np.zeros((4, 3))), [0, 1 / 3, 2 / 3, 1])


def test_mapped_stds_of_a_kept_diagonal_and_the_floor():
    cov = np.diag([4.0, 4.0, 4.0, 1.0, 1.0, 1.0])  # two interior points, sd 2 and 1
    sd = mapped_stds(cov, np.eye(2))
    assert np.allclose(sd, np.array([2, 2, 2, 1, 1, 1]) / 1.5)
    half = mapped_stds(cov, np.array([[0.5, 0.5], [0.0, 0.0]]), floor=0.25)
    # first: sqrt(0.25 * 4 + 0.25 * 1); second only the floor, 0.25 * mean sd (1.5)
    raw = np.array([np.sqrt(1.25)] * 3 + [0.375] * 3)
    assert np.allclose(half, raw / raw.mean())


def test_aim_window_is_the_costliest_point_and_its_neighbours():
    class S:
        n = 6
        point_cost = np.array([0, 1.0, 5.0, 2.0, 0.5, 0])

    assert aim_window(S(), np.random.default_rng(0)) == (1, 2, 3)
    S.point_cost = np.array([0, 9.0, 1, 1, 1, 0])
    assert aim_window(S(), np.random.default_rng(0)) == (1, 2)
    S.point_cost = np.zeros(6)
    got = {aim_window(S(), np.random.default_rng(s)) for s in range(40)}
    assert len(got) == 4  # a uniform draw among the 4 tied interior points
    assert window_coordinates((1, 3)).tolist() == [0, 1, 2, 6, 7, 8]


# --------------------------------------------------------------- the env
def test_check_env_passes_with_every_new_option():
    check_env(UAVPathWideEnv(budget=200, **ALL), skip_render_check=True)


def test_spaces_and_names():
    env = UAVPathWideEnv(budget=100, **ALL)
    assert env.action_space.nvec.tolist() == [14, 4, 4, 3]
    names = env.obs_names
    assert names[OBS_SIZE : OBS_SIZE + len(EXTRA_OBS_NAMES)] == EXTRA_OBS_NAMES
    assert names[-len(SCALE_FREE_NAMES) :] == SCALE_FREE_NAMES
    assert env.observation_space.shape == (len(names),)
    assert "last_aimed" in names and "last_sigma_x2" in names
    plain = UAVPathWideEnv(budget=100)
    assert plain.obs_names == (*plain.obs_names[:OBS_SIZE], *EXTRA_OBS_NAMES)
    with pytest.raises(ValueError, match="refine_carry"):
        UAVPathWideEnv(refine_carry="keep")
    with pytest.raises(ValueError, match="aimed_refine"):
        UAVPathWideEnv(refine=False, aimed_refine=True)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="4 integers"):
        env.step([REFINE, 0, 0])
    m = env.action_masks()
    assert m.shape == (14 + 4 + 4 + 3,) and m[REFINE] and m[AIMED]


def test_scale_free_entries_are_the_features_of_the_state():
    env = UAVPathWideEnv("C-rough", budget=300, scale_free_obs=True)
    obs, _ = env.reset(seed=1)
    k = len(SCALE_FREE_NAMES)
    assert np.array_equal(obs[-k:], scale_free_features(env))
    obs, *_ = env.step([REFINE, 0, 1])
    assert np.array_equal(obs[-k:], scale_free_features(env))
    assert obs[-k] < 1.0  # budget share went down


def _run(env, seed, actions):
    obs, _ = env.reset(seed=seed)
    out = [np.append(obs, 0.0)]
    for a in actions:
        obs, r, term, trunc, info = env.step(a)
        assert env.observation_space.contains(obs)
        out.append(np.append(obs, r))
        if trunc:
            break
    return np.array(out), env.best.cost.total


def test_same_seed_same_episode_with_every_option():
    rng = np.random.default_rng(3)
    env = UAVPathWideEnv("stream", budget=700, **ALL)
    acts = [np.array([rng.integers(n) for n in env.action_space.nvec]) for _ in range(300)]
    a = _run(UAVPathWideEnv("stream", budget=700, **ALL), 5, acts)
    np.random.seed(1)  # noqa: NPY002 - the env must not depend on the global state
    b = _run(UAVPathWideEnv("stream", budget=700, **ALL), 5, acts)
    assert np.array_equal(a[0], b[0]) and a[1] == b[1]


def _accept_heuristic(env, move=0):
    while True:
        _, _, _, _, info = env.step([move, 3, 0] + [1] * (len(env.nvec) - 3))
        if info["accepted"] and info["acted"]:
            return info


def test_recentre_keeps_step_size_and_covariance_on_the_same_number_of_points():
    env = UAVPathWideEnv("C-rough", budget=5000, start="line", refine_carry="recentre")
    env.reset(seed=2)
    for _ in range(6):
        env.step([REFINE, 0, 1])
    es = env._es
    cov = np.array(es.sm.covariance_matrix)
    sigma = float(es.sigma)
    _accept_heuristic(env, move=0)  # K1: an update, same number of points
    moved = env.current.points
    n_evals = env.evaluations
    env.step([REFINE, 0, 0])
    assert env._es is es  # carried over, not restarted
    assert env.evaluations == n_evals + 8
    # the generation was drawn around the new path with the kept sigma and covariance:
    # the mean it started from is the new path's encoding
    assert np.allclose(PathBox(env.scenario, moved.shape[0]).decode(es.mean_old), moved)
    assert not np.allclose(cov, np.eye(cov.shape[0]))
    assert es.sigma != pytest.approx(env.refine_sigma0) or sigma == pytest.approx(env.refine_sigma0)


def test_restart_is_still_the_default_and_rebuilds_the_strategy():
    env = UAVPathWideEnv("C-rough", budget=5000, start="line")
    assert env.refine_carry == "restart"
    env.reset(seed=2)
    for _ in range(3):
        env.step([REFINE, 0, 1])
    es = env._es
    _accept_heuristic(env, move=0)
    env.step([REFINE, 0, 0])
    assert env._es is not es


def test_recentre_maps_the_strategy_across_an_insert():
    env = UAVPathWideEnv("C-rough", budget=5000, start="line", refine_carry="recentre")
    env.reset(seed=4)
    for _ in range(4):
        env.step([REFINE, 0, 1])
    old = env._es
    n0 = env.current.n
    _accept_heuristic(env, move=1)  # K2: insert
    assert env.current.n == n0 + 1
    env.step([REFINE, 0, 0])
    new = env._es
    assert new is not old and new.N == 3 * (n0 + 1 - 2)
    assert new.sigma <= env.refine_sigma0 + 1e-12
    stds = np.asarray(new.opts["CMA_stds"], dtype=float)
    assert stds.shape == (new.N,) and stds.mean() == pytest.approx(1.0)


def test_aimed_refine_moves_only_the_window():
    env = UAVPathWideEnv("C-rough", budget=3000, start="line", aimed_refine=True)
    env.reset(seed=0)
    env.step([1, 3, 0])  # an insert, so that there are points outside the window
    env.step([1, 3, 0])
    cur = env.current
    seen = []
    orig = env._evaluate

    def spy(pts):
        seen.append(np.array(pts))
        return orig(pts)

    env._evaluate = spy
    _, _, _, _, info = env.step([AIMED, 0, 0])
    assert info["op"] == "refine-aimed" and info["step_evaluations"] == env.refine_popsize
    window = set(env._aim_window)
    assert window and len(window) <= 3
    for p in seen:
        assert p.shape == cur.points.shape
        for i in range(cur.n):
            if i not in window:
                assert np.array_equal(p[i], cur.points[i])
    assert any(not np.array_equal(p[i], cur.points[i]) for p in seen for i in window)


def test_sigma_factor_scales_the_first_generations_deviates():
    """Same seed, same deviates: factor 2 puts every candidate twice as far from the mean."""
    got = {}
    for f in (1, 2):
        env = UAVPathWideEnv("A-smooth", budget=3000, start="line", sigma_control=True)
        env.reset(seed=7)
        env.step([REFINE, 0, 0, 1])  # one plain generation to create the strategy
        mean = np.array(env._es.mean)
        seen = []
        orig = env._evaluate

        def spy(pts, seen=seen, orig=orig):
            seen.append(np.array(pts))
            return orig(pts)

        env._evaluate = spy
        env.step([REFINE, 0, 0, SIGMA_FACTORS.index(float(f))])
        box = env._es_box
        got[f] = (np.array([box.encode(p) for p in seen]), mean)
    # cma's bound handling is the identity only inside [0.05, 0.95]: compare there
    (x1, m1), (x2, m2) = got[1], got[2]
    assert np.array_equal(m1, m2)
    a, b = x1 - m1, x2 - m2

    def lin(x):
        return (x > 0.06) & (x < 0.94)

    inside = lin(x1) & lin(x2) & lin(m1)
    assert inside.mean() > 0.3
    assert np.allclose(b[inside], 2 * a[inside], rtol=1e-6, atol=1e-9)


# ---------------------------------------------------------- mixed stream
def test_mixed_stream_is_reproducible_and_draws_both_kinds():
    def names(seed):
        env = UAVPathEnv("mixed_stream", budget=50)
        out = []
        for i in range(12):
            env.reset(seed=seed if i == 0 else None)
            out.append(env.scenario.name)
        return out

    a, b = names(11), names(11)
    assert a == b
    real = [n for n in a if n.startswith("real")]
    assert 0 < len(real) < len(a), a


def test_real_share_sets_the_mix_of_the_mixed_stream():
    """0: every reset generated; 1: every reset a real crop; the default is 0.5."""

    def names(**kw):
        env = UAVPathEnv("mixed_stream", budget=50, **kw)
        out = []
        for i in range(10):
            env.reset(seed=5 if i == 0 else None)
            out.append(env.scenario.name)
        return out

    assert not any(n.startswith("real") for n in names(real_share=0.0))
    assert all(n.startswith("real") for n in names(real_share=1.0))
    assert names(real_share=0.5) == names()
    # a reset's kind is its first draw against 1 - real_share (seeded as gymnasium
    # seeds np_random), so 0.5 keeps the earlier "generated when u < 0.5" draws
    for share in (0.25, 0.5, 0.75):
        env = UAVPathEnv("mixed_stream", budget=50, real_share=share)
        for seed in range(20):
            env.reset(seed=seed)
            u = np.random.default_rng(seed).random()
            assert env.scenario.name.startswith("real") == (u >= 1.0 - share), (share, seed)
    more = names(real_share=0.75)
    assert more == names(real_share=0.75)  # same seed, same stream
    assert more != names()


@pytest.mark.parametrize("share", [-0.1, 1.5, float("nan"), "half", True])
def test_an_invalid_real_share_names_the_field(share):
    with pytest.raises(ValueError, match="real_share"):
        UAVPathEnv("mixed_stream", real_share=share)
    with pytest.raises(ValueError, match="real_share"):
        TrainConfig(env="UAVPathWide-v0", scenarios="mixed_stream", real_share=share)


def test_real_share_is_refused_without_the_mixed_stream():
    with pytest.raises(ValueError, match="real_share applies to scenario='mixed_stream'"):
        UAVPathEnv("stream", real_share=0.75)
    with pytest.raises(ValueError, match="real_share applies to scenarios: mixed_stream"):
        TrainConfig(env="UAVPathWide-v0", scenarios="stream", real_share=0.75)
    assert UAVPathEnv("stream", real_share=0.5).real_share == 0.5  # the default is no change


def test_real_share_reaches_the_training_envs():
    from experiments.runs.training import make_training_envs

    venv = make_training_envs("mixed_stream", 2, 3, budget=20, real_share=0.75)
    try:
        assert [e.unwrapped.real_share for e in venv.envs] == [0.75, 0.75]
    finally:
        venv.close()
    plain = make_training_envs("mixed_stream", 1, 3, budget=20)
    assert plain.envs[0].unwrapped.real_share == 0.5
    plain.close()


def test_wide_config_checks_the_new_fields():
    assert WideConfig(refine_carry="recentre", aimed_refine=True).aimed_refine
    with pytest.raises(ValueError, match="wide.refine_carry"):
        WideConfig(refine_carry="sometimes")
    with pytest.raises(ValueError, match="wide.sigma_control"):
        WideConfig(refine=False, sigma_control=True)
    with pytest.raises(ValueError, match="wide.scale_free_obs"):
        WideConfig(scale_free_obs="yes")
    tc = TrainConfig(env="UAVPathWide-v0", scenarios="mixed_stream")
    assert tc.scenarios == "mixed_stream"


def test_greedy_move_is_the_best_of_every_acting_heuristic():
    """Naive reference: the same draws (the generator's state put back), one heuristic at a time."""
    opts = {"greedy_move": True, "intensity_control": False}
    env = UAVPathWideEnv("C-rough", budget=2000, start="line", **opts)
    env.reset(seed=3)
    g = env.greedy_index
    assert g == REFINE + 1 and env.action_space.nvec.tolist() == [14, 4, 1]
    for _ in range(5):
        state = env.np_random.bit_generator.state
        counts = env.evaluations, env._pending_evals
        can = UAVPathEnv.action_masks(env)
        cands = []
        for a in np.flatnonzero(can):
            _, pts, res, _ = env._move(int(a), env.current)
            if res is not None:
                cands.append((res[12], np.array(pts)))
        env.np_random.bit_generator.state = state
        env.evaluations, env._pending_evals = counts
        before = env.evaluations
        _, _, _, _, info = env.step([g, 3, 0])  # AM: always taken
        assert info["step_evaluations"] == int(can.sum()) == env.evaluations - before
        tot, pts = min(cands, key=lambda c: c[0])
        assert env.current.cost.total == tot and np.array_equal(env.current.points, pts)
    with pytest.raises(ValueError, match="greedy_move"):
        UAVPathWideEnv(refine=False, greedy_move=True)


def test_greedy_then_refine_with_recentre_keeps_the_strategy():
    env = UAVPathWideEnv(
        "A-smooth", budget=3000, start="line", refine_carry="recentre", greedy_move=True
    )
    env.reset(seed=1)
    for _ in range(3):
        env.step([REFINE, 0, 0])
    es = env._es
    n = env.current.n
    while True:
        _, _, _, _, info = env.step([env.greedy_index, 3, 0])
        if info["accepted"] and env.current.n == n:
            break
        if env.current.n != n:  # an insert or delete: the mapping test covers it
            pytest.skip("greedy changed the number of points first")
    env.step([REFINE, 0, 0])
    assert env._es is es


def test_wide_refine_settings_reach_the_env_and_change_the_refine_move():
    """``wide.refine_sigma0`` / ``wide.refine_popsize``: the env a run builds, step for step."""
    from experiments.runs.config import from_mapping, to_mapping
    from experiments.runs.train_config import env_kwargs

    with pytest.raises(ValueError, match="wide.refine_sigma0"):
        WideConfig(refine_sigma0=0.0)
    with pytest.raises(ValueError, match="wide.refine_popsize"):
        WideConfig(refine_popsize=1)
    tc = TrainConfig(
        env="UAVPathWide-v0",
        wide=WideConfig(start="line", refine_sigma0=0.05, refine_popsize=12),
    )
    back = from_mapping(TrainConfig, to_mapping(tc))  # as config.yaml stores it
    kw = env_kwargs(back)
    assert kw["refine_sigma0"] == 0.05 and kw["refine_popsize"] == 12

    def first_refines(env):
        env.reset(seed=7)
        out = []
        for _ in range(3):
            env.step([REFINE, 2, 0])
            out.append((env.evaluations, env.current.points.copy()))
        return out

    built = first_refines(UAVPathWideEnv("C-rough", **{**kw, "budget": 2000}))
    direct = first_refines(
        UAVPathWideEnv("C-rough", budget=2000, start="line", refine_sigma0=0.05, refine_popsize=12)
    )
    default = first_refines(UAVPathWideEnv("C-rough", budget=2000, start="line"))
    assert [e for e, _ in built] == [13, 25, 37] == [e for e, _ in direct]  # start + 12 a gen.
    assert all(np.array_equal(a, b) for (_, a), (_, b) in zip(built, direct, strict=True))
    assert [e for e, _ in default] == [9, 17, 25]
    # the old default: a config saved without the fields builds the env it built before
    old = to_mapping(TrainConfig(env="UAVPathWide-v0"))
    del old["wide"]["refine_sigma0"], old["wide"]["refine_popsize"]
    assert env_kwargs(from_mapping(TrainConfig, old))["refine_sigma0"] == 0.075
