"""Compiled kernels of the low-level heuristics' moves (SPEC §6), fused with the cost.

:func:`propose` makes one elementary move (update, insert, delete) of a
heuristic on a path; :func:`propose_evaluate` makes it and evaluates the new
path with the cost kernels of :mod:`uavpath_env.model._kernels` in one
compiled call (the env's hot path).  They trust their inputs (checked by
:mod:`uavpath_env.search.heuristics`).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from uavpath_env.model._geometry import bilinear1 as _bilinear1
from uavpath_env.model._kernels import CPRM_LEN, STORE_COLS, _cost, _samples, feasible_point

_jit = nb.njit(cache=True, nogil=True)

#: Layout of the ``prm`` argument of :func:`propose` and :func:`propose_evaluate`:
#: x_max, y_max, ceiling, whether new points are placed by :func:`feasible_point`
#: (1/0), then the cost kernels' ``cprm`` (:data:`CPRM_LEN` entries from index 4).
PRM_LEN = 4 + CPRM_LEN
#: Elementary operator codes of :func:`propose`.
OP_UPDATE, OP_INSERT, OP_DELETE = 0, 1, 2


# C901: a hot compiled loop, kept whole (splitting it risks the bit-for-bit results).
@_jit
def propose(P, segc, op, knowledge, pos, u, H, threats, prm):  # noqa: C901
    """One elementary move of a low-level heuristic (SPEC §6) on ``P`` (n, 3).

    ``op`` is :data:`OP_UPDATE`, :data:`OP_INSERT` or :data:`OP_DELETE`.  With
    ``knowledge`` and ``pos < 0`` the point (or gap) is the one of highest §5
    cost, from the segment costs ``segc`` (n - 1,), first maximum on ties;
    otherwise it is ``pos``.  The uniforms
    ``u`` are, for a knowledge-based point, ``(k, eps_x, eps_y, z)`` and for
    a random one ``(x, y, z)`` (unused by a delete), each in [0, 1), turned
    into the heuristic's draws exactly as ``Generator.uniform`` would.
    ``prm`` holds the scenario's scalars (:data:`PRM_LEN`); where its entry 3
    is 1 (``feasibility_first`` by default) the new point is placed by
    :func:`feasible_point` (same uniforms).  Returns the new points and the index updated, inserted
    or deleted.
    """
    x_max, y_max, ceiling, cell, d_min, d_max = prm[0], prm[1], prm[2], prm[4], prm[5], prm[6]
    n = P.shape[0]
    if knowledge and pos < 0:
        if op == OP_INSERT:
            at = 0
            for s in range(1, n - 1):
                if segc[s] > segc[at]:
                    at = s
            at += 1  # insert after the first point of the costliest segment
        else:
            at = 1
            best = segc[0] + segc[1]
            for j in range(2, n - 1):
                c = segc[j - 1] + segc[j]
                if c > best:
                    best = c
                    at = j
    else:
        at = pos
    if op == OP_DELETE:
        out = np.empty((n - 1, 3))
        out[:at] = P[:at]
        out[at:] = P[at + 1 :]
        return out, at
    if knowledge:
        a = at - 1
        b = at if op == OP_INSERT else at + 1
        k = u[0]
        x = P[a, 0] + k * (P[b, 0] - P[a, 0]) + (-1.0 + 2.0 * u[1]) * cell
        y = P[a, 1] + k * (P[b, 1] - P[a, 1]) + (-1.0 + 2.0 * u[2]) * cell
        uz = u[3]
    else:
        x = x_max * u[0]
        y = y_max * u[1]
        uz = u[2]
    if x < 0.0:
        x = 0.0
    if x > x_max:
        x = x_max
    if y < 0.0:
        y = 0.0
    if y > y_max:
        y = y_max
    if prm[3] == 0.0:
        z = _bilinear1(H, cell, x, y) + (d_min + (d_max - d_min) * uz)
    else:
        x, y, z = feasible_point(H, cell, threats, x_max, y_max, d_min, d_max, x, y, uz)
    if z > ceiling:
        z = ceiling
    if op == OP_INSERT:
        out = np.empty((n + 1, 3))
        out[:at] = P[:at]
        out[at + 1 :] = P[at:]
    else:
        out = P.copy()
    out[at, 0] = x
    out[at, 1] = y
    out[at, 2] = z
    return out, at


@_jit
def propose_evaluate(
    P, segc, op, knowledge, pos, u, B, xi, H, V, Gr, weights, threats, prm, S, terms, samp, res
):
    """:func:`propose` then :func:`evaluate_one` of the new points in one call.

    ``B`` and ``xi`` are the design matrix and Greville abscissae for the new
    number of points; ``prm`` (:data:`PRM_LEN`,) holds the scenario's scalars;
    ``S``, ``terms``, ``samp`` are scratch as in :func:`evaluate_one`.  Writes
    the cost row into ``res`` and returns the new points and their segment
    costs (n' - 1,).
    """
    out, _ = propose(P, segc, op, knowledge, pos, u, H, threats, prm)
    _samples(out, B, S)
    seg_new = np.empty(out.shape[0] - 1)
    _cost(
        out,
        xi,
        H,
        V,
        Gr,
        weights,
        threats,
        prm[4:],
        S,
        terms,
        samp,
        seg_new,
        np.empty((0, STORE_COLS)),
        np.empty(0, np.int64),
        res,
    )
    return out, seg_new
