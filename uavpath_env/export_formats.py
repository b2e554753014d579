"""The file formats of a plan: waypoints CSV, GeoJSON, KML and a QGroundControl ``.plan``.

:mod:`uavpath_env.export` writes a plan's files (``path.json`` and
:func:`~uavpath_env.export.write_plan`); this module holds the formats it writes
besides ``path.json``, and the helpers both share (input checks, exact JSON
values, the cost detail of a path).  Every name here is also importable from
:mod:`uavpath_env.export`.

- ``waypoints.csv``: the curve samples in the local frame, the DEM's CRS
  easting/northing where the terrain is georeferenced, ground height and
  altitude above ground.
- ``path.geojson`` (RFC 7946: WGS84 longitude/latitude, a LineString with Z),
  ``mission.kml`` and ``mission.plan`` (QGroundControl): only for a
  georeferenced terrain, and they need pyproj (``pip install 'uavpath[geo]'``).

Each ``write_*`` writes its file atomically.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any
from xml.sax.saxutils import escape

import numpy as np
from numpy.typing import ArrayLike

from uavpath_env import geo
from uavpath_env.atomic import atomic_write_text
from uavpath_env.cost import CostDetail, CostModel
from uavpath_env.paths import as_control_points
from uavpath_env.scenario import Scenario

__all__ = [
    "ALTITUDE_MODES",
    "CONSTRAINTS",
    "geojson_dict",
    "kml_text",
    "qgc_plan_dict",
    "waypoints_csv",
    "write_geojson",
    "write_kml",
    "write_qgc_plan",
    "write_waypoints_csv",
    # helpers shared with uavpath_env.export
    "arc_length",
    "check_altitude",
    "check_scenario",
    "cost_detail",
    "ground_heights",
    "jsonable",
    "violation_mask",
]

#: Constraint labels of terms 1-4 (SPEC §4), as reports name them.
CONSTRAINTS = (("C1", "collision"), ("C2", "clearance"), ("C3", "curvature"), ("C4", "threat"))

#: Altitude references of the WGS84 outputs.
ALTITUDE_MODES = ("terrain", "amsl")


# ------------------------------------------------------------------------------ helpers
def check_scenario(scenario: Any) -> Scenario:
    """``scenario`` itself; ``ValueError`` unless it is a :class:`Scenario`."""
    if not isinstance(scenario, Scenario):
        raise ValueError(f"scenario must be a uavpath_env.Scenario, got {type(scenario).__name__}")
    return scenario


def check_altitude(altitude: str) -> str:
    """``altitude`` itself; ``ValueError`` unless it is one of :data:`ALTITUDE_MODES`."""
    if altitude not in ALTITUDE_MODES:
        raise ValueError(f"altitude must be one of {ALTITUDE_MODES}, got {altitude!r}")
    return altitude


def jsonable(v: Any, where: str) -> Any:
    """Plain JSON values; floats kept exactly (``repr``), non-finite refused."""
    if isinstance(v, Mapping):
        return {str(k): jsonable(x, f"{where}.{k}") for k, x in v.items()}
    if isinstance(v, np.ndarray):
        return jsonable(v.tolist(), where)
    if isinstance(v, (list, tuple)):
        return [jsonable(x, f"{where}[{i}]") for i, x in enumerate(v)]
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        f = float(v)
        if not math.isfinite(f):
            raise ValueError(f"{where} must be finite, got {f!r}")
        return f
    if v is None or isinstance(v, str):
        return v
    if isinstance(v, os.PathLike):
        return os.fspath(v)
    raise ValueError(f"{where}: {type(v).__name__} cannot be written to JSON")


def cost_detail(scenario: Scenario, points: ArrayLike) -> CostDetail:
    """``CostModel(scenario).evaluate_detailed`` of the control points ``points`` (checked)."""
    return CostModel(scenario).evaluate_detailed(as_control_points(points, "points"))


def violation_mask(detail: CostDetail) -> np.ndarray:
    """``(m, 4)`` bool: sample ``i`` violates C1..C4."""
    return np.asarray(detail.sample_terms[:, :4] > 0.0)


def ground_heights(scenario: Scenario, xyz: np.ndarray) -> np.ndarray:
    """The terrain height (metres) under each ``(x, y, z)`` row of ``xyz``."""
    return scenario.terrain.height(xyz[:, 0], xyz[:, 1])


def arc_length(S: np.ndarray) -> np.ndarray:
    """Cumulative chord length (metres) along the samples ``S``, 0 at the first."""
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(S, axis=0), axis=1))])


# ------------------------------------------------------------------------------ CSV
def waypoints_csv(
    scenario: Scenario, points: ArrayLike, *, detail: CostDetail | None = None
) -> str:
    """The text of ``waypoints.csv``: one row per curve sample.

    Columns ``index, distance`` (along the curve, m), ``x, y, z`` (world,
    m), ``easting, northing`` (DEM CRS; only for a georeferenced terrain),
    ``ground`` (DEM height, m), ``agl`` (altitude above ground, m) and
    ``violations`` (``C1``..``C4`` the sample fails, ``;``-separated).
    """
    s = check_scenario(scenario)
    d = detail if detail is not None else cost_detail(s, points)
    S = d.samples
    ground = ground_heights(s, S)
    mask = violation_mask(d)
    dist = arc_length(S)
    en = geo.to_crs(s.terrain, S[:, :2]) if s.terrain.georef is not None else None
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    head = ["index", "distance", "x", "y", "z"]
    if en is not None:
        head += ["easting", "northing"]
    w.writerow(head + ["ground", "agl", "violations"])
    for i in range(S.shape[0]):
        row = [i, repr(float(dist[i])), *(repr(float(v)) for v in S[i])]
        if en is not None:
            row += [repr(float(en[i, 0])), repr(float(en[i, 1]))]
        row += [
            repr(float(ground[i])),
            repr(float(S[i, 2] - ground[i])),
            ";".join(lab for q, (lab, _n) in enumerate(CONSTRAINTS) if mask[i, q]),
        ]
        w.writerow(row)
    return buf.getvalue()


def write_waypoints_csv(
    path: str | os.PathLike[str],
    scenario: Scenario,
    points: ArrayLike,
    *,
    detail: CostDetail | None = None,
) -> Path:
    """Write :func:`waypoints_csv` to ``path`` atomically."""
    return atomic_write_text(path, waypoints_csv(scenario, points, detail=detail))


# ------------------------------------------------------------------------------ WGS84 outputs
def _wgs84_samples(s: Scenario, S: np.ndarray, what: str) -> np.ndarray:
    geo.require_georef(s.terrain, what)
    return geo.to_wgs84(s.terrain, S)


def _circle(s: Scenario, cx: float, cy: float, r: float, k: int = 64) -> np.ndarray:
    a = np.linspace(0.0, 2.0 * np.pi, k + 1)
    a[-1] = 0.0  # closed ring: the last position equals the first exactly
    pts = np.column_stack([cx + r * np.cos(a), cy + r * np.sin(a), np.zeros(k + 1)])
    ll = geo.to_wgs84(s.terrain, pts)[:, :2]
    # RFC 7946 rings run counter-clockwise; a north-down raster mirrors them
    area = np.sum(ll[:-1, 0] * ll[1:, 1] - ll[1:, 0] * ll[:-1, 1])
    return ll if area > 0 else ll[::-1]


def geojson_dict(
    scenario: Scenario, points: ArrayLike, *, detail: CostDetail | None = None
) -> dict[str, Any]:
    """An RFC 7946 FeatureCollection of the path, its endpoints and the threats.

    The path is a LineString with Z (WGS84 longitude, latitude, altitude in the
    DEM's vertical datum), source and destination are Points and the threats'
    ground footprints Polygons.

    ``ValueError`` for a terrain in a local frame; ``ImportError`` (saying
    ``pip install 'uavpath[geo]'``) without pyproj.
    """
    s = check_scenario(scenario)
    d = detail if detail is not None else cost_detail(s, points)
    ll = _wgs84_samples(s, d.samples, "GeoJSON")
    ends = geo.to_wgs84(s.terrain, np.vstack([s.source, s.destination]))
    c = d.cost
    georef = s.terrain.georef
    assert georef is not None  # a terrain without one made _wgs84_samples raise
    props = {
        "name": s.name,
        "total": c.total,
        "feasible": c.feasible,
        "length_m": float(c.raw[4]),
        "crs_of_dem": georef.crs,
        "altitude": "metres in the DEM's vertical datum (not converted to ellipsoidal height)",
    }
    feats: list[dict[str, Any]] = [
        {
            "type": "Feature",
            "properties": props,
            "geometry": {"type": "LineString", "coordinates": ll.tolist()},
        },
        {
            "type": "Feature",
            "properties": {"name": "source"},
            "geometry": {"type": "Point", "coordinates": ends[0].tolist()},
        },
        {
            "type": "Feature",
            "properties": {"name": "destination"},
            "geometry": {"type": "Point", "coordinates": ends[1].tolist()},
        },
    ]
    for k, th in enumerate(s.threats):
        ring = _circle(s, th.centre[0], th.centre[1], th.radius)
        feats.append(
            {
                "type": "Feature",
                "properties": {
                    "name": f"threat {k}",
                    "shape": th.shape,
                    "radius_m": th.radius,
                    "centre_z": th.centre[2],
                },
                "geometry": {"type": "Polygon", "coordinates": [ring.tolist()]},
            }
        )
    return jsonable({"type": "FeatureCollection", "features": feats}, "geojson")


def write_geojson(
    path: str | os.PathLike[str],
    scenario: Scenario,
    points: ArrayLike,
    *,
    detail: CostDetail | None = None,
) -> Path:
    """Write :func:`geojson_dict` to ``path`` atomically."""
    return atomic_write_text(
        path, json.dumps(geojson_dict(scenario, points, detail=detail), allow_nan=False) + "\n"
    )


def _altitudes(s: Scenario, S: np.ndarray, altitude: str) -> np.ndarray:
    return S[:, 2] - ground_heights(s, S) if altitude == "terrain" else S[:, 2].copy()


def kml_text(
    scenario: Scenario,
    points: ArrayLike,
    *,
    altitude: str = "terrain",
    detail: CostDetail | None = None,
) -> str:
    """A KML document: the path (LineString) and the source and destination.

    ``altitude="terrain"``: heights above the DEM's ground
    (``relativeToGround``); ``"amsl"``: the world ``z`` (``absolute``, above
    mean sea level where the DEM's heights are).
    """
    s = check_scenario(scenario)
    mode = {"terrain": "relativeToGround", "amsl": "absolute"}[check_altitude(altitude)]
    d = detail if detail is not None else cost_detail(s, points)
    ll = _wgs84_samples(s, d.samples, "KML")
    alt = _altitudes(s, d.samples, altitude)
    ends = np.vstack([s.source, s.destination])
    ell = geo.to_wgs84(s.terrain, ends)
    ealt = _altitudes(s, ends, altitude)

    def coords(lonlat: np.ndarray, a: np.ndarray) -> str:
        return " ".join(
            f"{float(lo)!r},{float(la)!r},{float(z)!r}" for (lo, la), z in zip(lonlat[:, :2], a)
        )

    c = d.cost
    desc = (
        f"total {c.total!r}, {'feasible' if c.feasible else 'infeasible'}, length "
        f"{float(c.raw[4]):.1f} m; altitudes {mode}"
    )
    marks = "".join(
        f"<Placemark><name>{n}</name><Point><altitudeMode>{mode}</altitudeMode>"
        f"<coordinates>{coords(ell[k : k + 1], ealt[k : k + 1])}</coordinates></Point></Placemark>"
        for k, n in enumerate(("source", "destination"))
    )
    return (
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        '<kml xmlns="http://www.opengis.net/kml/2.2"><Document>'
        f"<name>{escape(s.name)}</name>"
        '<Style id="path"><LineStyle><color>ff0000ff</color><width>3</width></LineStyle>'
        "</Style>"
        f"<Placemark><name>{escape(s.name)} path</name>"
        f"<description>{escape(desc)}</description><styleUrl>#path</styleUrl>"
        f"<LineString><altitudeMode>{mode}</altitudeMode>"
        f"<coordinates>{coords(ll, alt)}</coordinates></LineString></Placemark>"
        f"{marks}</Document></kml>\n"
    )


def write_kml(
    path: str | os.PathLike[str],
    scenario: Scenario,
    points: ArrayLike,
    *,
    altitude: str = "terrain",
    detail: CostDetail | None = None,
) -> Path:
    """Write :func:`kml_text` to ``path`` atomically."""
    return atomic_write_text(path, kml_text(scenario, points, altitude=altitude, detail=detail))


# QGroundControl: AltitudeMode (QGroundControlQmlGlobal::AltMode) and MAV_FRAME values
_QGC_ALT_RELATIVE, _QGC_ALT_ABSOLUTE, _QGC_ALT_CALC_ABOVE_TERRAIN = 1, 2, 3
_MAV_FRAME_GLOBAL, _MAV_FRAME_GLOBAL_RELATIVE_ALT = 0, 3
_MAV_CMD_NAV_WAYPOINT, _MAV_CMD_NAV_TAKEOFF = 16, 22


def _qgc_item(
    jump_id: int,
    cmd: int,
    frame: int,
    mode: int,
    alt: float,
    amsl: float | None,
    lat: float,
    lon: float,
    p7: float,
) -> dict[str, Any]:
    """One ``SimpleItem`` of a QGroundControl mission (``doJumpId`` counts from 1)."""
    return {
        "AMSLAltAboveTerrain": amsl,
        "Altitude": alt,
        "AltitudeMode": mode,
        "autoContinue": True,
        "command": cmd,
        "doJumpId": jump_id,
        "frame": frame,
        "params": [0, 0, 0, None, lat, lon, p7],
        "type": "SimpleItem",
    }


def _qgc_items(
    s: Scenario, S: np.ndarray, ll: np.ndarray, altitude: str, takeoff_ground: float | None
) -> list[dict[str, Any]]:
    """The mission items: a takeoff (unless ``takeoff_ground`` is None), one waypoint a sample.

    ``S`` are the curve samples (world, metres), ``ll`` their WGS84 longitude,
    latitude and altitude, ``takeoff_ground`` the ground height under the source.
    """
    agl = S[:, 2] - ground_heights(s, S)
    items: list[dict[str, Any]] = []
    if takeoff_ground is not None:
        h = float(s.source[2]) - takeoff_ground
        items.append(
            _qgc_item(
                len(items) + 1,
                _MAV_CMD_NAV_TAKEOFF,
                _MAV_FRAME_GLOBAL_RELATIVE_ALT,
                _QGC_ALT_RELATIVE,
                h,
                None,
                float(ll[0, 1]),
                float(ll[0, 0]),
                h,
            )
        )
    for i in range(S.shape[0]):
        z = float(S[i, 2])
        if altitude == "amsl":
            mode, alt, amsl = _QGC_ALT_ABSOLUTE, z, None
        else:
            mode, alt, amsl = _QGC_ALT_CALC_ABOVE_TERRAIN, float(agl[i]), z
        items.append(
            _qgc_item(
                len(items) + 1,
                _MAV_CMD_NAV_WAYPOINT,
                _MAV_FRAME_GLOBAL,
                mode,
                alt,
                amsl,
                float(ll[i, 1]),
                float(ll[i, 0]),
                z,
            )
        )
    return items


def qgc_plan_dict(
    scenario: Scenario,
    points: ArrayLike,
    *,
    altitude: str = "terrain",
    takeoff: bool = True,
    cruise_speed: float = 15.0,
    hover_speed: float = 5.0,
    firmware_type: int = 12,
    vehicle_type: int = 2,
    detail: CostDetail | None = None,
) -> dict[str, Any]:
    """A QGroundControl ``.plan`` mission.

    An optional takeoff at the source, then one waypoint per curve sample.

    ``altitude="amsl"``: absolute altitudes (``MAV_FRAME_GLOBAL``);
    ``"terrain"``: QGroundControl's "calculated above terrain" mode: each
    item's ``Altitude`` is its height above the DEM's ground and the vehicle
    is sent the AMSL altitude ``AMSLAltAboveTerrain`` (this DEM's ``z``).
    The home position is the source's ground point.  ``firmware_type`` 12 is
    PX4 (3 ArduPilot), ``vehicle_type`` 2 a multicopter (1 fixed wing).
    """
    s = check_scenario(scenario)
    check_altitude(altitude)
    for name, v in (("cruise_speed", cruise_speed), ("hover_speed", hover_speed)):
        if not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
            raise ValueError(f"{name} must be a positive number, got {v!r}")
    d = detail if detail is not None else cost_detail(s, points)
    ll = _wgs84_samples(s, d.samples, "A QGroundControl plan")
    home_ground = float(s.terrain.height(s.source[0], s.source[1]))
    items = _qgc_items(s, d.samples, ll, altitude, home_ground if takeoff else None)
    home = geo.to_wgs84(s.terrain, [[s.source[0], s.source[1], home_ground]])[0]
    plan = {
        "fileType": "Plan",
        "geoFence": {"circles": [], "polygons": [], "version": 2},
        "groundStation": "QGroundControl",
        "mission": {
            "cruiseSpeed": float(cruise_speed),
            "firmwareType": int(firmware_type),
            "globalPlanAltitudeMode": (
                _QGC_ALT_ABSOLUTE if altitude == "amsl" else _QGC_ALT_CALC_ABOVE_TERRAIN
            ),
            "hoverSpeed": float(hover_speed),
            "items": items,
            "plannedHomePosition": [float(home[1]), float(home[0]), float(home[2])],
            "vehicleType": int(vehicle_type),
            "version": 2,
        },
        "rallyPoints": {"points": [], "version": 2},
        "version": 1,
    }
    return jsonable(plan, "mission.plan")


def write_qgc_plan(
    path: str | os.PathLike[str],
    scenario: Scenario,
    points: ArrayLike,
    *,
    altitude: str = "terrain",
    detail: CostDetail | None = None,
    **kw: Any,
) -> Path:
    """Write :func:`qgc_plan_dict` to ``path`` atomically."""
    plan = qgc_plan_dict(scenario, points, altitude=altitude, detail=detail, **kw)
    return atomic_write_text(path, json.dumps(plan, indent=1, allow_nan=False) + "\n")
