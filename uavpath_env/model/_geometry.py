"""Compiled scalar helpers shared by the cost, move and flown-check kernels.

``bilinear1`` is SPEC §1's ``h(x, y)`` (border-clamped bilinear interpolation
of a node raster); ``rint`` rounds half to even as ``numpy.rint`` (the f2
neighbourhood of SPEC §4).
"""

from __future__ import annotations

import math

import numba as nb

__all__ = ["bilinear1", "rint"]

_jit = nb.njit(cache=True, nogil=True)


@_jit
def bilinear1(H, cell, x, y):
    """Bilinear, border-clamped interpolation of the node raster ``H`` at ``(x, y)`` metres."""
    ny, nx = H.shape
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
    tx = fx - i0
    ty = fy - j0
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
