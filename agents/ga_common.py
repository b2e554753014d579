"""What the paper's GA (:mod:`agents.ga`) and the reference GA share.

The result type, the exact evaluation tracker, selection costs (fixed or Eq. 10
population-normalized totals), configuration and argument checks; the reference
GA is :mod:`agents.reference_ga`.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from uavpath_env.model.cost import BatchCost, Cost, CostModel, population_totals
from uavpath_env.model.validation import (
    MAX_BUDGET,
    check_choice,
    check_int,
    check_number,
    check_positive_int,
    check_seed,
)

__all__ = [
    "NORMALIZATIONS",
    "GAResult",
    "Tracker",
    "check_budget",
    "check_n_points",
    "check_rate",
    "config_from",
    "cost_row",
    "finish_result",
    "generation_capacity",
    "make_rng",
    "selection_cost",
]

#: How selection compares individuals: fixed SPEC §4 totals, or Eq. 10 over the population.
NORMALIZATIONS = ("fixed", "population")


def check_int_at_least(value: Any, name: str, low: int) -> int:
    """An integer ``>= low`` (``ValueError`` naming ``name``; bool is no integer)."""
    return check_int(value, name, low=low)


def check_rate(value: Any, name: str) -> float:
    """A probability in [0, 1]."""
    return check_number(value, name, low=0.0, high=1.0)


def check_choice_of(value: Any, name: str, valid: tuple[str, ...]) -> str:
    """One of ``valid``."""
    return check_choice(value, name, valid)


def check_n_points(value: Any) -> int | str:
    """``"auto"`` or an integer >= 2 (initial control points)."""
    if value == "auto":
        return "auto"
    return check_int(value, "n_control_points", expected="an integer >= 2 or 'auto'", low=2)


def check_budget(budget: Any) -> int:
    """A positive number of cost evaluations."""
    return check_positive_int(
        budget,
        "budget",
        high=MAX_BUDGET,
        expected=f"an integer in [1, {MAX_BUDGET:,}] (cost evaluations)",
    )


def generation_capacity(
    budget: Any, generations: Any, population: int, per_generation: int
) -> tuple[int, int | None]:
    """The tracker's capacity and the generation count of a run.

    Exactly one of ``budget`` (cost evaluations, spent exactly) and
    ``generations`` must be given.  With ``generations`` the capacity is an
    upper bound on what the run can spend, ``population + per_generation *
    generations``; the run then settles the tracker at what it used
    (:meth:`Tracker.settle`).  Returns ``(capacity, generations or None)``.
    """
    if generations is None:
        if budget is None:
            raise ValueError("budget must be given (cost evaluations), or generations")
        return check_budget(budget), None
    if budget is not None:
        raise ValueError(
            f"give budget or generations, not both (budget={budget!r}, generations={generations!r})"
        )
    g = check_positive_int(generations, "generations", high=MAX_BUDGET)
    return population + per_generation * g, g


def make_rng(seed: Any) -> tuple[np.random.Generator, int | None]:
    """The run's generator from a seed or a ``SeedSequence``, and the integer seed (or None)."""
    if isinstance(seed, np.random.SeedSequence):
        return np.random.default_rng(seed), None
    s = check_seed(seed, expected="a non-negative integer or a numpy SeedSequence")
    return np.random.default_rng(s), s


def selection_cost(
    raw: np.ndarray,
    totals: np.ndarray,
    weights: np.ndarray,
    normalization: str,
    feasible: np.ndarray | None = None,
    constraints: str = "weighted",
) -> np.ndarray:
    """(N,) cost that selection minimises: fixed totals or Eq. 10 totals.

    Eq. 10 totals follow the scenario's ``constraints`` (SPEC §4:
    :func:`uavpath_env.model.cost.population_totals`; ``feasible`` is needed for
    ``"feasibility_first"``).
    """
    if normalization == "fixed":
        return totals
    if feasible is None:
        feasible = np.zeros(len(raw), dtype=bool)
    return population_totals(raw, feasible, weights, constraints)


def cost_row(batch: BatchCost, i: int) -> Cost:
    """Row ``i`` of ``batch`` as a :class:`Cost` of its own (a copy, not a view)."""
    return batch[i].copy()


@dataclass
class GAResult:
    """The outcome of one GA run.

    Where they overlap, the fields are those of :class:`agents.runner.RunResult`:
    ``trace``, ``evaluations``, ``wall_seconds``, ``best_points``, ``best_cost``,
    ``best_total``.

    Attributes
    ----------
    algorithm : str
        ``"GA"`` or ``"REF-GA"``.
    scenario : str
        Scenario name.
    seed : int or None
        The integer seed (``None`` when a SeedSequence was given).
    trace : (evaluations,) float64 ndarray
        Best fixed SPEC §4 total after each cost evaluation; non-increasing.
    control_points : (n, 3) float64 ndarray
        Best path found, metres.
    cost : uavpath_env.Cost
        Its cost (fixed normalization); ``cost.total == trace[-1]``.
    evals_to_feasible : int or None
        The evaluation count at which the best path first was feasible
        (``None``: never).
    evaluations : int
        Cost evaluations spent (``== budget``).
    generations : int
        Generations run after the initial population (the last may be partial).
    wall_seconds : float
    population_best : (generations + 1,) float64 ndarray
        Best fixed total in the population after initialisation and after
        each generation; non-increasing (elitism).
    config : GAConfig or ReferenceGAConfig
        The resolved configuration.
    """

    algorithm: str
    scenario: str
    seed: int | None
    trace: np.ndarray
    control_points: np.ndarray
    cost: Cost
    evaluations: int
    generations: int
    wall_seconds: float
    population_best: np.ndarray
    config: Any = field(default=None, repr=False)
    evals_to_feasible: int | None = None

    @property
    def best_total(self) -> float:
        """Best total cost found (``trace[-1]``)."""
        return float(self.trace[-1])

    @property
    def best_points(self) -> np.ndarray:
        """Alias of :attr:`control_points` (the runner's name)."""
        return self.control_points

    @property
    def best_cost(self) -> Cost:
        """Alias of :attr:`cost` (the runner's name)."""
        return self.cost


class Tracker:
    """Exact evaluation count, trace and best-so-far of one run."""

    def __init__(self, budget: int) -> None:
        self.budget = budget
        self.used = 0
        self.trace = np.empty(budget, dtype=np.float64)
        self.best_total = np.inf
        self.best_points: np.ndarray | None = None
        self.best_cost: Cost | None = None
        self.evals_to_feasible: int | None = None

    @property
    def remaining(self) -> int:
        """Cost evaluations left in the budget."""
        return self.budget - self.used

    def record_batch(self, points: list[np.ndarray] | np.ndarray, batch: BatchCost) -> None:
        """Record a batch of evaluations, in order, as if evaluated one by one.

        Updates the best path and cost, ``evals_to_feasible`` (the first
        evaluation after which the best is feasible) and the trace, one entry
        per evaluation.
        """
        k = len(batch)
        tot = batch.total
        if self.evals_to_feasible is None and k and batch.feasible.any():
            run = self.best_total  # the first evaluation after which the best is feasible
            for i in range(k):
                if tot[i] < run:
                    run = tot[i]
                    if batch.feasible[i]:
                        self.evals_to_feasible = self.used + i + 1
                        break
        j = int(np.argmin(tot)) if k else 0
        if k and tot[j] < self.best_total:
            self.best_total = float(tot[j])
            self.best_points = np.array(points[j], dtype=np.float64)
            self.best_cost = cost_row(batch, j)
        prev = self.trace[self.used - 1] if self.used else np.inf
        self.trace[self.used : self.used + k] = np.minimum.accumulate(np.minimum(tot, prev))
        self.used += k

    def settle(self, generations: int | None = None) -> None:
        """End a run of fixed ``generations``: the budget becomes what was used.

        Does nothing for a run on an evaluation budget (``generations=None``).
        """
        if generations is not None:
            self.budget = self.used
            self.trace = self.trace[: self.used]

    def more(self, done: int, generations: int | None) -> bool:
        """Whether another generation runs: budget left, or fewer than ``generations`` done."""
        return self.remaining > 0 if generations is None else done < generations

    def progress(self, done: int, generations: int | None) -> float:
        """Fraction of the run spent: of the budget, or of the ``generations``."""
        return self.used / self.budget if generations is None else done / generations

    def check(self, model_count: int) -> tuple[np.ndarray, Cost]:
        """The best path and cost, after checking that the count is exact."""
        if model_count != self.used or self.used != self.budget or self.best_cost is None:
            raise RuntimeError(
                f"evaluation count mismatch: cost model {model_count}, "
                f"trace {self.used}, budget {self.budget}"
            )
        assert self.best_points is not None
        return self.best_points, self.best_cost

    def record_one(self, points: np.ndarray, cost: Cost) -> None:
        """Record one evaluation (the best, ``evals_to_feasible`` and one trace entry)."""
        if cost.total < self.best_total:
            self.best_total = cost.total
            self.best_points = np.array(points, dtype=np.float64)
            self.best_cost = cost.copy()
            if self.evals_to_feasible is None and cost.feasible:
                self.evals_to_feasible = self.used + 1
        self.trace[self.used] = self.best_total
        self.used += 1


def config_from(config_cls: type, config: Any, params: dict[str, Any]) -> Any:
    """The run's configuration: ``config`` (default ``config_cls()``) with ``params`` applied.

    ``ValueError`` for a ``config`` of another type or a parameter that is no
    field of ``config_cls``; the dataclass validates the values.
    """
    if config is None:
        config = config_cls()
    elif not isinstance(config, config_cls):
        raise ValueError(f"config must be a {config_cls.__name__}, got {type(config).__name__}")
    if params:
        names = {f.name for f in dataclasses.fields(config_cls)}
        unknown = sorted(set(params) - names)
        if unknown:
            raise ValueError(
                f"unknown {config_cls.__name__} parameter(s) {unknown}; valid: {sorted(names)}"
            )
        config = dataclasses.replace(config, **params)
    return config


def finish_result(
    algorithm: str,
    scenario: Any,
    seed: int | None,
    tracker: Tracker,
    model_count: int,
    generations: int,
    t0: float,
    population_best: list[float],
    config: Any,
) -> GAResult:
    """The :class:`GAResult` of a finished run (after checking the evaluation count).

    ``model_count`` is the cost model's evaluations during the run and ``t0``
    its ``time.perf_counter()`` start.
    """
    wall = time.perf_counter() - t0
    best_points, _ = tracker.check(model_count)
    best_cost = CostModel(scenario).evaluate(best_points)  # the scenario's, not the search's
    return GAResult(
        algorithm=algorithm,
        scenario=scenario.name,
        seed=seed,
        trace=tracker.trace,
        control_points=best_points,
        cost=best_cost,
        evaluations=tracker.used,
        generations=generations,
        wall_seconds=wall,
        population_best=np.asarray(population_best, dtype=np.float64),
        config=config,
        evals_to_feasible=tracker.evals_to_feasible,
    )
