"""Where a grid lies in its coordinate reference system: :class:`GeoRef` and the GeoTIFF keys.

A terrain read from a georeferenced file carries a :class:`GeoRef`
(``Terrain.georef``): the CRS (an ``"EPSG:n"`` code or a PROJ string, no
pyproj object), the CRS coordinates of grid node ``(0, 0)`` and the signed
CRS step per grid column and per grid row.  GeoTIFF keys are read with
tifffile's tag values (no GDAL): :func:`parse_geokeys`,
:func:`crs_from_geokeys`, :func:`georef_from_geotiff`, and
:func:`geotiff_grid_problem` (why a file's grid is not the square metric
grid of SPEC §1).  The transforms of a terrain's points are in
:mod:`uavpath_env.model.geo`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

__all__ = [
    "REPROJECT_HINT",
    "GeoRef",
    "crs_from_geokeys",
    "geotiff_grid_problem",
    "georef_from_geotiff",
    "georef_from_npz",
    "parse_geokeys",
]

# GeoKey ids (GeoTIFF 1.1, OGC 19-008r4)
_GT_MODEL_TYPE, _GT_RASTER_TYPE, _GT_CITATION = 1024, 1025, 1026
_GEOGRAPHIC_TYPE, _GEOG_CITATION, _GEOG_DATUM = 2048, 2049, 2050
_GEOG_ELLIPSOID, _GEOG_SEMI_MAJOR, _GEOG_SEMI_MINOR, _GEOG_INV_FLAT = 2056, 2057, 2058, 2059
_PROJECTED_CS_TYPE, _PCS_CITATION, _PROJECTION, _PROJ_COORD_TRANS = 3072, 3073, 3074, 3075
_PROJ_LINEAR_UNITS = 3076
_PROJ_NAT_ORIGIN_LONG, _PROJ_NAT_ORIGIN_LAT = 3080, 3081
_PROJ_FALSE_EASTING, _PROJ_FALSE_NORTHING = 3082, 3083
_PROJ_CENTER_LONG, _PROJ_SCALE_NAT_ORIGIN, _PROJ_SCALE_CENTER = 3088, 3092, 3093
_USER_DEFINED = 32767
_LINEAR_METRE = 9001
_CT_TRANSVERSE_MERCATOR = 1

#: Datums (EPSG datum code, and the code of its geographic CRS) whose UTM
#: zones have EPSG codes: name, ellipsoid for a PROJ string, and a function
#: (zone, south) -> EPSG code or None.
_UTM_FAMILIES: dict[str, tuple[tuple[int, ...], str, Any]] = {
    "WGS 84": (
        (6326, 4326),
        "WGS84",
        lambda z, s: (32700 if s else 32600) + z if 1 <= z <= 60 else None,
    ),
    "GDA94": ((6283, 4283), "GRS80", lambda z, s: 28300 + z if s and 48 <= z <= 58 else None),
    "GDA2020": ((1168, 7844), "GRS80", lambda z, s: 7800 + z if s and 46 <= z <= 59 else None),
    "NAD83": ((6269, 4269), "GRS80", lambda z, s: 26900 + z if not s and 1 <= z <= 23 else None),
    "ETRS89": ((6258, 4258), "GRS80", lambda z, s: 25800 + z if not s and 28 <= z <= 38 else None),
}


@dataclass(frozen=True)
class GeoRef:
    """Where a terrain grid lies in a coordinate reference system.

    Attributes
    ----------
    crs : str or None
        ``"EPSG:n"``, a PROJ string or WKT; ``None`` where the file's CRS
        could not be identified (``note`` says why).
    origin_x, origin_y : float
        CRS coordinates of grid node ``(0, 0)`` (the centre of pixel
        ``(0, 0)`` for an area-registered raster), CRS units.
    pixel_x, pixel_y : float
        Signed CRS step from one grid column (``pixel_x``) and one grid row
        (``pixel_y``) to the next: negative ``pixel_y`` where the rows run
        north-down, as in most GeoTIFFs.
    crs_name : str
        A human-readable name (the file's citation, or the EPSG name).
    note : str
        How the CRS was identified, or why it was not.
    """

    crs: str | None
    origin_x: float
    origin_y: float
    pixel_x: float
    pixel_y: float
    crs_name: str = ""
    note: str = ""

    def __post_init__(self) -> None:
        for f in ("origin_x", "origin_y", "pixel_x", "pixel_y"):
            try:
                v = float(getattr(self, f))
            except (TypeError, ValueError) as exc:
                raise ValueError(
                    f"georef {f} must be a finite number, got {getattr(self, f)!r}"
                ) from exc
            if not math.isfinite(v):
                raise ValueError(f"georef {f} must be a finite number, got {v!r}")
            object.__setattr__(self, f, v)
        for f in ("pixel_x", "pixel_y"):
            if getattr(self, f) == 0.0:
                raise ValueError(f"georef {f} must be non-zero")
        if self.crs is not None and (not isinstance(self.crs, str) or not self.crs.strip()):
            raise ValueError(f"georef crs must be a non-empty string or None, got {self.crs!r}")

    @property
    def north_down(self) -> bool:
        """Whether the grid rows run from north to south (``pixel_y < 0``)."""
        return self.pixel_y < 0.0

    def to_dict(self) -> dict[str, Any]:
        """A plain mapping (for ``path.json``)."""
        return {
            "crs": self.crs,
            "crs_name": self.crs_name,
            "origin": [self.origin_x, self.origin_y],
            "pixel_size": [self.pixel_x, self.pixel_y],
            "note": self.note,
        }


# ------------------------------------------------------------------------------ GeoTIFF keys
def parse_geokeys(
    directory: Sequence[int],
    doubles: Sequence[float] | None = None,
    ascii_params: str | bytes | None = None,
) -> dict[int, Any]:
    """Decode a ``GeoKeyDirectoryTag`` into ``{key id: value}``.

    Values stored in the tag itself are ints, those in ``GeoDoubleParamsTag``
    floats (a tuple where the key has several), those in
    ``GeoAsciiParamsTag`` strings (without the ``|`` terminator).
    """
    d = [int(v) for v in directory]
    if len(d) < 4:
        raise ValueError(f"GeoKeyDirectoryTag is too short ({len(d)} values)")
    n = d[3]
    if len(d) < 4 + 4 * n:
        raise ValueError(f"GeoKeyDirectoryTag says {n} keys but holds {(len(d) - 4) // 4}")
    dbl = [float(v) for v in (doubles or ())]
    if isinstance(ascii_params, bytes):
        ascii_params = ascii_params.decode("latin-1")
    asc = ascii_params or ""
    keys: dict[int, Any] = {}
    for k in range(n):
        key, loc, count, off = d[4 + 4 * k : 8 + 4 * k]
        if loc == 0:
            keys[key] = off
        elif loc == 34736:
            vals = dbl[off : off + count]
            if len(vals) == count:
                keys[key] = vals[0] if count == 1 else tuple(vals)
        elif loc == 34737:
            keys[key] = asc[off : off + count].rstrip("|").rstrip("\x00")
    return keys


def _datum_family(keys: Mapping[int, Any]) -> str | None:
    codes = {keys.get(_GEOG_DATUM), keys.get(_GEOGRAPHIC_TYPE)}
    for name, (family_codes, _ellps, _code) in _UTM_FAMILIES.items():
        if codes & set(family_codes):
            return name
    return None


def _utm_zone(keys: Mapping[int, Any]) -> tuple[int, bool] | None:
    """The UTM ``(zone, south)`` of the GeoKeys, or ``None``.

    Read from ``ProjectionGeoKey`` (16001–16060 north, 16101–16160 south) or from
    transverse-Mercator parameters that are a UTM zone's.
    """
    proj = keys.get(_PROJECTION)
    if isinstance(proj, int):
        if 16001 <= proj <= 16060:
            return proj - 16000, False
        if 16101 <= proj <= 16160:
            return proj - 16100, True
    if keys.get(_PROJ_COORD_TRANS) == _CT_TRANSVERSE_MERCATOR:
        lon0 = keys.get(_PROJ_NAT_ORIGIN_LONG, keys.get(_PROJ_CENTER_LONG))
        lat0 = keys.get(_PROJ_NAT_ORIGIN_LAT, 0.0)
        k0 = keys.get(_PROJ_SCALE_NAT_ORIGIN, keys.get(_PROJ_SCALE_CENTER))
        fe, fn = keys.get(_PROJ_FALSE_EASTING), keys.get(_PROJ_FALSE_NORTHING, 0.0)
        if k0 is None or fe is None or not isinstance(lon0, float):
            return None
        zone = (lon0 + 183.0) / 6.0
        if (
            abs(zone - round(zone)) < 1e-9
            and 1 <= round(zone) <= 60
            and abs(lat0) < 1e-12
            and abs(k0 - 0.9996) < 1e-12
            and abs(fe - 500000.0) < 1e-6
            and (abs(fn) < 1e-6 or abs(fn - 10000000.0) < 1e-6)
        ):
            return int(round(zone)), fn > 1.0
    return None


def _ellipsoid_proj(keys: Mapping[int, Any], family: str | None) -> str | None:
    a, rf, b = keys.get(_GEOG_SEMI_MAJOR), keys.get(_GEOG_INV_FLAT), keys.get(_GEOG_SEMI_MINOR)
    if isinstance(a, float) and isinstance(rf, float) and rf > 0:
        return f"+a={a!r} +rf={rf!r}"
    if isinstance(a, float) and isinstance(b, float):
        return f"+a={a!r} +b={b!r}"
    if family is not None:
        return f"+ellps={_UTM_FAMILIES[family][1]}"
    return None


def crs_from_geokeys(keys: Mapping[int, Any]) -> tuple[str | None, str, str]:
    """The CRS that decoded GeoKeys describe: ``(crs, name, note)``.

    ``crs`` is ``"EPSG:n"`` where the file names an EPSG code, or where a
    user-defined projected CRS is a UTM zone of WGS 84, GDA94, GDA2020, NAD83
    or ETRS89 (for those, the CRS with that EPSG code); else a PROJ string
    for a UTM zone or transverse Mercator on a known ellipsoid; else ``None``
    (``note`` says why).
    """
    model = keys.get(_GT_MODEL_TYPE)
    name = str(keys.get(_GT_CITATION) or keys.get(_PCS_CITATION) or keys.get(_GEOG_CITATION) or "")
    units = keys.get(_PROJ_LINEAR_UNITS, _LINEAR_METRE)
    if model == 2:  # geographic
        code = keys.get(_GEOGRAPHIC_TYPE)
        if isinstance(code, int) and 0 < code < _USER_DEFINED:
            return f"EPSG:{code}", name, f"GeographicTypeGeoKey {code}"
        family = _datum_family(keys)
        if family == "WGS 84":
            return "EPSG:4326", name, "user-defined geographic CRS on the WGS 84 datum"
        return None, name, "user-defined geographic CRS that is not recognised"
    if model != 1:
        return (
            None,
            name,
            (
                f"GTModelTypeGeoKey {model!r} is not a projected or geographic CRS"
                if model is not None
                else "no GTModelTypeGeoKey"
            ),
        )
    code = keys.get(_PROJECTED_CS_TYPE)
    if isinstance(code, int) and 0 < code < _USER_DEFINED:
        return f"EPSG:{code}", name, f"ProjectedCSTypeGeoKey {code}"
    family = _datum_family(keys)
    zone = _utm_zone(keys)
    if zone is not None and units == _LINEAR_METRE:
        z, south = zone
        if family is not None:
            epsg = _UTM_FAMILIES[family][2](z, south)
            if epsg is not None:
                return (
                    f"EPSG:{epsg}",
                    name or f"{family} / UTM zone {z}{'S' if south else 'N'}",
                    f"user-defined projected CRS: {family} datum with the UTM zone {z} "
                    f"{'south' if south else 'north'} projection, the same as EPSG:{epsg}",
                )
        ellps = _ellipsoid_proj(keys, family)
        if ellps is not None:
            towgs = " +towgs84=0,0,0" if family is not None else ""
            return (
                f"+proj=utm +zone={z}{' +south' if south else ''} {ellps}{towgs} +units=m +no_defs",
                name,
                f"user-defined projected CRS: UTM zone {z} "
                f"{'south' if south else 'north'} as a PROJ string",
            )
    if keys.get(_PROJ_COORD_TRANS) == _CT_TRANSVERSE_MERCATOR and units == _LINEAR_METRE:
        lon0 = keys.get(_PROJ_NAT_ORIGIN_LONG, keys.get(_PROJ_CENTER_LONG))
        lat0 = keys.get(_PROJ_NAT_ORIGIN_LAT, 0.0)
        k0 = keys.get(_PROJ_SCALE_NAT_ORIGIN, keys.get(_PROJ_SCALE_CENTER, 1.0))
        fe = keys.get(_PROJ_FALSE_EASTING, 0.0)
        fn = keys.get(_PROJ_FALSE_NORTHING, 0.0)
        ellps = _ellipsoid_proj(keys, family)
        if isinstance(lon0, float) and ellps is not None:
            towgs = " +towgs84=0,0,0" if family is not None else ""
            return (
                f"+proj=tmerc +lat_0={lat0!r} +lon_0={lon0!r} +k={k0!r} +x_0={fe!r} "
                f"+y_0={fn!r} {ellps}{towgs} +units=m +no_defs",
                name,
                "user-defined transverse Mercator as a PROJ string",
            )
    return (
        None,
        name,
        (
            "user-defined projected CRS that is not recognised (only UTM zones "
            "and transverse Mercator in metres are built from the keys)"
        ),
    )


def georef_from_geotiff(tags: Mapping[str, Any]) -> GeoRef | None:
    """A :class:`GeoRef` from a GeoTIFF page's tags (by tifffile tag name), or ``None``.

    Needs ``ModelTiepointTag`` with ``ModelPixelScaleTag``, or a
    ``ModelTransformationTag`` without rotation; ``None`` without them (or
    with a rotated grid).  Area-registered pixels (``RasterPixelIsArea``, the
    default) put node ``(0, 0)`` at the centre of pixel ``(0, 0)``: half a
    pixel in from the tie point's corner.
    """
    keys: dict[int, Any] = {}
    if tags.get("GeoKeyDirectoryTag") is not None:
        keys = parse_geokeys(
            tags["GeoKeyDirectoryTag"],
            tags.get("GeoDoubleParamsTag"),
            tags.get("GeoAsciiParamsTag"),
        )
    area = keys.get(_GT_RASTER_TYPE, 1) != 2
    half = 0.5 if area else 0.0
    tie, scale = tags.get("ModelTiepointTag"), tags.get("ModelPixelScaleTag")
    trans = tags.get("ModelTransformationTag")
    if tie is not None and scale is not None and len(tie) >= 6 and len(scale) >= 2:
        i0, j0, x0, y0 = float(tie[0]), float(tie[1]), float(tie[3]), float(tie[4])
        sx, sy = float(scale[0]), float(scale[1])
        if sx <= 0.0 or sy == 0.0:
            return None
        px, py = sx, -sy
        ox, oy = x0 + (half - i0) * px, y0 + (half - j0) * py
    elif trans is not None and len(trans) >= 8:
        m = [float(v) for v in trans]
        if m[1] != 0.0 or m[4] != 0.0 or m[0] == 0.0 or m[5] == 0.0:
            return None  # rotated or sheared grids are not represented
        px, py = m[0], m[5]
        ox, oy = m[3] + half * px, m[7] + half * py
    else:
        return None
    crs, name, note = crs_from_geokeys(keys) if keys else (None, "", "no GeoKeyDirectoryTag")
    if crs is None:
        note = f"CRS unknown: {note}"
    return GeoRef(
        crs=crs, origin_x=ox, origin_y=oy, pixel_x=px, pixel_y=py, crs_name=name, note=note
    )


#: How to turn a geographic or non-square DEM into the square metric grid of SPEC §1.
REPROJECT_HINT = (
    "reproject it to a square grid in metres first, e.g. with GDAL: "
    "gdalwarp -t_srs EPSG:<the UTM zone's code> -tr <metres> <metres> -r bilinear in.tif out.tif"
)


def geotiff_grid_problem(tags: Mapping[str, Any]) -> str | None:
    """Why a GeoTIFF's grid is not a square grid in metres (SPEC §1), or ``None``.

    A geographic CRS (``GTModelTypeGeoKey`` 2: degrees), a projected CRS whose
    linear unit is not the metre, pixels whose two steps differ, or a rotated
    or sheared ``ModelTransformationTag``.  A file without GeoKeys or pixel
    scale says nothing of its units and passes (its ``cell_size`` then comes
    from the scenario, default 1 m).
    """
    keys: dict[int, Any] = {}
    if tags.get("GeoKeyDirectoryTag") is not None:
        keys = parse_geokeys(
            tags["GeoKeyDirectoryTag"],
            tags.get("GeoDoubleParamsTag"),
            tags.get("GeoAsciiParamsTag"),
        )
    model = keys.get(_GT_MODEL_TYPE)
    if model == 2:
        code = keys.get(_GEOGRAPHIC_TYPE)
        crs = f" (EPSG:{code})" if isinstance(code, int) and 0 < code < _USER_DEFINED else ""
        return f"its grid is geographic{crs}: cells in degrees, not metres"
    units = keys.get(_PROJ_LINEAR_UNITS)
    if model == 1 and units is not None and units != _LINEAR_METRE:
        return f"its projected CRS has linear unit code {units}, not the metre (9001)"
    scale = tags.get("ModelPixelScaleTag")
    if scale is not None and len(scale) >= 2:
        sx, sy = abs(float(scale[0])), abs(float(scale[1]))
        if not math.isclose(sx, sy, rel_tol=1e-6):
            return f"its cells are not square ({sx:g} x {sy:g} CRS units)"
    trans = tags.get("ModelTransformationTag")
    if scale is None and trans is not None and len(trans) >= 8:
        m = [float(v) for v in trans]
        if m[1] != 0.0 or m[4] != 0.0:
            return "its grid is rotated or sheared (ModelTransformationTag)"
        if not math.isclose(abs(m[0]), abs(m[5]), rel_tol=1e-6):
            return f"its cells are not square ({abs(m[0]):g} x {abs(m[5]):g} CRS units)"
    return None


def georef_from_npz(
    origin: ArrayLike, crs: Any, cell_size: float, pixel_size: ArrayLike | None = None
) -> GeoRef:
    """A :class:`GeoRef` from an ``.npz`` terrain's stored fields.

    ``origin`` holds the CRS coordinates of node (0, 0) (2 floats), ``crs`` is a
    string (may be empty) and the optional ``pixel_size`` 2 signed floats
    (default ``cell_size`` both ways, rows running north).
    """
    o = np.asarray(origin, dtype=np.float64).reshape(-1)
    if o.shape != (2,) or not np.isfinite(o).all():
        raise ValueError(
            f"origin must be 2 finite numbers (x, y of node (0, 0)), got "
            f"{np.asarray(origin).tolist()!r}"
        )
    if pixel_size is None:
        p = np.array([cell_size, cell_size], dtype=np.float64)
    else:
        p = np.asarray(pixel_size, dtype=np.float64).reshape(-1)
        if p.shape != (2,) or not np.isfinite(p).all() or (p == 0).any():
            raise ValueError(
                f"pixel_size must be 2 finite non-zero numbers, got "
                f"{np.asarray(pixel_size).tolist()!r}"
            )
    c = None
    if crs is not None:
        c = str(np.asarray(crs).item() if isinstance(crs, np.ndarray) else crs).strip() or None
    return GeoRef(
        crs=c,
        origin_x=float(o[0]),
        origin_y=float(o[1]),
        pixel_x=float(p[0]),
        pixel_y=float(p[1]),
        crs_name=c or "",
        note="from the .npz file" if c else "CRS unknown: the .npz file has no crs",
    )


# ------------------------------------------------------------------------------ transforms
