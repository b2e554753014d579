"""The reference GA of Nikolos et al. (2003) as Oz et al. (2012, §6.3) describe it.

A chromosome is a fixed number ``n`` of B-spline control points between the
scenario's fixed source and destination; its genes are the ``3 (n - 2)``
coordinates of the interior points.  Gene bounds: ``x`` in ``[0, x_max]``,
``y`` in ``[0, y_max]``, and ``z`` in ``[h(x, y) + d_min, ceiling]`` (the
ground plus the safety distance below, the scenario's ceiling above).

One generation (generational model):

1. *truncation*: the best ``T`` = 50 % of the population (by selection
   cost) survive unchanged into the next generation;
2. *roulette wheel*: the rest of the next generation is bred from parents
   drawn from the survivors with probability proportional to their fitness
   ``1 / (cost + 1e-9)`` (``roulette="inverse"``, default) or
   ``max(cost) - cost + 1e-9`` over the survivors (``roulette="shift"``);
3. each pair of parents is, with the probabilities of §6.3, recombined by
   the *heuristic crossover* (0.75, Eq. 24: ``x3 = r (x2 - x1) + x2`` with
   ``x2`` the parent that is not worse and one ``r ~ U(0, 1)`` for the whole
   gene vector; one child), by the *classical* one-point crossover on the
   gene vector (0.15; two children), or copied (the remaining 0.10; two
   children);
4. each child independently gets a *non-uniform mutation* with probability
   0.15 and a *uniform mutation* with probability 0.05, each acting on one
   gene drawn uniformly.  Non-uniform (Michalewicz): ``v' = v + D(ub - v)``
   or ``v - D(v - lb)`` with a fair coin, ``D = 1 - r ** ((1 - t) ** b)``,
   ``r ~ U(0, 1)``, ``b = 5``, and ``t`` the fraction of the evaluation
   budget spent, so the steps shrink as the run proceeds.  Uniform: the gene
   is redrawn uniformly within its bounds;
5. every changed child is repaired into the bounds (``x, y`` clipped to the
   extent, then ``z`` clipped to ``[h(x, y) + d_min, ceiling]``) and the new
   children are evaluated in one :meth:`CostModel.evaluate_batch` call.

Decisions where the paper is loose
----------------------------------
- The initial population is :func:`uavpath_env.model.paths.initial_path` (``x, y``
  uniform over the extent, ``z`` in the feasible band), as for the paper's GA.
- ``n_control_points="auto"`` uses the GA's 5 (smooth) / 8 (rough), so both
  GAs search paths of the same size.
- A copied child that no mutation touched keeps its parent's cost: it is not
  evaluated again and costs no budget.
- With ``normalization="population"`` selection uses Eq. 10 totals over the
  current population; the individual with the best fixed total always
  survives the truncation (it takes the last survivor's place if needed).
- *Budget*: exact.  The last generation breeds only as many evaluated
  children as the budget has left (a partial batch), so ``evaluations ==
  budget``; a budget below the population size evaluates only the first
  ``budget`` initial individuals.  ``trace[i]`` is the best fixed total
  over the first ``i + 1`` evaluations.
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
from uavpath_env.model.cost import search_model
from uavpath_env.model.datasets import resolve_scenario
from uavpath_env.model.paths import initial_path
from uavpath_env.model.rules import control_point_cap, ga_control_points
from uavpath_env.model.scenario import Scenario
from uavpath_env.model.validation import check_number

__all__ = ["ROULETTE_FITNESS", "ReferenceGAConfig", "heuristic_crossover", "run_reference_ga"]

#: Fitness used by the roulette wheel (see the module docstring).
ROULETTE_FITNESS = ("inverse", "shift")
_EPS = 1e-9


@dataclass(frozen=True)
class ReferenceGAConfig:
    """Parameters of the reference GA; defaults as Oz et al. §6.3.

    :param population: individuals (100; at least 2).
    :param truncation: fraction ``T`` of the best that survive and breed (0.5).
    :param heuristic_crossover: probability of the heuristic crossover (0.75).
    :param classical_crossover: probability of the one-point crossover (0.15);
        the two crossover probabilities sum to at most 1, the rest copies.
    :param nonuniform_mutation: probability of a non-uniform mutation (0.15).
    :param uniform_mutation: probability of a uniform mutation (0.05).
    :param nonuniform_b: exponent ``b`` of the non-uniform mutation (5).
    :param roulette: roulette-wheel fitness, one of :data:`ROULETTE_FITNESS`.
    :param n_control_points: control points of every individual (source and
        destination included), or ``"auto"`` (5 smooth, 8 rough).
    :param normalization: ``"fixed"`` or ``"population"`` (Eq. 10) for selection.

    Raises
    ------
    ValueError
        Naming the invalid field.
    """

    population: int = 100
    truncation: float = 0.5
    heuristic_crossover: float = 0.75
    classical_crossover: float = 0.15
    nonuniform_mutation: float = 0.15
    uniform_mutation: float = 0.05
    nonuniform_b: float = 5.0
    roulette: str = "inverse"
    n_control_points: int | str = "auto"
    normalization: str = "fixed"

    def __post_init__(self) -> None:
        setv = object.__setattr__
        setv(self, "population", check_int_at_least(self.population, "population", 2))
        t = check_rate(self.truncation, "truncation")
        if t <= 0.0 or t >= 1.0:
            raise ValueError(f"truncation must be in (0, 1), got {self.truncation!r}")
        setv(self, "truncation", t)
        for name in (
            "heuristic_crossover",
            "classical_crossover",
            "nonuniform_mutation",
            "uniform_mutation",
        ):
            setv(self, name, check_rate(getattr(self, name), name))
        if self.heuristic_crossover + self.classical_crossover > 1.0 + 1e-12:
            raise ValueError(
                "heuristic_crossover + classical_crossover must be <= 1, got "
                f"{self.heuristic_crossover} + {self.classical_crossover}"
            )
        setv(
            self,
            "nonuniform_b",
            check_number(
                self.nonuniform_b,
                "nonuniform_b",
                low=0.0,
                strict=True,
                expected="a positive number",
            ),
        )
        check_choice_of(self.roulette, "roulette", ROULETTE_FITNESS)
        n = check_n_points(self.n_control_points)
        if n != "auto" and int(n) < 3:
            raise ValueError(
                f"n_control_points must be >= 3 (at least one interior "
                f"point) or 'auto', got {self.n_control_points!r}"
            )
        setv(self, "n_control_points", n)
        check_choice_of(self.normalization, "normalization", NORMALIZATIONS)

    def replace(self, **changes: Any) -> ReferenceGAConfig:
        """A copy with ``changes`` applied (validated)."""
        return dataclasses.replace(self, **changes)


def heuristic_crossover(x1: np.ndarray, x2: np.ndarray, r: float) -> np.ndarray:
    """Eq. 24: ``x3 = r (x2 - x1) + x2``, with ``x2`` not worse than ``x1``.

    Parameters
    ----------
    x1, x2 : (k, 3) float64 ndarray
        Interior control points (genes) of the worse and the better parent.
    r : float
        In ``[0, 1]``.

    Returns
    -------
    (k, 3) float64 ndarray
        Before repair: it may leave the bounds.
    """
    return r * (x2 - x1) + x2


class _Bounds:
    """Gene bounds and repair for one scenario."""

    def __init__(self, scenario: Scenario) -> None:
        t = scenario.terrain
        self.terrain = t
        self.hi_xy = np.array([t.x_max, t.y_max])
        self.d_min = scenario.d_min
        self.ceiling = scenario.ceiling

    def z_low(self, x: np.ndarray | float, y: np.ndarray | float) -> np.ndarray:
        return np.minimum(self.terrain.height(x, y) + self.d_min, self.ceiling)

    def repair(self, g: np.ndarray) -> np.ndarray:
        """Clip control points ``(N, 3)`` in place into the gene bounds; returns ``g``."""
        np.clip(g[:, :2], 0.0, self.hi_xy, out=g[:, :2])
        np.clip(g[:, 2], self.z_low(g[:, 0], g[:, 1]), self.ceiling, out=g[:, 2])
        return g

    def gene_range(self, g: np.ndarray, j: int, a: int) -> tuple[float, float]:
        if a < 2:
            return 0.0, float(self.hi_xy[a])
        return float(self.z_low(g[j, 0], g[j, 1])), self.ceiling


def _roulette_weights(cost: np.ndarray, kind: str) -> np.ndarray:
    f = 1.0 / (cost + _EPS) if kind == "inverse" else cost.max() - cost + _EPS
    c = np.cumsum(f)
    return c / c[-1]


def run_reference_ga(
    scenario: Scenario | str | None,
    seed: int | np.random.SeedSequence,
    *,
    budget: int | None = None,
    config: ReferenceGAConfig | None = None,
    generations: int | None = None,
    **params: Any,
) -> GAResult:
    """Run the reference GA (Nikolos et al.) for ``budget`` cost evaluations.

    :param scenario: a :class:`Scenario`, a benchmark name, a scenario file,
        or ``None`` (the default scenario).
    :param seed: non-negative integer or ``numpy.random.SeedSequence``.
    :param budget: cost evaluations to spend (> 0); spent exactly.
    :param config: a :class:`ReferenceGAConfig` (defaults when omitted).
    :param generations: instead of ``budget``: run exactly this many generations
        after the initial population (the non-uniform mutation then shrinks
        with ``generation / generations``).
    :param params: :class:`ReferenceGAConfig` fields overriding ``config``.
    :return: a :class:`agents.ga.GAResult` with ``algorithm == "REF-GA"``.
    :raises ValueError: for an invalid parameter, naming it.
    """
    cfg: ReferenceGAConfig = config_from(ReferenceGAConfig, config, params)
    budget, n_gen = generation_capacity(budget, generations, cfg.population, cfg.population)
    rng, int_seed = make_rng(seed)
    scen = resolve_scenario(scenario)
    t0 = time.perf_counter()
    model = search_model(scen)  # the search keeps its margins; the result is re-evaluated
    w = model.weights
    ncp = cfg.n_control_points  # validated: a positive int or "auto"
    n = ga_control_points(scen) if ncp == "auto" else int(ncp)
    n_cap = control_point_cap(scen)
    if n > n_cap:
        raise ValueError(f"n_control_points must be <= {n_cap} for this scenario, got {n}")
    k = n - 2
    bounds = _Bounds(scen)
    tr = Tracker(budget)
    start_evals = model.n_evaluations

    P = min(cfg.population, budget)
    X = np.stack([initial_path(scen, n, rng) for _ in range(P)])  # (P, n, 3)
    bc = model.evaluate_batch(X)
    tr.record_batch(X, bc)
    raw, tot, feas = np.array(bc.raw), np.array(bc.total), np.array(bc.feasible)
    pop_best = [float(tot.min())]
    n_keep = max(1, min(P - 1, int(round(cfg.truncation * cfg.population))))
    p_hc = cfg.heuristic_crossover
    p_cx = p_hc + cfg.classical_crossover
    generations = 0
    while tr.more(generations, n_gen):
        sel = selection_cost(raw, tot, w, cfg.normalization, feas, scen.constraints)
        keep = np.argsort(sel, kind="stable")[:n_keep]
        elite = int(np.argmin(tot))
        if elite not in keep:
            keep[-1] = elite
        cum = _roulette_weights(sel[keep], cfg.roulette)
        n_new = cfg.population - n_keep
        progress = tr.progress(generations, n_gen)
        kids: list[np.ndarray] = []
        kid_evaluate: list[bool] = []
        kid_parent: list[int] = []
        n_eval = 0
        # roulette spins for the generation, 2 per pair, drawn up front (index < n_keep
        # since every spin is < 1 == cum[-1])
        spins = keep[np.searchsorted(cum, rng.random(2 * n_new), side="right")]
        n_pairs = 0
        while len(kids) < n_new and n_eval < tr.remaining:
            ia, ib = int(spins[2 * n_pairs]), int(spins[2 * n_pairs + 1])
            n_pairs += 1
            ga, gb = X[ia, 1:-1], X[ib, 1:-1]
            u = rng.random()
            if u < p_hc:
                x1, x2 = (ga, gb) if sel[ib] <= sel[ia] else (gb, ga)
                brood = [(heuristic_crossover(x1, x2, rng.random()), True, -1)]
            elif u < p_cx:
                flat_a, flat_b = ga.ravel(), gb.ravel()
                if flat_a.size >= 2:
                    c = int(rng.integers(1, flat_a.size))
                    ca = np.concatenate([flat_a[:c], flat_b[c:]]).reshape(k, 3)
                    cb = np.concatenate([flat_b[:c], flat_a[c:]]).reshape(k, 3)
                    brood = [(ca, True, -1), (cb, True, -1)]
                else:
                    brood = [(ga.copy(), False, ia), (gb.copy(), False, ib)]
            else:
                brood = [(ga.copy(), False, ia), (gb.copy(), False, ib)]
            for g, changed, parent in brood:
                if len(kids) >= n_new or n_eval >= tr.remaining:
                    break
                if rng.random() < cfg.nonuniform_mutation:
                    j, a = int(rng.integers(k)), int(rng.integers(3))
                    lo, hi = bounds.gene_range(g, j, a)
                    v = min(max(float(g[j, a]), lo), hi)
                    d = 1.0 - rng.random() ** ((1.0 - progress) ** cfg.nonuniform_b)
                    g[j, a] = v + d * (hi - v) if rng.random() < 0.5 else v - d * (v - lo)
                    changed = True
                if rng.random() < cfg.uniform_mutation:
                    j, a = int(rng.integers(k)), int(rng.integers(3))
                    lo, hi = bounds.gene_range(g, j, a)
                    g[j, a] = rng.uniform(lo, hi)
                    changed = True
                n_eval += int(changed)
                kids.append(g)
                kid_evaluate.append(changed)
                kid_parent.append(parent)
        # assemble the next generation: survivors, then the children
        m = len(kids)
        Xn = np.empty((n_keep + m, n, 3))
        Xn[:n_keep] = X[keep]
        Xn[n_keep:, 0] = scen.source
        Xn[n_keep:, -1] = scen.destination
        raw_n = np.empty((n_keep + m, 6))
        tot_n = np.empty(n_keep + m)
        feas_n = np.empty(n_keep + m, dtype=bool)
        raw_n[:n_keep], tot_n[:n_keep], feas_n[:n_keep] = raw[keep], tot[keep], feas[keep]
        todo = []
        for i, (g, ev, parent) in enumerate(zip(kids, kid_evaluate, kid_parent)):
            Xn[n_keep + i, 1:-1] = g
            if ev:
                todo.append(n_keep + i)
            else:
                raw_n[n_keep + i], tot_n[n_keep + i] = raw[parent], tot[parent]
                feas_n[n_keep + i] = feas[parent]
        if todo:
            idx = np.asarray(todo)
            G = Xn[idx, 1:-1].reshape(-1, 3)  # repair every changed child at once
            bounds.repair(G)
            Xn[idx, 1:-1] = G.reshape(idx.size, k, 3)
            oc = model.evaluate_batch(Xn[idx])
            tr.record_batch(Xn[idx], oc)
            raw_n[idx], tot_n[idx], feas_n[idx] = oc.raw, oc.total, oc.feasible
        X, raw, tot, feas = Xn, raw_n, tot_n, feas_n
        generations += 1
        pop_best.append(float(tot.min()))

    tr.settle(n_gen)
    return finish_result(
        "REF-GA",
        scen,
        int_seed,
        tr,
        model.n_evaluations - start_evals,
        generations,
        t0,
        pop_best,
        cfg,
    )
