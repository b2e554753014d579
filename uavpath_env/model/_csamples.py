"""Compiled kernels of the constraint samples and of the flown check (SPEC §4).

The *constraint samples* of a curve are where C1, C2 and C4 (and, in
``feasibility_first``, the length f5) are tested.  The curve's derivative is
a B-spline of degree ``k - 1`` with control points
``Q_j = k (P_{j+1} - P_j) / (t_{j+k+1} - t_{j+1})`` acting on
``[t_{j+1}, t_{j+k+1}]``, so on a model interval ``[u_i, u_{i+1}]`` the speed
``|c'(u)|`` is at most ``S_i``, the largest ``|Q_j|`` whose interval meets it
in more than a point (decided on integers: the knots are ``r / (n - k)`` and
``u_i = i / (m - 1)``).  Interval ``i`` is split into
``k_i = min(K, max(1, ceil(du S_i / resolution - 1e-9)))`` equal steps of
``u``; the samples are ``u_i + (j / k_i) du`` for ``j = 0 .. k_i - 1`` and
then ``u = 1``: ``M = 1 + sum k_i`` of them, and no stretch of curve between
two of them is longer than ``resolution`` unless a ``k_i`` reached ``K``.

Sample ``j = 0`` of interval ``i`` *is* model sample ``i`` (the same numbers,
from the design matrix), so the constraint samples contain the model
samples exactly; the others are evaluated by de Boor's algorithm.

These kernels trust their inputs (checked by :mod:`uavpath_env.model.cost`).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from uavpath_env.model._geometry import bilinear1

_jit = nb.njit(cache=True, nogil=True)

#: The cap ``K`` of the flown check (SPEC §4).
FLOWN_K = 8192
#: The flown check samples at this fraction of the scenario's ``resolution``.
FLOWN_FRACTION = 8

#: Layout of :func:`flown_check`'s output row (float64, length :data:`FLOWN_LEN`).
#: The margins and figures of SPEC §4, then where each margin is least (the
#: sample's ``x, y, z`` in metres and its curve parameter ``u``, 4 entries
#: each, in the margins' order).
FLOWN_FIELDS = (
    "min_clearance_margin",
    "min_node_gap",
    "min_floor_margin",
    "min_band_margin",
    "min_threat_margin",
    "min_height",
    "length",
    "resolution",
    "slope",
    "certified",
    "samples",
    "capped",
    "curvature",
)
FLOWN_AT = len(FLOWN_FIELDS)  # first index of the argmin locations
FLOWN_N_MARGINS = 6  # clearance, node gap, floor, band, threat, height
FLOWN_LEN = FLOWN_AT + 4 * FLOWN_N_MARGINS


def cap_of(m: int) -> int:
    """The cost's cap ``K = max(1, min(1024, floor(200000 / (m - 1))))`` for ``m`` model samples."""
    return max(1, min(1024, 200_000 // (m - 1)))


@_jit
def knot(r, n, k):
    """Knot ``t_r`` of the uniform clamped knot vector for ``n`` points of degree ``k`` (§3)."""
    if r <= k:
        return 0.0
    if r >= n:
        return 1.0
    return (r - k) / (n - k)


@_jit
def interval_counts(P, m, resolution, kcap, kint):
    """The steps ``k_i`` of each model interval, written into ``kint`` ``(m - 1,)`` int64.

    Returns ``(M, capped, r)``: the number of constraint samples, whether a
    ``k_i`` reached ``kcap``, and the achieved resolution ``max_i du S_i / k_i``
    (metres).
    """
    n = P.shape[0]
    k = min(3, n - 1)
    den = n - k
    mm = m - 1
    qn = np.empty(n - 1)
    for j in range(n - 1):
        dt = knot(j + k + 1, n, k) - knot(j + 1, n, k)
        dx = P[j + 1, 0] - P[j, 0]
        dy = P[j + 1, 1] - P[j, 1]
        dz = P[j + 1, 2] - P[j, 2]
        qn[j] = k * math.sqrt(dx * dx + dy * dy + dz * dz) / dt
    total = 1
    capped = False
    r = 0.0
    ja = 0
    for i in range(mm):
        # Q_j acts on [lo_j, hi_j] = [max(j+1-k, 0), min(j+1, den)] / den; it meets
        # [i, i+1] / mm in more than a point iff lo_j mm < (i+1) den and i den < hi_j mm.
        while ja < n - 2 and min(ja + 1, den) * mm <= i * den:
            ja += 1
        s = 0.0
        j = ja
        while j <= n - 2 and max(j + 1 - k, 0) * mm < (i + 1) * den:
            if qn[j] > s:
                s = qn[j]
            j += 1
        ui = i / mm
        du = (i + 1) / mm - ui
        v = du * s / resolution - 1e-9
        if v >= kcap:
            ki = kcap
        else:
            ki = int(math.ceil(v))
            if ki < 1:
                ki = 1
            if ki > kcap:
                ki = kcap
        if ki >= kcap:
            capped = True
        kint[i] = ki
        total += ki
        step = du * s / ki
        if step > r:
            r = step
    return total, capped, r


@_jit
def span_of(P, k, u, span):
    """The knot span ``l`` in ``[k, n - 1]`` with ``t_l <= u < t_{l+1}``, searched from ``span``."""
    n = P.shape[0]
    if span < k:
        span = k
    while span < n - 1 and knot(span + 1, n, k) <= u:
        span += 1
    while span > k and knot(span, n, k) > u:
        span -= 1
    return span


@_jit
def span_poly(P, k, span, wk, coef):
    """The curve on knot span ``span`` as a polynomial in ``s = u - t_span``.

    De Boor's algorithm run on polynomials (each blend ``alpha`` is affine in
    ``s``): writes ``coef`` (4, 3) with ``c(u) = sum_r coef[r] s**r``;
    ``wk`` (4, 4, 3) is scratch.
    """
    n = P.shape[0]
    ts = knot(span, n, k)
    for jj in range(k + 1):
        for r in range(4):
            for q in range(3):
                wk[jj, r, q] = 0.0
        for q in range(3):
            wk[jj, 0, q] = P[span - k + jj, q]
    for lev in range(1, k + 1):
        for jj in range(k, lev - 1, -1):
            i = span - k + jj
            t0 = knot(i, n, k)
            inv = 1.0 / (knot(i + k + 1 - lev, n, k) - t0)
            a0 = (ts - t0) * inv  # alpha = a0 + inv * s
            for q in range(3):
                # new = (1 - a0 - inv s) wk[jj-1] + (a0 + inv s) wk[jj], degree <= lev
                for r in range(lev, -1, -1):
                    lo = wk[jj - 1, r, q]
                    hi = wk[jj, r, q]
                    v = (1.0 - a0) * lo + a0 * hi
                    if r > 0:
                        v += inv * (wk[jj, r - 1, q] - wk[jj - 1, r - 1, q])
                    wk[jj, r, q] = v
    for r in range(4):
        for q in range(3):
            coef[r, q] = wk[k, r, q] if r <= k else 0.0


@_jit
def poly_point(coef, s):
    """``sum_r coef[r] s**r`` (Horner), the curve point of :func:`span_poly`'s span."""
    x = ((coef[3, 0] * s + coef[2, 0]) * s + coef[1, 0]) * s + coef[0, 0]
    y = ((coef[3, 1] * s + coef[2, 1]) * s + coef[1, 1]) * s + coef[0, 1]
    z = ((coef[3, 2] * s + coef[2, 2]) * s + coef[1, 2]) * s + coef[0, 2]
    return x, y, z


@_jit
def curve_point(P, k, u, wk):
    """The curve at parameter ``u`` in ``[0, 1)`` by de Boor's algorithm; ``wk`` (4, 3) scratch."""
    n = P.shape[0]
    span = span_of(P, k, u, k + int(u * (n - k)))
    for r in range(k + 1):
        wk[r, 0] = P[span - k + r, 0]
        wk[r, 1] = P[span - k + r, 1]
        wk[r, 2] = P[span - k + r, 2]
    for r in range(1, k + 1):
        for jj in range(k, r - 1, -1):
            i = span - k + jj
            t0 = knot(i, n, k)
            a = (u - t0) / (knot(i + k + 1 - r, n, k) - t0)
            b = 1.0 - a
            wk[jj, 0] = b * wk[jj - 1, 0] + a * wk[jj, 0]
            wk[jj, 1] = b * wk[jj - 1, 1] + a * wk[jj, 1]
            wk[jj, 2] = b * wk[jj - 1, 2] + a * wk[jj, 2]
    return wk[k, 0], wk[k, 1], wk[k, 2]


@_jit
def constraint_count(P, m, resolution, kcap):
    """``M``, the number of constraint samples of the path ``P`` (n, 3)."""
    kint = np.empty(m - 1, np.int64)
    total, _, _ = interval_counts(P, m, resolution, kcap, kint)
    return total


@_jit
def constraint_points(P, S, resolution, kcap, out_pts, out_u):
    """The constraint samples ``(M, 3)`` and their parameters ``u`` ``(M,)`` of ``P``.

    ``S`` (m, 3) are the model samples (the design matrix's); ``out_pts`` and
    ``out_u`` must hold at least ``M`` rows (:func:`constraint_count`).
    Returns ``M``.
    """
    n = P.shape[0]
    m = S.shape[0]
    k = min(3, n - 1)
    mm = m - 1
    kint = np.empty(mm, np.int64)
    total, _, _ = interval_counts(P, m, resolution, kcap, kint)
    wk = np.empty((4, 4, 3))
    coef = np.empty((4, 3))
    span = -1
    ts = 0.0
    idx = 0
    for i in range(mm):
        ki = kint[i]
        ui = i / mm
        du = (i + 1) / mm - ui
        out_pts[idx, 0] = S[i, 0]
        out_pts[idx, 1] = S[i, 1]
        out_pts[idx, 2] = S[i, 2]
        out_u[idx] = ui
        idx += 1
        for j in range(1, ki):
            u = ui + (j / ki) * du
            sp = span_of(P, k, u, span)
            if sp != span:
                span = sp
                span_poly(P, k, span, wk, coef)
                ts = knot(span, n, k)
            x, y, z = poly_point(coef, u - ts)
            out_pts[idx, 0] = x
            out_pts[idx, 1] = y
            out_pts[idx, 2] = z
            out_u[idx] = u
            idx += 1
    out_pts[idx, 0] = S[mm, 0]
    out_pts[idx, 1] = S[mm, 1]
    out_pts[idx, 2] = S[mm, 2]
    out_u[idx] = 1.0
    return total


@_jit
def curvature(S, theta_min, out, col, scale):
    """f3 of the model samples ``S`` (m, 3); each sample's ``p3 * scale`` into ``out[:, col]``.

    ``out`` is (m, c); rows without a contribution get 0.  An angle whose
    cosine is clearly below ``cos(theta_min)`` is wider than ``theta_min``
    and adds nothing: ``acos`` is skipped (the margin, 1e-9 in cosine, is far
    above the rounding of ``acos`` and degrees, so the result is the same to
    the last bit).  Returns ``f3``.
    """
    m = S.shape[0]
    f3 = 0.0
    cos_wide = math.cos(math.radians(theta_min)) - 1e-9
    for i in range(m):
        out[i, col] = 0.0
    for i in range(1, m - 1):
        ax = S[i - 1, 0] - S[i, 0]
        ay = S[i - 1, 1] - S[i, 1]
        az = S[i - 1, 2] - S[i, 2]
        bx = S[i + 1, 0] - S[i, 0]
        by = S[i + 1, 1] - S[i, 1]
        bz = S[i + 1, 2] - S[i, 2]
        na = math.sqrt(ax * ax + ay * ay + az * az)
        nb_ = math.sqrt(bx * bx + by * by + bz * bz)
        if na == 0.0 or nb_ == 0.0:
            theta = 180.0
        else:
            cs = (ax * bx + ay * by + az * bz) / (na * nb_)
            if cs <= cos_wide:
                continue
            if cs > 1.0:
                cs = 1.0
            elif cs < -1.0:
                cs = -1.0
            theta = math.degrees(math.acos(cs))
        p3 = (theta_min - theta) / theta_min
        if p3 > 0.0:
            f3 += p3
            out[i, col] = p3 * scale
    return f3


@_jit
def _cell_slope(H, cell, i0, j0):
    """Gradient bound of cell ``(i0, j0)`` (SPEC §4 flown check), metres per metre."""
    h00 = H[j0, i0]
    h10 = H[j0, i0 + 1]
    h01 = H[j0 + 1, i0]
    h11 = H[j0 + 1, i0 + 1]
    gx = max(abs(h10 - h00), abs(h11 - h01))
    gy = max(abs(h01 - h00), abs(h11 - h10))
    return math.sqrt(gx * gx + gy * gy) / cell


@_jit
def cell_of(H, cell, x, y):
    """The cell ``(i0, j0)`` that holds ``(x, y)`` (clamped as :func:`bilinear1` clamps)."""
    ny, nx = H.shape
    cx = min(max(x / cell, 0.0), nx - 1.0)
    cy = min(max(y / cell, 0.0), ny - 1.0)
    return min(int(math.floor(cx)), nx - 2), min(int(math.floor(cy)), ny - 2)


@_jit
def neighbourhood_slope(H, cell, i0, j0):
    """The largest gradient bound of cell ``(i0, j0)`` and its eight neighbours (SPEC §4)."""
    ny, nx = H.shape
    G = 0.0
    for cj in range(max(0, j0 - 1), min(ny - 2, j0 + 1) + 1):
        for ci in range(max(0, i0 - 1), min(nx - 2, i0 + 1) + 1):
            g = _cell_slope(H, cell, ci, cj)
            if g > G:
                G = g
    return G


@_jit
def sample_margins(H, cell, d_min, d_max, threats, w, x, y, z, clear_bound):
    """The flown check's six margins at one sample ``(x, y, z)``, metres.

    ``(clearance, node gap, floor, band, threat, height)`` as SPEC §4 defines
    them, over the nodes with ``|a - x / cell| <= w`` and ``|b - y / cell| <=
    w`` (``w = 1.5 + r / (2 cell)``).  A node whose height alone puts its
    distance at or above ``d_min + clear_bound`` is not measured (it cannot
    lower a running minimum of ``clear_bound``; the clearance is then
    ``+inf`` if no node is measured).
    """
    ny, nx = H.shape
    d = z - bilinear1(H, cell, x, y)
    clear = np.inf
    gap = np.inf
    fx = x / cell
    fy = y / cell
    a0 = max(0, int(math.ceil(fx - w)))
    a1 = min(nx - 1, int(math.floor(fx + w)))
    b0 = max(0, int(math.ceil(fy - w)))
    b1 = min(ny - 1, int(math.floor(fy + w)))
    for b in range(b0, b1 + 1):
        qy = b * cell
        for a in range(a0, a1 + 1):
            hq = H[b, a]
            dz = z - hq
            if dz < gap:
                gap = dz
            if dz >= 0.0 and dz - d_min >= min(clear, clear_bound):
                continue  # |c - q| >= dz: this node cannot lower the margin
            dx = x - a * cell
            dy = y - qy
            sd = math.sqrt(dx * dx + dy * dy + dz * dz)
            if dz < 0.0:
                sd = -sd
            if sd - d_min < clear:
                clear = sd - d_min
    thr = np.inf
    for t in range(threats.shape[0]):
        tx = x - threats[t, 0]
        ty = y - threats[t, 1]
        if threats[t, 4] != 0.0:
            dist = math.sqrt(tx * tx + ty * ty)
        else:
            tz = z - threats[t, 2]
            dist = math.sqrt(tx * tx + ty * ty + tz * tz)
        if dist - threats[t, 3] < thr:
            thr = dist - threats[t, 3]
    return clear, gap, d - d_min, d_max - d, thr, d


@_jit
def point_margins(pts, H, cell, d_min, d_max, threats, r, out):
    """The flown check's margins at single points ``pts`` (k, 3) for a spacing ``r``.

    Writes ``out`` (k, 7): the six margins of :func:`sample_margins` and the
    local slope bound ``G``.  A point of a certified path must have margins
    of ``r / 2`` (clearance, node gap, threat) and ``(1 + G) r / 2`` (floor,
    band, height) at least; an endpoint that has not can be in no certified
    path.
    """
    w = 1.5 + r / (2.0 * cell)
    for k in range(pts.shape[0]):
        x = pts[k, 0]
        y = pts[k, 1]
        z = pts[k, 2]
        mg = sample_margins(H, cell, d_min, d_max, threats, w, x, y, z, np.inf)
        for q in range(6):
            out[k, q] = mg[q]
        i0, j0 = cell_of(H, cell, x, y)
        out[k, 6] = neighbourhood_slope(H, cell, i0, j0)


# C901: one pass over the flown samples, kept whole like the cost kernels.
@_jit
def flown_check(P, S, H, cell, d_min, d_max, theta_min, threats, resolution, out):  # noqa: C901
    """The flown check of SPEC §4 for ``P`` (n, 3) with model samples ``S`` (m, 3).

    ``resolution`` is the flown spacing (the scenario's divided by
    :data:`FLOWN_FRACTION`); the cap is :data:`FLOWN_K`.  Writes
    :data:`FLOWN_FIELDS` and the argmin locations into ``out`` (FLOWN_LEN,).
    """
    n = P.shape[0]
    m = S.shape[0]
    k = min(3, n - 1)
    mm = m - 1
    kint = np.empty(mm, np.int64)
    total, capped, r = interval_counts(P, m, resolution, FLOWN_K, kint)
    w = 1.5 + r / (2.0 * cell)
    mins = np.full(FLOWN_N_MARGINS, np.inf)
    at = np.zeros((FLOWN_N_MARGINS, 4))
    G = 0.0
    length = 0.0
    last_i0 = -1
    last_j0 = -1
    wk = np.empty((4, 4, 3))
    coef = np.empty((4, 3))
    span = -1
    ts = 0.0
    px = S[0, 0]
    py = S[0, 1]
    pz = S[0, 2]
    for i in range(m):
        ki = kint[i] if i < mm else 1
        ui = i / mm
        du = (i + 1) / mm - ui if i < mm else 0.0
        for j in range(ki):
            if j == 0:
                x = S[i, 0]
                y = S[i, 1]
                z = S[i, 2]
                u = ui
            else:
                u = ui + (j / ki) * du
                sp = span_of(P, k, u, span)
                if sp != span:
                    span = sp
                    span_poly(P, k, span, wk, coef)
                    ts = knot(span, n, k)
                x, y, z = poly_point(coef, u - ts)
            ex = x - px
            ey = y - py
            ez = z - pz
            length += math.sqrt(ex * ex + ey * ey + ez * ez)
            px = x
            py = y
            pz = z
            mg = sample_margins(H, cell, d_min, d_max, threats, w, x, y, z, mins[0])
            for q in range(FLOWN_N_MARGINS):
                if mg[q] < mins[q]:
                    mins[q] = mg[q]
                    at[q, 0], at[q, 1], at[q, 2], at[q, 3] = x, y, z, u
            # the slope bound of the sample's cell and its eight neighbours
            i0, j0 = cell_of(H, cell, x, y)
            if i0 != last_i0 or j0 != last_j0:
                last_i0 = i0
                last_j0 = j0
                g = neighbourhood_slope(H, cell, i0, j0)
                if g > G:
                    G = g
    p3 = np.empty((m, 1))
    f3 = curvature(S, theta_min, p3, 0, 1.0)
    half = 0.5 * r
    band_need = (1.0 + G) * half
    certified = (
        mins[0] >= half
        and mins[1] >= half
        and mins[4] >= half
        and mins[2] >= band_need
        and mins[3] >= band_need
        and mins[5] >= band_need
        and f3 == 0.0
        and not capped
    )
    for q in range(6):
        out[q] = mins[q]
    out[6] = length
    out[7] = r
    out[8] = G
    out[9] = 1.0 if certified else 0.0
    out[10] = total
    out[11] = 1.0 if capped else 0.0
    out[12] = f3
    for q in range(FLOWN_N_MARGINS):
        for c in range(4):
            out[FLOWN_AT + 4 * q + c] = at[q, c]


__all__ = [
    "FLOWN_AT",
    "FLOWN_FIELDS",
    "FLOWN_FRACTION",
    "FLOWN_K",
    "FLOWN_LEN",
    "FLOWN_N_MARGINS",
    "cap_of",
    "constraint_count",
    "constraint_points",
    "curvature",
    "curve_point",
    "flown_check",
    "interval_counts",
    "knot",
    "neighbourhood_slope",
    "point_margins",
    "poly_point",
    "sample_margins",
    "span_of",
    "span_poly",
]
