"""experiments.runs.training and agents.ppo: tiny PPO runs, run directories, resume, PPOSelector."""

from __future__ import annotations

import csv
import json
import pickle
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback, CallbackList

from agents.ppo import PPOSelector, policy_probabilities, resolve_policy_dir
from experiments.runs.config import load_config
from experiments.runs.training import PPOConfig, TrainConfig, train
from uavpath_env import ScenarioSet, random_scenario
from uavpath_env.envs.env import ACCEPTANCE, REWARDS, UAVPathEnv
from uavpath_env.model.scenario_io import load_scenario_set


# ------------------------------------------------------------------ fixtures and helpers
@pytest.fixture(scope="module")
def sets(tmp_path_factory) -> tuple[Path, Path]:
    d = tmp_path_factory.mktemp("sets")
    ScenarioSet(
        [random_scenario(np.random.default_rng(k), size=33, name=f"train-{k}") for k in range(2)],
        name="tiny-train",
    ).to_file(d / "train.yaml")
    ScenarioSet(
        [random_scenario(np.random.default_rng(9), size=33, name="val-9")], name="tiny-val"
    ).to_file(d / "val.yaml")
    return d / "train.yaml", d / "val.yaml"


def tiny(sets: tuple[Path, Path], run_dir: Path | str = "", **kw) -> TrainConfig:
    base = dict(
        total_timesteps=256,
        n_envs=2,
        budget=64,
        eval_freq=128,
        eval_episodes=2,
        checkpoint_freq=128,
        progress=False,
        scenarios=str(sets[0]),
        validation=str(sets[1]),
        run_dir=str(run_dir),
        ppo=PPOConfig(n_steps=128, batch_size=64, n_epochs=2, net_arch=[16]),
    )
    base.update(kw)
    return TrainConfig(**base)


class Capture:
    """Wraps ``cls.learn`` to keep the in-memory model (and optionally interrupt it)."""

    def __init__(self, mp: pytest.MonkeyPatch, cls=PPO, interrupt_at: int | None = None):
        self.models: list = []
        self.start_params: list = []
        orig = cls.learn
        cap = self

        def learn(model, *args, callback=None, **kw):
            cap.models.append(model)
            cap.start_params.append({k: v.clone() for k, v in model.policy.state_dict().items()})
            if interrupt_at is not None:

                class Stop(BaseCallback):
                    def _on_step(self) -> bool:
                        if self.model.num_timesteps >= interrupt_at:
                            raise KeyboardInterrupt
                        return True

                callback = CallbackList([callback, Stop()])
            return orig(model, *args, callback=callback, **kw)

        mp.setattr(cls, "learn", learn)


def params(path: Path, cls=PPO) -> dict[str, torch.Tensor]:
    return cls.load(path, device="cpu").policy.state_dict()


def same_params(a: dict, b: dict) -> bool:
    return a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)


def observations(val_file: Path, n: int = 12) -> list[np.ndarray]:
    """Raw observations of a short random-action episode."""
    env = UAVPathEnv(load_scenario_set(val_file), budget=64)
    obs, _ = env.reset(seed=3)
    out = [obs]
    rng = np.random.default_rng(1)
    for _ in range(n - 1):
        obs, *_ = env.step(int(rng.integers(12)))
        out.append(obs)
    return out


def rows(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def trained(sets, tmp_path_factory):
    """One tiny run (256 steps) and its in-memory model."""
    run_dir = tmp_path_factory.mktemp("runs") / "run"
    cfg = tiny(sets, run_dir)
    with pytest.MonkeyPatch.context() as mp:
        cap = Capture(mp)
        res = train(cfg, command=["train.py", "total_timesteps=256"])
    return res, cfg, cap.models[-1]


# ------------------------------------------------------------------ a run end to end
def test_run_dir_contents(trained):
    res, cfg, model = trained
    d = res.run_dir
    assert res.timesteps == 256 and not res.interrupted and res.model_path == d / "model.zip"
    for name in (
        "model.zip",
        "vecnormalize.pkl",
        "config.yaml",
        "run.json",
        "checkpoints/model.zip",
        "checkpoints/vecnormalize.pkl",
        "checkpoints/state.json",
        "evaluations.csv",
        "best/model.zip",
        "best/vecnormalize.pkl",
    ):
        assert (d / name).is_file(), name
    assert list((d / "tb").rglob("events.out.tfevents*"))
    assert not list(d.rglob(".*tmp*"))  # no temporary files left behind
    state = json.loads((d / "checkpoints" / "state.json").read_text())
    assert state["timesteps"] == 256
    evals = rows(d / "evaluations.csv")
    # periodic validations, then the final policy (after the last update)
    assert [int(r["timesteps"]) for r in evals] == [128, 256, 256]
    assert [r["phase"] for r in evals] == ["periodic", "periodic", "final"]
    assert all(float(r["mean_best_cost"]) > 0 for r in evals)
    assert state["best_validation"] == pytest.approx(min(float(r["mean_best_cost"]) for r in evals))
    assert PPO.load(d / "model.zip").num_timesteps == 256


def test_config_yaml_is_resolved(trained):
    res, cfg, _ = trained
    saved = load_config(TrainConfig, res.run_dir / "config.yaml")
    assert saved == cfg
    assert saved.run_dir == str(res.run_dir) and saved.ppo.net_arch == [16]


def test_run_json(trained):
    res, cfg, _ = trained
    meta = json.loads((res.run_dir / "run.json").read_text())
    assert meta["seed"] == cfg.seed == 0
    assert meta["command"] == ["train.py", "total_timesteps=256"]
    for pkg in ("numpy", "torch", "stable-baselines3", "python"):
        assert meta["versions"][pkg] and meta["versions"][pkg] != "not installed"
    assert meta["versions"]["numpy"] == np.__version__
    assert meta["resumed"] is False and meta["interrupted"] is False
    assert meta["timesteps"] == 256 and meta["wall_seconds"] > 0
    assert meta["started"] <= meta["finished"]


def test_same_seed_same_model(trained, sets, tmp_path):
    """PPO on CPU with one thread is bit-reproducible: equal state_dict tensors."""
    res, _, _ = trained
    again = train(tiny(sets, tmp_path / "again"))
    assert same_params(params(res.model_path), params(again.model_path))
    with (
        open(res.run_dir / "vecnormalize.pkl", "rb") as f1,
        open(again.run_dir / "vecnormalize.pkl", "rb") as f2,
    ):
        n1, n2 = pickle.load(f1), pickle.load(f2)
    assert np.array_equal(n1.obs_rms.mean, n2.obs_rms.mean)
    assert np.array_equal(n1.obs_rms.var, n2.obs_rms.var)
    assert (res.run_dir / "evaluations.csv").read_text() == (
        again.run_dir / "evaluations.csv"
    ).read_text()
    other = train(tiny(sets, tmp_path / "other", seed=1))
    assert not same_params(params(res.model_path), params(other.model_path))


def test_existing_run_dir_needs_resume(trained, sets):
    res, _, _ = trained
    with pytest.raises(ValueError, match="resume"):
        train(tiny(sets, res.run_dir))


# ------------------------------------------------------------------ save / load / PPOSelector
def test_saved_model_matches_in_memory(trained, sets):
    res, _, model = trained
    sel = PPOSelector(res.model_path)  # the final model, not best/
    assert sel.folder == res.run_dir and not sel.masks and sel.acceptance == "IE"
    venv = model.get_env()
    for obs in observations(sets[1]):
        norm = venv.normalize_obs(obs)
        np.testing.assert_allclose(sel.normalize(obs), norm, rtol=1e-6, atol=1e-6)
        want = policy_probabilities(model, norm)
        got = sel.action_probabilities(obs)
        assert got.shape == (12,) and got.sum() == pytest.approx(1.0)
        np.testing.assert_allclose(got, want, atol=1e-6)
        action, _ = sel.predict(obs, deterministic=True)
        assert action == int(np.argmax(want))
        assert action == int(model.predict(norm, deterministic=True)[0])
        batched, _ = sel.predict(obs[None, :], deterministic=True)
        assert batched.shape == (1,) and int(batched[0]) == action


def test_stochastic_actions_follow_rng(trained, sets):
    res, _, model = trained
    obs_list = observations(sets[1])
    a = PPOSelector(res.model_path, rng=np.random.default_rng(5))
    b = PPOSelector(res.model_path, rng=np.random.default_rng(5))
    ref_rng = np.random.default_rng(5)
    venv = model.get_env()
    acts_a = [a.predict(o)[0] for o in obs_list]
    acts_b = [b.predict(o)[0] for o in obs_list]
    ref = []
    for o in obs_list:
        p = policy_probabilities(model, venv.normalize_obs(o))
        ref.append(int(ref_rng.choice(12, p=p)))
    assert acts_a == acts_b == ref
    c = PPOSelector(res.model_path, rng=np.random.default_rng(6))
    acts_c = [c.predict(o)[0] for o in obs_list * 3]
    acts_a2 = [
        PPOSelector(res.model_path, rng=np.random.default_rng(5)).predict(o)[0]
        for o in obs_list * 3
    ]
    assert acts_c != acts_a2


def test_selector_from_run_dir_prefers_best(trained):
    res, _, _ = trained
    assert resolve_policy_dir(res.run_dir) == res.run_dir / "best"
    assert resolve_policy_dir(res.run_dir / "model.zip") == res.run_dir
    sel = PPOSelector(res.run_dir)
    assert sel.folder == res.run_dir / "best"
    assert sel.config["seed"] == 0  # config.yaml found in the parent folder
    assert sel.obs_rms is not None


def test_numpy_fast_path_equals_torch(trained, sets):
    res, _, _ = trained
    sel = PPOSelector(res.run_dir)
    assert sel._numpy_net is not None
    rng = np.random.default_rng(0)
    for o in list(rng.normal(size=(8, sel.model.observation_space.shape[0])).astype(np.float32)) + [
        sel.normalize(x) for x in observations(sets[1], 4)
    ]:
        np.testing.assert_allclose(
            sel._probs(o, None), policy_probabilities(sel.model, o), atol=1e-6
        )
        mask = np.arange(12) % 3 != 0
        p = sel._probs(o, mask)
        np.testing.assert_allclose(p, policy_probabilities(sel.model, o, mask), atol=1e-6)
        assert np.all(p[~mask] == 0) and p.sum() == pytest.approx(1.0)


def test_missing_model(tmp_path):
    with pytest.raises(ValueError, match="no PPO model"):
        PPOSelector(tmp_path / "nothing")
    with pytest.raises(ValueError, match="no PPO model"):
        PPOSelector(tmp_path)


def test_corrupt_model(tmp_path):
    (tmp_path / "model.zip").write_bytes(b"not a zip file")
    with pytest.raises(ValueError, match="cannot load"):
        PPOSelector(tmp_path)


def test_incompatible_model(tmp_path):
    import gymnasium as gym

    env = gym.make("CartPole-v1")
    model = PPO(
        "MlpPolicy",
        env,
        n_steps=32,
        batch_size=32,
        n_epochs=1,
        policy_kwargs={"net_arch": [8]},
        seed=0,
        device="cpu",
    )
    model.learn(32)
    (tmp_path / "cartpole").mkdir()
    model.save(tmp_path / "cartpole" / "model.zip")
    env.close()
    with pytest.raises(ValueError, match="observation space"):
        PPOSelector(tmp_path / "cartpole")


# ------------------------------------------------------------------ resume
def test_resume_continues_from_checkpoint(sets, tmp_path):
    run = tmp_path / "run"
    first = train(tiny(sets, run))
    assert first.timesteps == 256
    ck_params = params(run / "checkpoints" / "model.zip")
    with pytest.MonkeyPatch.context() as mp:
        cap = Capture(mp)
        res = train(tiny(sets, total_timesteps=512), resume=run, command=["resume"])
    assert res.run_dir == run and res.timesteps == 512 and not res.interrupted
    # learning restarted from the checkpoint's weights and step count
    assert same_params(cap.start_params[0], ck_params)
    assert PPO.load(run / "model.zip").num_timesteps == 512
    assert json.loads((run / "checkpoints" / "state.json").read_text())["timesteps"] == 512
    assert [int(r["timesteps"]) for r in rows(run / "evaluations.csv")] == [
        128,
        256,
        256,
        384,
        512,
        512,
    ]
    meta = json.loads((run / "run.json").read_text())
    assert meta["resumed"] is True and meta["timesteps"] == 512
    # the original command is kept; each resume is appended
    assert meta["command"] == sys.argv and [r["command"] for r in meta["resumes"]] == [["resume"]]
    assert meta["resumes"][0]["from_timesteps"] == 256
    # the given config is saved as the run's (run_dir kept)
    saved = load_config(TrainConfig, run / "config.yaml")
    assert saved.total_timesteps == 512 and saved.run_dir == str(run)
    assert saved == tiny(sets, run, total_timesteps=512)


def test_resume_without_cfg_is_a_no_op_for_a_finished_run(sets, tmp_path):
    run = tmp_path / "run"
    train(tiny(sets, run))
    before = params(run / "model.zip")
    res = train(resume=run)
    assert res.timesteps == 256 and same_params(before, params(run / "model.zip"))


def test_resume_not_a_run_dir(tmp_path):
    with pytest.raises(ValueError, match="not a run directory"):
        train(resume=tmp_path / "nonexistent")


def test_resume_takes_eval_freq_from_cfg(sets, tmp_path):
    run = tmp_path / "run"
    train(tiny(sets, run))
    train(tiny(sets, total_timesteps=512, eval_freq=0), resume=run)
    # no validation rows added by the resumed part
    assert [int(r["timesteps"]) for r in rows(run / "evaluations.csv")] == [128, 256, 256]


# ------------------------------------------------------------------ interruption
def test_interrupted_run_keeps_a_checkpoint(sets, tmp_path):
    run = tmp_path / "run"
    with pytest.MonkeyPatch.context() as mp:
        cap = Capture(mp, interrupt_at=384)
        res = train(tiny(sets, run, total_timesteps=512, checkpoint_freq=256))
    model = cap.models[0]
    # saved at the interruption itself, with the steps that count: those of the completed
    # rollouts (256-step rollouts; the one interrupted at 384 is collected again on resume)
    assert res.interrupted and res.timesteps == 256
    state = json.loads((run / "checkpoints" / "state.json").read_text())
    assert state["timesteps"] == 256
    loaded = PPO.load(run / "checkpoints" / "model.zip", device="cpu")
    assert loaded.num_timesteps == 256
    assert same_params(loaded.policy.state_dict(), model.policy.state_dict())
    assert (run / "checkpoints" / "vecnormalize.pkl").is_file()
    sel = PPOSelector(run / "checkpoints")
    assert sel.predict(observations(sets[1], 1)[0])[0] in range(12)
    meta = json.loads((run / "run.json").read_text())
    assert meta["interrupted"] is True and meta["timesteps"] == 256
    assert not (run / "model.zip").exists()  # no final model for an unfinished run
    # and it resumes from there
    with pytest.MonkeyPatch.context() as mp:
        cap2 = Capture(mp)
        res2 = train(tiny(sets, total_timesteps=512), resume=run)
    assert same_params(cap2.start_params[0], loaded.policy.state_dict())
    # it ends where an uninterrupted run ends
    assert not res2.interrupted and res2.timesteps == 512
    assert (run / "model.zip").is_file()


# ------------------------------------------------------------------ MaskablePPO
def test_masks_trains_maskable_ppo(sets, tmp_path):
    from sb3_contrib import MaskablePPO

    run = tmp_path / "run"
    with pytest.MonkeyPatch.context() as mp:
        cap = Capture(mp, cls=MaskablePPO)
        res = train(tiny(sets, run, masks=True, eval_freq=0))
    assert isinstance(cap.models[0], MaskablePPO) and res.timesteps == 256
    assert MaskablePPO.load(run / "model.zip").num_timesteps == 256
    assert not (run / "evaluations.csv").exists()  # eval_freq=0
    assert (run / "best" / "model.zip").is_file()  # the final model is copied to best/
    sel = PPOSelector(run)
    assert sel.masks and isinstance(sel.model, MaskablePPO)
    from agents.runner import run_agent

    r = run_agent(sel, load_scenario_set(sets[1])[0], 0, budget=40, max_steps=400)
    assert r.evaluations == 40 and r.best_total > 0


def test_masked_wide_policy_evaluates_in_run_and_masks_each_component(sets, tmp_path):
    """MaskablePPO on ``UAVPathWide-v0``: the in-run evaluation runs (it crashed on
    sb3-contrib's MaskableMultiCategorical), and masked probabilities are 0 with
    every component's block summing to 1, the torch and numpy paths alike."""
    from sb3_contrib import MaskablePPO

    from experiments.runs.train_config import WideConfig

    run = tmp_path / "run"
    train(tiny(sets, run, masks=True, env="UAVPathWide-v0", wide=WideConfig(start="line")))
    got = [(r["timesteps"], r["phase"]) for r in rows(run / "evaluations.csv")]
    assert got == [("128", "periodic"), ("256", "periodic"), ("256", "final")]
    sel = PPOSelector(run)
    assert sel.masks and isinstance(sel.model, MaskablePPO)
    env = sel.make_env(load_scenario_set(sets[1])[0], budget=64)
    obs, _ = env.reset(seed=0)
    mask = env.action_masks().copy()
    mask[[0, 12]] = False  # K1 and refine cannot be chosen
    obs_n = sel.normalize(obs)
    p = policy_probabilities(sel.model, obs_n, mask)
    nvec = sel.nvec
    assert p.shape == (int(nvec.sum()),) and list(nvec) == [13, 4, 4]
    assert np.all(p[~mask] == 0.0) and np.all(p[mask] > 0.0)
    ends = np.cumsum(nvec)
    assert np.allclose([p[a:b].sum() for a, b in zip(ends - nvec, ends)], 1.0)
    unmasked = policy_probabilities(sel.model, obs_n)
    assert unmasked[0] > 0.0 and unmasked[12] > 0.0
    assert np.allclose(sel.action_probabilities(obs, mask), p, atol=1e-6)


# ------------------------------------------------------------------ invalid configs
@pytest.mark.parametrize(
    "kw, match",
    [
        ({"total_timesteps": 0}, "total_timesteps"),
        ({"n_envs": 0}, "n_envs"),
        ({"budget": -1}, "budget"),
        ({"eval_episodes": 0}, "eval_episodes"),
        ({"checkpoint_freq": 0}, "checkpoint_freq"),
        ({"eval_freq": -1}, "eval_freq"),
        ({"ppo": PPOConfig(n_steps=16, batch_size=64)}, "batch_size"),
    ],
)
def test_invalid_train_config(kw, match):
    with pytest.raises(ValueError, match=match):
        TrainConfig(**({"n_envs": 2} | kw))


def test_batch_size_bound_uses_n_envs():
    TrainConfig(n_envs=4, ppo=PPOConfig(n_steps=16, batch_size=64))  # 64 <= 16 x 4
    with pytest.raises(ValueError, match=r"batch_size \(65\)"):
        TrainConfig(n_envs=4, ppo=PPOConfig(n_steps=16, batch_size=65))


def test_unknown_acceptance_and_reward_list_valid():
    with pytest.raises(ValueError) as err:
        TrainConfig(acceptance="XX")
    assert "XX" in str(err.value) and all(a in str(err.value) for a in ACCEPTANCE)
    with pytest.raises(ValueError) as err:
        TrainConfig(reward="nope")
    assert "nope" in str(err.value) and all(r in str(err.value) for r in REWARDS)
    with pytest.raises(ValueError, match="reward"):
        load_config(TrainConfig, overrides=["reward=nope"])


# ------------------------------------------------------------------ learning-rate schedules
class LearningRates:
    """Records the optimizer's learning rate at each PPO update (after SB3 sets it)."""

    def __init__(self, mp: pytest.MonkeyPatch):
        self.rates: list[float] = []
        orig = PPO._update_learning_rate
        rec = self

        def update(model, optimizers):
            orig(model, optimizers)
            rec.rates.append(float(model.policy.optimizer.param_groups[0]["lr"]))

        mp.setattr(PPO, "_update_learning_rate", update)


@pytest.mark.parametrize("schedule", ["constant", "linear"])
def test_lr_schedule_sets_the_rate_of_each_update(sets, tmp_path, schedule):
    """Updates at 256 and 512 of 512 steps: ``linear`` gives lr x 1/2 and lr x 0."""
    lr = 4e-4
    ppo = PPOConfig(
        n_steps=128,
        batch_size=64,
        n_epochs=2,
        net_arch=[16],
        learning_rate=lr,
        lr_schedule=schedule,
    )
    with pytest.MonkeyPatch.context() as mp:
        rec = LearningRates(mp)
        train(tiny(sets, tmp_path / "run", total_timesteps=512, eval_freq=0, ppo=ppo))
    want = [lr, lr] if schedule == "constant" else [lr / 2, 0.0]
    assert rec.rates == pytest.approx(want, abs=1e-12)
    # the saved model keeps its schedule and loads for evaluation
    loaded = PPO.load(tmp_path / "run" / "model.zip", device="cpu")
    assert loaded.lr_schedule(0.25) == pytest.approx(lr * (0.25 if schedule == "linear" else 1))
    sel = PPOSelector(tmp_path / "run")
    assert sel.predict(observations(sets[1], 1)[0])[0] in range(12)


def test_a_resumed_linear_schedule_continues_where_it_stopped(sets, tmp_path):
    """Interrupted after the update at 256 of 512 steps, the resumed update at 512 gets lr x 0."""
    lr = 4e-4
    ppo = PPOConfig(
        n_steps=128,
        batch_size=64,
        n_epochs=2,
        net_arch=[16],
        learning_rate=lr,
        lr_schedule="linear",
    )
    run = tmp_path / "run"
    cfg = tiny(sets, run, total_timesteps=512, checkpoint_freq=256, eval_freq=0, ppo=ppo)
    with pytest.MonkeyPatch.context() as mp:
        rec = LearningRates(mp)
        Capture(mp, interrupt_at=384)
        assert train(cfg).interrupted
    assert rec.rates == pytest.approx([lr / 2])
    with pytest.MonkeyPatch.context() as mp:
        rec = LearningRates(mp)
        res = train(tiny(sets, total_timesteps=512, eval_freq=0, ppo=ppo), resume=run)
    assert res.timesteps == 512 and rec.rates == pytest.approx([0.0], abs=1e-12)


def test_lr_schedule_values():
    from experiments.runs.training import ppo_learning_rate

    # the constant schedule passes the float itself (models built as before the option)
    got = ppo_learning_rate(PPOConfig(learning_rate=2e-4))
    assert type(got) is float and got == 2e-4
    lin = ppo_learning_rate(PPOConfig(learning_rate=2e-4, lr_schedule="linear"))
    assert [lin(p) for p in (1.0, 0.5, 0.0)] == pytest.approx([2e-4, 1e-4, 0.0])
    with pytest.raises(ValueError, match="ppo.lr_schedule"):
        PPOConfig(lr_schedule="cosine")
    cfg = load_config(TrainConfig, overrides=["ppo.lr_schedule=linear"])
    assert cfg.ppo.lr_schedule == "linear"


# ------------------------------------------------------------------ budgets per training env
def test_train_budgets_are_cycled_over_the_training_envs(sets, tmp_path):
    """Env ``i`` gets ``train_budgets[i % len]``: its episodes end at that many evaluations."""
    from experiments.runs.training import make_training_envs

    venv = make_training_envs(sets[0], 3, 5, budget=64, budgets=[20, 50])
    try:
        assert [e.unwrapped.budget for e in venv.envs] == [20, 50, 20]
        assert [w.env._max_episode_steps for w in venv.envs] == [20, 50, 20]  # the TimeLimits
        rng = np.random.default_rng(0)
        for env, budget in zip(venv.envs, [20, 50, 20]):
            env.reset(seed=1)
            done = False
            while not done:
                _, _, term, trunc, _ = env.step(int(rng.integers(12)))
                done = term or trunc
            u = env.unwrapped
            # the episode ends at its own budget (or its TimeLimit of as many steps)
            assert u.evaluations <= budget and (u.evaluations == budget or u.steps == budget)
            assert u.evaluations > 20 or budget == 20
    finally:
        venv.close()
    # without train_budgets every env has ``budget``
    plain = make_training_envs(sets[0], 2, 5, budget=64)
    assert [e.unwrapped.budget for e in plain.envs] == [64, 64]
    plain.close()


def test_train_budgets_reach_the_training_envs_and_not_the_validation(sets, tmp_path, monkeypatch):
    from experiments.runs import training

    seen: list[list[int]] = []
    orig = training.make_training_envs

    def spy(*args, **kw):
        venv = orig(*args, **kw)
        seen.append([e.unwrapped.budget for e in venv.envs])
        return venv

    monkeypatch.setattr(training, "make_training_envs", spy)
    cfg = tiny(sets, tmp_path / "run", total_timesteps=128, eval_freq=128, train_budgets=[40, 80])
    train(cfg)
    assert seen == [[40, 80]]
    saved = load_config(TrainConfig, tmp_path / "run" / "config.yaml")
    assert saved.train_budgets == [40, 80] and saved.budget == 64
    assert training.env_kwargs(saved)["budget"] == 64  # the in-run validation's env


@pytest.mark.parametrize(
    "budgets, match",
    [([0], r"train_budgets\[0\]"), ([10, True], r"train_budgets\[1\]"), ([1, 2, 3], "n_envs")],
)
def test_invalid_train_budgets_name_the_field(budgets, match):
    with pytest.raises(ValueError, match=match):
        TrainConfig(n_envs=2, train_budgets=budgets)
