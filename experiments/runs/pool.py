"""The one process pool that runs many independent jobs (evaluation sweeps, :func:`run_many`).

Jobs run in a ``ProcessPoolExecutor`` with the ``spawn`` start method (safe
with numba's threads and on every platform).  Each worker uses one numba and
one torch thread, and exits soon after the process that started it dies
(:func:`experiments.runs.store.watch_parent`), so a killed sweep leaves no
orphans.  Results come back in job order whatever the number of processes.
As with any spawn pool, a script that calls this at top level needs an
``if __name__ == "__main__":`` guard.
"""

from __future__ import annotations

import multiprocessing as mp
import os
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Any, TypeVar

from tqdm.auto import tqdm

from agents.base import Selector
from agents.runner import RunResult, run_agent
from experiments.runs.store import watch_parent
from uavpath_env.model.validation import check_positive_int

__all__ = ["init_worker", "run_many", "run_pool"]

J = TypeVar("J")
R = TypeVar("R")


def init_worker() -> None:
    """Set up a pool worker: exit with the parent, one numba and one torch thread."""
    watch_parent()
    # NUMBA_NUM_THREADS must not be changed here: numba is already imported, and a
    # changed variable makes its next compilation fail; set_num_threads is the switch.
    import numba

    numba.set_num_threads(1)
    try:
        import torch

        torch.set_num_threads(1)
    except ImportError:  # pragma: no cover
        pass


def run_pool(
    fn: Callable[[J], R],
    jobs: Sequence[J],
    n_jobs: int,
    *,
    on_done: Callable[[int, R], None] | None = None,
    weight: Callable[[J], float] | None = None,
    todo: Iterable[int] | None = None,
) -> list[R | None]:
    """``fn(job)`` for each job index in ``todo`` (default: all), over ``n_jobs`` processes.

    ``n_jobs <= 1`` (or a single job) runs in this process.  ``weight`` orders
    submission (heaviest first keeps every core busy at the end);
    ``on_done(i, result)`` is called in this process as each job finishes.
    Returns the results in job order (``None`` for jobs not in ``todo``).
    """
    results: list[R | None] = [None] * len(jobs)
    idx = list(range(len(jobs))) if todo is None else list(todo)

    def done(i: int, res: R) -> None:
        results[i] = res
        if on_done is not None:
            on_done(i, res)

    if n_jobs <= 1 or len(idx) <= 1:
        for i in idx:
            done(i, fn(jobs[i]))
        return results
    if weight is not None:
        idx.sort(key=lambda i: weight(jobs[i]), reverse=True)
    ctx = mp.get_context("spawn")
    with ProcessPoolExecutor(n_jobs, mp_context=ctx, initializer=init_worker) as pool:
        futs = {pool.submit(fn, jobs[i]): i for i in idx}
        for f in as_completed(futs):
            done(futs[f], f.result())
    return results


def _run_one(job: tuple[Any, Any, int, dict[str, Any]]) -> RunResult:
    agent, scenario, seed, kwargs = job
    return run_agent(agent, scenario, seed, **kwargs)


def _check_positive(value: Any, what: str, allow_none: bool) -> None:

    if value is None and allow_none:
        return
    check_positive_int(value, what)


def run_many(
    jobs: Iterable[tuple[Selector | str, Any, int]],
    *,
    n_jobs: int | None = None,
    progress: bool = True,
    **run_kwargs: Any,
) -> list[RunResult]:
    """Run many ``(agent, scenario, seed)`` episodes with :func:`agents.run_agent`.

    Results come in job order and do not depend on ``n_jobs``.

    :param jobs: ``(agent, scenario, seed)`` triples as for :func:`agents.run_agent`;
        the agent must be a name unless ``n_jobs == 1``; scenarios are best
        given by benchmark name or file path (cheap to send to workers).
    :param n_jobs: worker processes (``None``: ``os.cpu_count()``, at most one
        per job); ``1`` runs in this process.
    :param progress: show a tqdm progress bar.
    :param run_kwargs: passed to :func:`agents.run_agent` (``budget``, ``max_steps``, ...).
    """
    triples: list[tuple[Any, ...]] = [tuple(j) for j in jobs]
    for j in triples:
        if len(j) != 3:
            raise ValueError(f"each job must be (agent, scenario, seed), got {j!r}")
    if n_jobs is None:
        n_jobs = os.cpu_count() or 1
    _check_positive(n_jobs, "n_jobs", allow_none=False)
    _check_positive(run_kwargs.get("budget"), "budget", allow_none=True)
    n_jobs = max(1, min(int(n_jobs), len(triples)))
    if n_jobs > 1 and any(isinstance(j[0], Selector) for j in triples):
        raise ValueError(
            "Selector instances can only run in-process (n_jobs=1); "
            "pass agent names to run in parallel"
        )
    full = [(a, s, seed, run_kwargs) for a, s, seed in triples]
    with tqdm(total=len(full), disable=not progress, desc="episodes") as bar:
        out = run_pool(_run_one, full, n_jobs, on_done=lambda i, r: bar.update(1))
    return out  # type: ignore[return-value]
