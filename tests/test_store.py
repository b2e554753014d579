"""The one resumable store (experiments.runs.store.ResultStore): what a rerun reuses, what not."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from experiments.runs.store import ResultStore, StoredJob, job_key

COLS = ["agent", "seed", "total"]


def _job(i: int, reps: int = 1) -> tuple:
    return ("SR-IE", "set.yaml", f"s{i}", tuple(range(reps)), {"budget": 10 + i})


def _rows(i: int, reps: int = 1) -> list[dict]:
    return [{"agent": "SR-IE", "seed": r, "total": 0.1 * i + 1e-17 * r} for r in range(reps)]


def test_arrays_round_trip_exact(tmp_path):
    jobs = [_job(i) for i in range(3)]
    store = ResultStore(tmp_path / "results.partial.csv", COLS, key="job", arrays=True)
    store.start(jobs, {})
    rng = np.random.default_rng(0)
    sent = {}
    for i in (0, 2):
        trace, pts = rng.normal(size=17), rng.normal(size=(5, 3))
        row = {"agent": "SR-IE", "seed": i, "total": float(rng.normal())}
        store.add(jobs[i], [row], {"trace": trace, "points": pts})
        sent[i] = (row, trace, pts)
    store.close()
    got = ResultStore(tmp_path / "results.partial.csv", COLS, arrays=True).load(jobs)
    assert sorted(got) == [0, 2]
    for i, (row, trace, pts) in sent.items():
        assert got[i].rows == [row]  # exact floats: from the .npz, not the CSV text
        assert np.array_equal(got[i].arrays["trace"], trace)
        assert np.array_equal(got[i].arrays["points"], pts)
    assert (tmp_path / ".partial" / f"{job_key(jobs[0])}.npz").is_file()


def test_rows_are_flushed_at_once(tmp_path):
    """A row is on disk when add returns (a kill right after loses nothing)."""
    jobs = [_job(0)]
    store = ResultStore(tmp_path / "p.csv", COLS, key="task")
    store.start(jobs, {})
    store.add(jobs[0], _rows(0))
    other = ResultStore(tmp_path / "p.csv", COLS, key="task").load(jobs)
    assert list(other) == [0]
    store.close()


def test_task_needs_all_its_rows(tmp_path):
    jobs = [_job(0, reps=3), _job(1, reps=3)]
    store = ResultStore(tmp_path / "p.csv", COLS, key="task")
    store.start(jobs, {})
    store.add(jobs[0], _rows(0, 3))
    store.add(jobs[1], _rows(1, 3)[:2])  # two of three replications
    store.close()
    got = ResultStore(tmp_path / "p.csv", COLS, key="task").load(jobs, lambda j: len(j[3]))
    assert list(got) == [0]
    assert [r["seed"] for r in got[0].rows] == ["0", "1", "2"]  # CSV text, as written


def test_cut_line_and_other_header_not_reused(tmp_path):
    jobs = [_job(i) for i in range(3)]
    path = tmp_path / "p.csv"
    store = ResultStore(path, COLS, key="task")
    store.start(jobs, {})
    for i in range(3):
        store.add(jobs[i], _rows(i))
    store.close()
    text = path.read_text()
    path.write_text(text[: len(text) - 30])  # the last line cut by a kill
    got = ResultStore(path, COLS, key="task").load(jobs)
    assert sorted(got) == [0, 1]
    assert ResultStore(path, [*COLS, "extra"], key="task").load(jobs) == {}
    assert ResultStore(path, COLS, key="job").load(jobs) == {}  # another key column


def test_missing_or_foreign_npz_runs_again(tmp_path):
    jobs = [_job(i) for i in range(2)]
    store = ResultStore(tmp_path / "p.csv", COLS, arrays=True)
    store.start(jobs, {})
    for i in range(2):
        store.add(jobs[i], _rows(i), {"trace": np.arange(3.0)})
    store.close()
    k0, k1 = job_key(jobs[0]), job_key(jobs[1])
    d = tmp_path / ".partial"
    (d / f"{k0}.npz").unlink()
    assert sorted(ResultStore(tmp_path / "p.csv", COLS, arrays=True).load(jobs)) == [1]
    shutil.copy(d / f"{k1}.npz", d / f"{k0}.npz")  # another job's file under job 0's name
    assert sorted(ResultStore(tmp_path / "p.csv", COLS, arrays=True).load(jobs)) == [1]


def test_start_keeps_only_what_the_rerun_asks_for(tmp_path):
    path = tmp_path / "p.csv"
    first = [_job(i) for i in range(4)]
    store = ResultStore(path, COLS, key="task")
    store.start(first, {})
    for i in range(4):
        store.add(first[i], _rows(i))
    store.close()
    rerun = [first[1], first[3], _job(9)]
    s2 = ResultStore(path, COLS, key="task")
    kept = s2.load(rerun)
    assert sorted(kept) == [0, 1]
    s2.start(rerun, kept)
    s2.close()
    lines = path.read_text().splitlines()
    assert lines[0] == "agent,seed,total,task" and len(lines) == 3
    assert {ln.rsplit(",", 1)[1] for ln in lines[1:]} == {job_key(first[1]), job_key(first[3])}


def test_arrays_store_keeps_one_row_a_job(tmp_path):
    store = ResultStore(tmp_path / "p.csv", COLS, arrays=True)
    with pytest.raises(ValueError, match="rows"):
        store.add(_job(0), _rows(0, 2), {})


@settings(max_examples=30, deadline=None)
@given(
    reps=st.lists(st.integers(1, 4), min_size=1, max_size=6),
    done=st.lists(st.booleans(), min_size=6, max_size=6),
)
def test_property_reload_equals_what_was_added(tmp_path_factory, reps, done):
    path = tmp_path_factory.mktemp("store") / "p.csv"
    jobs = [_job(i, r) for i, r in enumerate(reps)]
    store = ResultStore(path, COLS, key="task")
    store.start(jobs, {})
    added = {}
    for i, job in enumerate(jobs):
        if done[i]:
            store.add(job, _rows(i, reps[i]))
            added[i] = [{k: str(v) for k, v in r.items()} for r in _rows(i, reps[i])]
    store.close()
    got = ResultStore(path, COLS, key="task").load(jobs, lambda j: len(j[3]))
    assert {i: g.rows for i, g in got.items()} == added
    # and a rerun that keeps them writes them back unchanged
    again = ResultStore(path, COLS, key="task")
    again.start(jobs, {i: StoredJob(r, {}) for i, r in added.items()})
    again.close()
    got2 = ResultStore(path, COLS, key="task").load(jobs, lambda j: len(j[3]))
    assert {i: g.rows for i, g in got2.items()} == added


WRITER = textwrap.dedent(
    """
    import sys, time
    import numpy as np
    from experiments.runs.store import ResultStore
    path = sys.argv[1]
    jobs = [("A", "f", f"s{i}", (0,), {}) for i in range(1000)]
    store = ResultStore(path, ["agent", "seed", "total"], arrays=True)
    store.start(jobs, {})
    for i, job in enumerate(jobs):
        store.add(job, [{"agent": "A", "seed": i, "total": i / 7}],
                  {"trace": np.full(50, i / 7)})
        time.sleep(0.01)
    """
)


def test_sigkill_loses_only_the_run_in_progress(tmp_path):
    """Killed by its PID mid-way: every job with a complete row is reused, exactly."""
    path = tmp_path / "results.partial.csv"
    root = Path(__file__).resolve().parents[1]
    proc = subprocess.Popen(
        [sys.executable, "-c", WRITER, str(path)],
        cwd=root,
        env={**os.environ, "PYTHONPATH": str(root)},
    )
    try:
        deadline = time.time() + 60
        while time.time() < deadline:
            if path.is_file() and path.read_text().count("\n") > 20:
                break
            time.sleep(0.05)
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(timeout=30)
    assert proc.returncode == -signal.SIGKILL
    jobs = [("A", "f", f"s{i}", (0,), {}) for i in range(1000)]
    got = ResultStore(path, ["agent", "seed", "total"], arrays=True).load(jobs)
    n = len(got)
    assert 20 <= n < 1000
    assert sorted(got) == list(range(n))  # a prefix: nothing lost before the kill
    for i, g in got.items():
        assert g.rows[0]["total"] == i / 7 and np.array_equal(g.arrays["trace"], np.full(50, i / 7))
