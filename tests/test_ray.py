"""Issue 14: the Ray backend of eval.py and the Ray Tune sweep of train.py, on a real local Ray.

The tests that need Ray are skipped, with the reason, where it cannot be
imported (``pip install -e '.[ray]'``); the ones about a missing Ray run everywhere.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from experiments.cluster import ray_backend
from experiments.runs.evaluation import EvalConfig, evaluate, run_job, run_jobs
from uavpath_env import ScenarioSet, random_scenario

ROOT = Path(__file__).resolve().parents[1]
#: One pytest-xdist process runs this module (``make test``'s ``--dist loadgroup``), so
#: its tests never start two local Ray instances at once.
pytestmark = pytest.mark.xdist_group("ray")
needs_ray = pytest.mark.skipif(
    not ray_backend.ray_available(), reason="Ray is not installed (pip install -e '.[ray]')"
)


@pytest.fixture(scope="module")
def two(tmp_path_factory) -> Path:
    f = tmp_path_factory.mktemp("sets") / "two.yaml"
    rng = np.random.default_rng(5)
    ScenarioSet(
        [random_scenario(rng, size=33, name=f"s{i}") for i in range(2)], name="two"
    ).to_file(f)
    return f


@pytest.fixture(scope="module")
def local_ray():
    """One local Ray instance (2 CPUs) for the module; evaluate() and run_sweep() use it."""
    if not ray_backend.ray_available():
        pytest.skip("Ray is not installed (pip install -e '.[ray]')")
    with ray_backend.ray_session("", num_cpus=2) as ray:
        yield ray


def comparable(df: pd.DataFrame) -> pd.DataFrame:
    return (
        df.drop(columns=["wall_seconds"])
        .sort_values(["agent", "scenario", "seed"])
        .reset_index(drop=True)
    )


def one_error_line(err: str, *words: str) -> str:
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    assert "Traceback" not in err
    for w in words:
        assert w in lines[0], (w, lines[0])
    return lines[0]


# ------------------------------------------------------------------ without Ray
_NO_RAY = (
    "import sys; sys.modules['ray'] = None\nfrom experiments.runs.cli import {fn}\n"
    "sys.exit({fn}(sys.argv[1:]))"
)


def test_backend_ray_without_ray_is_one_line_exit_2(two, tmp_path):
    out = tmp_path / "out"
    p = subprocess.run(
        [
            sys.executable,
            "-c",
            _NO_RAY.format(fn="eval_main"),
            "backend=ray",
            "agents=[SR-IE]",
            "seeds=1",
            "budget=20",
            f"scenarios={two}",
            f"out={out}",
            "progress=false",
            "report=false",
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert p.returncode == 2
    one_error_line(p.stderr, "backend=ray", "pip install -e '.[ray]'")
    assert not out.exists()  # nothing written


def test_sweep_without_ray_is_one_line_exit_2(tmp_path):
    f = tmp_path / "s.yaml"
    f.write_text("num_samples: 1\n")
    p = subprocess.run(
        [sys.executable, "-c", _NO_RAY.format(fn="train_main"), f"sweep={f}"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert p.returncode == 2
    one_error_line(p.stderr, "sweep", "pip install -e '.[ray]'")


def test_bad_backend_is_refused():
    with pytest.raises(ValueError, match="backend must be"):
        EvalConfig(backend="dask")


# ------------------------------------------------------------------ same numbers
@needs_ray
def test_ray_and_processes_give_the_same_results(local_ray, two, tmp_path):
    kw = dict(
        agents=["SCF-IE", "GR-AM", "FIXED-R2", "REF-GA"],
        scenarios=str(two),
        seeds=3,
        budget=120,
        n_jobs=2,
        progress=False,
        report=False,
    )
    a = evaluate(EvalConfig(out=str(tmp_path / "p"), backend="processes", **kw))
    b = evaluate(EvalConfig(out=str(tmp_path / "r"), backend="ray", **kw))
    pa, pb = pd.read_csv(a.results_csv), pd.read_csv(b.results_csv)
    assert len(pa) == 24
    pd.testing.assert_frame_equal(comparable(pa), comparable(pb))
    assert list(pa.columns) == list(pb.columns)
    with np.load(tmp_path / "p" / "traces.npz") as ta, np.load(tmp_path / "r" / "traces.npz") as tb:
        assert sorted(ta.files) == sorted(tb.files)
        for k in ta.files:
            np.testing.assert_array_equal(ta[k], tb[k])
    assert yaml.safe_load((tmp_path / "r" / "config.yaml").read_text())["backend"] == "ray"


@needs_ray
def test_ray_rerun_skips_the_runs_already_stored(local_ray, two, tmp_path, capsys):
    opts = {
        "budget": 60,
        "budget_mode": "evaluations",
        "n_control_points": "auto",
        "constraints": "",
    }
    jobs = [
        (a, str(two), s, seed, opts)
        for a in ("SR-IE", "RD-AM")
        for s in ("s0", "s1")
        for seed in range(3)
    ]
    partial = tmp_path / "results.partial.csv"
    run_jobs(jobs[:5], 1, progress=False, partial=partial)  # an "interrupted" first run
    capsys.readouterr()
    res = run_jobs(jobs, 2, progress=False, partial=partial, backend="ray")
    assert "resuming: 5 of 12 runs" in capsys.readouterr().err
    stored = pd.read_csv(partial)
    assert len(stored) == 12 and stored["job"].is_unique  # 7 new rows streamed in, no repeats
    for job, r in zip(jobs, res):
        ref = run_job(job)
        assert {k: v for k, v in r[0].items() if k != "wall_seconds"} == {
            k: v for k, v in ref[0].items() if k != "wall_seconds"
        }


# ------------------------------------------------------------------ a killed worker
def _kill_me_once(item, scenarios):
    """Runs the evaluation job; on the first attempt, then waits to be killed (SIGKILL)."""
    job, marker = item
    res = ray_backend._eval_job(job, scenarios)
    m = Path(marker)
    if not m.exists():
        m.write_text(str(os.getpid()))
        time.sleep(120)  # the test kills this worker here: the result is lost, the task retried
    return res


@needs_ray
def test_killed_worker_is_retried_to_the_same_results(local_ray, two, tmp_path):
    from ray import cloudpickle  # Ray's own copy pickles the task arguments

    cloudpickle.register_pickle_by_value(sys.modules[__name__])  # workers cannot import tests
    opts = {
        "budget": 80,
        "budget_mode": "evaluations",
        "n_control_points": "auto",
        "constraints": "",
    }
    jobs = [(a, str(two), "s0", seed, opts) for a in ("SCF-IE", "GR-IE") for seed in range(2)]
    marker = tmp_path / "pid"
    items = [
        (job, str(marker) if i == 1 else str(tmp_path / "never")) for i, job in enumerate(jobs)
    ]
    (tmp_path / "never").write_text("x")  # only job 1 waits to be killed
    killed: list[int] = []

    def killer() -> None:
        deadline = time.time() + 120
        while time.time() < deadline and not marker.exists():
            time.sleep(0.05)
        time.sleep(0.2)
        if not marker.exists():
            return
        pid = int(marker.read_text())
        os.kill(pid, signal.SIGKILL)
        killed.append(pid)

    th = threading.Thread(target=killer, daemon=True)
    th.start()
    done: list[int] = []
    shared = ray_backend._shared_scenarios(jobs, range(len(jobs)))
    try:
        res = ray_backend.run_tasks(
            _kill_me_once,
            items,
            shared=shared,
            batch_size=2,
            on_done=lambda i, r: done.append(i),
            max_retries=2,
        )
    finally:
        th.join(timeout=130)
        cloudpickle.unregister_pickle_by_value(sys.modules[__name__])
    assert killed and killed[0] != os.getpid()
    assert sorted(done) == [0, 1, 2, 3]  # each once, the retried batch too
    for job, r in zip(jobs, res):
        ref = run_job(job)
        assert {k: v for k, v in r[0].items() if k != "wall_seconds"} == {
            k: v for k, v in ref[0].items() if k != "wall_seconds"
        }
        np.testing.assert_array_equal(r[1], ref[1])
        np.testing.assert_array_equal(r[2], ref[2])


# ------------------------------------------------------------------ SIGKILL of eval.py
def _proc_table() -> dict[int, tuple[int, str]]:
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


def _cmdline(pid: int) -> str:
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as f:
            return f.read().replace(b"\0", b" ").decode(errors="replace")
    except OSError:
        return ""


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


def mentioning(text: str) -> set[int]:
    return {p for p in _proc_table() if p != os.getpid() and text in _cmdline(p)}


@pytest.mark.slow  # a long end-to-end check: make test-slow
@needs_ray
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_sigkill_of_eval_leaves_no_ray_process_and_rerun_continues(two, tmp_path):
    out = tmp_path / "out"
    args = [
        sys.executable,
        "eval.py",
        "agents=[SR-IE,RD-IE,GR-AM]",
        "seeds=20",
        "budget=800",
        f"scenarios={two}",
        f"out={out}",
        "n_jobs=2",
        "progress=false",
        "report=false",
        "backend=ray",
    ]
    proc = subprocess.Popen(
        args, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True
    )
    kids: set[int] = set()
    session = ""
    try:
        partial = out / "results.partial.csv"
        deadline = time.time() + 240
        while time.time() < deadline and proc.poll() is None:
            kids |= descendants(proc.pid)
            if partial.is_file() and len(partial.read_text().splitlines()) >= 4:
                break
            time.sleep(0.05)
        assert proc.poll() is None, proc.stderr.read()
        kids |= descendants(proc.pid)
        for p in kids:
            m = re.search(r"(/tmp/uvr-[^/\s]+)", _cmdline(p))
            if m:
                session = m.group(1)
        assert session, "no Ray process of eval.py's own local instance found"
        names = " ".join(_cmdline(p) for p in kids)
        assert "raylet" in names and "gcs_server" in names
        assert len(kids) >= 5, kids  # gcs, raylet, workers, ...
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=30)
        deadline = time.time() + 8
        while (alive(kids) or mentioning(session)) and time.time() < deadline:
            time.sleep(0.1)
        left = alive(kids) | mentioning(session)
        assert not left, f"left behind: {[(p, _cmdline(p)[:80]) for p in left]}"
    finally:
        if proc.poll() is None:
            os.kill(proc.pid, signal.SIGKILL)
            proc.wait()
        for p in alive(kids) | (mentioning(session) if session else set()):
            try:
                os.kill(p, signal.SIGKILL)
            except OSError:
                pass
        if proc.stderr is not None:
            proc.stderr.close()
    done = len(pd.read_csv(out / "results.partial.csv"))
    assert 1 <= done < 120
    again = subprocess.run(args, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert again.returncode == 0, again.stderr[-2000:]
    assert f"resuming: {done} of 120 runs" in again.stderr
    df = pd.read_csv(out / "results.csv")
    assert len(df) == 120 and not df.duplicated(["agent", "scenario", "seed"]).any()
    assert not (out / "results.partial.csv").exists()


# ------------------------------------------------------------------ Ray Tune
@pytest.mark.slow  # heavy end-to-end; kept out of make test's 10-minute budget
@needs_ray
def test_two_trial_tune_sweep_writes_run_dirs_and_summary(local_ray, tmp_path):
    from experiments.cluster.tune import SweepConfig, run_sweep
    from experiments.runs.config import load_config
    from experiments.runs.training import TrainConfig

    sweep = tmp_path / "sweep.yaml"
    sweep.write_text(
        yaml.safe_dump(
            {
                "out": str(tmp_path / "sw"),
                "num_samples": 1,
                "base": {
                    "total_timesteps": 64,
                    "eval_freq": 32,
                    "checkpoint_freq": 32,
                    "n_envs": 1,
                    "budget": 30,
                    "eval_episodes": 1,
                    "ppo": {"n_steps": 32, "batch_size": 16, "n_epochs": 1, "net_arch": [8]},
                },
                "space": {
                    "ppo.learning_rate": {"loguniform": [1e-4, 1e-3]},
                    "seed": {"grid": [0, 1]},
                },
                "asha": {"grace_period": 32},
            }
        )
    )
    cfg = load_config(SweepConfig, sweep)
    res = run_sweep(cfg, sweep_file=str(sweep))
    assert len(res.rows) == 2
    trials = sorted((tmp_path / "sw" / "trials").iterdir())
    assert len(trials) == 2
    seeds = set()
    for d in trials:
        for name in (
            "model.zip",
            "vecnormalize.pkl",
            "config.yaml",
            "run.json",
            "evaluations.csv",
            "best/model.zip",
        ):
            assert (d / name).is_file(), (d, name)
        seeds.add(load_config(TrainConfig, d / "config.yaml").seed)
    assert seeds == {0, 1}
    table = pd.read_csv(res.summary_csv)
    assert len(table) == 2 and set(table["status"]) == {"finished"}
    assert {"ppo.learning_rate", "seed", "best_mean_best_cost", "run_dir"} <= set(table.columns)
    assert "| rank |" in res.summary_md.read_text() and "Best: trial" in res.summary_md.read_text()
    best = load_config(TrainConfig, res.best_config)  # a config train.py --config takes
    assert best.total_timesteps == 64
    # the same command again resumes: the finished trials are kept, nothing is retrained
    stamp = {d.name: (d / "model.zip").stat().st_mtime_ns for d in trials}
    again = run_sweep(load_config(SweepConfig, sweep), sweep_file=str(sweep))
    assert sorted(r["trial"] for r in again.rows) == sorted(r["trial"] for r in res.rows)
    assert {d.name: (d / "model.zip").stat().st_mtime_ns for d in trials} == stamp


def test_sweep_space_errors_are_one_line(tmp_path):
    pytest.importorskip("ray", reason="Ray is not installed (pip install -e '.[ray]')")
    f = tmp_path / "s.yaml"
    f.write_text(yaml.safe_dump({"space": {"ppo.gamma": {"uniform": [0.9, 1.5]}}}))
    p = subprocess.run(
        [sys.executable, "train.py", f"sweep={f}"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert p.returncode == 2
    one_error_line(p.stderr, "space.ppo.gamma")


@needs_ray
def test_a_ray_session_restores_the_signal_handlers():
    """ray.init installs SIGINT/SIGTERM handlers and shutdown leaves them; the session
    restores the process's own (a later training's Ctrl-C handling relies on them)."""
    from experiments.cluster.ray_backend import ray_session

    before = (signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM))
    with ray_session("", num_cpus=1):
        pass
    assert (signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)) == before
