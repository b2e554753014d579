"""Compiled scalar helpers shared by the cost, move and flown-check kernels.

``bilinear1`` is SPEC §1's ``h(x, y)`` (border-clamped bilinear interpolation
of a node raster); ``rint`` rounds half to even as ``numpy.rint`` (the f2
neighbourhood of SPEC §4).
"""

from __future__ import annotations

import math

import numba as nb

__all__ = ["bilinear1", "bilinear_cell", "bilinear_vis", "rint", "trace_node", "vis_node"]

_jit = nb.njit(cache=True, nogil=True)


@_jit
def bilinear_cell(ny, nx, cell, x, y):
    """The cell of a ``(ny, nx)`` node raster holding ``(x, y)`` metres, border-clamped.

    Returns ``(i0, j0, tx, ty)``: the cell's lower-left node (column, row) and
    the position's fractions in it, in ``[0, 1]``; :func:`bilinear1` and
    :func:`bilinear_vis` weight the cell's four nodes with them.
    """
    fx = x / cell
    fy = y / cell
    if fx < 0.0:
        fx = 0.0
    elif fx > nx - 1:
        fx = float(nx - 1)
    if fy < 0.0:
        fy = 0.0
    elif fy > ny - 1:
        fy = float(ny - 1)
    i0 = int(math.floor(fx))
    j0 = int(math.floor(fy))
    if i0 > nx - 2:
        i0 = nx - 2
    if j0 > ny - 2:
        j0 = ny - 2
    return i0, j0, fx - i0, fy - j0


@_jit
def bilinear1(H, cell, x, y):
    """Bilinear, border-clamped interpolation of the node raster ``H`` at ``(x, y)`` metres."""
    ny, nx = H.shape
    i0, j0, tx, ty = bilinear_cell(ny, nx, cell, x, y)
    return (
        (1.0 - tx) * (1.0 - ty) * H[j0, i0]
        + tx * (1.0 - ty) * H[j0, i0 + 1]
        + (1.0 - tx) * ty * H[j0 + 1, i0]
        + tx * ty * H[j0 + 1, i0 + 1]
    )


@_jit
def rint(v):
    """Round half to even, as ``numpy.rint``."""
    f = math.floor(v)
    d = v - f
    if d > 0.5:
        return int(f) + 1
    if d < 0.5:
        return int(f)
    fi = int(f)
    return fi + 1 if fi % 2 != 0 else fi


@nb.njit(cache=True, nogil=True)
def trace_node(H, cell, ox, oy, oz, b, a):
    """Minimum visible height above node ``(b, a)`` (row, column) from ``(ox, oy, oz)``.

    SPEC §4 f6: ``K = max(2, ceil(|g - O|_xy / (0.5 cell)))``, ray samples
    ``q_j = O + (j/K)(g - O)`` for ``j = 1..K-1`` and
    ``V = max(h(g), max_j O_z + (h(q_j) - O_z) * K / j)``.
    """
    half = 0.5 * cell
    ddx = a * cell - ox
    ddy = b * cell - oy
    K = int(math.ceil(math.sqrt(ddx * ddx + ddy * ddy) / half))
    if K < 2:
        K = 2
    best = H[b, a]
    for j in range(1, K):
        t = j / K
        hq = bilinear1(H, cell, ox + t * ddx, oy + t * ddy)
        v = oz + (hq - oz) * K / j
        if v > best:
            best = v
    return best


@nb.njit(cache=True, nogil=True)
def vis_node(V, H, cell, obs, b, a):
    """``V[b, a]``, traced and stored first if it is NaN (not traced yet: a lazy raster)."""
    v = V[b, a]
    if v != v:
        v = trace_node(H, cell, obs[0], obs[1], obs[2], b, a)
        V[b, a] = v
    return v


@nb.njit(cache=True, nogil=True)
def bilinear_vis(V, H, cell, obs, x, y):
    """:func:`bilinear1` of the visibility raster ``V``, tracing the corner nodes it lacks.

    Bit for bit :func:`bilinear1` of the full raster: each node is traced by
    :func:`trace_node`, as the full raster's kernel does, at most once (a
    node traced by two threads at once gets the same value twice).
    """
    ny, nx = H.shape
    i0, j0, tx, ty = bilinear_cell(ny, nx, cell, x, y)
    return (
        (1.0 - tx) * (1.0 - ty) * vis_node(V, H, cell, obs, j0, i0)
        + tx * (1.0 - ty) * vis_node(V, H, cell, obs, j0, i0 + 1)
        + (1.0 - tx) * ty * vis_node(V, H, cell, obs, j0 + 1, i0)
        + tx * ty * vis_node(V, H, cell, obs, j0 + 1, i0 + 1)
    )
