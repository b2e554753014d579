"""A naive, independent reference implementation of SPEC §3–§5.

Written from ``SPEC.md`` alone, sample by sample, for clarity rather than
speed: the library's vectorised / compiled cost model is checked against it.
Nothing here imports ``uavpath_env``.

- §3: clamped uniform B-spline of degree ``k = min(3, n - 1)``, evaluated with
  a hand-written Cox–de Boor recursion (no scipy).
- §4: the six raw terms, the normalized terms, the total and feasibility;
  bilinear ``h`` clamped to the extent; the f2 neighbourhood with
  ``numpy.rint`` rounding and border handling; the f6 visibility raster.
- §4 constraint samples (``feasibility_first``): the derivative's control
  points ``Q_j``, the bound ``S(a, b)`` decided on exact rationals
  (``fractions.Fraction``), the steps ``k_i``, the samples evaluated with the
  Cox–de Boor recursion, ``M0``; the ground point in the f2 neighbourhood.
- §4 flown check: the same rule at ``resolution / 8`` and every margin by
  plain loops.
- §5: Greville abscissae, the segment of each sample, per-sample penalties,
  segment and control-point costs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np

# ----------------------------------------------------------------------------
# §3 Path
# ----------------------------------------------------------------------------


def degree(n: int) -> int:
    """Spline degree for ``n`` control points."""
    return min(3, n - 1)


def knot_vector(n: int) -> np.ndarray:
    """``k+1`` zeros, interior knots ``1/(n-k), 2/(n-k), ...``, ``k+1`` ones."""
    k = degree(n)
    interior = [j / (n - k) for j in range(1, n - k)]
    return np.array([0.0] * (k + 1) + interior + [1.0] * (k + 1), dtype=float)


def basis(j: int, p: int, u: float, t: np.ndarray) -> float:
    """Cox–de Boor ``N_{j,p}(u)`` on knots ``t`` (0/0 taken as 0).

    Degree-0 functions use half-open intervals ``[t_j, t_{j+1})`` except at
    the right end of the knot vector, where the last non-empty interval is
    closed so that the clamped curve ends at the last control point.
    """
    if p == 0:
        if t[j] <= u < t[j + 1]:
            return 1.0
        if u == t[-1] and t[j] < t[j + 1] and t[j + 1] == t[-1]:
            return 1.0
        return 0.0
    left = 0.0
    if t[j + p] != t[j]:
        left = (u - t[j]) / (t[j + p] - t[j]) * basis(j, p - 1, u, t)
    right = 0.0
    if t[j + p + 1] != t[j + 1]:
        right = (t[j + p + 1] - u) / (t[j + p + 1] - t[j + 1]) * basis(j + 1, p - 1, u, t)
    return left + right


def sample_parameters(m: int) -> list[float]:
    """``u_i = i / (m - 1)``."""
    return [i / (m - 1) for i in range(m)]


def design_matrix(n: int, m: int) -> np.ndarray:
    """``B[i, j] = N_{j,k}(u_i)``."""
    k = degree(n)
    t = knot_vector(n)
    B = np.zeros((m, n))
    for i, u in enumerate(sample_parameters(m)):
        for j in range(n):
            B[i, j] = basis(j, k, u, t)
    return B


def point_at(P, u: float) -> np.ndarray:
    """``c(u) = sum_j N_{j,k}(u) P_j`` for one parameter ``u``."""
    P = np.asarray(P, dtype=float)
    n = P.shape[0]
    k = degree(n)
    t = knot_vector(n)
    c = np.zeros(3)
    for j in range(n):
        b = basis(j, k, u, t)
        if b != 0.0:
            c += b * P[j]
    return c


def curve(P, m: int) -> np.ndarray:
    """``c_i = sum_j N_{j,k}(u_i) P_j`` as an ``(m, 3)`` array."""
    P = np.asarray(P, dtype=float)
    n = P.shape[0]
    B = design_matrix(n, m)
    c = np.zeros((m, 3))
    for i in range(m):
        for j in range(n):
            c[i] += B[i, j] * P[j]
    return c


# ----------------------------------------------------------------------------
# §4 constraint samples
# ----------------------------------------------------------------------------


def cap(m: int) -> int:
    """``K = max(1, min(1024, floor(200000 / (m - 1))))``."""
    return max(1, min(1024, math.floor(200000 / (m - 1))))


def knot_fraction(r: int, n: int) -> Fraction:
    """Knot ``t_r`` as an exact rational."""
    k = degree(n)
    if r <= k:
        return Fraction(0)
    if r >= n:
        return Fraction(1)
    return Fraction(r - k, n - k)


def speed_bound(P, i: int, m: int) -> float:
    """``S(u_i, u_{i+1}) = max |Q_j|`` over the ``Q_j`` whose interval meets it (in > a point)."""
    P = np.asarray(P, dtype=float)
    n = P.shape[0]
    k = degree(n)
    t = knot_vector(n)
    a, b = Fraction(i, m - 1), Fraction(i + 1, m - 1)
    best = 0.0
    for j in range(n - 1):
        lo, hi = knot_fraction(j + 1, n), knot_fraction(j + k + 1, n)
        if max(lo, a) < min(hi, b):  # more than a point in common
            q = k * (P[j + 1] - P[j]) / (t[j + k + 1] - t[j + 1])
            best = max(best, math.sqrt(float(q[0] ** 2 + q[1] ** 2 + q[2] ** 2)))
    return best


def steps(P, m: int, resolution: float, K: int) -> list[int]:
    """``k_i`` of every model interval."""
    out = []
    for i in range(m - 1):
        du = (i + 1) / (m - 1) - i / (m - 1)
        v = math.ceil(du * speed_bound(P, i, m) / resolution - 1e-9)
        out.append(min(K, max(1, v)))
    return out


def constraint_parameters(P, m: int, resolution: float, K: int) -> tuple[list[float], list[int]]:
    """The ``u`` of every constraint sample, and the ``k_i``."""
    ks = steps(P, m, resolution, K)
    us = []
    for i, ki in enumerate(ks):
        ui = i / (m - 1)
        du = (i + 1) / (m - 1) - ui
        for j in range(ki):
            us.append(ui + (j / ki) * du)
    us.append(1.0)
    return us, ks


def m0(sc: RefScenario) -> int:
    """``M0 = max(m, 1 + ceil(L0 / resolution - 1e-9))``."""
    L0 = float(np.linalg.norm(np.asarray(sc.destination) - np.asarray(sc.source)))
    return max(sc.m, 1 + math.ceil(L0 / sc.res - 1e-9))


# ----------------------------------------------------------------------------
# §5 Greville abscissae and segments
# ----------------------------------------------------------------------------


def greville(n: int) -> np.ndarray:
    """``xi_j = (t_{j+1} + ... + t_{j+k}) / k``."""
    k = degree(n)
    t = knot_vector(n)
    return np.array([sum(t[j + 1 : j + k + 1]) / k for j in range(n)])


def segment_of(n: int, u: float, last: bool) -> int:
    """Segment ``s`` holds ``xi_s <= u < xi_{s+1}``; the last sample is in ``n-2``."""
    if last:
        return n - 2
    xi = greville(n)
    for s in range(n - 1):
        if xi[s] <= u < xi[s + 1]:
            return s
    raise AssertionError((n, u))


def sample_segments(n: int, m: int) -> np.ndarray:
    """Segment ``s`` holds ``xi_s <= u_i < xi_{s+1}``; the last sample is in ``n-2``."""
    xi = greville(n)
    seg = np.zeros(m, dtype=np.int64)
    for i, u in enumerate(sample_parameters(m)):
        if i == m - 1:
            seg[i] = n - 2
            continue
        found = None
        for s in range(n - 1):
            if xi[s] <= u < xi[s + 1]:
                found = s
                break
        assert found is not None, (n, m, i, u)
        seg[i] = found
    return seg


# ----------------------------------------------------------------------------
# §1 Terrain interpolation
# ----------------------------------------------------------------------------


def bilinear(grid: np.ndarray, cell: float, x: float, y: float) -> float:
    """Bilinear interpolation of a node raster, queries clamped to the extent.

    Interpolates along x on the two rows, then along y (a different order of
    operations from the library's four-weight sum).
    """
    ny, nx = grid.shape
    fx = min(max(float(x) / cell, 0.0), nx - 1.0)
    fy = min(max(float(y) / cell, 0.0), ny - 1.0)
    i0 = min(int(math.floor(fx)), nx - 2)
    j0 = min(int(math.floor(fy)), ny - 2)
    tx, ty = fx - i0, fy - j0
    lower = grid[j0, i0] + tx * (grid[j0, i0 + 1] - grid[j0, i0])
    upper = grid[j0 + 1, i0] + tx * (grid[j0 + 1, i0 + 1] - grid[j0 + 1, i0])
    return float(lower + ty * (upper - lower))


def visibility(heights: np.ndarray, cell: float, observer) -> tuple[np.ndarray, np.ndarray]:
    """``(V_raw, V)`` of SPEC §4 f6, node by node, ray sample by ray sample."""
    ox, oy, oz = (float(v) for v in observer)
    ny, nx = heights.shape
    v_raw = np.zeros((ny, nx))
    for b in range(ny):
        for a in range(nx):
            gx, gy = a * cell, b * cell
            dist = math.hypot(gx - ox, gy - oy)
            K = max(2, math.ceil(dist / (0.5 * cell)))
            best = -math.inf
            for j in range(1, K):
                qx = ox + (j / K) * (gx - ox)
                qy = oy + (j / K) * (gy - oy)
                hq = bilinear(heights, cell, qx, qy)
                best = max(best, oz + (hq - oz) * K / j)
            v_raw[b, a] = best
    return v_raw, np.maximum(v_raw, heights)


# ----------------------------------------------------------------------------
# §4 Cost
# ----------------------------------------------------------------------------


@dataclass
class RefThreat:
    centre: tuple[float, float, float]
    radius: float
    shape: str = "sphere"


@dataclass
class RefScenario:
    heights: np.ndarray
    cell: float
    source: np.ndarray
    destination: np.ndarray
    threats: list[RefThreat] = field(default_factory=list)
    observer: np.ndarray | None = None
    d_min: float = 5.0
    d_max: float = 40.0
    theta_min: float = 50.0
    m: int = 50
    weights: np.ndarray = field(default_factory=lambda: np.array([0.2] * 5 + [0.0]))
    constraints: str = "feasibility_first"
    resolution: float | None = None
    _V: np.ndarray | None = None

    @property
    def res(self) -> float:
        return self.cell if self.resolution is None else float(self.resolution)

    @property
    def observer_point(self) -> np.ndarray:
        src = self.source if self.observer is None else self.observer
        return np.asarray(src, dtype=float)

    @property
    def V(self) -> np.ndarray:
        if self._V is None:
            self._V = visibility(self.heights, self.cell, self.observer_point)[1]
        return self._V

    def h(self, x: float, y: float) -> float:
        return bilinear(self.heights, self.cell, x, y)


def f2_neighbourhood_penalty(sc: RefScenario, x: float, y: float, z: float) -> float:
    """``max_{q in N(i)} max(0, (d_min - s_iq) / d_min)`` (0 for an empty N(i))."""
    H = sc.heights
    ny, nx = H.shape
    ia = int(np.rint(x / sc.cell))
    ib = int(np.rint(y / sc.cell))
    best = 0.0
    for a in range(ia - 1, ia + 2):
        if not 0 <= a < nx:
            continue
        for b in range(ib - 1, ib + 2):
            if not 0 <= b < ny:
                continue
            qx, qy, qz = a * sc.cell, b * sc.cell, H[b, a]
            dist = math.sqrt((x - qx) ** 2 + (y - qy) ** 2 + (z - qz) ** 2)
            s = dist if z >= qz else -dist
            best = max(best, max(0.0, (sc.d_min - s) / sc.d_min))
    return best


def clearance_penalty_ff(sc: RefScenario, x: float, y: float, z: float) -> float:
    """The f2,1 summand with the ground point below the sample in the neighbourhood."""
    d = z - sc.h(x, y)
    return max(f2_neighbourhood_penalty(sc, x, y, z), max(0.0, (sc.d_min - d) / sc.d_min))


def angle_deg(c_prev, c, c_next) -> float:
    """Angle at ``c`` between ``c_prev - c`` and ``c_next - c`` (180 for a zero vector)."""
    a = [c_prev[0] - c[0], c_prev[1] - c[1], c_prev[2] - c[2]]
    b = [c_next[0] - c[0], c_next[1] - c[1], c_next[2] - c[2]]
    na = math.sqrt(a[0] ** 2 + a[1] ** 2 + a[2] ** 2)
    nb = math.sqrt(b[0] ** 2 + b[1] ** 2 + b[2] ** 2)
    if na == 0.0 or nb == 0.0:
        return 180.0
    cross = [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
    ncross = math.sqrt(cross[0] ** 2 + cross[1] ** 2 + cross[2] ** 2)
    dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    return math.degrees(math.atan2(ncross, dot))


def threat_penalty(th: RefThreat, x: float, y: float, z: float) -> float:
    cx, cy, cz = th.centre
    if th.shape == "cylinder":
        dist = math.hypot(x - cx, y - cy)
    else:
        dist = math.sqrt((x - cx) ** 2 + (y - cy) ** 2 + (z - cz) ** 2)
    return max(0.0, (th.radius - dist) / th.radius)


@dataclass
class RefResult:
    raw: np.ndarray
    normalized: np.ndarray
    total: float
    feasible: bool
    violation: float
    objective: float
    samples: np.ndarray
    clearance: np.ndarray
    sample_terms: np.ndarray
    sample_penalty: np.ndarray
    segment_cost: np.ndarray
    point_cost: np.ndarray
    hidden: np.ndarray
    p21: np.ndarray
    p22: np.ndarray
    p3: np.ndarray
    p4: np.ndarray


def evaluate(sc: RefScenario, P) -> RefResult:
    if sc.constraints == "feasibility_first":
        return evaluate_ff(sc, P)
    P = np.asarray(P, dtype=float)
    n = P.shape[0]
    m = sc.m
    c = curve(P, m)

    d = np.zeros(m)
    p21 = np.zeros(m)
    p22 = np.zeros(m)
    p3 = np.zeros(m)
    p4 = np.zeros(m)
    hidden = np.zeros(m, dtype=bool)
    for i in range(m):
        x, y, z = c[i]
        d[i] = z - sc.h(x, y)
        p21[i] = f2_neighbourhood_penalty(sc, x, y, z)
        p22[i] = max(0.0, (d[i] - sc.d_max) / sc.d_max)
        for th in sc.threats:
            p4[i] += threat_penalty(th, x, y, z)
        hidden[i] = z < bilinear(sc.V, sc.cell, x, y)
    for i in range(1, m - 1):
        theta = angle_deg(c[i - 1], c[i], c[i + 1])
        p3[i] = max(0.0, (sc.theta_min - theta) / sc.theta_min)

    f1 = float(sum(1 for i in range(m) if d[i] <= 0))
    f2 = float(sum(p21[i] + p22[i] for i in range(m)))
    f3 = float(sum(p3))
    f4 = float(sum(p4))
    f5 = 0.0
    for i in range(m - 1):
        f5 += math.sqrt(sum((c[i + 1][q] - c[i][q]) ** 2 for q in range(3)))
    f6 = float(sum(hidden))
    raw = np.array([f1, f2, f3, f4, f5, f6])

    L0 = math.sqrt(sum((sc.destination[q] - sc.source[q]) ** 2 for q in range(3)))
    normalized = np.array(
        [
            f1 / m,
            sum(min(1.0, p21[i] + p22[i]) for i in range(m)) / m,
            f3 / (m - 2) if m >= 3 else 0.0,
            sum(min(1.0, p4[i]) for i in range(m)) / m,
            1.0 - L0 / f5 if f5 > 0 else 0.0,
            f6 / m,
        ]
    )
    w = np.asarray(sc.weights, dtype=float)
    # SPEC §4 "Violation and objective": C1-C4 are hard constraints.
    feasible = bool(f1 == 0 and f2 == 0 and f3 == 0 and f4 == 0)
    violation = float(sum(w[q] * normalized[q] for q in range(4)))
    objective = float(w[4] * normalized[4] + w[5] * normalized[5])
    if sc.constraints == "weighted":
        total = float(sum(w[q] * normalized[q] for q in range(6)))
    elif feasible:
        total = objective
    else:
        total = float(w[4] + w[5] + 1.0 + violation)

    # §5: per-sample shares of normalized terms 1, 2, 3, 4, 6 (length left out).
    terms = np.zeros((m, 6))
    for i in range(m):
        terms[i, 0] = (1.0 if d[i] <= 0 else 0.0) / m
        terms[i, 1] = min(1.0, p21[i] + p22[i]) / m
        terms[i, 2] = p3[i] / (m - 2) if m >= 3 else 0.0
        terms[i, 3] = min(1.0, p4[i]) / m
        terms[i, 5] = (1.0 if hidden[i] else 0.0) / m
    if sc.constraints == "weighted":
        shares = (0, 1, 2, 3, 5)
    elif feasible:
        shares = (5,)  # once feasible: line of sight only
    else:
        shares = (0, 1, 2, 3)  # while infeasible: the violation only
    penalty = np.array([sum(w[q] * terms[i, q] for q in shares) for i in range(m)])
    seg = sample_segments(n, m)
    segment_cost = np.zeros(n - 1)
    for i in range(m):
        segment_cost[seg[i]] += penalty[i]
    point_cost = np.zeros(n)
    for j in range(1, n - 1):
        point_cost[j] = segment_cost[j - 1] + segment_cost[j]

    return RefResult(
        raw=raw,
        normalized=normalized,
        total=total,
        feasible=feasible,
        violation=violation,
        objective=objective,
        samples=c,
        clearance=d,
        sample_terms=terms,
        sample_penalty=penalty,
        segment_cost=segment_cost,
        point_cost=point_cost,
        hidden=hidden,
        p21=p21,
        p22=p22,
        p3=p3,
        p4=p4,
    )


def evaluate_ff(sc: RefScenario, P) -> RefResult:
    """SPEC §4 in ``feasibility_first``: C1, C2, C4 and f5 at the constraint samples."""
    P = np.asarray(P, dtype=float)
    n = P.shape[0]
    m = sc.m
    model = curve(P, m)
    us, _ks = constraint_parameters(P, m, sc.res, cap(m))
    M = len(us)
    # the model sample i is the constraint sample with u == u_i
    model_at = {}
    pos = 0
    for i in range(m):
        ui = i / (m - 1)
        while us[pos] != ui:
            pos += 1
        model_at[pos] = i
    c = np.array([model[model_at[r]] if r in model_at else point_at(P, us[r]) for r in range(M)])
    d = np.zeros(M)
    p21 = np.zeros(M)
    p22 = np.zeros(M)
    p4 = np.zeros(M)
    for r in range(M):
        x, y, z = c[r]
        d[r] = z - sc.h(x, y)
        p21[r] = clearance_penalty_ff(sc, x, y, z)
        p22[r] = max(0.0, (d[r] - sc.d_max) / sc.d_max)
        for th in sc.threats:
            p4[r] += threat_penalty(th, x, y, z)
    p3m = np.zeros(m)
    for i in range(1, m - 1):
        p3m[i] = max(
            0.0, (sc.theta_min - angle_deg(model[i - 1], model[i], model[i + 1])) / sc.theta_min
        )
    hidden_m = np.array(
        [model[i][2] < bilinear(sc.V, sc.cell, model[i][0], model[i][1]) for i in range(m)]
    )

    f1 = float(sum(1 for r in range(M) if d[r] <= 0))
    f2 = float(sum(p21[r] + p22[r] for r in range(M)))
    f3 = float(sum(p3m))
    f4 = float(sum(p4))
    f5 = 0.0
    for r in range(M - 1):
        f5 += math.sqrt(sum((c[r + 1][q] - c[r][q]) ** 2 for q in range(3)))
    f6 = float(sum(hidden_m))
    raw = np.array([f1, f2, f3, f4, f5, f6])
    M0 = m0(sc)
    L0 = math.sqrt(sum((sc.destination[q] - sc.source[q]) ** 2 for q in range(3)))
    normalized = np.array(
        [
            f1 / M0,
            sum(min(1.0, p21[r] + p22[r]) for r in range(M)) / M0,
            f3 / (m - 2) if m >= 3 else 0.0,
            sum(min(1.0, p4[r]) for r in range(M)) / M0,
            max(0.0, 1.0 - L0 / f5) if f5 > 0 else 0.0,
            f6 / m,
        ]
    )
    w = np.asarray(sc.weights, dtype=float)
    feasible = bool(f1 == 0 and f2 == 0 and f3 == 0 and f4 == 0)
    violation = float(sum(w[q] * normalized[q] for q in range(4)))
    objective = float(w[4] * normalized[4] + w[5] * normalized[5])
    total = objective if feasible else float(w[4] + w[5] + 1.0 + violation)

    terms = np.zeros((M, 6))
    for r in range(M):
        terms[r, 0] = (1.0 if d[r] <= 0 else 0.0) / M0
        terms[r, 1] = min(1.0, p21[r] + p22[r]) / M0
        terms[r, 3] = min(1.0, p4[r]) / M0
        if r in model_at:
            i = model_at[r]
            terms[r, 2] = p3m[i] / (m - 2) if m >= 3 else 0.0
            terms[r, 5] = (1.0 if hidden_m[i] else 0.0) / m
    shares = (5,) if feasible else (0, 1, 2, 3)
    penalty = np.array([sum(w[q] * terms[r, q] for q in shares) for r in range(M)])
    seg = [segment_of(n, us[r], r == M - 1) for r in range(M)]
    segment_cost = np.zeros(n - 1)
    for r in range(M):
        segment_cost[seg[r]] += penalty[r]
    point_cost = np.zeros(n)
    for j in range(1, n - 1):
        point_cost[j] = segment_cost[j - 1] + segment_cost[j]
    hidden = np.zeros(M, dtype=bool)
    p3 = np.zeros(M)
    for r, i in model_at.items():
        hidden[r] = hidden_m[i]
        p3[r] = p3m[i]
    return RefResult(
        raw=raw,
        normalized=normalized,
        total=total,
        feasible=feasible,
        violation=violation,
        objective=objective,
        samples=c,
        clearance=d,
        sample_terms=terms,
        sample_penalty=penalty,
        segment_cost=segment_cost,
        point_cost=point_cost,
        hidden=hidden,
        p21=p21,
        p22=p22,
        p3=p3,
        p4=p4,
    )


# ----------------------------------------------------------------------------
# §4 flown check
# ----------------------------------------------------------------------------


def flown_check(sc: RefScenario, P) -> dict:
    """Every field of the flown check, by plain loops over its samples."""
    P = np.asarray(P, dtype=float)
    m = sc.m
    model = curve(P, m)
    r_spec = sc.res / 8
    us, ks = constraint_parameters(P, m, r_spec, 8192)
    r = 0.0
    for i, ki in enumerate(ks):
        du = (i + 1) / (m - 1) - i / (m - 1)
        r = max(r, du * speed_bound(P, i, m) / ki)
    capped = any(ki >= 8192 for ki in ks)
    pts = []
    pos = 0
    for i in range(m):
        ui = i / (m - 1)
        while us[pos] != ui:
            pts.append(point_at(P, us[pos]))
            pos += 1
        pts.append(model[i])
        pos += 1
    assert len(pts) == len(us)
    H = sc.heights
    ny, nx = H.shape
    cell = sc.cell
    w = 1.5 + r / (2 * cell)
    out = {k: math.inf for k in ("clear", "gap", "floor", "band", "threat", "height")}
    G = 0.0
    for x, y, z in pts:
        d = z - sc.h(x, y)
        out["floor"] = min(out["floor"], d - sc.d_min)
        out["band"] = min(out["band"], sc.d_max - d)
        out["height"] = min(out["height"], d)
        for b in range(ny):
            if abs(b - y / cell) > w:
                continue
            for a in range(nx):
                if abs(a - x / cell) > w:
                    continue
                hq = H[b, a]
                dist = math.sqrt((x - a * cell) ** 2 + (y - b * cell) ** 2 + (z - hq) ** 2)
                s = dist if z >= hq else -dist
                out["clear"] = min(out["clear"], s - sc.d_min)
                out["gap"] = min(out["gap"], z - hq)
        for th in sc.threats:
            cx, cy, cz = th.centre
            if th.shape == "cylinder":
                dist = math.hypot(x - cx, y - cy)
            else:
                dist = math.sqrt((x - cx) ** 2 + (y - cy) ** 2 + (z - cz) ** 2)
            out["threat"] = min(out["threat"], dist - th.radius)
        fx = min(max(x / cell, 0.0), nx - 1.0)
        fy = min(max(y / cell, 0.0), ny - 1.0)
        i0 = min(int(math.floor(fx)), nx - 2)
        j0 = min(int(math.floor(fy)), ny - 2)
        for cj in (j0 - 1, j0, j0 + 1):
            for ci in (i0 - 1, i0, i0 + 1):
                if 0 <= ci <= nx - 2 and 0 <= cj <= ny - 2:
                    h00, h10 = H[cj, ci], H[cj, ci + 1]
                    h01, h11 = H[cj + 1, ci], H[cj + 1, ci + 1]
                    gx = max(abs(h10 - h00), abs(h11 - h01))
                    gy = max(abs(h01 - h00), abs(h11 - h10))
                    G = max(G, math.sqrt(gx * gx + gy * gy) / cell)
    length = sum(float(np.linalg.norm(pts[q + 1] - pts[q])) for q in range(len(pts) - 1))
    f3 = 0.0
    for i in range(1, m - 1):
        f3 += max(
            0.0, (sc.theta_min - angle_deg(model[i - 1], model[i], model[i + 1])) / sc.theta_min
        )
    half = r / 2
    certified = (
        out["clear"] >= half
        and out["gap"] >= half
        and out["threat"] >= half
        and min(out["floor"], out["band"], out["height"]) >= (1 + G) * half
        and f3 == 0.0
        and not capped
    )
    return {
        "min_clearance_margin": out["clear"],
        "min_node_gap": out["gap"],
        "min_floor_margin": out["floor"],
        "min_band_margin": out["band"],
        "min_threat_margin": out["threat"],
        "min_height": out["height"],
        "length": length,
        "resolution": r,
        "slope": G,
        "certified": certified,
        "samples": len(pts),
    }


def population_normalized(raw) -> np.ndarray:
    """Paper Eq. 10: each column divided by its population maximum (0 where that is 0)."""
    raw = np.asarray(raw, dtype=float)
    out = np.zeros_like(raw)
    for q in range(raw.shape[1]):
        mx = max(raw[:, q])
        if mx != 0:
            for r in range(raw.shape[0]):
                out[r, q] = raw[r, q] / mx
    return out
