"""The cost model of SPEC §4 (paper §3.1, Eqs. 1–10) and the §5 attributions.

``CostModel(scenario).evaluate(P)`` samples the B-spline of the control points
``P`` (n, 3) at ``m = scenario.n_samples`` parameters and returns a
:class:`Cost`:

- ``raw`` (6,): f1 collisions (count), f2 clearance penalty, f3 curvature
  penalty, f4 threat penalty, f5 length (metres), f6 hidden samples (count);
- ``normalized`` (6,): the fixed-scale normalized terms of SPEC §4 (in
  ``feasibility_first`` terms 1, 2 and 4 are divided by the scenario's
  ``M0`` and may exceed 1 on a path longer than the straight route);
- ``violation`` ``V = w1 n1 + w2 n2 + w3 n3 + w4 n4`` (constraints C1–C4)
  and ``objective`` ``J = w5 n5 + w6 n6`` (Obj1–Obj2), ``J <= J_max = w5 + w6``;
- ``feasible``: ``f1 = f2 = f3 = f4 = 0`` — no sample under the ground, every
  sample's clearance test passed (3 x 3 node neighbourhood and ``d_max``), no
  angle below ``theta_min``, no sample inside a threat;
- ``constraint_samples`` ``M``: where C1, C2, C4 (and in ``feasibility_first``
  f5) were tested — the ``m`` model samples in ``"weighted"`` (the paper's
  model), and in ``"feasibility_first"`` samples at most the scenario's
  ``resolution`` apart along the curve (:mod:`uavpath_env.model._csamples`), the
  f2 neighbourhood holding the ground point below each sample too;
- ``total``, by the scenario's ``constraints``: ``J`` when feasible and
  ``J_max + 1 + V`` otherwise (``"feasibility_first"``, the default: every
  feasible path costs less than every infeasible one), or the paper's
  weighted sum ``weights . normalized`` (``"weighted"``, Eq. 1).

``CostModel(scenario).flown_check(P)`` is the certificate of SPEC §4 (the
same rule at ``resolution / 8``; :class:`uavpath_env.model.certificate.FlownCheck`).

The work is done by compiled kernels in :mod:`uavpath_env.model._kernels` and
:mod:`uavpath_env.model._csamples`; this module validates once and dispatches.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from uavpath_env.model import _csamples, _kernels
from uavpath_env.model.certificate import FlownCheck
from uavpath_env.model.paths import as_control_points, design_matrix, greville
from uavpath_env.model.scenario import Scenario

__all__ = [
    "BatchCost",
    "Cost",
    "CostDetail",
    "CostModel",
    "FlownCheck",
    "KernelArgs",
    "SearchMargins",
    "Scratch",
    "TERM_NAMES",
    "population_normalized",
    "population_totals",
    "search_model",
]

_new = object.__new__
_set = object.__setattr__


@dataclass(frozen=True)
class SearchMargins:
    """A search model's margins (:class:`CostModel` ``margins``), in units of ``resolution``.

    Attributes
    ----------
    share : float
        ``delta / resolution``: half the constraint samples' spacing plus half
        the flown check's (``resolution / 8``), 0.5625 — the margin that makes
        a sample's neighbourhood cover every point of the curve within half a
        spacing, with the certificate's own ``r / 2`` on top.
    band_base, band_slope : float
        The band margin is ``(band_base + band_slope G) delta``: the height
        above ground of a point half a spacing away moves by at most ``(1 + G)
        delta``.
    band_share : float
        The band margin takes at most this share of ``d_max - d_min``.
    taper : float
        The margins grow from 0 at the endpoints (which are fixed, and need
        only the flown check's own margins) to full this many resolutions away.
    """

    share: float = 0.5 + 0.5 / _csamples.FLOWN_FRACTION
    band_base: float = 1.0
    band_slope: float = 1.0
    band_share: float = 0.25
    taper: float = 4.0

    def as_array(self, resolution: float) -> np.ndarray:
        """The kernels' ``smg`` (``_kernels.SMG_LEN``,) for a scenario's ``resolution``."""
        return np.array(
            [self.share * resolution, self.band_base, self.band_slope, self.band_share, self.taper]
        )


#: Short names of the six cost terms, in order.
TERM_NAMES = ("collision", "clearance", "curvature", "threat", "length", "line_of_sight")


class KernelArgs(NamedTuple):
    """The scenario's arrays and scalars as the compiled cost kernels take them, in order.

    ``_kernels.evaluate_one(P, B, xi, heights, visibility, slopes, weights, threats,
    cprm, S, terms, samp, segc, store, midx, res)`` with ``cprm`` the scalars packed
    by :func:`uavpath_env.model._kernels.cost_scalars` (one argument instead of ten:
    the per-call cost of a compiled function grows with its arguments).
    """

    heights: np.ndarray  #: (ny, nx) ground heights, metres
    cell: float  #: metres per cell
    d_min: float  #: metres
    d_max: float  #: metres
    theta_min: float  #: degrees
    weights: np.ndarray  #: (6,) w1..w6
    threats: np.ndarray  #: (T, 5) rows (cx, cy, cz, R, is_cylinder)
    visibility: np.ndarray  #: (ny, nx) minimum visible height, metres
    use_los: bool  #: count f6
    straight_length: float  #: L0, metres
    mode: int  #: _kernels.MODE_WEIGHTED or MODE_FEASIBILITY_FIRST
    resolution: float  #: metres between constraint samples (SPEC §4)
    m0: float  #: M0, the scenario's own count that normalizes terms 1, 2, 4
    kcap: int  #: the cap K of the constraint samples per model interval
    cprm: np.ndarray  #: (CPRM_LEN,) the scalars above (and the search margin), packed
    slopes: np.ndarray  #: (ny - 1, nx - 1) local slope bounds (a search model's), else (1, 1)


class Scratch(NamedTuple):
    """Work arrays of one evaluation, reused between calls (one set per cost model)."""

    samples: np.ndarray  #: (m, 3) model samples of the curve
    terms: np.ndarray  #: (m, 6) per-sample shares of the normalized terms
    per_sample: np.ndarray  #: (m, 2) clearance and weighted §5 penalty


@dataclass(frozen=True, slots=True)
class Cost:
    """Cost of one path (SPEC §9).

    Attributes
    ----------
    raw : (6,) float64
        f1..f6 as SPEC §4 defines them.
    normalized : (6,) float64
        The six normalized terms, each in [0, 1].
    total : float
        By the scenario's ``constraints`` (SPEC §4): ``objective`` when
        feasible, else ``w5 + w6 + 1 + violation`` (``"feasibility_first"``);
        ``weights . normalized`` (``"weighted"``).
    feasible : bool
        ``f1 = f2 = f3 = f4 = 0``.
    violation : float
        ``V = w1 n1 + w2 n2 + w3 n3 + w4 n4``.
    objective : float
        ``J = w5 n5 + w6 n6``.
    constraint_samples : int
        ``M``: the samples where C1, C2 and C4 were tested (``m`` in ``"weighted"``).
    """

    raw: np.ndarray
    normalized: np.ndarray
    total: float
    feasible: bool
    violation: float
    objective: float
    constraint_samples: int = 0

    @classmethod
    def _from_row(cls, res: np.ndarray) -> Cost:
        """The cost in a kernel result row (the hot path: the frozen ``__init__`` is bypassed)."""
        v = res.tolist()  # one conversion
        c = _new(cls)
        _set(c, "raw", res[0:6])
        _set(c, "normalized", res[6:12])
        _set(c, "total", v[12])
        _set(c, "feasible", v[13] != 0.0)
        _set(c, "violation", v[14])
        _set(c, "objective", v[15])
        _set(c, "constraint_samples", int(v[16]))
        return c

    def copy(self) -> Cost:
        """A copy that owns its arrays."""
        return Cost(
            self.raw.copy(),
            self.normalized.copy(),
            self.total,
            self.feasible,
            self.violation,
            self.objective,
            self.constraint_samples,
        )

    def as_dict(self) -> dict[str, float | bool]:
        """The fields as one flat mapping.

        Keys: ``total``, ``violation``, ``objective``, ``feasible``,
        ``constraint_samples``, ``f1``..``f6`` (raw terms) and ``n1``..``n6``
        (normalized terms).
        """
        d: dict[str, float | bool] = {
            "total": self.total,
            "violation": self.violation,
            "objective": self.objective,
            "feasible": self.feasible,
            "constraint_samples": self.constraint_samples,
        }
        for q in range(6):
            d[f"f{q + 1}"] = float(self.raw[q])
        for q in range(6):
            d[f"n{q + 1}"] = float(self.normalized[q])
        return d


@dataclass(frozen=True)
class CostDetail:
    """Cost of one path with the per-sample, per-segment and per-point shares (SPEC §5).

    The per-sample arrays run over the ``M`` constraint samples, in order of
    ``u``; they contain the ``m`` model samples (rows ``model_index``), where
    terms 3 and 6 sit.  In ``"weighted"`` mode the two sets are the same.

    Attributes
    ----------
    cost : Cost
    control_points : (n, 3) float64
    samples : (M, 3) float64
        Constraint samples of the curve, metres.
    u : (M,) float64
        Their curve parameters.
    clearance : (M,) float64
        ``z_i - h(x_i, y_i)``, metres.
    sample_terms : (M, 6) float64
        Share of each sample in each normalized term (unweighted): terms 1, 2
        and 4 on every constraint sample (divided by ``M0``), terms 3 and 6 on
        the model samples only; column 4 (length) is 0, as the paper leaves
        length out of segment costs.
    sample_penalty : (M,) float64
        Each sample's weighted §5 penalty: ``sample_terms @ weights`` in
        ``"weighted"``; in ``"feasibility_first"`` the share of terms 1–4
        while the path is infeasible and of term 6 once it is feasible.
    sample_segment : (M,) int64
        The segment of each sample (by its ``u``, SPEC §5).
    model_index : (m,) int64
        The row of each model sample.
    segment_cost : (n - 1,) float64
        Sum of ``sample_penalty`` over the samples of each segment (as the
        compiled kernel adds it up).
    point_cost : (n,) float64
        For an interior control point the sum of its two segments; 0 at the
        endpoints, which no operator moves.
    """

    cost: Cost
    control_points: np.ndarray
    samples: np.ndarray
    u: np.ndarray
    clearance: np.ndarray
    sample_terms: np.ndarray
    sample_penalty: np.ndarray
    sample_segment: np.ndarray
    model_index: np.ndarray
    segment_cost: np.ndarray
    point_cost: np.ndarray

    @property
    def model_samples(self) -> np.ndarray:
        """The ``m`` model samples ``(m, 3)``, metres (SPEC §3)."""
        return self.samples[self.model_index]


@dataclass(frozen=True)
class BatchCost:
    """Costs of ``N`` paths.

    Attributes
    ----------
    raw, normalized : (N, 6) float64
    total : (N,) float64
    feasible : (N,) bool
    violation, objective : (N,) float64
    constraint_samples : (N,) int64
        ``M`` of each path.
    """

    raw: np.ndarray
    normalized: np.ndarray
    total: np.ndarray
    feasible: np.ndarray
    violation: np.ndarray
    objective: np.ndarray
    constraint_samples: np.ndarray | None = None

    def __len__(self) -> int:
        return int(self.total.shape[0])

    def __getitem__(self, i: int) -> Cost:
        return Cost(
            self.raw[i],
            self.normalized[i],
            float(self.total[i]),
            bool(self.feasible[i]),
            float(self.violation[i]),
            float(self.objective[i]),
            0 if self.constraint_samples is None else int(self.constraint_samples[i]),
        )

    @classmethod
    def stack(cls, costs: Sequence[Cost]) -> BatchCost:
        """The costs of single evaluations as one batch."""
        return cls(
            np.array([c.raw for c in costs], dtype=np.float64).reshape(-1, 6),
            np.array([c.normalized for c in costs], dtype=np.float64).reshape(-1, 6),
            np.array([c.total for c in costs], dtype=np.float64),
            np.array([c.feasible for c in costs], dtype=bool),
            np.array([c.violation for c in costs], dtype=np.float64),
            np.array([c.objective for c in costs], dtype=np.float64),
            np.array([c.constraint_samples for c in costs], dtype=np.int64),
        )


def search_model(scenario: Scenario, margins: bool | SearchMargins = True) -> CostModel:
    """The cost model a search compares candidates with: :class:`CostModel` with ``margins``.

    In ``feasibility_first`` the search keeps the margins that make what it
    calls feasible certified as a rule (``CostModel``'s ``margins``); in
    ``weighted``, and with ``margins=False`` (an ablation switch), the plain
    model.  Report a path's cost with ``CostModel(scenario)``.
    """
    return CostModel(scenario, margins=margins)


def population_normalized(raw: ArrayLike) -> np.ndarray:
    """The paper's population-relative normalization (Eq. 10).

    Each raw term divided by its maximum over the population (minimum taken
    as 0, as the paper does); a column whose maximum is 0 stays 0.

    Parameters
    ----------
    raw : (N, 6) array_like
        Raw terms of a population.

    Returns
    -------
    (N, 6) float64 ndarray in [0, 1]
    """
    r = np.asarray(raw, dtype=np.float64)
    if r.ndim != 2 or r.shape[1] != 6:
        raise ValueError(f"raw must have shape (N, 6), got {r.shape}")
    mx = r.max(axis=0) if r.shape[0] else np.zeros(6)
    out = np.zeros_like(r)
    np.divide(r, mx, out=out, where=mx > 0)
    return out


def population_totals(
    raw: ArrayLike, feasible: ArrayLike, weights: ArrayLike, constraints: str = "weighted"
) -> np.ndarray:
    """Totals of a population under Eq. 10 normalization (SPEC §4, the GAs' option).

    ``"weighted"``: ``population_normalized(raw) @ weights`` (the paper).
    ``"feasibility_first"``: ``feasible`` from the raw terms (as given), ``V``
    and ``J`` from the population-normalized terms, then the same total
    formula as :class:`Cost` (``J`` if feasible, else ``w5 + w6 + 1 + V``).

    Parameters
    ----------
    raw : (N, 6) array_like
    feasible : (N,) array_like of bool
    weights : (6,) array_like
    constraints : {"weighted", "feasibility_first"}

    Returns
    -------
    (N,) float64 ndarray
    """
    w = np.asarray(weights, dtype=np.float64)
    pn = population_normalized(raw)
    if constraints == "weighted":
        return pn @ w
    if constraints != "feasibility_first":
        raise ValueError(
            f"constraints must be 'feasibility_first' or 'weighted', got {constraints!r}"
        )
    V = pn[:, :4] @ w[:4]
    J = pn[:, 4:] @ w[4:]
    return np.where(np.asarray(feasible, dtype=bool), J, w[4] + w[5] + 1.0 + V)


class CostModel:
    """Evaluates paths on one scenario.

    Parameters
    ----------
    scenario : Scenario
    margins : bool
        A *search model*: in ``feasibility_first``, the constraints are tested
        with margins of the search's own (SPEC §4 "a search may keep margins
        of its own"), so that a path it calls feasible is certified by
        :meth:`flown_check` as a rule: with ``delta = (resolution +
        resolution / 8) / 2`` (half the constraint samples' spacing, plus half
        the flown check's), the clearance test reaches every node within
        ``1.5 + delta / cell`` cells and asks ``d_min + delta`` and a node gap
        of ``delta``, the height above ground ``d_min + (1 + G) delta`` and
        at most ``d_max - (1 + G) delta`` (``G``: ``Terrain.slope_bounds``),
        every threat ``R + delta`` (the margins taper to 0 at the endpoints;
        ``_kernels.SEARCH_TAPER``).  Its costs are for a search to compare
        candidates; the cost of a path is always that of the plain model
        (``margins=False``, the default), which agents report.  ``weighted``
        scenarios take no margins (the paper's model).

    Attributes
    ----------
    n_evaluations : int
        Paths evaluated so far (``evaluate`` and ``evaluate_detailed`` count
        one, ``evaluate_batch`` one per path; a fused kernel call made with
        :attr:`kernel_args` adds its own count; :meth:`flown_check` counts
        nothing: it is a certificate, not a search step).
    kernel_args : KernelArgs
        What the compiled kernels take, for fused callers
        (:func:`uavpath_env.search.heuristics.propose_evaluate`).
    scratch : Scratch
        Work arrays those callers may reuse.
    mode : int
        ``_kernels.MODE_WEIGHTED`` or ``_kernels.MODE_FEASIBILITY_FIRST``.

    Notes
    -----
    The line-of-sight raster of the scenario is computed on construction
    (once per scenario; it is cached there): f6 is always counted, whatever
    ``w6``.
    """

    def __init__(self, scenario: Scenario, *, margins: bool | SearchMargins = False) -> None:
        if not isinstance(scenario, Scenario):
            raise ValueError(f"scenario must be a uavpath_env.Scenario, got {type(scenario)}")
        s = scenario
        self.scenario = s
        self.weights = s.weights
        self.n_evaluations = 0
        t = s.terrain
        self._use_los = True
        V = s.lazy_visibility  # traced node by node as the search reads it (SPEC §4)
        m = s.n_samples
        self.mode = (
            _kernels.MODE_WEIGHTED
            if s.constraints == "weighted"
            else _kernels.MODE_FEASIBILITY_FIRST
        )
        kcap = _csamples.cap_of(m)
        sm = margins if isinstance(margins, SearchMargins) else SearchMargins()
        self.margins = bool(margins) and self.mode == _kernels.MODE_FEASIBILITY_FIRST
        smg = sm.as_array(s.resolution) if self.margins else None
        self.search_margin = float(smg[0]) if smg is not None else 0.0
        Gr = t.slope_bounds() if self.margins else _NO_SLOPES
        cprm = _kernels.cost_scalars(
            t.cell_size,
            s.d_min,
            s.d_max,
            s.theta_min,
            s.straight_length,
            self._use_los,
            self.mode,
            s.resolution,
            float(s.m0),
            kcap,
            smg,
            s.observer_point,
        )
        cprm.setflags(write=False)
        self.kernel_args = KernelArgs(
            t.heights,
            t.cell_size,
            s.d_min,
            s.d_max,
            s.theta_min,
            np.ascontiguousarray(s.weights),
            s.threat_array,
            V,
            self._use_los,
            s.straight_length,
            self.mode,
            s.resolution,
            float(s.m0),
            kcap,
            cprm,
            Gr,
        )
        k = self.kernel_args
        self._args = (k.heights, k.visibility, k.slopes, k.weights, k.threats, k.cprm)
        self._xi: dict[int, np.ndarray] = {}
        self.scratch = Scratch(np.empty((m, 3)), np.empty((m, 6)), np.empty((m, 2)))
        self._S, self._terms, self._samp = self.scratch
        self._B: dict[int, np.ndarray] = {}

    def design(self, n: int) -> np.ndarray:
        """The ``(m, n)`` B-spline design matrix for ``n`` control points (cached, read-only)."""
        B = self._B.get(n)
        if B is None:
            B = self._B[n] = design_matrix(n, self.scenario.n_samples)
        return B

    _design = design

    def greville(self, n: int) -> np.ndarray:
        """The ``(n,)`` Greville abscissae for ``n`` control points (cached, read-only)."""
        xi = self._xi.get(n)
        if xi is None:
            xi = self._xi[n] = greville(n)
        return xi

    def _run(self, P: np.ndarray, segc: np.ndarray, store: np.ndarray, midx: np.ndarray) -> Cost:
        """One compiled evaluation of a valid ``P`` into ``segc``, ``store`` and ``midx``."""
        res = np.empty(_kernels.RES_LEN)
        n = P.shape[0]
        B = self._B.get(n)
        if B is None:
            B = self._design(n)
        xi = self._xi.get(n)
        if xi is None:
            xi = self.greville(n)
        _kernels.evaluate_one(
            P, B, xi, *self._args, self._S, self._terms, self._samp, segc, store, midx, res
        )
        self.n_evaluations += 1
        return Cost._from_row(res)

    # ------------------------------------------------------------------ one
    def evaluate(self, control_points: ArrayLike) -> Cost:
        """Cost of one path.

        Parameters
        ----------
        control_points : (n, 3) array_like
            World metres, ``n >= 2``, finite.
        """
        return self._evaluate(as_control_points(control_points))

    def _evaluate(self, P: np.ndarray) -> Cost:
        """Fast path for callers holding a valid C-contiguous float64 ``(n, 3)``."""
        return self._run(P, _NO_SEG, _NO_STORE, _NO_MIDX)

    def _evaluate_segments(self, P: np.ndarray) -> tuple[Cost, np.ndarray]:
        """Fast path: the cost and the §5 cost of each segment ``(n - 1,)`` (a new array)."""
        segc = np.empty(P.shape[0] - 1)
        return self._run(P, segc, _NO_STORE, _NO_MIDX), segc

    def constraint_count(self, control_points: ArrayLike) -> int:
        """``M``, the number of constraint samples of a path (``m`` in ``"weighted"``)."""
        P = as_control_points(control_points)
        if self.mode == _kernels.MODE_WEIGHTED:
            return self.scenario.n_samples
        k = self.kernel_args
        return int(_csamples.constraint_count(P, self.scenario.n_samples, k.resolution, k.kcap))

    def constraint_samples(self, control_points: ArrayLike) -> np.ndarray:
        """The constraint samples of a path, ``(M, 3)`` metres, in order of ``u``."""
        return self.evaluate_detailed(control_points).samples

    def evaluate_detailed(self, control_points: ArrayLike) -> CostDetail:
        """Cost of one path with per-sample, per-segment and per-point shares."""
        return self._evaluate_detailed(as_control_points(control_points))

    def _evaluate_detailed(self, P: np.ndarray) -> CostDetail:
        n = P.shape[0]
        m = self.scenario.n_samples
        M = self.constraint_count(P)
        store = np.empty((M, _kernels.STORE_COLS))
        midx = np.empty(m, np.int64)
        seg = np.empty(n - 1)
        cost = self._run(P, seg, store, midx)
        pt = np.zeros(n)
        pt[1:-1] = seg[:-1] + seg[1:]
        T = _kernels.ST_TERMS
        return CostDetail(
            cost,
            P,
            store[:, 0:3].copy(),
            store[:, _kernels.ST_U].copy(),
            store[:, _kernels.ST_D].copy(),
            store[:, T : T + 6].copy(),
            store[:, _kernels.ST_PEN].copy(),
            store[:, _kernels.ST_SEG].astype(np.int64),
            midx,
            seg,
            pt,
        )

    # ---------------------------------------------------------- certificate
    def flown_check(self, control_points: ArrayLike) -> FlownCheck:
        """The flown check of SPEC §4: the curve tested at ``resolution / 8``.

        The constraint-sample rule of ``feasibility_first`` at an eighth of
        the scenario's ``resolution`` (cap ``K = 8192``), in either mode; the
        least margins over those samples and whether they certify the path
        everywhere along the curve.  Counts no evaluation.

        Parameters
        ----------
        control_points : (n, 3) array_like

        Returns
        -------
        FlownCheck
        """
        P = as_control_points(control_points)
        s = self.scenario
        t = s.terrain
        S = np.empty((s.n_samples, 3))
        _kernels._samples(P, self._design(P.shape[0]), S)
        out = np.empty(_csamples.FLOWN_LEN)
        _csamples.flown_check(
            P,
            S,
            t.heights,
            t.cell_size,
            s.d_min,
            s.d_max,
            s.theta_min,
            s.threat_array,
            s.resolution / _csamples.FLOWN_FRACTION,
            out,
        )
        return FlownCheck.from_row(out)

    # ---------------------------------------------------------------- batch
    def evaluate_batch(self, paths: np.ndarray | Sequence[ArrayLike]) -> BatchCost:
        """Costs of many paths at once.

        Parameters
        ----------
        paths : (N, n, 3) array_like, or a sequence of (n_i, 3) arrays
            Paths with the same or with different numbers of control points.

        Returns
        -------
        BatchCost
        """
        if isinstance(paths, np.ndarray) and paths.ndim == 3:
            arr = np.ascontiguousarray(paths, dtype=np.float64)
            if arr.shape[2] != 3 or arr.shape[1] < 2:
                raise ValueError(f"paths must have shape (N, n >= 2, 3), got {arr.shape}")
            if not np.isfinite(arr).all():
                raise ValueError("paths must be finite (found NaN or inf)")
            return self._batch_same(arr)
        items = [as_control_points(p, f"paths[{i}]") for i, p in enumerate(paths)]
        return self._batch_list(items)

    def _many(self, stack: np.ndarray, out: np.ndarray) -> None:
        n = stack.shape[1]
        _kernels.evaluate_many(stack, self._design(n), self.greville(n), *self._args, out)

    def _batch_same(self, arr: np.ndarray) -> BatchCost:
        out = np.empty((arr.shape[0], _kernels.RES_LEN))
        if arr.shape[0]:
            self._many(arr, out)
        self.n_evaluations += arr.shape[0]
        return _batch_from(out)

    def _batch_list(self, items: list[np.ndarray]) -> BatchCost:
        out = np.empty((len(items), _kernels.RES_LEN))
        by_n: dict[int, list[int]] = {}
        for i, p in enumerate(items):
            by_n.setdefault(p.shape[0], []).append(i)
        for idx in by_n.values():
            sub = np.empty((len(idx), _kernels.RES_LEN))
            self._many(np.stack([items[i] for i in idx]), sub)
            out[idx] = sub
        self.n_evaluations += len(items)
        return _batch_from(out)


_NO_SLOPES = np.zeros((1, 1))  # a plain model reads no slope bounds
_NO_STORE = np.empty((0, _kernels.STORE_COLS))  # no per-sample record
_NO_MIDX = np.empty(0, np.int64)
_NO_SEG = np.empty(0)  # no segment costs


def _batch_from(out: np.ndarray) -> BatchCost:
    return BatchCost(
        out[:, 0:6],
        out[:, 6:12],
        out[:, 12].copy(),
        out[:, 13] != 0.0,
        out[:, 14].copy(),
        out[:, 15].copy(),
        out[:, 16].astype(np.int64),
    )
