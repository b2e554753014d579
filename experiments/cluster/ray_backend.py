"""Running evaluation sweeps on Ray (``eval.py backend=ray``): Ray Core tasks, same results.

:func:`run_eval_jobs` is what :func:`experiments.runs.evaluation.run_jobs` calls
with ``backend="ray"``.  It runs the same jobs through the same
:func:`experiments.runs.evaluation.run_job` as the process pool, so every row is
the same as with ``backend=processes`` (runs are seeded; only
``wall_seconds`` differs), and results stream back to the caller's
``on_done`` (the partial-results store and the progress bar) as tasks finish.

- **Shared data once**: every scenario the jobs use (terrain heights and the
  line-of-sight raster, computed in the driver first) is put in the object
  store with one ``ray.put``; each worker process fetches it once and keeps
  it for the rest of the sweep.  A task carries only job tuples.
- **One run per task**, by default: on the paper's protocol (runs of 30-300 ms)
  batches of 2-8 runs a task measured no faster than one run a task
  (``benchmarks/bench_ray.py``; Ray's per-task cost is about a millisecond),
  and single runs balance the load best, stream results one by one and
  retry the least.  Only past 1,000 tasks per CPU are runs batched
  (:func:`auto_batch_size`, at most 8 a task), to spare the scheduler.  A
  batch is what a retry repeats.
- **Retries**: each task has ``max_retries`` (default 3): a worker that dies
  mid-task (killed, out of memory, a lost node) is replaced and the task runs
  again, with the same seeds and so the same rows.  An exception raised by a
  run itself is not retried: it stops the sweep as with the process pool.
- **Where it runs** (:func:`ray_session`): ``address=""`` starts a private
  local instance (``num_cpus`` = ``n_jobs``, no dashboard, its own temporary
  directory) and shuts it down at the end; a watchdog process kills that
  instance's processes if the evaluating process dies (even by SIGKILL), so
  nothing is left behind.  ``address="auto"`` (or ``ray://host:10001``, or
  ``host:6379``) joins a running cluster and leaves it running.  If Ray is
  already initialised in this process (a test, a notebook) it is used as is.

Ray is an optional dependency (``pip install -e '.[ray]'``); without it
:func:`require_ray` raises a one-line ``ValueError`` saying how to install it.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from typing import Any

from experiments.runs.jobs import job_scenario, run_job

__all__ = [
    "INSTALL_HINT",
    "auto_batch_size",
    "ray_available",
    "ray_session",
    "require_ray",
    "run_eval_jobs",
    "run_tasks",
    "startup_seconds",
]

INSTALL_HINT = (
    "{what} needs Ray, which is not installed: pip install -e '.[ray]' "
    "(or pip install 'ray[tune]>=2.9')"
)

#: Seconds the last :func:`ray_session` took to start or join Ray (reported apart by the bench).
_STARTUP: list[float] = [0.0]


def ray_available() -> bool:
    """Whether Ray can be imported."""
    try:
        import ray  # noqa: F401
    except ImportError:
        return False
    return True


def require_ray(what: str = "backend=ray") -> Any:
    """Import and return ``ray``, or raise ``ValueError`` (one line: how to install it)."""
    try:
        import ray
    except ImportError as exc:
        raise ValueError(INSTALL_HINT.format(what=what)) from exc
    return ray


def startup_seconds() -> float:
    """How long the last :func:`ray_session` took to start (or join) Ray."""
    return _STARTUP[0]


# ------------------------------------------------------------------ the local instance
_REAPER = r"""
import os, signal, sys, threading, time
parent, tmp = int(sys.argv[1]), sys.argv[2].encode()
me = os.getpid()
def table():
    out = {}
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                with open(f"/proc/{d}/stat") as f:
                    rest = f.read().rsplit(")", 1)[1].split()
                out[int(d)] = (int(rest[1]), rest[19])  # ppid, start time
            except (OSError, IndexError, ValueError):
                pass
    return out
def cmdline(pid):
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as f:
            return f.read()
    except OSError:
        return b""
seen = {}  # pid -> start time: the instance's processes (named by tmp) and their children
lock = threading.Lock()
def scan():
    with lock:
        return _scan()
def _scan():
    t = table()
    for p in t:
        if p not in (me, parent) and p not in seen and tmp in cmdline(p):
            seen[p] = t[p][1]
    kids = {}
    for p, (pp, _) in t.items():
        kids.setdefault(pp, []).append(p)
    stack = [p for p in seen if p in t]
    while stack:
        for c in kids.get(stack.pop(), []):
            if c not in (me, parent) and c not in seen:
                seen[c] = t[c][1]
                stack.append(c)
    return t
def watch():
    while True:
        scan()
        time.sleep(0.25)
threading.Thread(target=watch, daemon=True).start()
sys.stdin.read()  # EOF: the evaluating process has gone (closed its end, or died)
for _ in range(4):
    t = scan()
    for pid, start in list(seen.items()):
        if pid in t and t[pid][1] == start:
            try:
                os.kill(pid, signal.SIGKILL)
            except OSError:
                pass
    time.sleep(0.2)
import shutil
shutil.rmtree(tmp.decode(), ignore_errors=True)
"""


def _start_reaper(tmp: str) -> subprocess.Popen[bytes] | None:
    """A watchdog that kills every process of the instance in ``tmp`` once we are gone.

    It waits for EOF on a pipe only this process holds; the kernel closes the
    pipe when this process dies however it dies.  Linux only (reads /proc).
    """
    if not sys.platform.startswith("linux"):
        return None
    return subprocess.Popen(
        [sys.executable, "-c", _REAPER, str(os.getpid()), tmp],
        stdin=subprocess.PIPE,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        close_fds=True,
        start_new_session=True,
    )


@contextlib.contextmanager
def ray_session(address: str = "", num_cpus: int | None = None) -> Iterator[Any]:
    """Ray, initialised for the block: a private local instance, a cluster, or as it was.

    ``ray.init`` installs signal handlers of its own (SIGINT, SIGTERM) and
    ``ray.shutdown`` leaves them; the process's handlers are restored when the
    block ends, so a later training run's Ctrl-C handling still works.

    :param address: as :func:`_ray_session`.
    :param num_cpus: as :func:`_ray_session`.
    """
    main = threading.current_thread() is threading.main_thread()
    saved = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)} if main else {}
    try:
        with _ray_session(address, num_cpus) as ray:
            yield ray
    finally:
        for sig, handler in saved.items():
            if handler is not None:
                signal.signal(sig, handler)


@contextlib.contextmanager
def _ray_session(address: str = "", num_cpus: int | None = None) -> Iterator[Any]:
    """Ray, initialised for the block: a private local instance, a cluster, or as it was.

    :param address: ``""`` starts a local instance with ``num_cpus`` CPUs and
        shuts it down afterwards (its processes are killed if this process
        dies first); ``"auto"`` or a cluster address joins that cluster
        (disconnects afterwards, the cluster keeps running).
    :param num_cpus: CPUs of a local instance (``None``: all cores).
    """
    ray = require_ray()
    t0 = time.perf_counter()
    if ray.is_initialized():
        _STARTUP[0] = 0.0
        yield ray
        return
    common = {"log_to_driver": False, "logging_level": "WARNING", "configure_logging": True}
    if address:
        try:
            ray.init(address=address, **common)
        except (ConnectionError, RuntimeError) as exc:
            raise ValueError(
                f"ray_address={address}: cannot join the cluster: "
                f"{str(exc).strip().splitlines()[0] if str(exc).strip() else exc}"
                "; start one with `ray start --head`, or use ray_address= (empty) "
                "for a local instance"
            ) from exc
        _STARTUP[0] = time.perf_counter() - t0
        try:
            yield ray
        finally:
            ray.shutdown()
        return
    # short: Ray's unix sockets live under it (at most 107 bytes in a socket path)
    tmp = tempfile.mkdtemp(prefix="uvr-", dir="/tmp" if os.path.isdir("/tmp") else None)
    reaper = _start_reaper(tmp)
    try:
        # "local": a new instance even where `ray start` runs one (join that with "auto")
        ray.init(
            address="local",
            num_cpus=num_cpus or os.cpu_count() or 1,
            include_dashboard=False,
            _temp_dir=tmp,
            **common,
        )
        _STARTUP[0] = time.perf_counter() - t0
        yield ray
    finally:
        with contextlib.suppress(Exception):
            ray.shutdown()
        if reaper is not None:  # EOF: it kills whatever of the instance is left
            with contextlib.suppress(OSError):
                reaper.stdin.close()  # type: ignore[union-attr]
            with contextlib.suppress(subprocess.TimeoutExpired):
                reaper.wait(timeout=10)
        shutil.rmtree(tmp, ignore_errors=True)


# ------------------------------------------------------------------ tasks
_SHARED: dict[str, Any] = {}
_WORKER_READY: list[bool] = [False]


def _worker_setup() -> None:
    """Once per worker process: one numba and one torch thread (as the process pool)."""
    if _WORKER_READY[0]:
        return
    _WORKER_READY[0] = True
    import numba

    numba.set_num_threads(1)
    try:
        import torch

        torch.set_num_threads(1)
    except ImportError:  # pragma: no cover
        pass


def _shared(holder: list[Any] | None) -> Any:
    """The shared object behind ``holder`` (``[ObjectRef]``), fetched once per worker."""
    if not holder:
        return None
    import ray

    ref = holder[0]
    key = ref.hex()
    if key not in _SHARED:
        _SHARED.clear()  # one sweep at a time: drop the previous one's data
        _SHARED[key] = ray.get(ref)
    return _SHARED[key]


def _batch(
    fn: Callable[[Any, Any], Any], holder: list[Any] | None, items: list[tuple[int, Any]]
) -> list[tuple[int, Any]]:
    """Run ``fn(job, shared)`` for each ``(index, job)`` of a batch (in a Ray worker)."""
    _worker_setup()
    shared = _shared(holder)
    return [(i, fn(job, shared)) for i, job in items]


def auto_batch_size(n_jobs: int, n_workers: int) -> int:
    """Runs per task: 1, unless there are more than 1,000 tasks per worker (then up to 8).

    On the paper's protocol (runs of 30-300 ms) batching measured no faster
    (``benchmarks/bench_ray.py``), and single runs balance the load best.
    """
    return max(1, min(8, n_jobs // max(1, 1000 * n_workers)))


def run_tasks(
    fn: Callable[[Any, Any], Any],
    jobs: Sequence[Any],
    *,
    on_done: Callable[[int, Any], None] | None = None,
    todo: Iterable[int] | None = None,
    weight: Callable[[Any], float] | None = None,
    shared: Any = None,
    batch_size: int | None = None,
    max_retries: int = 3,
) -> list[Any]:
    """``fn(job, shared)`` for each job index in ``todo`` as Ray tasks (Ray must be initialised).

    ``shared`` goes into the object store once.  ``weight`` orders the
    submission (heaviest first); ``batch_size`` runs go in one task
    (``None``: :func:`auto_batch_size`).  ``on_done(i, result)`` is called in
    this process as results arrive.  Returns the results in job order
    (``None`` for jobs not in ``todo``).  ``fn`` must be importable by the
    workers (a module-level function).
    """
    import ray

    results: list[Any] = [None] * len(jobs)
    idx = list(range(len(jobs))) if todo is None else list(todo)
    if not idx:
        return results
    if weight is not None:
        idx.sort(key=lambda i: weight(jobs[i]), reverse=True)
    workers = max(
        1, int(ray.available_resources().get("CPU", 0) or ray.cluster_resources().get("CPU", 1))
    )
    size = batch_size if batch_size and batch_size > 0 else auto_batch_size(len(idx), workers)
    holder = None if shared is None else [ray.put(shared)]
    task = ray.remote(num_cpus=1, max_retries=max_retries)(_batch)
    pending = [
        task.remote(fn, holder, [(i, jobs[i]) for i in idx[k : k + size]])
        for k in range(0, len(idx), size)
    ]
    try:
        while pending:
            ready, pending = ray.wait(pending, num_returns=1)
            for ref in ready:
                try:
                    out = ray.get(ref)
                except ray.exceptions.RayTaskError as exc:
                    raise exc.as_instanceof_cause() from None
                for i, res in out:
                    results[i] = res
                    if on_done is not None:
                        on_done(i, res)
    finally:
        for ref in pending:
            with contextlib.suppress(Exception):
                ray.cancel(ref, force=True)
    return results


# ------------------------------------------------------------------ evaluation jobs
def _eval_job(job: tuple[str, str, str, int, dict[str, Any]], scenarios: dict[Any, Any]) -> Any:

    key = (job[1], job[2], job[4].get("constraints") or "")
    return run_job(job, scenario=scenarios.get(key))


def _shared_scenarios(jobs: Sequence[Any], idx: Iterable[int]) -> dict[Any, Any]:
    """Every scenario the jobs use, as the process pool's workers build them, raster included."""
    out: dict[Any, Any] = {}
    for i in idx:
        _, sfile, sname, _, opts = jobs[i]
        key = (sfile, sname, opts.get("constraints") or "")
        if key not in out:
            s = job_scenario(*key)
            s.visibility  # noqa: B018 - the f6 raster, computed once, here
            out[key] = s
    return out


def run_eval_jobs(
    jobs: Sequence[Any],
    n_jobs: int,
    *,
    address: str = "",
    on_done: Callable[[int, Any], None] | None = None,
    weight: Callable[[Any], float] | None = None,
    todo: Iterable[int] | None = None,
    batch_size: int | None = None,
    max_retries: int = 3,
) -> list[Any]:
    """Evaluation jobs (as :func:`experiments.runs.evaluation.run_job` takes them) on Ray.

    ``n_jobs`` is the CPU count of a local instance (``address=""``); on a
    cluster every free CPU is used.
    """
    idx = list(range(len(jobs))) if todo is None else list(todo)
    if not idx:
        return [None] * len(jobs)
    with ray_session(address, num_cpus=max(1, n_jobs)):
        return run_tasks(
            _eval_job,
            jobs,
            on_done=on_done,
            todo=idx,
            weight=weight,
            shared=_shared_scenarios(jobs, idx),
            batch_size=batch_size,
            max_retries=max_retries,
        )
