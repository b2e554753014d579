"""A planner that certifies its paths: ``uavpath plan``'s search (SPEC §4, flown check).

:func:`plan_certified` runs the agent on the scenario as given, then checks
the best path with :meth:`uavpath_env.CostModel.flown_check`.  A path is
called safe only when that certificate holds: every constraint everywhere
along the curve, not only at the cost's constraint samples.

When the best path is feasible but not certified — it grazes a constraint
between its constraint samples, a threat passed by centimetres, a terrain
node just outside a sample's 3 x 3 test — the planner first *repairs* it
(:func:`uavpath_env.search.repair.repair_certificate`: the control point of
largest weight where the certificate fails moves away from what it fails,
by the shortfall, while the path stays feasible; a few evaluations, no
change a pilot would notice).  When that does not certify it, the planner
searches again on a *margin scenario* — the same problem with the threats
inflated, the clearance band narrowed at both ends and the constraint
samples twice as dense — repairs the result and certifies it on the
scenario as given (its cost is always the given scenario's; the margins
only steer the search).  The
margins cover what the constraint samples cannot see: between two of them
the curve strays by at most half their spacing ``resolution``, so its height
above ground moves by at most ``(1 + G) resolution / 2`` (``G`` the local
slope bound of the flown check), and the certificate itself asks for
``(1 + G) r / 2`` more at the flown spacing ``r = resolution / 8``.  Each
margin stage gets a quarter of the budget on top; a selector continues
from the best path so far (a GA or a black-box solver starts afresh on the
margin scenario).  Up to three stages, the margins doubling each time
(:data:`MARGIN_STAGES`).  The planner keeps the best certified path (by the
given scenario's total), or, when none is certified, the best path found,
and says which constraint fails where.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from agents.base import Selector
from agents.runner import RunResult, run_agent
from uavpath_env.model.certificate import FlownCheck
from uavpath_env.model.cost import Cost, CostModel
from uavpath_env.model.scenario import Scenario
from uavpath_env.model.threat import Threat
from uavpath_env.search.repair import repair_certificate

__all__ = ["MARGIN_STAGES", "PlanOutcome", "Stage", "margin_scenario", "plan_certified"]

#: The margin factors of the stages after the plain search.
MARGIN_STAGES = (1.0, 2.0, 4.0)
#: Each margin stage's budget, as a fraction of the plain search's.
STAGE_BUDGET = 0.25
#: The band keeps at least this fraction of its width after narrowing.
MIN_BAND_KEPT = 0.5


@dataclass(frozen=True)
class Stage:
    """One search of the planner.

    Attributes
    ----------
    name : str
        ``"search"`` (the scenario as given), ``"repair"`` or ``"margins x<f>"``.
    budget : int
        Cost evaluations it could spend.
    evaluations : int
        Cost evaluations it spent.
    threat_margin, band_margin : float
        Metres added to every threat's radius, taken off each end of the band.
    resolution : float
        The constraint samples' spacing the search used, metres.
    feasible : bool
        Its best path is feasible on the scenario as given (at its constraint samples).
    certified : bool
        Its best path is certified on the scenario as given.
    total : float
        The given scenario's total of its best path.
    moves, inserted : int
        A repair's control-point moves kept and points inserted.
    """

    name: str
    budget: int
    evaluations: int
    threat_margin: float
    band_margin: float
    resolution: float
    feasible: bool
    certified: bool
    total: float
    moves: int = 0
    inserted: int = 0

    def to_dict(self) -> dict[str, Any]:
        """The stage as a plain mapping (for ``path.json``)."""
        return dict(self.__dict__)


@dataclass
class PlanOutcome:
    """What :func:`plan_certified` returns.

    Attributes
    ----------
    result : RunResult
        The chosen path: its ``best_points``, its ``best_cost`` on the
        scenario as given, the steps, evaluations and seconds of every stage
        together; ``trace`` and ``evals_to_feasible`` are the plain search's
        (a margin stage's totals are those of its margin scenario).
    flown : FlownCheck
        The chosen path's certificate.
    stages : list of Stage
        Every search, in order.
    """

    result: RunResult
    flown: FlownCheck
    stages: list[Stage] = field(default_factory=list)

    @property
    def certified(self) -> bool:
        """Whether the chosen path is certified."""
        return self.flown.certified

    @property
    def evaluations(self) -> int:
        """Cost evaluations of every stage together."""
        return sum(s.evaluations for s in self.stages)

    def actions(self) -> list[str]:
        """What the planner did beyond the plain search, one line each."""
        out = []
        for st in self.stages[1:]:
            verdict = "certified" if st.certified else "not certified"
            if st.name == "repair":
                out.append(
                    f"repaired the path where the flown check failed: {st.moves} control-point "
                    f"move{'s' if st.moves != 1 else ''}"
                    + (f", {st.inserted} inserted" if st.inserted else "")
                    + f" ({st.evaluations} evaluations): {verdict}"
                )
            else:
                out.append(
                    f"searched again with margins ({st.name}: threats +{st.threat_margin:.3g} m, "
                    f"band narrowed by {st.band_margin:.3g} m at each end, constraint samples "
                    f"{st.resolution:.3g} m apart; {st.evaluations:,} more evaluations): {verdict}"
                )
        return out


def margins(scenario: Scenario, slope: float) -> tuple[float, float]:
    """The base threat and band margins (metres) for a local slope bound ``slope``.

    ``resolution / 2`` (the curve between two constraint samples) plus the
    certificate's own ``r / 2`` at the flown spacing ``r = resolution / 8``;
    times ``1 + slope`` for the band, whose height above ground moves with
    the ground.
    """
    r = scenario.resolution
    base = 0.5 * r + 0.5 * r / 8.0
    return base, (1.0 + max(0.0, float(slope))) * base


def margin_scenario(scenario: Scenario, threat_margin: float, band_margin: float) -> Scenario:
    """The scenario a margin stage searches: threats inflated, band narrowed, samples denser.

    Every threat's radius grows by ``threat_margin``; ``d_min`` rises and
    ``d_max`` falls by ``band_margin`` (at most so far that half of the band
    is left); ``resolution`` halves.  Endpoints that fail the narrowed band
    keep the scenario's own tests only in what the cost of the scenario as
    given says: the margin scenario's warnings are not shown.
    """
    width = scenario.d_max - scenario.d_min
    b = min(band_margin, 0.5 * (1.0 - MIN_BAND_KEPT) * width)
    threats = [
        Threat(centre=t.centre, radius=t.radius + threat_margin, shape=t.shape)
        for t in scenario.threats
    ]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # endpoints may graze the margins
        return scenario.with_(
            threats=threats,
            d_min=scenario.d_min + b,
            d_max=scenario.d_max - b,
            resolution=0.5 * scenario.resolution,
            name=f"{scenario.name}+margins",
        )


def _run(
    agent: Any,
    scenario: Scenario,
    seed: int,
    budget: int,
    start: np.ndarray | None,
    on_step: Any,
) -> RunResult:
    if isinstance(agent, Selector):
        return run_agent(
            agent,
            scenario,
            seed,
            budget=budget,
            max_steps=20 * budget,
            record_actions=False,
            on_step=on_step,
            initial_points=start,
        )
    return agent.solve(scenario, seed, budget=budget)


def plan_certified(
    agent: Any,
    scenario: Scenario,
    seed: int,
    budget: int,
    *,
    on_step: Any = None,
) -> PlanOutcome:
    """Plan with ``agent`` and certify the path (module docstring).

    Parameters
    ----------
    agent : Selector or Solver
        An agent of :func:`agents.make_agent`.
    scenario : Scenario
    seed : int
    budget : int
        Cost evaluations of the plain search; each margin stage adds
        ``STAGE_BUDGET * budget`` (at least 1).
    on_step : callable, optional
        A selector's per-step callback (a progress bar).

    Returns
    -------
    PlanOutcome
    """
    model = CostModel(scenario)
    r = _run(agent, scenario, seed, budget, None, on_step)
    runs = [r]
    cost, flown = model.evaluate(r.best_points), model.flown_check(r.best_points)
    stages = [_stage("search", budget, r.evaluations, cost, flown, 0.0, 0.0, scenario.resolution)]
    best = (r.best_points, cost, flown)
    if not flown.certified:
        best = _repaired(model, best, stages)
    if not best[2].certified:
        t0, b0 = margins(scenario, best[2].slope)
        extra = max(1, int(STAGE_BUDGET * budget))
        width = scenario.d_max - scenario.d_min
        for factor in MARGIN_STAGES:
            ms = margin_scenario(scenario, factor * t0, factor * b0)
            r2 = _run(agent, ms, seed, extra, best[0], on_step)
            runs.append(r2)
            cost, flown = model.evaluate(r2.best_points), model.flown_check(r2.best_points)
            b_used = min(factor * b0, 0.5 * (1 - MIN_BAND_KEPT) * width)
            stages.append(
                _stage(
                    f"margins x{factor:g}",
                    extra,
                    r2.evaluations,
                    cost,
                    flown,
                    factor * t0,
                    b_used,
                    ms.resolution,
                )
            )
            cand = (r2.best_points, cost, flown)
            if not flown.certified:
                cand = _repaired(model, cand, stages)
            if _better(cand, best):
                best = cand
            if best[2].certified:
                break
    P, cost, flown = best
    first = runs[0]
    result = RunResult(
        agent=first.agent,
        scenario=scenario.name,
        seed=int(seed),
        trace=np.asarray(first.trace, dtype=np.float64),
        best_points=np.array(P, dtype=np.float64),
        best_cost=cost,
        steps=sum(x.steps for x in runs),
        evaluations=sum(st.evaluations for st in stages),
        wall_seconds=sum(x.wall_seconds for x in runs),
        evals_to_feasible=first.evals_to_feasible,
    )
    return PlanOutcome(result, flown, stages)


def _better(a: tuple[Any, Cost, FlownCheck], b: tuple[Any, Cost, FlownCheck]) -> bool:
    """Certified first, then the given scenario's total."""
    if a[2].certified != b[2].certified:
        return a[2].certified
    return a[1].total < b[1].total


def _repaired(
    model: CostModel, cand: tuple[Any, Cost, FlownCheck], stages: list[Stage]
) -> tuple[Any, Cost, FlownCheck]:
    """The certificate repair of a feasible candidate, recorded as a stage."""
    if not cand[1].feasible:
        return cand
    rep = repair_certificate(model, cand[0])
    stages.append(
        _stage(
            "repair",
            rep.tried,
            rep.tried,
            rep.cost,
            rep.flown,
            0.0,
            0.0,
            model.scenario.resolution,
            moves=rep.steps,
            inserted=rep.inserted,
        )
    )
    return (
        (rep.points, rep.cost, rep.flown)
        if _better((rep.points, rep.cost, rep.flown), cand)
        else cand
    )


def _stage(
    name: str,
    budget: int,
    evaluations: int,
    cost: Cost,
    flown: FlownCheck,
    tm: float,
    bm: float,
    res: float,
    *,
    moves: int = 0,
    inserted: int = 0,
) -> Stage:
    return Stage(
        name=name,
        budget=int(budget),
        evaluations=int(evaluations),
        threat_margin=float(tm),
        band_margin=float(bm),
        resolution=float(res),
        feasible=bool(cost.feasible),
        certified=bool(flown.certified),
        total=float(cost.total),
        moves=int(moves),
        inserted=int(inserted),
    )
