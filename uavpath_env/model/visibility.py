"""The line-of-sight raster of term f6 (SPEC §4): traced lazily, node by node, and cached.

:func:`lazy_visibility` gives the raster the cost kernels read: NaN where a
node is not traced yet; a kernel that reads a node traces it then, once, and
stores it (SPEC §4 allows this: each node is traced at most once per scenario
and observer).  The first plan on a large DEM thus costs what the search's
samples touch, not the whole raster.  :func:`visibility_raster` gives the full
raster (the 3-D view, reports), tracing only the nodes still missing.  Both
are bit for bit the values of SPEC §4: one function traces every node.
:func:`save_partial` writes a lazy raster to the disk cache, and a later
process starts from it.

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

__all__ = [
    "DISK_MIN_NODES",
    "MEMO_BYTES",
    "cache_dir",
    "clear_memo",
    "compute_visibility",
    "lazy_visibility",
    "save_partial",
    "traced_fraction",
    "visibility_raster",
]

#: Bytes of rasters the in-process memo holds at most.
MEMO_BYTES = 256 * 2**20
#: Terrains with more nodes than this have their rasters cached on disk too.
DISK_MIN_NODES = 65536

#: Rasters computed in this process, by ``(ny, nx, sha1 of heights, cell, observer)``.
_MEMO: dict[tuple[int, int, str], np.ndarray] = {}
#: The read-only views of the full rasters that callers get, by the same key.
_VIEWS: dict[tuple[int, int, str], np.ndarray] = {}
#: Lazy rasters of this process (NaN: not traced yet), by the same key.
_LAZY: dict[tuple[int, int, str], np.ndarray] = {}


def _key(t: Terrain, observer: np.ndarray) -> tuple[int, int, str]:
    h = hashlib.sha1(t.heights.tobytes())
    h.update(np.array([t.cell_size, *observer], dtype=np.float64).tobytes())
    return (t.ny, t.nx, h.hexdigest())


def _disk_path(t: Terrain, digest: str, partial: bool = False) -> Path:
    tail = ".partial" if partial else ""
    return cache_dir() / f"visibility-{t.ny}x{t.nx}-{digest[:20]}{tail}.npy"


def _load(path: Path, shape: tuple[int, int]) -> np.ndarray | None:
    if not path.is_file():
        return None
    try:
        V = np.load(path, allow_pickle=False)
    except (OSError, ValueError):
        return None
    return V if V.shape == shape and V.dtype == np.float64 else None


def lazy_visibility(terrain: Terrain, observer: np.ndarray) -> np.ndarray:
    """The raster the cost kernels read for ``terrain`` seen from ``observer`` (metres).

    The full raster where this process or the disk cache has it; otherwise
    one writable ``(ny, nx)`` float64 array shared by every cost model of
    this terrain and observer, NaN at the nodes not traced yet (the
    kernels trace a node the first time they read it), started from a
    partial raster of the disk cache where there is one (:func:`save_partial`).
    """
    key = _key(terrain, observer)
    V = _MEMO.get(key)
    if V is not None:
        return V
    V = _LAZY.get(key)
    if V is not None:
        return V
    if terrain.heights.size > DISK_MIN_NODES:
        full = _load(_disk_path(terrain, key[2]), terrain.shape)
        if full is not None:
            _remember(key, full)
            return full
        V = _load(_disk_path(terrain, key[2], partial=True), terrain.shape)
    if V is None:
        V = np.full(terrain.shape, np.nan)
    _LAZY[key] = V
    return V


def clear_memo() -> None:
    """Forget this process's rasters, full and lazy (the disk cache stays)."""
    _MEMO.clear()
    _LAZY.clear()
    _VIEWS.clear()


def traced_fraction(terrain: Terrain, observer: np.ndarray) -> float:
    """Share of the nodes traced so far for ``terrain`` and ``observer`` (1.0: the full raster)."""
    key = _key(terrain, observer)
    if key in _MEMO:
        return 1.0
    V = _LAZY.get(key)
    return 0.0 if V is None else float(np.count_nonzero(~np.isnan(V))) / V.size


def save_partial(terrain: Terrain, observer: np.ndarray) -> Path | None:
    """Write the lazy raster of ``terrain`` and ``observer`` to the disk cache (atomically).

    Returns the file, or ``None`` where there is nothing to save (no lazy
    raster, a terrain too small for the disk cache, a read-only cache).
    A later :func:`lazy_visibility` in any process starts from it.
    """
    key = _key(terrain, observer)
    V = _LAZY.get(key)
    if V is None or terrain.heights.size <= DISK_MIN_NODES:
        return None
    path = _disk_path(terrain, key[2], partial=True)
    snapshot = V.copy()
    try:
        atomic_write(path, lambda f: np.save(f, snapshot))
    except OSError:
        return None
    return path


def _remember(key: tuple[int, int, str], V: np.ndarray) -> None:
    while _MEMO and sum(v.nbytes for v in _MEMO.values()) + V.nbytes > MEMO_BYTES:
        oldest = next(iter(_MEMO))  # oldest first
        del _MEMO[oldest]
        _VIEWS.pop(oldest, None)
    _MEMO[key] = V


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
    out = _trace_all(terrain, observer).view()
    out.setflags(write=False)
    return out


def _trace_all(terrain: Terrain, o: np.ndarray) -> np.ndarray:
    V = np.empty(terrain.shape)
    _kernels.visibility_raster(
        terrain.heights, terrain.cell_size, float(o[0]), float(o[1]), float(o[2]), V
    )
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
    key = _key(t, observer)
    V = _MEMO.get(key)
    if V is None:
        lazy = _LAZY.pop(key, None)
        V = _from_disk_or_traced(t, observer, key[2], lazy)
        _remember(key, V)
    out = _VIEWS.get(key)
    if out is None or out.base is not V:
        out = V.view()  # the kernels keep the writable base; callers get a read-only view
        out.setflags(write=False)
        _VIEWS[key] = out
    return out


def _fill(t: Terrain, o: np.ndarray, V: np.ndarray) -> np.ndarray:
    """Trace the NaN nodes of ``V`` in place; ``V``."""
    _kernels.fill_visibility(t.heights, t.cell_size, float(o[0]), float(o[1]), float(o[2]), V)
    return V


def _from_disk_or_traced(
    t: Terrain, o: np.ndarray, digest: str, lazy: np.ndarray | None = None
) -> np.ndarray:
    if t.heights.size <= DISK_MIN_NODES:
        return _trace_all(t, o) if lazy is None else _fill(t, o, lazy)
    path = _disk_path(t, digest)
    V = _load(path, t.shape)
    if V is not None:
        return V
    if lazy is None:
        lazy = _load(_disk_path(t, digest, partial=True), t.shape)
    V = _trace_all(t, o) if lazy is None else _fill(t, o, lazy)
    try:
        atomic_write(path, lambda f: np.save(f, V))
        _disk_path(t, digest, partial=True).unlink(missing_ok=True)
    except OSError:
        pass  # a read-only cache is no error
    return V
