"""train.py / eval.py / python -m experiments.runs.mainjob: exit codes and messages."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from experiments.runs import cli
from uavpath_env import ScenarioSet, random_scenario

ROOT = Path(__file__).resolve().parents[1]


def run(*args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, *args], cwd=ROOT, capture_output=True, text=True, timeout=timeout
    )


def assert_clean_error(p: subprocess.CompletedProcess, *words: str) -> str:
    """Exit status 2, a one-line ``error: ...`` message, no traceback."""
    assert p.returncode == 2, (p.returncode, p.stdout, p.stderr)
    assert "Traceback" not in p.stderr and "Traceback" not in p.stdout
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), p.stderr
    for w in words:
        assert w in lines[0], (w, lines[0])
    return lines[0]


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> dict[str, Path]:
    d = tmp_path_factory.mktemp("cli")
    ScenarioSet(
        [random_scenario(np.random.default_rng(3), size=33, name="s3")], name="one"
    ).to_file(d / "one.yaml")
    ScenarioSet(
        [random_scenario(np.random.default_rng(k), size=33, name=f"t{k}") for k in range(2)],
        name="two",
    ).to_file(d / "two.yaml")
    (d / "empty.yaml").write_text(yaml.safe_dump({"name": "empty", "scenarios": []}))
    import gymnasium as gym
    from stable_baselines3 import PPO

    env = gym.make("CartPole-v1")
    (d / "cartpole").mkdir()
    PPO(
        "MlpPolicy", env, n_steps=32, batch_size=32, policy_kwargs={"net_arch": [8]}, device="cpu"
    ).save(d / "cartpole" / "model.zip")
    env.close()
    return {
        "one": d / "one.yaml",
        "two": d / "two.yaml",
        "empty": d / "empty.yaml",
        "cartpole": d / "cartpole",
        "dir": d,
    }


# ------------------------------------------------------------------ eval.py
def test_eval_runs(files, tmp_path):
    out = tmp_path / "out"
    p = run(
        "eval.py",
        "agents=[SR-IE]",
        "seeds=1",
        "budget=30",
        f"scenarios={files['one']}",
        f"out={out}",
        "n_jobs=1",
        "progress=false",
    )
    assert p.returncode == 0, p.stderr
    assert "Traceback" not in p.stderr
    df = pd.read_csv(out / "results.csv")
    assert len(df) == 1 and df["agent"].iloc[0] == "SR-IE" and df["evaluations"].iloc[0] == 30
    assert (out / "report.md").is_file() and f"results: {out / 'results.csv'}" in p.stdout
    meta = json.loads((out / "run.json").read_text())
    assert meta["command"][0] == "eval.py" and "seeds=1" in meta["command"]


@pytest.mark.slow  # a long end-to-end check: make test-slow
def test_eval_parallel_compiles_in_fresh_workers(files, tmp_path):
    """Worker processes that compile the kernels themselves (an empty numba cache, as
    on a fresh checkout) must run: the first ``make run`` on a new machine does this."""
    import os

    out = tmp_path / "out"
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba-cache"))
    p = subprocess.run(
        [
            sys.executable,
            "eval.py",
            "agents=[SR-IE,GR-AM]",
            "seeds=2",
            "budget=40",
            f"scenarios={files['one']}",
            f"out={out}",
            "n_jobs=2",
            "progress=false",
            "report=false",
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300,
        env=env,
    )
    assert p.returncode == 0, p.stderr[-2000:]
    df = pd.read_csv(out / "results.csv")
    assert len(df) == 4 and (df["evaluations"] == 40).all()


def eval_args(files, tmp_path, *extra: str) -> list[str]:
    return [
        "eval.py",
        "agents=[SR-IE]",
        "seeds=1",
        "budget=30",
        f"scenarios={files['one']}",
        f"out={tmp_path / 'out'}",
        "n_jobs=1",
        "progress=false",
        *extra,
    ]


@pytest.mark.parametrize(
    "extra, words",
    [
        (["agents=[NOPE-IE]"], ["NOPE", "valid"]),
        (["bogus=1"], ["bogus"]),
        (["seeds=0"], ["seeds"]),
        (["seeds=many"], ["seeds"]),
        (["budget_mode=steps"], ["budget_mode"]),
        (["agents=[PPO:/nonexistent/run]"], ["/nonexistent/run"]),
        (["scenarios=/nonexistent/set.yaml"], ["/nonexistent/set.yaml"]),
        (["--config", "/nonexistent/eval.yaml"], ["/nonexistent/eval.yaml"]),
    ],
)
def test_eval_bad_input(files, tmp_path, extra, words):
    assert_clean_error(run(*eval_args(files, tmp_path, *extra)), *words)


def test_eval_empty_scenario_set(files, tmp_path):
    assert_clean_error(run(*eval_args(files, tmp_path, f"scenarios={files['empty']}")), "empty")


@pytest.mark.slow  # heavy end-to-end; kept out of make test's 10-minute budget
def test_eval_incompatible_model(files, tmp_path):
    assert_clean_error(
        run(*eval_args(files, tmp_path, f"agents=[PPO:{files['cartpole']}]")), "observation space"
    )


def test_eval_bad_option_shows_usage():
    p = run("eval.py", "--bogus")
    assert p.returncode == 2 and "Traceback" not in p.stderr
    assert "usage: eval.py" in p.stderr and "error: " in p.stderr


def test_eval_help():
    p = run("eval.py", "--help")
    assert p.returncode == 0 and "usage: eval.py" in p.stdout and "key=value" in p.stdout


# ------------------------------------------------------------------ train.py
@pytest.mark.parametrize(
    "args, words",
    [
        (["total_timesteps=0"], ["total_timesteps"]),
        (["--resume", "/nonexistent/run"], ["/nonexistent/run"]),
        (["bogus=1"], ["bogus"]),
        (["ppo.bogus=1"], ["ppo.bogus"]),
        (["acceptance=XX"], ["acceptance", "IE"]),
        (["ppo.batch_size=100000"], ["batch_size"]),
    ],
)
def test_train_bad_input(args, words):
    assert_clean_error(run("train.py", *args), *words)


@pytest.fixture(scope="module")
def train_run(files):
    run_dir = files["dir"] / "trainrun"
    args = [
        "total_timesteps=256",
        "n_envs=2",
        "ppo.n_steps=128",
        "ppo.batch_size=64",
        "ppo.n_epochs=2",
        "ppo.net_arch=[16]",
        "budget=64",
        "eval_freq=128",
        "eval_episodes=2",
        "checkpoint_freq=128",
        "progress=false",
        f"scenarios={files['two']}",
        f"validation={files['one']}",
        f"run_dir={run_dir}",
    ]
    return run_dir, args, run("train.py", *args)


def test_train_runs(train_run):
    run_dir, args, p = train_run
    assert p.returncode == 0, p.stderr
    assert "Traceback" not in p.stderr
    assert "finished: 256 steps" in p.stdout and str(run_dir) in p.stdout
    for name in (
        "model.zip",
        "vecnormalize.pkl",
        "config.yaml",
        "best/model.zip",
        "checkpoints/state.json",
        "evaluations.csv",
    ):
        assert (run_dir / name).is_file(), name
    meta = json.loads((run_dir / "run.json").read_text())
    assert meta["command"] == ["train.py", *args] and meta["timesteps"] == 256
    saved = yaml.safe_load((run_dir / "config.yaml").read_text())
    assert saved["ppo"]["net_arch"] == [16] and saved["total_timesteps"] == 256


@pytest.mark.slow  # heavy end-to-end; kept out of make test's 10-minute budget
def test_train_resume_finished_run(train_run):
    run_dir, _, p0 = train_run
    assert p0.returncode == 0
    p = run("train.py", "--resume", str(run_dir))
    assert p.returncode == 0 and "Traceback" not in p.stderr, p.stderr


def test_train_resume_with_override_keeps_run_total(tmp_path, monkeypatch):
    import experiments.runs.training

    run_dir = tmp_path / "run"
    run_dir.mkdir()
    (run_dir / "config.yaml").write_text(yaml.safe_dump({"total_timesteps": 256}))
    seen = {}

    def fake_train(cfg=None, *, resume=None, command=None):
        seen["cfg"], seen["resume"] = cfg, resume
        return experiments.runs.training.TrainResult(run_dir, run_dir / "model.zip", 0, 0.0, False)

    monkeypatch.setattr(cli, "train", fake_train)
    assert cli.train_main(["--resume", str(run_dir), "progress=false"]) == 0
    assert seen["resume"] == str(run_dir)
    assert seen["cfg"] is None or seen["cfg"].total_timesteps == 256


# ------------------------------------------------------------------ in-process pieces
def test_guarded_exit_codes(capsys):
    def bad(argv):
        raise ValueError("nope\n")

    def interrupted(argv):
        raise KeyboardInterrupt

    assert cli.guarded(bad)([]) == 2
    assert "error: nope" in capsys.readouterr().err
    assert cli.guarded(interrupted)([]) == 130
    assert cli.guarded(lambda argv: len(argv))(["a", "b"]) == 2


def test_train_main_in_process_passes_config(tmp_path, monkeypatch):
    import experiments.runs.training

    seen = {}

    def fake_train(cfg=None, *, resume=None, command=None):
        seen.update(cfg=cfg, resume=resume, command=command)
        return experiments.runs.training.TrainResult(tmp_path, tmp_path / "model.zip", 7, 0.0, True)

    monkeypatch.setattr(cli, "train", fake_train)
    f = tmp_path / "c.yaml"
    f.write_text("seed: 4\n")
    # an interrupted run exits 130, like Ctrl-C
    assert cli.train_main(["--config", str(f), "ppo.learning_rate=1e-4"]) == 130
    assert seen["cfg"].seed == 4 and seen["cfg"].ppo.learning_rate == 1e-4
    assert seen["resume"] is None
    assert seen["command"] == ["train.py", "--config", str(f), "ppo.learning_rate=1e-4"]


# ------------------------------------------------------------------ the main job
def test_mainjob_bad_input(tmp_path):
    p = run(
        "-m",
        "experiments.runs.mainjob",
        "--timesteps",
        "0",
        "--runs",
        str(tmp_path / "r"),
        "--out",
        str(tmp_path / "o"),
    )
    assert_clean_error(p, "total_timesteps")


def test_mainjob_bad_input_keeps_previous_run(tmp_path):
    runs = tmp_path / "r"
    runs.mkdir()
    (runs / "keep.txt").write_text("previous run")
    p = run(
        "-m",
        "experiments.runs.mainjob",
        "--timesteps",
        "0",
        "--runs",
        str(runs),
        "--out",
        str(tmp_path / "o"),
    )
    assert p.returncode == 2
    assert (runs / "keep.txt").is_file()


def test_mainjob_bad_budgets(tmp_path):
    p = run(
        "-m",
        "experiments.runs.mainjob",
        "--budgets",
        "1000,lots",
        "--runs",
        str(tmp_path / "r"),
        "--out",
        str(tmp_path / "o"),
    )
    assert_clean_error(p, "--budgets")
    assert not (tmp_path / "r").exists()


@pytest.mark.slow  # heavy end-to-end; kept out of make test's 10-minute budget
def test_tools_bad_input_is_one_line(tmp_path):
    for tool, args, field in (
        ("tools/run_headline.py", ["--sets", "test,nowhere"], "nowhere"),
        ("tools/run_headline.py", ["--seeds", "many"], "--seeds"),
        ("tools/tune_baselines.py", ["--families", "CMA-ES,PSO"], "--families"),
        ("tools/tune_baselines.py", ["--seeds", "0"], "--seeds"),
    ):
        p = run(tool, *args, "--out", str(tmp_path / "o"))
        assert_clean_error(p, field)


def test_mainjob_trains_with_the_shipped_recipe_budgets_included():
    """The short training takes every recipe field of ppo-default's config.yaml; the
    shipped model was trained at 1,000 and 5,000 evaluations an episode (before,
    ``train_budgets`` was not a recipe field and the main job trained at one budget)."""
    import yaml

    from agents.ppo import DEFAULT_POLICY
    from experiments.runs.config import from_mapping
    from experiments.runs.mainjob import RECIPE_KEYS, shipped_recipe
    from experiments.runs.train_config import TrainConfig

    saved = yaml.safe_load((DEFAULT_POLICY / "config.yaml").read_text(encoding="utf-8"))
    got = shipped_recipe()
    assert got == {k: saved[k] for k in RECIPE_KEYS if k in saved}
    assert got["train_budgets"] == saved["train_budgets"] == [1000, 5000]
    cfg = from_mapping(TrainConfig, {**got, "total_timesteps": 64, "budget": 1000})
    assert cfg.train_budgets == [1000, 5000] and cfg.n_envs == saved["n_envs"]
