"""Training and evaluating PPO on UAVPathWide-v0 and the instance stream (issue 12)."""

import shutil

import numpy as np
import pytest
import yaml

from agents.ppo import PPOSelector, policy_probabilities, sample_action
from agents.runner import run_agent
from experiments.runs.config import from_mapping
from experiments.runs.training import TrainConfig, train


@pytest.fixture(scope="module")
def wide_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("wide") / "run"
    cfg = from_mapping(
        TrainConfig,
        {
            "env": "UAVPathWide-v0",
            "scenarios": "stream",
            "wide": {"start": "line"},
            "reward": "new_best",
            "total_timesteps": 256,
            "n_envs": 2,
            "budget": 80,
            "eval_freq": 128,
            "eval_episodes": 2,
            "checkpoint_freq": 128,
            "run_dir": str(out),
            "progress": False,
            "ppo": {"n_steps": 64, "batch_size": 64, "n_epochs": 1},
        },
    )
    train(cfg)
    return out


def test_trained_wide_policy_loads_and_repeats(wide_run):
    saved = yaml.safe_load((wide_run / "config.yaml").read_text())
    assert saved["env"] == "UAVPathWide-v0" and saved["scenarios"] == "stream"
    a = PPOSelector(wide_run, label="W")
    assert a.env_id == "UAVPathWide-v0" and a.nvec.tolist() == [13, 4, 4]
    env = a.make_env("A-smooth", budget=50)
    assert env.start == "line" and env.action_space.nvec.tolist() == [13, 4, 4]
    r1 = a.solve("B-smooth", 3, budget=120)
    r2 = a.solve("B-smooth", 3, budget=120)
    assert r1.evaluations == 120 and np.array_equal(r1.trace, r2.trace)
    assert not np.array_equal(r1.trace, a.solve("B-smooth", 4, budget=120).trace)
    r = run_agent(a, "A-smooth", 0, budget=60, max_steps=500)
    assert len(r.actions) == r.steps and (r.actions < 13 * 4 * 4).all()


def test_numpy_net_matches_torch_per_component(wide_run):
    a = PPOSelector(wide_run)
    assert a._numpy_net is not None
    rng = np.random.default_rng(0)
    for _ in range(5):
        o = rng.normal(size=a.model.observation_space.shape).astype(np.float32)
        p = a._probs(o, None)
        q = policy_probabilities(a.model, o)
        assert np.allclose(p, q, atol=1e-6)
        for lo, hi in ((0, 13), (13, 17), (17, 21)):
            assert p[lo:hi].sum() == pytest.approx(1.0)


def test_sample_action_draws_each_component_with_its_block():
    nvec = np.array([3, 2])
    p = np.array([0.0, 1.0, 0.0, 0.0, 1.0])
    for seed in range(5):
        assert sample_action(p, nvec, np.random.default_rng(seed)).tolist() == [1, 1]
    assert sample_action(np.array([0.0, 0.0, 1.0]), np.array([3]), np.random.default_rng(0)) == 2


def test_a_policy_whose_config_names_another_env_is_rejected(wide_run, tmp_path):
    bad = tmp_path / "bad"
    shutil.copytree(wide_run, bad)
    cfg = yaml.safe_load((bad / "config.yaml").read_text())
    cfg["env"] = "UAVPath-v0"
    (bad / "config.yaml").write_text(yaml.safe_dump(cfg))
    with pytest.raises(ValueError, match="space"):
        PPOSelector(bad)
    cfg["env"] = "Pong-v5"
    (bad / "config.yaml").write_text(yaml.safe_dump(cfg))
    with pytest.raises(ValueError, match="env"):
        PPOSelector(bad)


def test_eval_runs_a_wide_policy(wide_run, tmp_path):
    from experiments.runs.evaluation import EvalConfig, evaluate

    out = evaluate(
        EvalConfig(
            agents=[f"PPO:{wide_run}", "SR-IE"],
            scenarios="uavpath_env/data/scenarios/validation.yaml",
            seeds=1,
            budget=60,
            n_jobs=1,
            out=str(tmp_path / "ev"),
            progress=False,
            report=False,
        )
    )
    import pandas as pd

    df = pd.read_csv(tmp_path / "ev" / "results.csv")
    assert set(df.agent) == {"PPO[run]", "SR-IE"} and (df.evaluations == 60).all()
    assert out is not None


@pytest.mark.parametrize(
    "bad,field",
    [({"env": "CartPole-v1"}, "env"), ({"wide": {"start": "x"}}, "wide.start")],
)
def test_bad_train_config_names_the_field(bad, field):
    with pytest.raises(ValueError, match=field):
        from_mapping(TrainConfig, bad)


def test_refine_only_agent_is_the_refine_loop():
    from agents.registry import make_agent
    from uavpath_env.envs.wide_env import REFINE, UAVPathWideEnv

    a = make_agent("refine")
    assert a.name == "REFINE" and make_agent("REFINE-random").name == "REFINE-random"
    r = a.solve("C-rough", 2, budget=300)
    env = UAVPathWideEnv("C-rough", budget=300, start="line")
    env_seed = int(np.random.SeedSequence(2).spawn(2)[0].generate_state(1, dtype=np.uint32)[0])
    env.reset(seed=env_seed)
    while not env.step([REFINE, 0, 0])[3]:
        pass
    assert r.evaluations == 300 and np.array_equal(r.trace, np.array(env.trace))


def test_an_issue24_policy_trains_on_the_mixed_stream_and_loads(tmp_path):
    out = tmp_path / "run24"
    wide = {
        "start": "line",
        "refine_carry": "recentre",
        "aimed_refine": True,
        "sigma_control": True,
        "scale_free_obs": True,
    }
    cfg = from_mapping(
        TrainConfig,
        {
            "env": "UAVPathWide-v0",
            "scenarios": "mixed_stream",
            "wide": wide,
            "total_timesteps": 128,
            "n_envs": 1,
            "budget": 60,
            "eval_freq": 128,
            "eval_episodes": 1,
            "checkpoint_freq": 128,
            "run_dir": str(out),
            "progress": False,
            "ppo": {"n_steps": 64, "batch_size": 64, "n_epochs": 1},
        },
    )
    train(cfg)
    a = PPOSelector(out, label="W24")
    assert a.nvec.tolist() == [14, 4, 4, 3]
    env = a.make_env("A-smooth", budget=50)
    assert env.refine_carry == "recentre" and env.scale_free_obs
    r1 = a.solve("B-smooth", 3, budget=100)
    r2 = a.solve("B-smooth", 3, budget=100)
    assert r1.evaluations == 100 and np.array_equal(r1.trace, r2.trace)
    r = run_agent(a, "A-smooth", 0, budget=60, max_steps=500)
    assert len(r.actions) == r.steps and (r.actions < 14 * 4 * 4 * 3).all()
