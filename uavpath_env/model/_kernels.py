"""Compiled kernels (numba) behind the validating API.

These are plain array functions that trust their inputs: shapes, dtypes and
finiteness are checked once by :mod:`uavpath_env.model.terrain`,
:mod:`uavpath_env.model.scenario`, :mod:`uavpath_env.model.cost` and
:mod:`uavpath_env.search.heuristics`.  The cost kernels write into preallocated
outputs; :func:`propose` and :func:`propose_evaluate` return the new control
points (and segment costs) as new arrays.

Layout of a result row ``res`` (float64, length :data:`RES_LEN`):

=========  ===============================================
index      content
=========  ===============================================
0 .. 5     raw terms f1 .. f6 (SPEC §4)
6 .. 11    normalized terms 1 .. 6
12         total cost: ``weights . normalized`` (``weighted``), or ``J`` when
           feasible and ``J_max + 1 + V`` otherwise (``feasibility_first``)
13         1.0 when feasible (f1 = f2 = f3 = f4 = 0), else 0.0
14         violation ``V = w1 n1 + w2 n2 + w3 n3 + w4 n4``
15         objective ``J = w5 n5 + w6 n6``
16         ``M``, the number of constraint samples (``m`` in ``weighted``)
=========  ===============================================

``mode`` (an argument of the cost kernels) is :data:`MODE_WEIGHTED` or
:data:`MODE_FEASIBILITY_FIRST` (SPEC §4).  In ``weighted`` C1, C2, C4 are
tested at the ``m`` model samples (the paper's model, bit for bit); in
``feasibility_first`` at the constraint samples of
:mod:`uavpath_env.model._csamples` (``resolution`` apart along the curve, terms 1,
2, 4 divided by ``M0``), the clearance neighbourhood holding the ground point
below each sample too.  The mode also sets each sample's weighted §5
penalty: all of terms 1–4 and 6 in ``weighted``; terms 1–4 while the path is
infeasible and term 6 once it is feasible in ``feasibility_first``.  The cost
kernels write each segment's §5 cost (the sum of its samples' penalties,
constraint samples and model samples alike by their ``u``) into ``segc``
``(>= n - 1,)``.

The optional per-sample record ``store`` (``(>= M, STORE_COLS)``; zero rows
to skip it) receives one row per constraint sample: ``x, y, z`` (metres),
``u``, the clearance ``z - h``, the shares of the six normalized terms
(unweighted; column 4, length, is 0; terms 3 and 6 sit on the model
samples), the weighted penalty and the segment; ``midx`` ``(m,)`` the row
of each model sample.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from uavpath_env.model._csamples import cell_of as _cell_of
from uavpath_env.model._csamples import (
    curvature,
    interval_counts,
    knot,
    poly_point,
    span_of,
    span_poly,
)
from uavpath_env.model._geometry import bilinear1 as _bilinear1
from uavpath_env.model._geometry import bilinear_vis as _bilinear_vis
from uavpath_env.model._geometry import rint as _rint
from uavpath_env.model._geometry import trace_node as _trace_node

RES_LEN = 17
#: Codes of the ``constraints`` modes (SPEC §4 total cost).
MODE_WEIGHTED, MODE_FEASIBILITY_FIRST = 0, 1

# Threat rows: (cx, cy, cz, radius, is_cylinder)
THREAT_COLS = 5

#: Columns of the per-sample record ``store``.
ST_X, ST_U, ST_D, ST_TERMS, ST_PEN, ST_SEG = 0, 3, 4, 5, 11, 12
STORE_COLS = 13

_jit = nb.njit(cache=True, nogil=True)


@_jit
def bilinear(H, cell, xs, ys, out):
    """Bilinear, border-clamped interpolation of grid ``H`` at ``(xs, ys)``."""
    for k in range(xs.shape[0]):
        out[k] = _bilinear1(H, cell, xs[k], ys[k])


@_jit
def _samples(P, B, S):
    m, n = B.shape
    for i in range(m):
        sx = 0.0
        sy = 0.0
        sz = 0.0
        for j in range(n):
            b = B[i, j]
            if b != 0.0:
                sx += b * P[j, 0]
                sy += b * P[j, 1]
                sz += b * P[j, 2]
        S[i, 0] = sx
        S[i, 1] = sy
        S[i, 2] = sz


@_jit
def _p21(H, cell, d_min, x, y, z):
    """Per-sample summand of f2,1 at ``(x, y, z)``: the 3 x 3 node neighbourhood (SPEC §4)."""
    ny, nx = H.shape
    dmin2 = d_min * d_min
    ri = _rint(x / cell)
    rj = _rint(y / cell)
    p21 = 0.0
    for b in range(rj - 1, rj + 2):
        if b < 0 or b >= ny:
            continue
        qy = b * cell
        for a in range(ri - 1, ri + 2):
            if a < 0 or a >= nx:
                continue
            hq = H[b, a]
            dx = x - a * cell
            dy = y - qy
            dz = z - hq
            r2 = dx * dx + dy * dy + dz * dz
            if z >= hq:
                if r2 >= dmin2:
                    continue
                s = math.sqrt(r2)
            else:
                s = -math.sqrt(r2)
            v = (d_min - s) / d_min
            if v > p21:
                p21 = v
    return p21


@_jit
def _p4(threats, x, y, z):
    """Per-sample summand of f4 at ``(x, y, z)`` over every threat (SPEC §4)."""
    p4 = 0.0
    for t in range(threats.shape[0]):
        dx = x - threats[t, 0]
        dy = y - threats[t, 1]
        if threats[t, 4] != 0.0:
            dist = math.sqrt(dx * dx + dy * dy)
        else:
            dz = z - threats[t, 2]
            dist = math.sqrt(dx * dx + dy * dy + dz * dz)
        r = threats[t, 3]
        if dist < r:
            p4 += (r - dist) / r
    return p4


@_jit
def _p21_window(H, cell, d_min, x, y, z, w, need, gap):
    """The search-margin clearance summand at ``(x, y, z)`` (:class:`CostModel` ``margins``).

    Over the nodes with ``|a - x / cell| <= w`` and ``|b - y / cell| <= w``:
    ``max((need - s) / d_min, (gap - (z - h_q)) / d_min, 0)``, ``s`` the signed
    distance of SPEC §4.  With ``w = 1.5 + delta / cell``, ``need = d_min +
    delta`` and ``gap = delta`` a sample that passes keeps the flown check's
    clearance and node gap for every point of the curve within ``delta``.
    """
    ny, nx = H.shape
    fx = x / cell
    fy = y / cell
    a0 = max(0, int(math.ceil(fx - w)))
    a1 = min(nx - 1, int(math.floor(fx + w)))
    b0 = max(0, int(math.ceil(fy - w)))
    b1 = min(ny - 1, int(math.floor(fy + w)))
    p = 0.0
    for b in range(b0, b1 + 1):
        qy = b * cell
        for a in range(a0, a1 + 1):
            dz = z - H[b, a]
            if dz >= need:
                continue  # |c - q| >= dz >= need > gap: nothing to add
            if dz < gap:
                v = (gap - dz) / d_min
                if v > p:
                    p = v
            dx = x - a * cell
            dy = y - qy
            sd = math.sqrt(dx * dx + dy * dy + dz * dz)
            if dz < 0.0:
                sd = -sd
            if sd < need:
                v = (need - sd) / d_min
                if v > p:
                    p = v
    return p


@_jit
def _p4_margin(threats, x, y, z, delta):
    """The f4 summand with every radius grown by ``delta`` (the search margin)."""
    p4 = 0.0
    for t in range(threats.shape[0]):
        dx = x - threats[t, 0]
        dy = y - threats[t, 1]
        if threats[t, 4] != 0.0:
            dist = math.sqrt(dx * dx + dy * dy)
        else:
            dz = z - threats[t, 2]
            dist = math.sqrt(dx * dx + dy * dy + dz * dz)
        r = threats[t, 3] + delta
        if dist < r:
            p4 += (r - dist) / threats[t, 3]
    return p4


@_jit
def point_terms(pts, H, cell, d_min, d_max, threats, ground, out):
    """Constraint tests of single points ``pts`` (k, 3) as curve samples (SPEC §4).

    Writes ``out`` (k, 4): clearance ``z - h``, the f2,1 and f2,2 summands
    and the f4 summand.  With ``ground`` (``feasibility_first``) the f2,1
    neighbourhood holds the ground point below the sample too.  A point
    passes its own sample's tests iff ``clearance > 0`` and the three
    summands are 0.
    """
    for k in range(pts.shape[0]):
        x = pts[k, 0]
        y = pts[k, 1]
        z = pts[k, 2]
        d = z - _bilinear1(H, cell, x, y)
        out[k, 0] = d
        p21 = _p21(H, cell, d_min, x, y, z)
        if ground and d < d_min:
            g = (d_min - d) / d_min
            if g > p21:
                p21 = g
        out[k, 1] = p21
        p22 = (d - d_max) / d_max
        out[k, 2] = p22 if p22 > 0.0 else 0.0
        out[k, 3] = _p4(threats, x, y, z)


@_jit
def _segment_of(xi, u, s):
    """The segment of a sample at ``u``: from ``s`` up, the last with ``xi[s] <= u`` (<= n - 2)."""
    n2 = xi.shape[0] - 2
    while s < n2 and xi[s + 1] <= u:
        s += 1
    return s


# C901: a hot compiled loop, kept whole (splitting it risks the bit-for-bit results).
@_jit
def _terms(  # noqa: C901
    S,
    xi,
    H,
    cell,
    d_min,
    d_max,
    theta_min,
    weights,
    threats,
    V,
    obs,
    use_los,
    L0,
    terms,
    samp,
    segc,
    store,
    midx,
    res,
):
    """Cost terms of one sampled curve ``S`` (m, 3) in ``weighted`` mode (the paper's model).

    ``samp`` (m, 2) receives each sample's clearance ``z - h`` (column 0) and
    its weighted §5 penalty (column 1; length excluded); ``segc`` the segment
    costs; ``store`` and ``midx`` the per-sample record when it has rows.
    """
    m = S.shape[0]
    ny, nx = H.shape
    dmin2 = d_min * d_min
    n_thr = threats.shape[0]
    f1 = 0.0
    f21 = 0.0
    f22 = 0.0
    f4 = 0.0
    f5 = 0.0
    f6 = 0.0
    s2 = 0.0
    s4 = 0.0
    clear_ok = True
    inv_m = 1.0 / m
    inv_m2 = 1.0 / (m - 2) if m >= 3 else 0.0
    for i in range(m):
        x = S[i, 0]
        y = S[i, 1]
        z = S[i, 2]
        h = _bilinear1(H, cell, x, y)
        d = z - h
        samp[i, 0] = d
        # f1: collision
        c1 = 1.0 if d <= 0.0 else 0.0
        f1 += c1
        # f2,1: safety distance over the 3 x 3 node neighbourhood
        # (the 3 x 3 test and the threats are written out here, not called: this is the
        # hot loop; _p21 and _p4 are the same arithmetic for single points)
        ri = _rint(x / cell)
        rj = _rint(y / cell)
        p21 = 0.0
        for b in range(rj - 1, rj + 2):
            if b < 0 or b >= ny:
                continue
            qy = b * cell
            for a in range(ri - 1, ri + 2):
                if a < 0 or a >= nx:
                    continue
                hq = H[b, a]
                dx = x - a * cell
                dy = y - qy
                dz = z - hq
                r2 = dx * dx + dy * dy + dz * dz
                if z >= hq:
                    if r2 >= dmin2:
                        continue
                    s = math.sqrt(r2)
                else:
                    s = -math.sqrt(r2)
                v = (d_min - s) / d_min
                if v > p21:
                    p21 = v
        f21 += p21
        # f2,2: maximum distance
        p22 = (d - d_max) / d_max
        if p22 < 0.0:
            p22 = 0.0
        f22 += p22
        if p21 > 0.0 or p22 > 0.0:
            clear_ok = False
        q2 = p21 + p22
        if q2 > 1.0:
            q2 = 1.0
        s2 += q2
        # f4: threats
        p4 = 0.0
        for t in range(n_thr):
            dx = x - threats[t, 0]
            dy = y - threats[t, 1]
            if threats[t, 4] != 0.0:
                dist = math.sqrt(dx * dx + dy * dy)
            else:
                dz = z - threats[t, 2]
                dist = math.sqrt(dx * dx + dy * dy + dz * dz)
            r = threats[t, 3]
            if dist < r:
                p4 += (r - dist) / r
        f4 += p4
        q4 = p4 if p4 < 1.0 else 1.0
        s4 += q4
        # f6: line of sight
        hid = 0.0
        if use_los:
            if z < _bilinear_vis(V, H, cell, obs, x, y):
                hid = 1.0
        f6 += hid
        # f5: length
        if i + 1 < m:
            ex = S[i + 1, 0] - x
            ey = S[i + 1, 1] - y
            ez = S[i + 1, 2] - z
            f5 += math.sqrt(ex * ex + ey * ey + ez * ez)
        terms[i, 0] = c1 * inv_m
        terms[i, 1] = q2 * inv_m
        terms[i, 3] = q4 * inv_m
        terms[i, 4] = 0.0
        terms[i, 5] = hid * inv_m
    # f3: curvature at interior samples, its shares into terms[:, 2]
    f3 = curvature(S, theta_min, terms, 2, inv_m2)
    feasible = f1 == 0.0 and clear_ok and f3 == 0.0 and f4 == 0.0
    w0, w1, w2, w3, w5 = weights[0], weights[1], weights[2], weights[3], weights[5]
    n = xi.shape[0]
    want_seg = segc.shape[0] > 0  # an empty segc: the caller needs no segment costs
    keep = store.shape[0] > 0
    for q in range(n - 1 if want_seg else 0):
        segc[q] = 0.0
    sg = 0
    mm = m - 1
    for i in range(m):
        pen = (
            w0 * terms[i, 0]
            + w1 * terms[i, 1]
            + w2 * terms[i, 2]
            + w3 * terms[i, 3]
            + w5 * terms[i, 5]
        )
        samp[i, 1] = pen
        if want_seg or keep:
            sg = _segment_of(xi, i / mm, sg)
        if want_seg:
            segc[sg] += pen
        if keep:
            store[i, 0] = S[i, 0]
            store[i, 1] = S[i, 1]
            store[i, 2] = S[i, 2]
            store[i, ST_U] = i / mm
            store[i, ST_D] = samp[i, 0]
            for q in range(6):
                store[i, ST_TERMS + q] = terms[i, q]
            store[i, ST_PEN] = pen
            store[i, ST_SEG] = sg
            midx[i] = i
    res[0] = f1
    res[1] = f21 + f22
    res[2] = f3
    res[3] = f4
    res[4] = f5
    res[5] = f6
    res[6] = f1 * inv_m
    res[7] = s2 * inv_m
    res[8] = f3 * inv_m2
    res[9] = s4 * inv_m
    res[10] = _n5(L0, f5)
    res[11] = f6 * inv_m
    viol = w0 * res[6] + w1 * res[7] + w2 * res[8] + w3 * res[9]
    obj = weights[4] * res[10] + w5 * res[11]
    tot = 0.0
    for q in range(6):
        tot += weights[q] * res[6 + q]
    res[12] = tot
    res[13] = 1.0 if feasible else 0.0
    res[14] = viol
    res[15] = obj
    res[16] = m


@_jit
def _n5(L0, f5):
    """Normalized term 5, ``1 - L0 / f5`` (0 when ``f5 = 0``; never below 0)."""
    n5 = 0.0
    if f5 > 0.0:
        n5 = 1.0 - L0 / f5
        if n5 < 0.0:
            n5 = 0.0
    return n5


# C901: a hot compiled loop, kept whole.
@_jit
def _ff_terms(  # noqa: C901
    P,
    S,
    xi,
    H,
    cell,
    d_min,
    d_max,
    theta_min,
    weights,
    threats,
    V,
    obs,
    use_los,
    L0,
    resolution,
    M0,
    kcap,
    smg,
    Gr,
    samp,
    segc,
    store,
    midx,
    res,
):
    """Cost terms of the path ``P`` (n, 3) in ``feasibility_first`` (SPEC §4).

    ``smg`` holds a search's own margins (:data:`SMG_LEN`; never the
    scenario's cost): with ``delta = smg[0] > 0`` the clearance test reaches
    every node within ``1.5 + delta / cell`` cells and asks ``d_min + delta``
    of it, ``delta`` of node gap, ``d_min + b`` of height above ground and
    ``d_max - b`` at most, ``b = (smg[1] + smg[2] G) delta`` (``G = Gr[cell]``,
    the local slope bound; at most ``smg[3]`` of the band), and ``R + delta``
    of each threat; the margins grow linearly from 0 at the endpoints to full
    ``smg[4]`` resolutions away from them.

    ``S`` (m, 3) are its model samples; C1, C2, C4 and f5 are taken at the
    constraint samples (:mod:`uavpath_env.model._csamples`), f3 and f6 at the model
    samples.  ``samp`` (m, 2) is scratch; ``segc``, ``store``, ``midx`` and
    ``res`` as in the module docstring (an empty ``segc``: no segment costs).
    """
    n = P.shape[0]
    m = S.shape[0]
    k = min(3, n - 1)
    mm = m - 1
    kint = np.empty(mm, np.int64)
    M, _, _ = interval_counts(P, m, resolution, kcap, kint)
    wk = np.empty((4, 4, 3))
    coef = np.empty((4, 3))
    span = -1
    ts = 0.0
    keep = store.shape[0] > 0
    w0, w1, w2, w3, w5 = weights[0], weights[1], weights[2], weights[3], weights[5]
    inv_M0 = 1.0 / M0
    delta = smg[0]
    band_cap = smg[3] * (d_max - d_min)
    taper2 = (smg[4] * resolution) ** 2
    f1 = 0.0
    f21 = 0.0
    f22 = 0.0
    f4 = 0.0
    f5 = 0.0
    s2 = 0.0
    s4 = 0.0
    clear_ok = True
    want_seg = segc.shape[0] > 0  # an empty segc: the caller needs no segment costs
    for q in range(n - 1 if want_seg else 0):
        segc[q] = 0.0
    sg = 0
    idx = 0
    px = S[0, 0]
    py = S[0, 1]
    pz = S[0, 2]
    for i in range(m):
        ki = kint[i] if i < mm else 1
        ui = i / mm if i < mm else 1.0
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
            d = z - _bilinear1(H, cell, x, y)
            c1 = 1.0 if d <= 0.0 else 0.0
            f1 += c1
            if delta > 0.0:
                e0x = x - P[0, 0]
                e0y = y - P[0, 1]
                e0z = z - P[0, 2]
                e1x = x - P[n - 1, 0]
                e1y = y - P[n - 1, 1]
                e1z = z - P[n - 1, 2]
                near2 = min(e0x * e0x + e0y * e0y + e0z * e0z, e1x * e1x + e1y * e1y + e1z * e1z)
                dl = delta if near2 >= taper2 else delta * math.sqrt(near2 / taper2)
                ci, cj = _cell_of(H, cell, x, y)
                bm = (smg[1] + smg[2] * Gr[cj, ci]) * dl
                if bm > band_cap:
                    bm = band_cap
                p21 = _p21_window(H, cell, d_min, x, y, z, 1.5 + dl / cell, d_min + dl, dl)
                fl = d_min + bm
                if d < fl:
                    g = (fl - d) / d_min
                    if g > p21:
                        p21 = g
                p22 = (d - (d_max - bm)) / d_max
                p4 = _p4_margin(threats, x, y, z, dl)
            else:
                p21 = _p21(H, cell, d_min, x, y, z)
                if d < d_min:  # the ground point below the sample, signed distance d
                    g = (d_min - d) / d_min
                    if g > p21:
                        p21 = g
                p22 = (d - d_max) / d_max
                p4 = _p4(threats, x, y, z)
            f21 += p21
            if p22 < 0.0:
                p22 = 0.0
            f22 += p22
            if p21 > 0.0 or p22 > 0.0:
                clear_ok = False
            q2 = p21 + p22
            if q2 > 1.0:
                q2 = 1.0
            s2 += q2
            f4 += p4
            q4 = p4 if p4 < 1.0 else 1.0
            s4 += q4
            ex = x - px
            ey = y - py
            ez = z - pz
            f5 += math.sqrt(ex * ex + ey * ey + ez * ez)
            px = x
            py = y
            pz = z
            if want_seg or keep:
                sg = _segment_of(xi, u, sg)
            if want_seg:
                segc[sg] += w0 * c1 * inv_M0 + w1 * q2 * inv_M0 + w3 * q4 * inv_M0
            if keep:
                store[idx, 0] = x
                store[idx, 1] = y
                store[idx, 2] = z
                store[idx, ST_U] = u
                store[idx, ST_D] = d
                store[idx, ST_TERMS] = c1 * inv_M0
                store[idx, ST_TERMS + 1] = q2 * inv_M0
                store[idx, ST_TERMS + 2] = 0.0
                store[idx, ST_TERMS + 3] = q4 * inv_M0
                store[idx, ST_TERMS + 4] = 0.0
                store[idx, ST_TERMS + 5] = 0.0
                store[idx, ST_SEG] = sg
                if j == 0:
                    midx[i] = idx
            idx += 1
    # terms 3 and 6 on the model samples
    f3 = curvature(S, theta_min, samp, 1, 1.0)
    inv_m = 1.0 / m
    inv_m2 = 1.0 / (m - 2) if m >= 3 else 0.0
    segl = np.zeros(n - 1 if want_seg else 0)
    f6 = 0.0
    sg = 0
    for i in range(m):
        p3 = samp[i, 1]
        hid = 0.0
        if use_los and S[i, 2] < _bilinear_vis(V, H, cell, obs, S[i, 0], S[i, 1]):
            hid = 1.0
        f6 += hid
        if want_seg:
            sg = _segment_of(xi, i / mm, sg)
            segc[sg] += w2 * p3 * inv_m2
            segl[sg] += w5 * hid * inv_m
        if keep:
            store[midx[i], ST_TERMS + 2] = p3 * inv_m2
            store[midx[i], ST_TERMS + 5] = hid * inv_m
    feasible = f1 == 0.0 and clear_ok and f3 == 0.0 and f4 == 0.0
    if feasible and want_seg:
        for q in range(n - 1):
            segc[q] = segl[q]
    if keep:
        for r in range(M):
            if feasible:
                store[r, ST_PEN] = w5 * store[r, ST_TERMS + 5]
            else:
                store[r, ST_PEN] = (
                    w0 * store[r, ST_TERMS]
                    + w1 * store[r, ST_TERMS + 1]
                    + w2 * store[r, ST_TERMS + 2]
                    + w3 * store[r, ST_TERMS + 3]
                )
    res[0] = f1
    res[1] = f21 + f22
    res[2] = f3
    res[3] = f4
    res[4] = f5
    res[5] = f6
    res[6] = f1 * inv_M0
    res[7] = s2 * inv_M0
    res[8] = f3 * inv_m2
    res[9] = s4 * inv_M0
    res[10] = _n5(L0, f5)
    res[11] = f6 * inv_m
    viol = w0 * res[6] + w1 * res[7] + w2 * res[8] + w3 * res[9]
    obj = weights[4] * res[10] + w5 * res[11]
    res[12] = obj if feasible else weights[4] + w5 + 1.0 + viol
    res[13] = 1.0 if feasible else 0.0
    res[14] = viol
    res[15] = obj
    res[16] = M


#: Layout of a search's margins (the last :data:`SMG_LEN` entries of ``cprm``):
#: ``delta`` (metres; 0: the scenario's cost), the band margin's base and slope
#: factors, the band share it may take at most, and the taper (resolutions).
SMG_LEN = 5
#: Layout of the cost kernels' scalar argument ``cprm`` (float64, :data:`CPRM_LEN`):
#: cell, d_min, d_max, theta_min, L0, use_los (1/0), mode, resolution, M0, K, the
#: observer (x, y, z: the lazy visibility raster's rays start there), then the search margins.
CPRM_LEN = 13 + SMG_LEN


def cost_scalars(  # noqa: ANN201 - plain numbers in, an array out
    cell, d_min, d_max, theta_min, L0, use_los, mode, resolution, m0, kcap, smg=None, obs=None
):  # noqa: ANN001
    """The ``cprm`` array of the cost kernels (:data:`CPRM_LEN`,) from the scenario's scalars."""
    head = [cell, d_min, d_max, theta_min, L0, 1.0 if use_los else 0.0, mode, resolution, m0, kcap]
    head += [0.0, 0.0, 0.0] if obs is None else [float(v) for v in obs]
    tail = [0.0] * SMG_LEN if smg is None else [float(v) for v in smg]
    return np.array(head + tail, dtype=np.float64)


@_jit
def _cost(P, xi, H, V, Gr, weights, threats, cprm, S, terms, samp, segc, store, midx, res):
    """The cost of ``P`` whose model samples are already in ``S``, by the mode in ``cprm``.

    ``Gr`` is the local slope bound per cell (``Terrain.slope_bounds``), read
    only with a search margin (``cprm[13] > 0``, :data:`SMG_LEN`).  ``V`` may be a
    lazy raster (NaN where a node is not traced yet; the observer is ``cprm[10:13]``).
    """
    cell, d_min, d_max, theta_min, L0 = cprm[0], cprm[1], cprm[2], cprm[3], cprm[4]
    use_los = cprm[5] != 0.0
    if int(cprm[6]) == MODE_WEIGHTED:
        _terms(
            S,
            xi,
            H,
            cell,
            d_min,
            d_max,
            theta_min,
            weights,
            threats,
            V,
            cprm[10:13],
            use_los,
            L0,
            terms,
            samp,
            segc,
            store,
            midx,
            res,
        )
    else:
        _ff_terms(
            P,
            S,
            xi,
            H,
            cell,
            d_min,
            d_max,
            theta_min,
            weights,
            threats,
            V,
            cprm[10:13],
            use_los,
            L0,
            cprm[7],
            cprm[8],
            int(cprm[9]),
            cprm[13:],
            Gr,
            samp,
            segc,
            store,
            midx,
            res,
        )


@_jit
def evaluate_one(
    P, B, xi, H, V, Gr, weights, threats, cprm, S, terms, samp, segc, store, midx, res
):
    """Evaluate the path with control points ``P`` (n, 3), writing into the scratch arrays.

    Samples the B-spline with design matrix ``B`` (m, n) into ``S`` (m, 3)
    (``xi`` (n,) its Greville abscissae), and writes its cost into ``res``
    (RES_LEN,), the segment costs into ``segc`` and, when ``store`` has rows,
    the per-sample record (module docstring).  ``H`` and ``V`` are the
    terrain and visibility rasters, ``Gr`` the slope bounds (read with a
    search margin only), ``weights`` (6,), ``threats`` (T, 5),
    ``cprm`` the scalars (:data:`CPRM_LEN`); ``terms`` (m, 6) and ``samp``
    (m, 2) are scratch.
    """
    _samples(P, B, S)
    _cost(P, xi, H, V, Gr, weights, threats, cprm, S, terms, samp, segc, store, midx, res)


@_jit
def evaluate_many(Ps, B, xi, H, V, Gr, weights, threats, cprm, out):
    """Cost of each path ``Ps[k]`` (N, n, 3) into ``out[k]`` (N, RES_LEN)."""
    m = B.shape[0]
    S = np.empty((m, 3))
    terms = np.empty((m, 6))
    samp = np.empty((m, 2))
    segc = np.empty(0)  # no segment costs: a batch returns costs only
    store = np.empty((0, STORE_COLS))  # a store of no rows: the record is skipped
    midx = np.empty(0, np.int64)
    for k in range(Ps.shape[0]):
        _samples(Ps[k], B, S)
        _cost(
            Ps[k], xi, H, V, Gr, weights, threats, cprm, S, terms, samp, segc, store, midx, out[k]
        )


#: In ``feasibility_first``, a new point pushed out of a threat lands this
#: fraction of the radius beyond its border (curve samples cut the corners
#: between control points, so a point just outside would leave them inside).
THREAT_MARGIN = 0.1


@_jit
def band_floor(H, cell, d_min, x, y):
    """Lowest altitude at ``(x, y)`` that passes the clearance test of term 2 (SPEC §4).

    ``h(x, y) + d_min``, raised until the sample is above every node of the
    3 x 3 neighbourhood and at least ``d_min`` away from each (plus a
    rounding margin), metres.
    """
    ny, nx = H.shape
    dmin2 = d_min * d_min
    lo = _bilinear1(H, cell, x, y) + d_min
    ri = _rint(x / cell)
    rj = _rint(y / cell)
    for b in range(rj - 1, rj + 2):
        if b < 0 or b >= ny:
            continue
        dy = y - b * cell
        for a in range(ri - 1, ri + 2):
            if a < 0 or a >= nx:
                continue
            dx = x - a * cell
            r2 = dx * dx + dy * dy
            need = H[b, a]  # a sample below a node fails whatever the distance
            if r2 < dmin2:
                need += math.sqrt(dmin2 - r2)
            if need > lo:
                lo = need
    return lo + 1e-7 * (d_min + abs(lo))


@_jit
def _feasible_z(H, cell, d_min, d_max, x, y, uz):
    """A height drawn by ``uz`` in [0, 1) from the clearance band at ``(x, y)``.

    The height passes the 3 x 3 test: it lies in ``[band_floor, h + d_max]`` (the
    band's top alone where the two cross, on slopes steeper than the band allows:
    SPEC §6 keeps every new point in the band ``h + [d_min, d_max]``).
    """
    lo = band_floor(H, cell, d_min, x, y)
    h = _bilinear1(H, cell, x, y)
    hi = h + d_max * (1.0 - 1e-12)  # just inside the band's top, whatever the rounding
    if hi < lo:
        return hi
    return lo + (hi - lo) * uz


@_jit
def feasible_point(H, cell, threats, x_max, y_max, d_min, d_max, x, y, uz):
    """Place a new point "in a feasible region" (paper §5.1.3; ``feasibility_first``).

    ``(x, y)`` is moved horizontally out of every threat it falls in (radially
    from the threat's axis to ``(1 + THREAT_MARGIN)`` times the radius it
    needs at its height), clamped to the extent, and its height drawn by
    ``uz`` from the band that passes the clearance tests (:func:`_feasible_z`);
    repeated a few times, since a move changes the ground under the point.
    Returns ``(x, y, z)``, metres.
    """
    z = _feasible_z(H, cell, d_min, d_max, x, y, uz)
    for _ in range(4):
        moved = False
        for t in range(threats.shape[0]):
            cx = threats[t, 0]
            cy = threats[t, 1]
            r = threats[t, 3]
            if threats[t, 4] != 0.0:
                need = r
            else:
                dz = z - threats[t, 2]
                if abs(dz) >= r:
                    continue
                need = math.sqrt(r * r - dz * dz)
            dx = x - cx
            dy = y - cy
            rxy = math.sqrt(dx * dx + dy * dy)
            if rxy >= need:
                continue
            if rxy > 0.0:
                ux = dx / rxy
                uy = dy / rxy
            else:
                ux = 1.0
                uy = 0.0
            x = min(max(cx + ux * need * (1.0 + THREAT_MARGIN), 0.0), x_max)
            y = min(max(cy + uy * need * (1.0 + THREAT_MARGIN), 0.0), y_max)
            moved = True
        if not moved:
            break
        z = _feasible_z(H, cell, d_min, d_max, x, y, uz)
    return x, y, z


@_jit
def feasible_points(H, cell, threats, x_max, y_max, d_min, d_max, xs, ys, uzs, out):
    """:func:`feasible_point` for many points: ``out`` (k, 3) from ``xs, ys, uzs`` (k,)."""
    for k in range(xs.shape[0]):
        x, y, z = feasible_point(H, cell, threats, x_max, y_max, d_min, d_max, xs[k], ys[k], uzs[k])
        out[k, 0] = x
        out[k, 1] = y
        out[k, 2] = z


@nb.njit(cache=True, nogil=True, parallel=True)
def visibility_raster(H, cell, ox, oy, oz, V):
    """Minimum visible height above each node from observer ``(ox, oy, oz)``.

    SPEC §4 f6, node by node (:func:`uavpath_env.model._geometry.trace_node`):
    ``K = max(2, ceil(|g - O|_xy / (0.5 cell)))``, ray samples
    ``q_j = O + (j/K)(g - O)`` for ``j = 1..K-1`` and
    ``V = max(heights, max_j O_z + (h(q_j) - O_z) * K / j)``.
    """
    ny, nx = H.shape
    for b in nb.prange(ny):
        for a in range(nx):
            V[b, a] = _trace_node(H, cell, ox, oy, oz, b, a)


@nb.njit(cache=True, nogil=True, parallel=True)
def fill_visibility(H, cell, ox, oy, oz, V):
    """Trace the nodes of a lazy raster ``V`` that are still NaN (the others are kept)."""
    ny, nx = H.shape
    for b in nb.prange(ny):
        for a in range(nx):
            if V[b, a] != V[b, a]:
                V[b, a] = _trace_node(H, cell, ox, oy, oz, b, a)
