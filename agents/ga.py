"""The paper's steady-state genetic algorithm (Oz et al. 2012, §5.1, Algorithms 1–3).

A chromosome is a path: ``n`` control points ``(n, 3)`` in world metres whose
first and last rows are the scenario's source and destination, fixed; ``n``
may change under mutation and differ between individuals.

One *generation* (the paper's "iteration"):

1. two parents, each the best of a tournament of ``tournament`` (5)
   individuals drawn uniformly with replacement;
2. with probability ``crossover_rate`` the parents are recombined into two
   offspring (:func:`one_point_crossover`, :func:`knowledge_crossover`, or
   ``"random"``: one of the two drawn with probability 1/2), otherwise the
   offspring are copies of the parents;
3. each offspring is mutated with probability ``mutation_rate`` by the
   low-level heuristic of :mod:`uavpath_env.search.heuristics` that matches
   ``mutation`` and ``mutation_point`` (:data:`MUTATION_ACTIONS`): the
   knowledge-based variants (K1, K4, K5, K6) pick the worst control point or
   segment by its §5 cost, the random ones (R1, R4, R5, R6) a uniform one;
4. both offspring are evaluated (one :meth:`CostModel.evaluate_batch` call)
   and the better one replaces the worst individual of the population.

Decisions where the paper is loose
----------------------------------
- *Elitism.*  The replacement is unconditional, as the paper says, but the
  individual with the best fixed (SPEC §4) total is never the one replaced,
  so the population's best never gets worse, also when selection runs on
  the paper's population-relative costs (``normalization="population"``,
  Eq. 10), under which the "worst" could otherwise be the fixed-cost best.
- *Knowledge-based mutation needs §5 costs* (per-sample shares), which a
  batch evaluation does not return: an offspring about to receive a
  knowledge-based mutation is first evaluated on its own
  (:meth:`HeuristicContext.solution`).  That *probe* is a real, counted cost
  evaluation of a real path, so it enters the trace and may become the best
  path found, like the look-ahead evaluations of the hyper-heuristic env.
- *Budget.*  Evaluations are counted exactly and the run stops when
  ``budget`` is spent, never over it: in the last generation an offspring
  is dropped when its evaluations (1, or 2 with a probe) no longer fit, and
  if not even the first fits (1 evaluation left, a probe wanted) it gets the
  random-point variant of its mutation instead.  A budget smaller than the
  population evaluates only the first ``budget`` initial individuals
  (``generations == 0``).  Thus ``evaluations == budget`` always.
  ``run_ga(..., generations=G)`` runs exactly ``G`` generations instead
  (the paper's Table 2 protocol): ``population + 2 * G`` evaluations plus
  the probes.
- *Trace.*  ``trace[i]`` is the best fixed total over the first ``i + 1``
  evaluations (initial individuals in order, probes, offspring).
- *Initial population* (§5.1.1): :func:`uavpath_env.model.paths.initial_path`,
  ``n_control_points`` each (``"auto"``: 5 on smooth terrain, 8 on rough,
  ``terrain.ruggedness() >= 1`` meaning rough, as the paper's §6.1).
- Offspring that would hold more than ``n_cap`` control points (the
  heuristics' cap, :attr:`HeuristicContext.n_cap`) are replaced by a copy of
  the parent that gave their head.

Example
-------
>>> from agents.ga import run_ga
>>> res = run_ga("A-smooth", seed=0, budget=2_000)       # doctest: +SKIP
>>> res.evaluations, res.trace.shape                      # doctest: +SKIP
(2000, (2000,))
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from agents.ga_common import (
    NORMALIZATIONS,
    GAResult,
    Tracker,
    check_choice_of,
    check_int_at_least,
    check_n_points,
    check_rate,
    config_from,
    finish_result,
    generation_capacity,
    make_rng,
    selection_cost,
)
from uavpath_env.model.cost import BatchCost, CostModel, population_totals, search_model
from uavpath_env.model.datasets import resolve_scenario
from uavpath_env.model.paths import initial_path
from uavpath_env.model.rules import ga_control_points
from uavpath_env.model.scenario import Scenario
from uavpath_env.model.validation import check_bool
from uavpath_env.search.heuristics import HeuristicContext, Solution, apply_heuristic

__all__ = [
    "CROSSOVERS",
    "MUTATIONS",
    "MUTATION_ACTIONS",
    "MUTATION_POINTS",
    "NORMALIZATIONS",
    "GAConfig",
    "GAResult",
    "auto_control_points",
    "knowledge_crossover",
    "knowledge_cut_points",
    "one_point_crossover",
    "run_ga",
]

#: Crossover operators (§5.1.2); ``"random"`` draws one of the other two each time.
CROSSOVERS = ("one-point", "knowledge-based", "random")
#: Mutation operators (§5.1.3, Table 2).
MUTATIONS = ("update", "insert-delete", "threshold", "insert-delete-update")
#: How the mutated control point / segment is chosen (Table 2, factor F).
MUTATION_POINTS = ("knowledge-based", "random")
#: Cost used for selection: fixed SPEC §4 totals or the paper's Eq. 10.
#: Heuristic action (SPEC §6 index) of each (mutation, mutation_point).
MUTATION_ACTIONS: dict[tuple[str, str], int] = {
    ("update", "knowledge-based"): 0,  # K1
    ("insert-delete", "knowledge-based"): 3,  # K4
    ("insert-delete-update", "knowledge-based"): 4,  # K5
    ("threshold", "knowledge-based"): 5,  # K6
    ("update", "random"): 6,  # R1
    ("insert-delete", "random"): 9,  # R4
    ("insert-delete-update", "random"): 10,  # R5
    ("threshold", "random"): 11,  # R6
}


def auto_control_points(scenario: Scenario) -> int:
    """Initial control points the paper uses for its GA (§6.1): 8 rough, 5 smooth.

    The rule's one home is :func:`uavpath_env.model.rules.ga_control_points`.
    """
    return ga_control_points(scenario)


# --------------------------------------------------------------- operators
def one_point_crossover(p1: np.ndarray, p2: np.ndarray, cut: int) -> tuple[np.ndarray, np.ndarray]:
    """One-point crossover at the same index in both parents (§5.1.2, Figure 3(b)).

    Parameters
    ----------
    p1, p2 : (n1, 3), (n2, 3) float64 ndarray
        Parents with the same source and destination, ``min(n1, n2) >= 3``.
    cut : int
        Last control point of the head, ``1 <= cut <= min(n1, n2) - 2``.

    Returns
    -------
    child1 : (n2, 3) float64 ndarray
        ``p1[:cut + 1]`` followed by ``p2[cut + 1:]``.
    child2 : (n1, 3) float64 ndarray
        ``p2[:cut + 1]`` followed by ``p1[cut + 1:]``.
    """
    return (
        np.concatenate([p1[: cut + 1], p2[cut + 1 :]]),
        np.concatenate([p2[: cut + 1], p1[cut + 1 :]]),
    )


def knowledge_cut_points(
    p1: np.ndarray, p2: np.ndarray, c1: int, c2: int, destination: np.ndarray
) -> tuple[int, int]:
    """Algorithm 1: move the crossover points so that no offspring turns back.

    With ``D1 = |p1[c1] - d|`` and ``D2 = |p2[c2] - d|`` (``d`` the
    destination): while ``D1 > D2`` advance ``c1`` (recomputing ``D1``),
    then while ``D2 > D1`` advance ``c2``.  Offspring 2 is
    ``p2[:c2 + 1] + p1[c1 + 1:]``: its tail would start behind its head's end
    if ``p1[c1]`` were farther from the destination than ``p2[c2]``, which
    the first loop prevents; the second loop does the same for offspring 1.
    A point never advances past the last interior point ``n - 2``.

    Parameters
    ----------
    p1, p2 : (n1, 3), (n2, 3) float64 ndarray
    c1, c2 : int
        Initial crossover points, ``1 <= c <= n - 2``.
    destination : (3,) float64 ndarray

    Returns
    -------
    (c1, c2) : tuple of int
    """
    n1, n2 = p1.shape[0], p2.shape[0]
    d1 = float(np.linalg.norm(p1[c1] - destination))
    d2 = float(np.linalg.norm(p2[c2] - destination))
    while d1 > d2 and c1 < n1 - 2:
        c1 += 1
        d1 = float(np.linalg.norm(p1[c1] - destination))
    while d2 > d1 and c2 < n2 - 2:
        c2 += 1
        d2 = float(np.linalg.norm(p2[c2] - destination))
    return c1, c2


def knowledge_crossover(
    p1: np.ndarray, p2: np.ndarray, cut: int, destination: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Knowledge-based crossover (§5.1.2, Figure 3(c), Algorithm 1).

    Both crossover points start at ``cut`` and are moved by
    :func:`knowledge_cut_points`; then ``child1 = p1[:c1 + 1] + p2[c2 + 1:]``
    and ``child2 = p2[:c2 + 1] + p1[c1 + 1:]``, so the offspring may have
    different numbers of control points from their parents (``n1 + n2`` in
    total, each at least 3).

    Parameters
    ----------
    p1, p2 : (n1, 3), (n2, 3) float64 ndarray
        ``min(n1, n2) >= 3``.
    cut : int
        ``1 <= cut <= min(n1, n2) - 2``.
    destination : (3,) float64 ndarray

    Returns
    -------
    child1, child2 : (n1', 3), (n2', 3) float64 ndarray
    """
    c1, c2 = knowledge_cut_points(p1, p2, cut, cut, destination)
    return (
        np.concatenate([p1[: c1 + 1], p2[c2 + 1 :]]),
        np.concatenate([p2[: c2 + 1], p1[c1 + 1 :]]),
    )


# ------------------------------------------------------------------ config
@dataclass(frozen=True)
class GAConfig:
    """Parameters of the paper's GA; defaults as its §6.1.

    :param population: individuals (200; at least 2).
    :param crossover_rate: probability that two parents are recombined (0.9).
    :param mutation_rate: probability that an offspring is mutated (0.1).
    :param crossover: one of :data:`CROSSOVERS` (``"random"``).
    :param mutation: one of :data:`MUTATIONS` (``"insert-delete-update"``).
    :param mutation_point: one of :data:`MUTATION_POINTS`
        (``"knowledge-based"``: the worst point / segment by §5 costs).
    :param tournament: tournament size (5).
    :param n_control_points: control points of each initial individual, or
        ``"auto"`` (5 smooth, 8 rough; :func:`auto_control_points`).
    :param normalization: ``"fixed"`` (SPEC §4 totals) or ``"population"``
        (the paper's Eq. 10 over the current population) for selection; the
        reported costs are always fixed totals.
    :param batch_evaluation: evaluate with :meth:`CostModel.evaluate_batch`
        (``True``) or one :meth:`CostModel.evaluate` call per path (``False``,
        for benchmarking; same results bit for bit).

    Raises
    ------
    ValueError
        Naming the invalid field.
    """

    population: int = 200
    crossover_rate: float = 0.9
    mutation_rate: float = 0.1
    crossover: str = "random"
    mutation: str = "insert-delete-update"
    mutation_point: str = "knowledge-based"
    tournament: int = 5
    n_control_points: int | str = "auto"
    normalization: str = "fixed"
    batch_evaluation: bool = True

    def __post_init__(self) -> None:
        setv = object.__setattr__
        setv(self, "population", check_int_at_least(self.population, "population", 2))
        setv(self, "crossover_rate", check_rate(self.crossover_rate, "crossover_rate"))
        setv(self, "mutation_rate", check_rate(self.mutation_rate, "mutation_rate"))
        check_choice_of(self.crossover, "crossover", CROSSOVERS)
        check_choice_of(self.mutation, "mutation", MUTATIONS)
        check_choice_of(self.mutation_point, "mutation_point", MUTATION_POINTS)
        setv(self, "tournament", check_int_at_least(self.tournament, "tournament", 1))
        setv(self, "n_control_points", check_n_points(self.n_control_points))
        check_choice_of(self.normalization, "normalization", NORMALIZATIONS)
        setv(self, "batch_evaluation", check_bool(self.batch_evaluation, "batch_evaluation"))

    def replace(self, **changes: Any) -> GAConfig:
        """A copy with ``changes`` applied (validated)."""
        return dataclasses.replace(self, **changes)


def _evaluate(model: CostModel, paths: list[np.ndarray], batch: bool) -> BatchCost:
    if batch:
        n = paths[0].shape[0]
        if all(p.shape[0] == n for p in paths):
            return model.evaluate_batch(np.stack(paths))  # one (N, n, 3) block: no grouping
        return model.evaluate_batch(paths)
    return BatchCost.stack([model.evaluate(p) for p in paths])


# --------------------------------------------------------------------- run
def run_ga(
    scenario: Scenario | str | None,
    seed: int | np.random.SeedSequence,
    *,
    budget: int | None = None,
    config: GAConfig | None = None,
    generations: int | None = None,
    **params: Any,
) -> GAResult:
    """Run the paper's steady-state GA for ``budget`` cost evaluations or ``generations``.

    :param scenario: a :class:`Scenario`, a benchmark name (``"A-smooth"``,
        ...), a scenario file, or ``None`` (the default scenario).
    :param seed: non-negative integer or ``numpy.random.SeedSequence``; every
        random choice draws from ``numpy.random.default_rng(seed)``.
    :param budget: cost evaluations to spend (> 0); spent exactly.
    :param config: a :class:`GAConfig` (defaults when omitted).
    :param generations: instead of ``budget``: run exactly this many
        generations (> 0) after the full initial population, whatever they
        cost: ``population + 2 * generations`` offspring evaluations plus one
        counted probe per knowledge-based mutation (the paper's Table 2
        protocol, "1000 generations" for every population size).
    :param params: :class:`GAConfig` fields overriding ``config``.
    :return: a :class:`GAResult`.
    :raises ValueError: for an invalid parameter, naming it.
    """
    cfg: GAConfig = config_from(GAConfig, config, params)
    budget, n_gen = generation_capacity(budget, generations, cfg.population, 4)
    rng, int_seed = make_rng(seed)
    scen = resolve_scenario(scenario)
    t0 = time.perf_counter()
    model = search_model(scen)  # the search keeps its margins; the result is re-evaluated
    ctx = HeuristicContext(scen, model)
    w = model.weights
    ncp = cfg.n_control_points  # validated: a positive int or "auto"
    n0 = auto_control_points(scen) if ncp == "auto" else int(ncp)
    if n0 > ctx.n_cap:
        raise ValueError(f"n_control_points must be <= {ctx.n_cap} for this scenario, got {n0}")
    dest = scen.destination
    batch = cfg.batch_evaluation
    tr = Tracker(budget)
    start_evals = model.n_evaluations

    # initial population (§5.1.1)
    P = min(cfg.population, budget)
    pop = [initial_path(scen, n0, rng) for _ in range(P)]
    bc = _evaluate(model, pop, batch)
    tr.record_batch(pop, bc)
    raw = np.array(bc.raw)
    tot = np.array(bc.total)
    feas = np.array(bc.feasible)
    mode = scen.constraints
    sel = selection_cost(raw, tot, w, cfg.normalization, feas, mode)
    elite = int(np.argmin(tot))
    pop_best = [float(tot[elite])]

    action_k = MUTATION_ACTIONS[(cfg.mutation, cfg.mutation_point)]
    action_r = MUTATION_ACTIONS[(cfg.mutation, "random")]
    knowledge = cfg.mutation_point == "knowledge-based"
    k_tour = cfg.tournament
    done = 0
    while tr.more(done, n_gen):
        # 1. tournament selection
        i1 = rng.integers(0, P, k_tour)
        i2 = rng.integers(0, P, k_tour)
        a = pop[int(i1[np.argmin(sel[i1])])]
        b = pop[int(i2[np.argmin(sel[i2])])]
        # 2. crossover
        kids = [a, b]
        if rng.random() < cfg.crossover_rate:
            m = min(a.shape[0], b.shape[0])
            if m >= 3:
                cut = int(rng.integers(1, m - 1))
                kind = cfg.crossover
                if kind == "random":
                    kind = "one-point" if rng.random() < 0.5 else "knowledge-based"
                if kind == "one-point":
                    c1, c2 = one_point_crossover(a, b, cut)
                else:
                    c1, c2 = knowledge_crossover(a, b, cut, dest)
                kids = [
                    c1 if c1.shape[0] <= ctx.n_cap else a,
                    c2 if c2.shape[0] <= ctx.n_cap else b,
                ]
        # 3. mutation, planned against the remaining budget
        mutate = [rng.random() < cfg.mutation_rate for _ in range(2)]
        probe = [mt and knowledge for mt in mutate]
        chosen: list[int] = []
        spend = 0
        for i in range(2):
            need = 1 + int(probe[i])
            if spend + need <= tr.remaining:
                chosen.append(i)
                spend += need
        if not chosen:
            chosen, probe[0] = [0], False
        offspring: list[np.ndarray] = []
        for i in chosen:
            child = kids[i]
            if mutate[i]:
                if probe[i]:
                    sol = ctx.solution(child)
                    tr.record_one(sol.points, sol.cost)
                    child, _ = apply_heuristic(action_k, sol, ctx, rng)
                else:
                    # the random operators read only the points
                    sol = Solution(child, None, None)  # type: ignore[arg-type]
                    child, _ = apply_heuristic(action_r if knowledge else action_k, sol, ctx, rng)
            offspring.append(np.array(child, dtype=np.float64))
        # 4. evaluate; the better offspring replaces the worst non-elite individual
        oc = _evaluate(model, offspring, batch)
        tr.record_batch(offspring, oc)
        if cfg.normalization == "fixed":
            o_sel = oc.total
        else:
            o_sel = population_totals(
                np.concatenate([raw, oc.raw]), np.concatenate([feas, oc.feasible]), w, mode
            )[P:]
        j = int(np.argmin(o_sel))
        masked = sel.copy()
        masked[elite] = -np.inf
        worst = int(np.argmax(masked))
        pop[worst] = offspring[j]
        raw[worst] = oc.raw[j]
        tot[worst] = oc.total[j]
        feas[worst] = oc.feasible[j]
        if tot[worst] < tot[elite]:
            elite = worst
        sel = (
            tot
            if cfg.normalization == "fixed"
            else selection_cost(raw, tot, w, cfg.normalization, feas, mode)
        )
        done += 1
        pop_best.append(float(tot[elite]))

    tr.settle(n_gen)  # fixed generations: the capacity held room for probes; keep what was used
    return finish_result(
        "GA", scen, int_seed, tr, model.n_evaluations - start_evals, done, t0, pop_best, cfg
    )
