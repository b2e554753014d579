"""Evaluation runs that survive an interruption: the partial-results store and worker lifetime.

:class:`PartialStore` keeps what :func:`experiments.evaluation.evaluate` has
computed so far in its output folder::

    results.partial.csv   one row per finished run (the result columns, then ``job``)
    .partial/<job>.npz    that run's row, trace and best control points

``job`` is a hash of the whole job (agent, scenario file, scenario, seed and
options), so a rerun with the same ``out=`` reuses exactly the runs it would
compute again and runs the rest.  The CSV is read by column names: a file
written with another set of result columns is not reused (its runs are
simply run again).  The header is flushed as soon as the file is opened and
every row as soon as its run is done; each ``.npz`` is written atomically
before its row, so a kill (even SIGKILL) loses at most the runs in progress.

A rerun starts by rewriting the CSV with only the rows it reuses
(:meth:`PartialStore.start`): rows of runs that are not among its jobs (another
agent list, other seeds or options) or whose ``.npz`` is missing or unreadable
are dropped.  Their ``.npz`` stays in ``.partial/``, but a later rerun no longer
finds them (it reads the CSV first), so a rerun with a different command
discards the stored runs it does not share.

:func:`watch_parent` makes a pool worker exit when the process that started
it dies, so a killed ``eval.py`` leaves no worker behind.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import os
import shutil
import sys
import threading
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from uavpath_env.atomic import atomic_save, atomic_write_text

__all__ = ["PREVIOUS_OUTPUTS", "PartialStore", "clean_previous", "job_key", "watch_parent"]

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
            import ctypes
            import signal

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


def _plain(v: Any) -> Any:
    if isinstance(v, np.generic):
        return v.item()
    return v


def clean_previous(out: Path) -> list[Path]:
    """Remove an earlier evaluation's results and report from ``out`` (plots/ too).

    Only the files an evaluation writes (:data:`PREVIOUS_OUTPUTS`, ``plots/``)
    are removed, and ``plots/`` only where ``out`` holds an evaluation's
    ``run.json`` or ``results.csv``; the partial results (see
    :class:`PartialStore`) are kept.  Returns what was removed.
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


class PartialStore:
    """Results of finished runs, kept in the output folder until the evaluation completes.

    :param out: the output folder.
    :param columns: the result columns (``RESULT_COLUMNS``), in order.
    """

    def __init__(
        self, out: Path, columns: Sequence[str], name: str = "results.partial.csv"
    ) -> None:
        self.out = Path(out)
        self.columns = list(columns)
        self.csv = self.out / name
        self.dir = self.out / ".partial"
        self._fh: Any = None
        self._writer: Any = None

    # ------------------------------------------------------------------ reading
    def load(
        self, jobs: Sequence[Sequence[Any]]
    ) -> dict[int, tuple[dict[str, Any], np.ndarray, np.ndarray]]:
        """The results already stored for ``jobs``, by job index."""
        if not self.csv.is_file():
            return {}
        try:
            with open(self.csv, newline="", encoding="utf-8") as fh:
                reader = csv.DictReader(fh)
                fields = reader.fieldnames or []
                if "job" not in fields or not set(self.columns) <= set(fields):
                    return {}  # another column set: run again
                done = {row["job"] for row in reader if row.get("job")}
        except (OSError, UnicodeDecodeError, csv.Error):
            return {}
        found: dict[int, tuple[dict[str, Any], np.ndarray, np.ndarray]] = {}
        for i, job in enumerate(jobs):
            key = job_key(job)
            if key not in done or i in found:
                continue
            try:
                with np.load(self.dir / f"{key}.npz", allow_pickle=False) as z:
                    row = json.loads(str(z["row"]))
                    trace = np.asarray(z["trace"], dtype=np.float64)
                    pts = np.asarray(z["points"], dtype=np.float64)
                    same = str(z["job"]) == key
            except Exception:  # noqa: BLE001 - missing or broken: run it again
                continue
            if same and isinstance(row, dict) and set(row) == set(self.columns):
                found[i] = (row, trace, pts)
        return found

    # ------------------------------------------------------------------ writing
    def start(
        self,
        jobs: Sequence[Sequence[Any]],
        kept: dict[int, tuple[dict[str, Any], np.ndarray, np.ndarray]],
    ) -> None:
        """Rewrite the CSV with the ``kept`` rows only (header flushed now), then append to it.

        Rows of the file that are not in ``kept`` are dropped; see the module docstring.
        """
        self.out.mkdir(parents=True, exist_ok=True)
        fields = [*self.columns, "job"]
        buf = io.StringIO()
        w = csv.DictWriter(buf, fieldnames=fields, extrasaction="ignore")
        w.writeheader()
        for i in sorted(kept):
            w.writerow({**kept[i][0], "job": job_key(jobs[i])})
        atomic_write_text(self.csv, buf.getvalue())
        self._fh = open(self.csv, "a", newline="", encoding="utf-8")
        self._writer = csv.DictWriter(self._fh, fieldnames=fields, extrasaction="ignore")

    def add(self, job: Sequence[Any], result: tuple[dict[str, Any], Any, Any]) -> None:
        """Store one finished run: its ``.npz`` (atomically), then its CSV row (flushed)."""
        row, trace, pts = result
        key = job_key(job)
        plain = {k: _plain(v) for k, v in row.items()}
        self.dir.mkdir(parents=True, exist_ok=True)
        atomic_save(
            self.dir / f"{key}.npz",
            lambda tmp: np.savez(
                tmp,
                row=np.array(json.dumps(plain)),
                job=np.array(key),
                trace=np.asarray(trace, dtype=np.float64),
                points=np.asarray(pts, dtype=np.float64),
            ),
        )
        if self._writer is not None:
            self._writer.writerow({**plain, "job": key})
            self._fh.flush()

    def close(self) -> None:
        """Close the CSV file, if open (the stored runs stay)."""
        if self._fh is not None:
            self._fh.close()
            self._fh = self._writer = None

    def remove(self) -> None:
        """Delete the CSV and the stored runs (the evaluation is complete)."""
        self.close()
        self.csv.unlink(missing_ok=True)
        if self.dir.is_dir():
            shutil.rmtree(self.dir)
