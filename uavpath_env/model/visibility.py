"""The line-of-sight raster of term f6 (SPEC §4), computed once and cached.

:func:`visibility_raster` gives the minimum visible height raster ``V`` of
a terrain seen from an observer.  Rasters are kept in this process, keyed
by content (heights, cell size, observer), so that scenario sets loaded
again (one per vectorised env, validation, evaluation workers) share them
instead of tracing every ray again; that memo is bounded in bytes
(:data:`MEMO_BYTES`, oldest dropped first).  Rasters of large terrains
(more than :data:`DISK_MIN_NODES` nodes) are also cached on disk, in
``$UAVPATH_CACHE`` (default ``~/.cache/uavpath``).
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numpy as np

from uavpath_env.model import _kernels
from uavpath_env.model.atomic import atomic_write
from uavpath_env.model.terrain import Terrain

__all__ = ["DISK_MIN_NODES", "MEMO_BYTES", "cache_dir", "compute_visibility", "visibility_raster"]

#: Bytes of rasters the in-process memo holds at most.
MEMO_BYTES = 256 * 2**20
#: Terrains with more nodes than this have their rasters cached on disk too.
DISK_MIN_NODES = 65536

#: Rasters computed in this process, by ``(ny, nx, sha1 of heights, cell, observer)``.
_MEMO: dict[tuple[int, int, str], np.ndarray] = {}


def cache_dir() -> Path:
    """Return the disk cache folder: ``$UAVPATH_CACHE``, default ``~/.cache/uavpath``.

    Returns
    -------
    pathlib.Path
        The folder (not created here).
    """
    return Path(os.environ.get("UAVPATH_CACHE", Path.home() / ".cache" / "uavpath"))


def compute_visibility(terrain: Terrain, observer: np.ndarray) -> np.ndarray:
    """Trace the raster, with no cache.

    Parameters
    ----------
    terrain : Terrain
        The terrain.
    observer : (3,) array
        The observer, metres.

    Returns
    -------
    numpy.ndarray
        ``V``, shape ``(ny, nx)``, metres, read-only.
    """
    o = observer
    V = np.empty(terrain.shape)
    _kernels.visibility_raster(
        terrain.heights, terrain.cell_size, float(o[0]), float(o[1]), float(o[2]), V
    )
    V.setflags(write=False)
    return V


def visibility_raster(terrain: Terrain, observer: np.ndarray) -> np.ndarray:
    """Return the raster ``V`` seen from ``observer``: from the memo, the disk, or traced.

    Parameters
    ----------
    terrain : Terrain
        The terrain.
    observer : (3,) array
        The observer, metres.

    Returns
    -------
    numpy.ndarray
        ``V``, shape ``(ny, nx)``, metres, read-only; the same object for
        equal terrains and observers within one process.
    """
    t = terrain
    h = hashlib.sha1(t.heights.tobytes())
    h.update(np.array([t.cell_size, *observer], dtype=np.float64).tobytes())
    key = (t.ny, t.nx, h.hexdigest())
    V = _MEMO.get(key)
    if V is None:
        V = _from_disk_or_traced(t, observer, key[2])
        while _MEMO and sum(v.nbytes for v in _MEMO.values()) + V.nbytes > MEMO_BYTES:
            del _MEMO[next(iter(_MEMO))]  # oldest first
        _MEMO[key] = V
    return V


def _from_disk_or_traced(t: Terrain, o: np.ndarray, digest: str) -> np.ndarray:
    if t.heights.size <= DISK_MIN_NODES:
        return compute_visibility(t, o)
    path = cache_dir() / f"visibility-{t.ny}x{t.nx}-{digest[:20]}.npy"
    if path.is_file():
        try:
            V = np.load(path, allow_pickle=False)
            if V.shape == t.shape and V.dtype == np.float64:
                V.setflags(write=False)
                return V
        except (OSError, ValueError):
            pass
    V = compute_visibility(t, o)
    try:
        atomic_write(path, lambda f: np.save(f, V))
    except OSError:
        pass  # a read-only cache is no error
    return V
