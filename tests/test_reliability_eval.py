"""Issue 11: eval.py survives kills, continues where it stopped, and fails in one line.

Each test fails on the code before the fix for the reason in its docstring.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

import experiments.runs.evaluation as evaluation
from agents.registry import clear_policy_cache
from experiments.runs import cli
from experiments.runs.evaluation import RESULT_COLUMNS, EvalConfig, evaluate
from experiments.runs.training import PPOConfig, TrainConfig, train
from uavpath_env import ScenarioSet, random_scenario

ROOT = Path(__file__).resolve().parents[1]
_REAL = evaluation.run_job


@pytest.fixture(scope="module")
def one(tmp_path_factory) -> Path:
    f = tmp_path_factory.mktemp("sets") / "one.yaml"
    ScenarioSet(
        [random_scenario(np.random.default_rng(3), size=33, name="s3")], name="one"
    ).to_file(f)
    return f


def cfg(one: Path, out: Path, **kw) -> EvalConfig:
    base = dict(
        agents=["SR-IE", "GR-IE"],
        scenarios=str(one),
        seeds=3,
        budget=40,
        n_jobs=1,
        out=str(out),
        progress=False,
        report=False,
    )
    base.update(kw)
    return EvalConfig(**base)


def one_error_line(err: str, *words: str) -> str:
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    assert "Traceback" not in err
    for w in words:
        assert w in lines[0], (w, lines[0])
    return lines[0]


def comparable(df: pd.DataFrame) -> pd.DataFrame:
    return (
        df.drop(columns=["wall_seconds"])
        .sort_values(["agent", "scenario", "seed"])
        .reset_index(drop=True)
    )


# ------------------------------------------------------------------ 4. SIGKILL: no orphans
def _proc_table() -> dict[int, tuple[int, str]]:
    """pid -> (ppid, state) from /proc."""
    table = {}
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open(f"/proc/{d}/stat") as f:
                rest = f.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        table[int(d)] = (int(rest[1]), rest[0])
    return table


def descendants(pid: int) -> set[int]:
    children: dict[int, list[int]] = {}
    for p, (pp, _) in _proc_table().items():
        children.setdefault(pp, []).append(p)
    out: set[int] = set()
    stack = [pid]
    while stack:
        for c in children.get(stack.pop(), []):
            if c not in out:
                out.add(c)
                stack.append(c)
    return out


def alive(pids: set[int]) -> set[int]:
    table = _proc_table()
    return {p for p in pids if p in table and table[p][1] not in ("Z", "X")}


@pytest.mark.slow  # heavy end-to-end; kept out of make test's 10-minute budget
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_sigkill_leaves_no_worker_and_rerun_continues(one, tmp_path):
    """Before: pool workers and the resource tracker outlived a SIGKILLed eval.py (over
    60 s), and a rerun started from scratch."""
    out = tmp_path / "out"
    args = [
        sys.executable,
        "eval.py",
        "agents=[SR-IE,RD-IE,GR-AM]",
        "seeds=30",
        "budget=800",
        f"scenarios={one}",
        f"out={out}",
        "n_jobs=2",
        "progress=false",
        "report=false",
    ]
    proc = subprocess.Popen(
        args, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True
    )
    kids: set[int] = set()
    try:
        partial = out / "results.partial.csv"
        deadline = time.time() + 180
        while time.time() < deadline and proc.poll() is None:
            kids |= descendants(proc.pid)
            if partial.is_file() and len(partial.read_text().splitlines()) >= 3:
                break
            time.sleep(0.05)
        assert proc.poll() is None, proc.stderr.read()
        kids |= descendants(proc.pid)
        assert len(kids) >= 2, kids  # the two workers (and the resource tracker)
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
        deadline = time.time() + 5
        while alive(kids) and time.time() < deadline:
            time.sleep(0.1)
        assert not alive(kids), f"left behind: {alive(kids)}"
    finally:
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGKILL)
            proc.wait()
        for p in alive(kids):
            os.kill(p, signal.SIGKILL)
        if proc.stderr is not None:
            proc.stderr.close()
    done = len(pd.read_csv(out / "results.partial.csv"))
    assert 1 <= done < 90
    again = subprocess.run(args, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert again.returncode == 0, again.stderr[-2000:]
    assert f"resuming: {done} of 90 runs" in again.stderr
    df = pd.read_csv(out / "results.csv")
    assert len(df) == 90 and not df.duplicated(["agent", "scenario", "seed"]).any()
    assert (df["evaluations"] == 800).all()
    assert not (out / "results.partial.csv").exists() and not (out / ".partial").exists()


def test_worker_exits_when_its_parent_dies(tmp_path):
    """The mechanism itself: a process running watch_parent() exits once its parent is gone."""
    ready = tmp_path / "ready"
    code = (
        "import os, subprocess, sys, time\n"
        "child = subprocess.Popen([sys.executable, '-c', 'from experiments.runs.store import "
        "watch_parent; import pathlib, sys, time; watch_parent(0.1); "
        "pathlib.Path(sys.argv[1]).touch(); time.sleep(60)', sys.argv[1]])\n"
        "print(child.pid, flush=True)\n"
        "time.sleep(60)\n"
    )
    parent = subprocess.Popen(
        [sys.executable, "-c", code, str(ready)], cwd=ROOT, stdout=subprocess.PIPE, text=True
    )
    try:
        child = int(parent.stdout.readline())
        deadline = time.time() + 60  # the child watches its parent once its imports are done
        while not ready.exists() and time.time() < deadline:
            time.sleep(0.05)
        assert ready.exists() and alive({child})
        os.kill(parent.pid, signal.SIGKILL)
        parent.wait(timeout=10)
        deadline = time.time() + 5
        while alive({child}) and time.time() < deadline:
            time.sleep(0.05)
        assert not alive({child})
    finally:
        if parent.poll() is None:
            os.kill(parent.pid, signal.SIGKILL)
            parent.wait()
        parent.stdout.close()


def test_partial_header_flushed_at_once(one, tmp_path, monkeypatch):
    """Before: results.partial.csv stayed 0 bytes until the first row was flushed."""
    seen = []
    real = evaluation.run_job

    def spy(job):
        seen.append((tmp_path / "out" / "results.partial.csv").read_text())
        return real(job)

    monkeypatch.setattr(evaluation, "run_job", spy)
    evaluate(cfg(one, tmp_path / "out", seeds=1, agents=["SR-IE"]))
    assert seen and seen[0].splitlines()[0].split(",")[:3] == ["agent", "scenario", "seed"]
    assert set(RESULT_COLUMNS) <= set(seen[0].splitlines()[0].split(","))


# ------------------------------------------------------------------ 8. continue an eval
def interrupt_after(monkeypatch, n: int) -> list[int]:
    real = _REAL
    calls: list[int] = []

    def job(j):
        if len(calls) == n:
            raise KeyboardInterrupt
        calls.append(1)
        return real(j)

    monkeypatch.setattr(evaluation, "run_job", job)
    return calls


def count_runs(monkeypatch) -> list[tuple]:
    real = _REAL
    calls: list[tuple] = []

    def job(j):
        calls.append(j)
        return real(j)

    monkeypatch.setattr(evaluation, "run_job", job)
    return calls


def test_interrupted_eval_continues_where_it_stopped(one, tmp_path, monkeypatch):
    """Before: a rerun with the same out= started from scratch."""
    whole = evaluate(cfg(one, tmp_path / "whole"))
    out = tmp_path / "out"
    interrupt_after(monkeypatch, 4)
    with pytest.raises(KeyboardInterrupt):
        evaluate(cfg(one, out))
    assert len(pd.read_csv(out / "results.partial.csv")) == 4
    calls = count_runs(monkeypatch)
    res = evaluate(cfg(one, out))
    assert len(calls) == 2  # 6 runs, 4 already done
    pd.testing.assert_frame_equal(comparable(res.results), comparable(whole.results))
    with np.load(out / "traces.npz") as a, np.load(tmp_path / "whole" / "traces.npz") as b:
        assert sorted(a.files) == sorted(b.files)
        for k in a.files:
            np.testing.assert_array_equal(a[k], b[k])
    assert not (out / "results.partial.csv").exists()


def test_parallel_rerun_reuses_a_serial_partial(one, tmp_path, monkeypatch):
    out = tmp_path / "out"
    interrupt_after(monkeypatch, 3)
    with pytest.raises(KeyboardInterrupt):
        evaluate(cfg(one, out))
    monkeypatch.undo()
    res = evaluate(cfg(one, out, n_jobs=2))
    assert len(res.results) == 6
    whole = evaluate(cfg(one, tmp_path / "whole"))
    pd.testing.assert_frame_equal(comparable(res.results), comparable(whole.results))


def test_partial_with_other_options_is_run_again(one, tmp_path, monkeypatch):
    out = tmp_path / "out"
    interrupt_after(monkeypatch, 4)
    with pytest.raises(KeyboardInterrupt):
        evaluate(cfg(one, out))
    monkeypatch.undo()
    calls = count_runs(monkeypatch)
    res = evaluate(cfg(one, out, budget=50))  # other options: nothing reused
    assert len(calls) == 6 and (res.results["evaluations"] == 50).all()


def test_partial_with_other_columns_is_run_again(one, tmp_path, monkeypatch):
    """Rows written with an older set of result columns are simply run again."""
    out = tmp_path / "out"
    interrupt_after(monkeypatch, 4)
    with pytest.raises(KeyboardInterrupt):
        evaluate(cfg(one, out))
    p = out / "results.partial.csv"
    pd.read_csv(p).drop(columns=[RESULT_COLUMNS[-2]]).to_csv(p, index=False)
    monkeypatch.undo()
    calls = count_runs(monkeypatch)
    evaluate(cfg(one, out))
    assert len(calls) == 6


def test_previous_report_and_plots_removed(one, tmp_path):
    """Before: out= a previous evaluation's folder replaced results.csv but left old plots."""
    out = tmp_path / "out"
    evaluate(cfg(one, out, seeds=1, report=True))
    assert (out / "report.md").is_file() and list((out / "plots").glob("*.png"))
    (out / "plots" / "stale-agent.png").write_bytes(b"old")
    evaluate(cfg(one, out, seeds=1, report=False))
    for name in ("report.md", "report.html", "summary.csv", "statistics.json", "plots"):
        assert not (out / name).exists(), name
    assert (out / "results.csv").is_file()
    # a folder that never held an evaluation keeps its own files
    other = tmp_path / "other"
    (other / "plots").mkdir(parents=True)
    (other / "plots" / "mine.png").write_bytes(b"mine")
    evaluate(cfg(one, other, seeds=1, report=False))
    assert (other / "plots" / "mine.png").read_bytes() == b"mine"


# ------------------------------------------------------------------ 5. agents=[GA]
def test_ga_alone(one, tmp_path):
    """Before: agents=[GA] ran GA and REF-GA (the group 'ga' shadowed the agent)."""
    res = evaluate(cfg(one, tmp_path / "out", agents=["GA"], seeds=1, budget=300))
    assert list(res.results["agent"].unique()) == ["GA"]
    assert (
        cli.eval_main.__doc__
        and "GA"
        in subprocess.run(
            [sys.executable, "eval.py", "--help"],
            cwd=ROOT,
            capture_output=True,
            text=True,
            timeout=60,
        ).stdout
    )


# ------------------------------------------------------------------ 6. one line, exit 2
def eval_args(one: Path, out: Path, *extra: str) -> list[str]:
    return [
        "agents=[SR-IE]",
        "seeds=1",
        "budget=30",
        f"scenarios={one}",
        f"out={out}",
        "n_jobs=1",
        "progress=false",
        "report=false",
        *extra,
    ]


def test_out_that_is_a_file_or_unwritable(one, tmp_path, capsys):
    """Before: a FileExistsError / PermissionError traceback with exit 1."""
    f = tmp_path / "afile"
    f.write_text("keep")
    assert cli.eval_main(eval_args(one, f)) == 2
    one_error_line(capsys.readouterr().err, "out", str(f))
    assert f.read_text() == "keep"
    assert cli.eval_main(eval_args(one, f / "below")) == 2
    one_error_line(capsys.readouterr().err, "out")
    assert cli.eval_main(eval_args(one, Path("/proc/uavpath-nowhere/out"))) == 2
    one_error_line(capsys.readouterr().err, "out")


@pytest.mark.skipif(
    hasattr(os, "geteuid") and os.geteuid() == 0, reason="root writes to read-only folders"
)
def test_out_in_a_read_only_folder(one, tmp_path, capsys):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        assert cli.eval_main(eval_args(one, ro / "out")) == 2
        one_error_line(capsys.readouterr().err, "out", "not writable")
    finally:
        ro.chmod(0o755)


def test_out_file_subprocess(one, tmp_path):
    f = tmp_path / "afile"
    f.write_text("x")
    p = subprocess.run(
        [sys.executable, "eval.py", *eval_args(one, f)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert p.returncode == 2
    one_error_line(p.stderr, "out")


@pytest.fixture(scope="module")
def ppo_run(one, tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("ppo")
    tset = d / "train.yaml"
    ScenarioSet(
        [random_scenario(np.random.default_rng(k), size=33, name=f"t{k}") for k in range(2)],
        name="t",
    ).to_file(tset)
    run = d / "tinyrun"
    train(
        TrainConfig(
            total_timesteps=256,
            n_envs=2,
            budget=64,
            eval_freq=0,
            progress=False,
            scenarios=str(tset),
            validation="none",
            run_dir=str(run),
            ppo=PPOConfig(n_steps=128, batch_size=64, n_epochs=1, net_arch=[8]),
        )
    )
    return run


@pytest.mark.parametrize(
    "spoil, words",
    [
        (lambda d: (d / "vecnormalize.pkl").write_bytes(b"\x80\x04garbage"), ["vecnormalize.pkl"]),
        (lambda d: (d / "vecnormalize.pkl").unlink(), ["vecnormalize.pkl"]),
        (lambda d: (d / "config.yaml").write_text("masks: [unclosed\n"), ["config.yaml"]),
        (lambda d: (d / "config.yaml").write_text("- a list\n"), ["config.yaml"]),
        (lambda d: (d / "config.yaml").write_text("masks: maybe\n"), ["masks"]),
    ],
)
def test_broken_policy_files(ppo_run, one, tmp_path, capsys, spoil, words):
    """Before: a corrupt vecnormalize.pkl or config.yaml gave a traceback with exit 1, and a
    missing vecnormalize.pkl was ignored (the policy ran on unnormalized observations)."""
    model = tmp_path / "model"
    shutil.copytree(ppo_run, model)
    shutil.rmtree(model / "best")  # the final model, in the folder with config.yaml
    assert cli.eval_main(eval_args(one, tmp_path / "ok", f"agents=[PPO:{model}]")) == 0
    capsys.readouterr()
    clear_policy_cache()  # loaded again, as a new eval.py process would
    spoil(model)
    assert cli.eval_main(eval_args(one, tmp_path / "out", f"agents=[PPO:{model}]")) == 2
    one_error_line(capsys.readouterr().err, *words)


def test_unnormalized_policy_without_statistics_is_fine(ppo_run, one, tmp_path, capsys):
    model = tmp_path / "model"
    shutil.copytree(ppo_run, model)
    shutil.rmtree(model / "best")
    (model / "vecnormalize.pkl").unlink()
    c = yaml.safe_load((model / "config.yaml").read_text())
    c["normalize"] = False
    (model / "config.yaml").write_text(yaml.safe_dump(c))
    assert cli.eval_main(eval_args(one, tmp_path / "out", f"agents=[PPO:{model}]")) == 0


def test_huge_terrain_in_a_scenario_file(tmp_path, capsys):
    """Before: a 128 GiB allocation error after seconds (16000^2 ate 6.5 GB first)."""
    f = tmp_path / "huge.yaml"
    f.write_text(
        yaml.safe_dump(
            {
                "name": "huge",
                "terrain": {"generator": "diamond_square", "size": [100000, 100000], "seed": 0},
                "source": [1, 1, 60],
                "destination": [50, 50, 60],
            }
        )
    )
    t0 = time.perf_counter()
    assert cli.eval_main(eval_args(f, tmp_path / "out")) == 2
    one_error_line(capsys.readouterr().err, "size", "cells")
    assert time.perf_counter() - t0 < 10
