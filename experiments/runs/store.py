"""Runs that survive an interruption: the one resumable result store, and worker lifetime.

:class:`ResultStore` keeps what a long run has computed so far.  For
:func:`experiments.runs.evaluation.evaluate` (``arrays=True``) in its output folder::

    results.partial.csv   one row per finished run (the result columns, then ``job``)
    .partial/<job>.npz    that run's row, trace and best control points

and for the paper designs (:mod:`experiments.studies.designs`, ``key="task"``)
``results.partial.csv`` with one row per replication of each finished task.

``job`` is a hash of the whole job (agent, scenario file, scenario, seed and
options), so a rerun with the same ``out=`` reuses exactly the runs it would
compute again and runs the rest.  A file written with another set of
result columns is not reused (its runs are simply run again), nor is a line
cut by a kill.  The header is flushed as soon as the file is opened and
every row as soon as its run is done; each ``.npz`` is written atomically
before its row, so a kill (even SIGKILL) loses at most the runs in progress.

A rerun starts by rewriting the CSV with only the rows it reuses
(:meth:`ResultStore.start`): rows of runs that are not among its jobs (another
agent list, other seeds or options) or whose ``.npz`` is missing or unreadable
are dropped.  Their ``.npz`` stays in ``.partial/``, but a later rerun no longer
finds them (it reads the CSV first), so a rerun with a different command
discards the stored runs it does not share.

:func:`watch_parent` makes a pool worker exit when the process that started
it dies, so a killed ``eval.py`` leaves no worker behind.
"""

from __future__ import annotations

import csv
import ctypes
import hashlib
import io
import json
import os
import shutil
import signal
import sys
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from uavpath_env.model.atomic import atomic_save, atomic_write_text

__all__ = [
    "PREVIOUS_OUTPUTS",
    "ResultStore",
    "StoredJob",
    "clean_previous",
    "job_key",
    "watch_parent",
]

#: What an earlier evaluation in the same folder wrote and a new one replaces.
PREVIOUS_OUTPUTS = (
    "results.csv",
    "traces.npz",
    "report.md",
    "report.html",
    "summary.csv",
    "statistics.json",
)


def watch_parent(interval: float = 0.5) -> None:
    """Exit this process (``os._exit``) soon after its parent dies.

    A daemon thread compares ``os.getppid()`` with the parent at the time of
    the call every ``interval`` seconds; a dead parent's children are
    re-parented, so the id changes.  On Linux the kernel is also asked to
    send SIGKILL at the parent's death (``PR_SET_PDEATHSIG``) when the parent
    is the process that started this one.
    """
    parent = os.getppid()
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, int(signal.SIGKILL), 0, 0, 0)  # PR_SET_PDEATHSIG
            if os.getppid() != parent:  # died before prctl took effect
                os._exit(1)
        except (OSError, AttributeError):  # pragma: no cover - no prctl: the thread does it
            pass

    def watch() -> None:
        while True:
            time.sleep(interval)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, name="watch-parent", daemon=True).start()


def job_key(job: Sequence[Any]) -> str:
    """A stable hash of a job tuple (agent, scenario file, scenario, seed, options)."""
    text = json.dumps(list(job), sort_keys=True, default=str)
    return hashlib.sha1(text.encode("utf-8")).hexdigest()[:20]


class StoredJob(NamedTuple):
    """One stored job: its rows (result column -> value) and its arrays (name -> ndarray)."""

    rows: list[dict[str, Any]]
    arrays: dict[str, np.ndarray]


def _plain(v: Any) -> Any:
    if isinstance(v, np.generic):
        return v.item()
    return v


def clean_previous(out: Path) -> list[Path]:
    """Remove an earlier evaluation's results and report from ``out`` (plots/ too).

    Only the files an evaluation writes (:data:`PREVIOUS_OUTPUTS`, ``plots/``)
    are removed, and ``plots/`` only where ``out`` holds an evaluation's
    ``run.json`` or ``results.csv``; the partial results (see
    :class:`ResultStore`) are kept.  Returns what was removed.
    """
    removed: list[Path] = []
    was_eval = (out / "run.json").is_file() or (out / "results.csv").is_file()
    for name in PREVIOUS_OUTPUTS:
        p = out / name
        if p.is_file():
            p.unlink()
            removed.append(p)
    plots = out / "plots"
    if was_eval and plots.is_dir():
        shutil.rmtree(plots)
        removed.append(plots)
    return removed


class ResultStore:
    """Finished jobs' results, kept on disk as they finish so a rerun can skip them.

    One store serves the evaluation's runs (one row and two arrays a job:
    the trace and the best control points) and the paper designs' tasks
    (one row per replication, no arrays).  Each job's rows are appended to
    ``path`` with a ``key`` column (:func:`job_key`, the hash of the whole
    job) and flushed at once, in one write; with ``arrays=True`` the job's
    row and arrays are first written atomically to ``<folder>/.partial/<key>.npz``,
    which is what :meth:`load` reads back (exact floats), the CSV row only
    marking it finished.

    :param path: the CSV file.
    :param columns: the result columns, in order (a file with other columns is not reused).
    :param key: the name of the job-hash column (``"job"`` or ``"task"``).
    :param arrays: keep each job's arrays (and its exact row) in a ``.npz``.
    """

    def __init__(
        self,
        path: Path,
        columns: Sequence[str],
        *,
        key: str = "job",
        arrays: bool = False,
    ) -> None:
        self.path = Path(path)
        self.columns = list(columns)
        self.key = str(key)
        self.arrays = bool(arrays)
        self.dir = self.path.parent / ".partial"
        self._fh: Any = None

    @property
    def fields(self) -> list[str]:
        """The CSV header: the result columns, then the key column."""
        return [*self.columns, self.key]

    # ------------------------------------------------------------------ reading
    def load(
        self,
        jobs: Sequence[Sequence[Any]],
        rows_per_job: Callable[[Sequence[Any]], int] | None = None,
    ) -> dict[int, StoredJob]:
        """The stored results of every complete job among ``jobs``, by job index.

        A job is complete when it has ``rows_per_job(job)`` rows (default 1)
        or, with ``arrays``, a row and a readable ``.npz`` of its own; lines cut by a
        kill and a file with another header are ignored (those jobs run again).
        """
        if not self.path.is_file():
            return {}
        by_key: dict[str, list[dict[str, str]]] = {}
        try:
            with open(self.path, newline="", encoding="utf-8") as fh:
                reader = csv.DictReader(fh)
                if (reader.fieldnames or []) != self.fields:
                    return {}  # another column set: run again
                for row in reader:
                    if None in row or any(v is None for v in row.values()):
                        continue  # a line cut by a kill
                    by_key.setdefault(row[self.key], []).append(row)
        except (OSError, UnicodeDecodeError, csv.Error):
            return {}
        found: dict[int, StoredJob] = {}
        for i, job in enumerate(jobs):
            k = job_key(job)
            rows = by_key.get(k)
            if rows is None:
                continue
            if not self.arrays:
                want = 1 if rows_per_job is None else int(rows_per_job(job))
                if len(rows) != want:
                    continue
                found[i] = StoredJob([{c: r[c] for c in self.columns} for r in rows], {})
                continue
            stored = self._read_npz(k)
            if stored is not None:
                found[i] = stored
        return found

    def _read_npz(self, k: str) -> StoredJob | None:
        try:
            with np.load(self.dir / f"{k}.npz", allow_pickle=False) as z:
                row = json.loads(str(z["row"]))
                same = str(z["job"]) == k
                arrays = {
                    n: np.asarray(z[n], dtype=np.float64)
                    for n in z.files
                    if n not in ("row", "job")
                }
        except Exception:  # noqa: BLE001 - missing or broken: run it again
            return None
        if not (same and isinstance(row, dict) and set(row) == set(self.columns)):
            return None
        return StoredJob([row], arrays)

    # ------------------------------------------------------------------ writing
    def start(self, jobs: Sequence[Sequence[Any]], kept: dict[int, StoredJob]) -> None:
        """Rewrite the CSV with the ``kept`` jobs only (atomically, header at once), then append.

        Rows of jobs not in ``kept`` are dropped (their ``.npz`` stays, but
        is no longer found: a rerun reads the CSV first).
        """
        self.path.parent.mkdir(parents=True, exist_ok=True)
        buf = io.StringIO()
        w = csv.DictWriter(buf, fieldnames=self.fields, extrasaction="ignore")
        w.writeheader()
        for i in sorted(kept):
            k = job_key(jobs[i])
            for r in kept[i].rows:
                w.writerow({**r, self.key: k})
        atomic_write_text(self.path, buf.getvalue())
        self._fh = open(self.path, "a", newline="", encoding="utf-8")

    def add(
        self,
        job: Sequence[Any],
        rows: Sequence[Mapping[str, Any]],
        arrays: Mapping[str, Any] | None = None,
    ) -> None:
        """Store one finished job: its ``.npz`` (atomically, with ``arrays``), then its rows.

        The rows go in one write, flushed, so a kill cuts at most this job's lines.
        """
        k = job_key(job)
        plain = [{c: _plain(v) for c, v in r.items()} for r in rows]
        if self.arrays:
            if len(plain) != 1:
                raise ValueError(f"rows: a store with arrays keeps one row a job, got {len(plain)}")
            data: dict[str, Any] = {
                n: np.asarray(a, dtype=np.float64) for n, a in (arrays or {}).items()
            }
            data["row"] = np.array(json.dumps(plain[0]))
            data["job"] = np.array(k)
            self.dir.mkdir(parents=True, exist_ok=True)
            atomic_save(
                self.dir / f"{k}.npz",
                lambda tmp: np.savez(tmp, **data),
            )
        if self._fh is None:
            return
        buf = io.StringIO()
        w = csv.DictWriter(buf, fieldnames=self.fields, extrasaction="ignore")
        for r in plain:
            w.writerow({**r, self.key: k})
        self._fh.write(buf.getvalue())
        self._fh.flush()

    def close(self) -> None:
        """Close the CSV file, if open (the stored jobs stay)."""
        if self._fh is not None:
            self._fh.close()
            self._fh = None

    def remove(self) -> None:
        """Delete the CSV and the stored arrays (the run is complete)."""
        self.close()
        self.path.unlink(missing_ok=True)
        if self.arrays and self.dir.is_dir():
            shutil.rmtree(self.dir)
