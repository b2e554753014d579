"""The one interface :mod:`experiments.runs.evaluation` compares agents through.

Every agent — a heuristic selector (classic, FIXED, PPO) or a solver that is
not a selector (the paper's GA, the reference GA) — has a ``name`` and

    agent.solve(scenario, seed, budget=..., budget_mode=..., n_control_points=...)
        -> agents.RunResult

with the same budget accounting (cost evaluations, or the paper's
iterations), seeds and result fields.  :class:`GeneticSolver` wraps the GAs;
:meth:`agents.Selector.solve` runs a selector's episode.
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

from agents.ga import GAConfig, run_ga
from agents.reference_ga import run_reference_ga
from agents.result import RunResult
from uavpath_env.model.scenario import Scenario
from uavpath_env.model.validation import check_choice

__all__ = [
    "BUDGET_MODES",
    "GA_AGENTS",
    "GA_BUDGET_MODES",
    "GeneticSolver",
    "Solver",
    "evaluation_budget",
]

#: ``"evaluations"``: equal work in cost evaluations; ``"iterations"``: the paper's.
BUDGET_MODES = ("evaluations", "iterations")
#: The GAs also take ``"generations"``: exactly ``budget`` generations of their own,
#: whatever they cost (``population + 2 * budget`` evaluations and the probes for the
#: paper's GA; the paper's Table 2 protocol, where the population size is a factor).
GA_BUDGET_MODES = (*BUDGET_MODES, "generations")
#: The solvers that are not heuristic selectors.
GA_AGENTS = ("GA", "REF-GA")


def evaluation_budget(budget: int, budget_mode: str) -> int:
    """The cost evaluations a solver that is not a selector may spend.

    ``budget`` itself in ``budget_mode="evaluations"``; in ``"iterations"``
    (the paper's), the evaluations of ``budget`` steady-state GA generations
    (2 each) on top of the paper GA's initial population: ``200 + 2 * budget``.
    """
    check_choice(budget_mode, "budget_mode", BUDGET_MODES)
    return budget if budget_mode == "evaluations" else GAConfig().population + 2 * budget


@runtime_checkable
class Solver(Protocol):
    """What an agent offers :func:`experiments.runs.evaluation.evaluate`."""

    @property
    def name(self) -> str:
        """The agent's name in results (``"SCF-IE"``, ``"GA"``, ``"PPO"``)."""
        ...

    def solve(
        self,
        scenario: Scenario,
        seed: int,
        *,
        budget: int,
        budget_mode: str = "evaluations",
        n_control_points: int | str = "auto",
    ) -> RunResult:
        """One seeded run on ``scenario`` within ``budget``; see the module docstring."""
        ...


class GeneticSolver:
    """The paper's GA (``"GA"``) or the reference GA (``"REF-GA"``) as a :class:`Solver`.

    In ``budget_mode="iterations"`` both GAs get the same number of
    evaluations, the paper's GA's: its default initial population
    (``GAConfig().population``, 200) plus ``budget`` steady-state generations
    of 2 evaluations each.  REF-GA (population 100, generational) is held to
    that count too, so the two compare at equal work, and so is a GA whose
    ``population`` parameter is changed.  ``budget_mode="generations"`` runs
    exactly ``budget`` generations of the GA's own instead (its full
    population first), so work grows with the population, as in the paper's
    Table 2 design.

    :param algorithm: ``"GA"`` or ``"REF-GA"``.
    :param params: GA configuration fields (:class:`agents.ga.GAConfig` or
        :class:`agents.reference_ga.ReferenceGAConfig`).
    """

    def __init__(self, algorithm: str, **params: Any) -> None:
        self._algorithm = check_choice(algorithm, "algorithm", GA_AGENTS)
        self.params = params

    @property
    def name(self) -> str:
        """``"GA"`` or ``"REF-GA"``."""
        return self._algorithm

    def __repr__(self) -> str:
        return f"GeneticSolver({self._algorithm!r})"

    def solve(
        self,
        scenario: Scenario,
        seed: int,
        *,
        budget: int,
        budget_mode: str = "evaluations",
        n_control_points: int | str = "auto",
    ) -> RunResult:
        """Run the GA once; the result in the runner's fields (``steps``: generations)."""
        fn = run_ga if self._algorithm == "GA" else run_reference_ga
        kw = dict(self.params)
        if n_control_points != "auto":
            kw["n_control_points"] = n_control_points
        check_choice(budget_mode, "budget_mode", GA_BUDGET_MODES)
        if budget_mode == "generations":
            r = fn(scenario, int(seed), generations=budget, **kw)
        else:
            r = fn(scenario, int(seed), budget=evaluation_budget(budget, budget_mode), **kw)
        return RunResult(
            agent=self.name,
            scenario=r.scenario,
            seed=int(seed),
            trace=r.trace,
            best_points=r.control_points,
            best_cost=r.cost,
            steps=r.generations,
            evaluations=r.evaluations,
            wall_seconds=r.wall_seconds,
            evals_to_feasible=r.evals_to_feasible,
        )
