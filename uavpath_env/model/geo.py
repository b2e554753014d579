"""Georeferencing a terrain's points: to its CRS, back, and to WGS84.

World coordinates keep the project's axis rule (row ``j`` at ``y = j *
cell_size``, in file order), so for a GeoTIFF that runs north-down, as most
do, the row step of its :class:`~uavpath_env.model.georef.GeoRef` is negative
and :func:`to_crs` flips ``y``.  The CRS itself is read from the file's keys
by :mod:`uavpath_env.model.georef`.

:func:`to_wgs84` needs pyproj, the optional extra ``uavpath[geo]``; it is
imported only there.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from uavpath_env.model.georef import GeoRef
from uavpath_env.model.terrain import Terrain

__all__ = [
    "GEO_INSTALL_HINT",
    "GeoRef",
    "crs_bounds",
    "from_crs",
    "pyproj_available",
    "require_georef",
    "to_crs",
    "to_wgs84",
]

#: What to install for WGS84 output (GeoJSON, KML, QGroundControl plans).
GEO_INSTALL_HINT = "pip install 'uavpath[geo]'"


def require_georef(terrain: Terrain, what: str = "this") -> GeoRef:
    """``terrain.georef``, or a ``ValueError`` saying that ``what`` needs one."""
    g = getattr(terrain, "georef", None)
    if g is None:
        raise ValueError(
            f"{what} needs a georeferenced terrain: the terrain is in a local "
            "frame (no GeoTIFF tie point or .npz origin)"
        )
    return g


def _xy(xy: ArrayLike, field: str, ncol: int = 2) -> np.ndarray:
    a = np.asarray(xy, dtype=np.float64)
    if a.ndim == 1:
        a = a.reshape(1, -1)
    if a.ndim != 2 or a.shape[1] < ncol:
        raise ValueError(f"{field} must have shape (k, {ncol}), got {np.shape(xy)}")
    if not np.isfinite(a[:, :ncol]).all():
        raise ValueError(f"{field} must be finite (found NaN or inf)")
    return a


def to_crs(terrain: Terrain, xy_world: ArrayLike) -> np.ndarray:
    """World ``(x, y)`` (metres, ``(k, 2)`` or more columns) to the DEM's CRS, ``(k, 2)``.

    ``easting = origin_x + (x / cell_size) * pixel_x`` and likewise for
    ``y``: a north-down raster (``pixel_y < 0``) flips ``y``.
    """
    g = require_georef(terrain, "to_crs")
    a = _xy(xy_world, "xy_world")
    cs = terrain.cell_size
    out = np.empty((a.shape[0], 2))
    out[:, 0] = g.origin_x + (a[:, 0] / cs) * g.pixel_x
    out[:, 1] = g.origin_y + (a[:, 1] / cs) * g.pixel_y
    return out


def from_crs(terrain: Terrain, en: ArrayLike) -> np.ndarray:
    """The inverse of :func:`to_crs`: CRS coordinates ``(k, 2)`` to world ``(x, y)``."""
    g = require_georef(terrain, "from_crs")
    a = _xy(en, "en")
    cs = terrain.cell_size
    out = np.empty((a.shape[0], 2))
    out[:, 0] = (a[:, 0] - g.origin_x) / g.pixel_x * cs
    out[:, 1] = (a[:, 1] - g.origin_y) / g.pixel_y * cs
    return out


def crs_bounds(terrain: Terrain) -> tuple[float, float, float, float]:
    """The DEM's extent in its CRS, pixel edges included: ``(xmin, ymin, xmax, ymax)``."""
    g = require_georef(terrain, "crs_bounds")
    xs = (g.origin_x - 0.5 * g.pixel_x, g.origin_x + (terrain.nx - 0.5) * g.pixel_x)
    ys = (g.origin_y - 0.5 * g.pixel_y, g.origin_y + (terrain.ny - 0.5) * g.pixel_y)
    return min(xs), min(ys), max(xs), max(ys)


def pyproj_available() -> bool:
    """Whether pyproj (the ``[geo]`` extra) can be imported."""
    try:
        import pyproj  # noqa: F401
    except ImportError:
        return False
    return True


def _transformer(crs: str) -> Any:
    try:
        import pyproj
    except ImportError as exc:
        raise ImportError(f"WGS84 coordinates need pyproj: {GEO_INSTALL_HINT}") from exc
    try:
        src = pyproj.CRS.from_user_input(crs)
    except Exception as exc:  # noqa: BLE001 - pyproj raises its own CRSError
        raise ValueError(f"georef crs {crs!r} is not understood by pyproj: {exc}") from exc
    return pyproj.Transformer.from_crs(src, pyproj.CRS.from_epsg(4326), always_xy=True)


def to_wgs84(terrain: Terrain, xyz_world: ArrayLike) -> np.ndarray:
    """World points ``(k, 3)`` to ``(k, 3)``: longitude, latitude (degrees, WGS84), altitude.

    The altitude is ``z`` as it is (metres in the DEM's vertical datum,
    usually mean sea level); no vertical datum shift is applied.  Needs
    pyproj (``pip install 'uavpath[geo]'``; ``ImportError`` saying so
    without it) and a terrain whose CRS is known (``ValueError`` else).
    """
    g = require_georef(terrain, "WGS84 output")
    if g.crs is None:
        raise ValueError(f"WGS84 output needs the terrain's CRS, which is unknown ({g.note})")
    a = _xy(xyz_world, "xyz_world", 3)
    en = to_crs(terrain, a[:, :2])
    lon, lat = _transformer(g.crs).transform(en[:, 0], en[:, 1])
    out = np.empty((a.shape[0], 3))
    out[:, 0] = lon
    out[:, 1] = lat
    out[:, 2] = a[:, 2]
    if not np.isfinite(out).all():
        raise ValueError(f"the transform from {g.crs} to WGS84 gave non-finite coordinates")
    return out
