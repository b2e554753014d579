"""Generic black-box optimizers as agents: ``CMA-ES`` and ``DE`` (issue 12).

A path planner a user would pick instead of a hyper-heuristic: an
off-the-shelf continuous optimizer on the control points of a fixed-length
path, with the same cost model (SPEC §4 totals, the scenario's
``constraints``), budget accounting, seeds and result fields as every other
agent (:class:`agents.solver.Solver`).

Encoding
    ``n`` control points, ``n = uavpath_env.model.rules.ga_control_points(scenario)``
    (8 on rough terrain, 5 on smooth: the GA's rule) unless ``n_control_points``
    is given (an integer >= 3); the source and destination are fixed, the
    ``n - 2`` interior points are the ``3 (n - 2)`` decision variables, each
    scaled to ``[0, 1]``: ``x`` over the terrain extent ``[0, x_max]``, ``y``
    over ``[0, y_max]``, ``z`` over the altitude band ``[min ground + d_min,
    ceiling]`` (``Scenario.ceiling``).  Every evaluated path lies in those
    bounds (CMA-ES: ``cma``'s bound handling, then a clip; DE: scipy keeps its
    trial vectors in the box).
Start
    The straight line between the endpoints (interior points evenly spaced
    along it), each point at the middle of its local clearance band,
    ``h(x, y) + (d_min + d_max) / 2``, clipped to the altitude band
    (``start="terrain"``; ``start="band"`` puts every point at the middle of
    the altitude band instead).
Budget
    ``budget_mode="evaluations"``: exactly ``budget`` cost evaluations
    (``CostModel.n_evaluations == budget``; a generation that would pass the
    budget is cut, its first candidates evaluated in order).
    ``budget_mode="iterations"``: the same evaluation count a GA gets there,
    ``GAConfig().population + 2 * budget`` (200 + 2 x iterations), so the
    solvers that have no iterations of the paper's kind compare with the GAs
    at equal work.  The trace is the best total after each evaluation
    (:class:`agents.ga_common.Tracker`), and so is ``evals_to_feasible``;
    ``steps`` counts generations.
Seeds
    ``numpy.random.SeedSequence(seed)`` seeds everything: CMA-ES gets one
    positive 31-bit seed per restart from it (``cma`` seeds ``numpy.random``'s
    global state, which :meth:`BlackBoxSolver.solve` saves and restores
    around the run), DE one ``numpy.random.Generator`` per restart (scipy's
    ``rng=``).  Same seed, same result, bit for bit.

The settings below are the code defaults (issue 12's tuning); ``eval.py``
runs both agents with the settings of issue 23's tuning on all three
validation halves (:data:`agents.tuned.TUNED_PARAMS`, ``docs/baselines.md``).

Issue 12's settings (tuned on the validation set, ``uavpath_env/data/scenarios/validation.yaml``,
4 scenarios x 5-10 seeds, 1,000 evaluations, by mean rank over (scenario, seed)
blocks; every setting tried was feasible in 100 % of the CMA-ES runs; the test set
was not used)

``CMA-ES``: ``sigma0 = 0.075`` of the box and ``popsize = 8`` (tried: sigma0
0.05, 0.075, 0.1, 0.15, 0.2, 0.3 x population cma's default ``4 + floor(3 ln
d)`` = 10-12, 8, 20 x both starts; mean rank 8.4 of 24 for this one against
9.6 for the default population and 14.3 for sigma0 0.15; a large step leaves the
neighbourhood of the start line, whose points already sit in the clearance
band, and 1,000 evaluations are too few to come back), ``start="terrain"``
(better than ``"band"`` at every sigma0: a mid-band line crosses the hills
of a rough terrain or flies above ``d_max``), ``cma``'s default stopping
rules, and IPOP restarts: when a run stops before the budget is spent, the
next starts from the best point so far (``restart="best"``; ``"random"``, a
uniform point of the box, is the other choice) with the population doubled
(``incpopsize=2``) and ``sigma0`` again.  At 1,000 evaluations no run on the
validation set stopped early (the four restart choices gave identical
results), so the restart rule is the standard IPOP one, not a tuned one; it
spends larger budgets.

``DE``: ``strategy="best1bin"`` (better than ``rand1bin`` at every
population), ``popsize=2`` (scipy's multiplier: ``2 d`` individuals, 18 on
smooth and 36 on rough terrain; tried 1, 2, 3, 5, 10, 15: scipy's default 15
spends a fifth to a third of a 1,000-evaluation budget on the initial
population and is worst), ``mutation=0.5`` and ``recombination=0.7`` (tried
the dithered ``(0.5, 1.0)`` and 0.9), Latin-hypercube initialisation with
the start path as one member (``x0``), ``polish=False`` (a gradient polish
would spend evaluations outside DE), ``tol=atol=0`` (run until the budget is
spent; a converged run restarts with the next generator),
``updating="immediate"``.  It stays far behind CMA-ES at these budgets, as
issue 12 found outside the project.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import differential_evolution

from agents.ga_common import Tracker
from agents.result import RunResult
from agents.solver import evaluation_budget
from uavpath_env.model.cost import CostModel, search_model
from uavpath_env.model.datasets import resolve_scenario
from uavpath_env.model.rules import ga_control_points
from uavpath_env.model.scenario import Scenario
from uavpath_env.model.validation import (
    MAX_BUDGET,
    check_choice,
    check_int,
    check_number,
    check_seed,
)
from uavpath_env.search.pathbox import PathBox

__all__ = [
    "BLACKBOX_AGENTS",
    "BlackBoxSolver",
    "CMAConfig",
    "DEConfig",
    "PathBox",
    "run_cma",
    "run_de",
]

#: The black-box optimizers offered as agents.
BLACKBOX_AGENTS = ("CMA-ES", "DE")


@dataclass(frozen=True)
class CMAConfig:
    """Settings of ``CMA-ES`` (see the module docstring for why these).

    :param sigma0: initial step size, as a fraction of the ``[0, 1]`` box.
    :param popsize: population (``None``: cma's default ``4 + floor(3 ln d)``).
    :param restart: ``"best"`` (a restart starts at the best point so far) or
        ``"random"`` (a uniform point of the box).
    :param incpopsize: population factor at each restart (IPOP; 1: plain restarts).
    :param start: ``"terrain"`` or ``"band"`` (the first run's mean; module docstring).
    """

    sigma0: float = 0.075
    popsize: int | None = 8
    restart: str = "best"
    incpopsize: float = 2.0
    start: str = "terrain"

    def __post_init__(self) -> None:
        check_number(self.sigma0, "sigma0", low=1e-6, high=1.0)
        if self.popsize is not None:
            check_int(self.popsize, "popsize", low=2)
        check_choice(self.restart, "restart", ("best", "random"))
        check_number(self.incpopsize, "incpopsize", low=1.0)
        check_choice(self.start, "start", ("terrain", "band"))


@dataclass(frozen=True)
class DEConfig:
    """Settings of ``DE`` (scipy's ``differential_evolution``; module docstring).

    :param strategy: scipy's strategy name.
    :param popsize: scipy's population multiplier (``popsize * d`` individuals).
    :param mutation: differential weight, or a ``(low, high)`` dithering range.
    :param recombination: crossover probability.
    :param init: scipy's initialisation (``"latinhypercube"``, ``"sobol"``, ...).
    :param start: ``"terrain"`` or ``"band"``: the start path, one member (``x0``).
    """

    strategy: str = "best1bin"
    popsize: int = 2
    mutation: float | tuple[float, float] = 0.5
    recombination: float = 0.7
    init: str = "latinhypercube"
    start: str = "terrain"

    def __post_init__(self) -> None:
        check_int(self.popsize, "popsize", low=1)
        check_number(self.recombination, "recombination", low=0.0, high=1.0)
        check_choice(self.start, "start", ("terrain", "band"))


def _n_points(scenario: Scenario, n_control_points: int | str) -> int:
    if n_control_points == "auto":
        return ga_control_points(scenario)
    return check_int(
        n_control_points, "n_control_points", low=3, expected="an integer >= 3 or 'auto'"
    )


class _BudgetSpent(Exception):
    """Raised inside scipy's loop when the budget is spent (private)."""


@dataclass
class _Run:
    """What both optimizers return to :class:`BlackBoxSolver`."""

    scenario: str
    trace: np.ndarray
    best_points: np.ndarray
    best_cost: Any
    evaluations: int
    steps: int
    wall_seconds: float
    evals_to_feasible: int | None


def _finish(scen: Scenario, tr: Tracker, model: CostModel, steps: int, t0: float) -> _Run:
    pts, _ = tr.check(model.n_evaluations)
    return _Run(
        scen.name,
        tr.trace,
        pts,
        CostModel(scen).evaluate(pts),  # the scenario's cost, not the search's
        tr.used,
        steps,
        time.perf_counter() - t0,
        tr.evals_to_feasible,
    )


def _start(
    scenario: Scenario | str | None, seed: int, budget: int, n_control_points: int | str
) -> tuple[Scenario, PathBox, CostModel, Tracker, float]:
    """Set up a run of either optimizer.

    Returns the scenario, the encoding, the search's cost model (with its
    margins, :func:`uavpath_env.model.cost.search_model`), the tracker of exactly
    ``budget`` evaluations, and the start time.
    """
    scen = resolve_scenario(scenario)
    check_seed(seed)
    budget = check_int(budget, "budget", low=1, high=MAX_BUDGET)
    t0 = time.perf_counter()
    box = PathBox(scen, _n_points(scen, n_control_points))
    return scen, box, search_model(scen), Tracker(budget), t0


def run_cma(
    scenario: Scenario | str | None,
    seed: int,
    *,
    budget: int,
    n_control_points: int | str = "auto",
    config: CMAConfig | None = None,
) -> _Run:
    """CMA-ES (``cma``) with IPOP restarts for exactly ``budget`` evaluations (module doc)."""
    import cma

    cfg = config or CMAConfig()
    scen, box, model, tr, t0 = _start(scenario, seed, budget, n_control_points)
    ss = np.random.SeedSequence(int(seed))
    rng = np.random.default_rng(ss.spawn(1)[0])
    x0 = box.encode(box.start(cfg.start))
    popsize = cfg.popsize
    steps = 0
    restart = 0
    state = np.random.get_state()  # noqa: NPY002 (cma seeds the global generator: keep it)
    try:
        while tr.remaining > 0:
            cma_seed = int(ss.generate_state(restart + 1, dtype=np.uint32)[-1] % (2**31 - 2)) + 1
            opts: dict[str, Any] = {
                "bounds": [0.0, 1.0],
                "seed": cma_seed,
                "verbose": -9,
                "verb_log": 0,
                "verb_disp": 0,
            }
            if popsize is not None:
                opts["popsize"] = int(popsize)
            es = cma.CMAEvolutionStrategy(x0, cfg.sigma0, opts)
            while tr.remaining > 0 and not es.stop():
                xs = es.ask()
                k = min(len(xs), tr.remaining)
                X = np.asarray(xs[:k])
                paths = box.decode(X)
                bc = model.evaluate_batch(paths)
                tr.record_batch(paths, bc)
                steps += 1
                if k < len(xs):
                    break
                es.tell(xs, list(bc.total))
            if tr.remaining <= 0:
                break
            restart += 1
            popsize = int(round((popsize or es.popsize) * cfg.incpopsize))
            assert tr.best_points is not None
            x0 = box.encode(tr.best_points) if cfg.restart == "best" else rng.random(box.dim)
    finally:
        np.random.set_state(state)  # noqa: NPY002
    return _finish(scen, tr, model, steps, t0)


def run_de(
    scenario: Scenario | str | None,
    seed: int,
    *,
    budget: int,
    n_control_points: int | str = "auto",
    config: DEConfig | None = None,
) -> _Run:
    """Differential evolution (scipy) for exactly ``budget`` evaluations (module doc)."""
    cfg = config or DEConfig()
    scen, box, model, tr, t0 = _start(scenario, seed, budget, n_control_points)
    seeds = np.random.SeedSequence(int(seed))
    x0 = box.encode(box.start(cfg.start))
    gens = [0]

    def f(u: np.ndarray) -> float:
        if tr.remaining <= 0:
            raise _BudgetSpent
        P = box.decode(u)
        c = model._evaluate(np.ascontiguousarray(P))
        tr.record_one(P, c)
        return c.total

    def count(*_: Any) -> None:
        gens[0] += 1

    restart = 0
    while tr.remaining > 0:
        try:
            differential_evolution(
                f,
                [(0.0, 1.0)] * box.dim,
                strategy=cfg.strategy,
                maxiter=10**9,
                popsize=cfg.popsize,
                tol=0.0,
                atol=0.0,
                mutation=cfg.mutation,
                recombination=cfg.recombination,
                rng=np.random.default_rng(seeds.spawn(1)[0]),
                callback=count,
                polish=False,
                init=cfg.init,
                updating="immediate",
                x0=x0 if restart == 0 else None,
            )
        except _BudgetSpent:
            break
        restart += 1
    return _finish(scen, tr, model, gens[0], t0)


class BlackBoxSolver:
    """``CMA-ES`` or ``DE`` as a :class:`agents.solver.Solver` (module docstring).

    :param algorithm: ``"CMA-ES"`` or ``"DE"``.
    :param params: :class:`CMAConfig` or :class:`DEConfig` fields.
    """

    def __init__(self, algorithm: str, **params: Any) -> None:
        self._algorithm = check_choice(algorithm, "algorithm", BLACKBOX_AGENTS)
        cls = CMAConfig if self._algorithm == "CMA-ES" else DEConfig
        try:
            self.config: CMAConfig | DEConfig = cls(**params)
        except TypeError as exc:
            raise ValueError(f"{self._algorithm}: {exc}") from exc

    @property
    def name(self) -> str:
        """``"CMA-ES"`` or ``"DE"``."""
        return self._algorithm

    def __repr__(self) -> str:
        return f"BlackBoxSolver({self._algorithm!r})"

    def solve(
        self,
        scenario: Scenario,
        seed: int,
        *,
        budget: int,
        budget_mode: str = "evaluations",
        n_control_points: int | str = "auto",
    ) -> RunResult:
        """One seeded run; ``iterations`` mode gets the GA's count, ``200 + 2 * budget``."""
        budget = check_int(budget, "budget", low=1, high=MAX_BUDGET)
        evals = evaluation_budget(budget, budget_mode)
        if self._algorithm == "CMA-ES":
            assert isinstance(self.config, CMAConfig)
            r = run_cma(
                scenario, seed, budget=evals, n_control_points=n_control_points, config=self.config
            )
        else:
            assert isinstance(self.config, DEConfig)
            r = run_de(
                scenario, seed, budget=evals, n_control_points=n_control_points, config=self.config
            )
        return RunResult(
            agent=self.name,
            scenario=r.scenario,
            seed=int(seed),
            trace=r.trace,
            best_points=r.best_points,
            best_cost=r.best_cost,
            steps=r.steps,
            evaluations=r.evaluations,
            wall_seconds=r.wall_seconds,
            evals_to_feasible=r.evals_to_feasible,
        )
