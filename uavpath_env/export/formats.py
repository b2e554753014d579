"""The file formats of a plan: waypoints CSV, GeoJSON, KML and a QGroundControl ``.plan``.

Each format is a small pure function of a :class:`~uavpath_env.export.track.Track`
(the path checked and georeferenced once): :func:`csv_text`,
:func:`geojson_of`, :func:`kml_of`, :func:`qgc_plan_of`.  The functions of a
scenario and control points (:func:`waypoints_csv`, :func:`geojson_dict`,
:func:`kml_text`, :func:`qgc_plan_dict` and their ``write_*``) build the
track and call them.  :mod:`uavpath_env.export.plan` writes ``path.json`` and
all the files at once (:func:`~uavpath_env.export.plan.write_plan`), from one
track; every name here is also importable from there.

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

from uavpath_env.export.track import (
    ALTITUDE_MODES,
    CONSTRAINTS,
    Track,
    arc_length,
    build_track,
    check_altitude,
    check_scenario,
    cost_detail,
    ground_heights,
    violation_mask,
)
from uavpath_env.model.atomic import atomic_write_text
from uavpath_env.model.cost import CostDetail
from uavpath_env.model.scenario import Scenario

__all__ = [
    "ALTITUDE_MODES",
    "CONSTRAINTS",
    "csv_text",
    "geojson_dict",
    "geojson_file_text",
    "geojson_of",
    "kml_of",
    "kml_text",
    "qgc_file_text",
    "qgc_plan_dict",
    "qgc_plan_of",
    "waypoints_csv",
    "write_geojson",
    "write_kml",
    "write_qgc_plan",
    "write_waypoints_csv",
    # helpers shared with uavpath_env.export.plan
    "arc_length",
    "check_altitude",
    "check_scenario",
    "cost_detail",
    "ground_heights",
    "jsonable",
    "violation_mask",
]


# ------------------------------------------------------------------------------ helpers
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


# ------------------------------------------------------------------------------ CSV
def csv_text(track: Track) -> str:
    """The text of ``waypoints.csv``: one row per curve sample of ``track``.

    Columns ``index, distance`` (along the curve, m), ``x, y, z`` (world,
    m), ``easting, northing`` (DEM CRS; only for a georeferenced terrain),
    ``ground`` (DEM height, m), ``agl`` (altitude above ground, m) and
    ``violations`` (``C1``..``C4`` the sample fails, ``;``-separated).
    """
    S, en, mask = track.samples, track.easting_northing, track.violations
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    head = ["index", "distance", "x", "y", "z"]
    if en is not None:
        head += ["easting", "northing"]
    w.writerow(head + ["ground", "agl", "violations"])
    for i in range(S.shape[0]):
        row = [i, repr(float(track.distance[i])), *(repr(float(v)) for v in S[i])]
        if en is not None:
            row += [repr(float(en[i, 0])), repr(float(en[i, 1]))]
        row += [
            repr(float(track.ground[i])),
            repr(float(track.agl[i])),
            ";".join(lab for q, (lab, _n) in enumerate(CONSTRAINTS) if mask[i, q]),
        ]
        w.writerow(row)
    return buf.getvalue()


def waypoints_csv(
    scenario: Scenario, points: ArrayLike, *, detail: CostDetail | None = None
) -> str:
    """:func:`csv_text` of the path ``points`` (``(n, 3)`` control points) over ``scenario``."""
    return csv_text(build_track(scenario, points, detail=detail))


def write_waypoints_csv(
    path: str | os.PathLike[str],
    scenario: Scenario,
    points: ArrayLike,
    *,
    detail: CostDetail | None = None,
) -> Path:
    """Write :func:`waypoints_csv` to ``path`` atomically."""
    return atomic_write_text(path, csv_text(build_track(scenario, points, detail=detail)))


# ------------------------------------------------------------------------------ WGS84 outputs
def geojson_of(track: Track) -> dict[str, Any]:
    """An RFC 7946 FeatureCollection of the track, its endpoints and the threats.

    The path is a LineString with Z (WGS84 longitude, latitude, altitude in the
    DEM's vertical datum), source and destination are Points and the threats'
    ground footprints Polygons.

    ``ValueError`` for a terrain in a local frame; ``ImportError`` (saying
    ``pip install 'uavpath[geo]'``) without pyproj.
    """
    s = track.scenario
    ll = track.require_wgs84("GeoJSON")
    ends = track.ends_wgs84
    c = track.detail.cost
    props = {
        "name": s.name,
        "total": c.total,
        "feasible": c.feasible,
        "length_m": float(c.raw[4]),
        "crs_of_dem": track.crs,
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
    for k, (th, ring) in enumerate(zip(s.threats, track.threat_rings, strict=True)):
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


def geojson_dict(
    scenario: Scenario, points: ArrayLike, *, detail: CostDetail | None = None
) -> dict[str, Any]:
    """:func:`geojson_of` the path ``points`` (``(n, 3)`` control points) over ``scenario``."""
    return geojson_of(build_track(scenario, points, detail=detail))


def write_geojson(
    path: str | os.PathLike[str],
    scenario: Scenario,
    points: ArrayLike,
    *,
    detail: CostDetail | None = None,
) -> Path:
    """Write :func:`geojson_dict` to ``path`` atomically."""
    return atomic_write_text(path, geojson_file_text(build_track(scenario, points, detail=detail)))


def kml_of(track: Track, altitude: str = "terrain") -> str:
    """A KML document: the track (LineString) and the source and destination.

    ``altitude="terrain"``: heights above the DEM's ground
    (``relativeToGround``); ``"amsl"``: the world ``z`` (``absolute``, above
    mean sea level where the DEM's heights are).
    """
    s = track.scenario
    mode = {"terrain": "relativeToGround", "amsl": "absolute"}[check_altitude(altitude)]
    ll = track.require_wgs84("KML")
    alt = track.altitudes(altitude)
    ell = track.ends_wgs84
    ealt = track.ends_altitudes(altitude)

    def coords(lonlat: np.ndarray, a: np.ndarray) -> str:
        return " ".join(
            f"{float(lo)!r},{float(la)!r},{float(z)!r}" for (lo, la), z in zip(lonlat[:, :2], a)
        )

    c = track.detail.cost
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


def kml_text(
    scenario: Scenario,
    points: ArrayLike,
    *,
    altitude: str = "terrain",
    detail: CostDetail | None = None,
) -> str:
    """:func:`kml_of` the path ``points`` (``(n, 3)`` control points) over ``scenario``."""
    check_scenario(scenario)
    check_altitude(altitude)
    return kml_of(build_track(scenario, points, detail=detail), altitude)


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


def _qgc_items(track: Track, altitude: str, takeoff: bool) -> list[dict[str, Any]]:
    """The mission items: a takeoff (if ``takeoff``), then one waypoint a sample of ``track``."""
    s, S, ll, agl = track.scenario, track.samples, track.wgs84, track.agl
    items: list[dict[str, Any]] = []
    if takeoff:
        h = float(s.source[2]) - track.home_ground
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


def _check_speeds(cruise_speed: Any, hover_speed: Any) -> None:
    for name, v in (("cruise_speed", cruise_speed), ("hover_speed", hover_speed)):
        if not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
            raise ValueError(f"{name} must be a positive number, got {v!r}")


def qgc_plan_of(
    track: Track,
    altitude: str = "terrain",
    *,
    takeoff: bool = True,
    cruise_speed: float = 15.0,
    hover_speed: float = 5.0,
    firmware_type: int = 12,
    vehicle_type: int = 2,
) -> dict[str, Any]:
    """A QGroundControl ``.plan`` mission of ``track``.

    An optional takeoff at the source, then one waypoint per curve sample.

    ``altitude="amsl"``: absolute altitudes (``MAV_FRAME_GLOBAL``);
    ``"terrain"``: QGroundControl's "calculated above terrain" mode: each
    item's ``Altitude`` is its height above the DEM's ground and the vehicle
    is sent the AMSL altitude ``AMSLAltAboveTerrain`` (this DEM's ``z``).
    The home position is the source's ground point.  ``firmware_type`` 12 is
    PX4 (3 ArduPilot), ``vehicle_type`` 2 a multicopter (1 fixed wing).
    """
    check_altitude(altitude)
    _check_speeds(cruise_speed, hover_speed)
    track.require_wgs84("A QGroundControl plan")
    items = _qgc_items(track, altitude, bool(takeoff))
    home = track.home_wgs84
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


def qgc_plan_dict(
    scenario: Scenario,
    points: ArrayLike,
    *,
    altitude: str = "terrain",
    detail: CostDetail | None = None,
    **kw: Any,
) -> dict[str, Any]:
    """:func:`qgc_plan_of` the path ``points`` (``(n, 3)`` control points) over ``scenario``.

    ``kw``: ``takeoff``, ``cruise_speed``, ``hover_speed``, ``firmware_type``, ``vehicle_type``.
    """
    check_scenario(scenario)
    check_altitude(altitude)
    _check_speeds(kw.get("cruise_speed", 15.0), kw.get("hover_speed", 5.0))
    return qgc_plan_of(build_track(scenario, points, detail=detail), altitude, **kw)


def geojson_file_text(track: Track) -> str:
    """The text of ``path.geojson`` (:func:`geojson_of`)."""
    return json.dumps(geojson_of(track), allow_nan=False) + "\n"


def qgc_file_text(track: Track, altitude: str = "terrain", **kw: Any) -> str:
    """The text of ``mission.plan`` (:func:`qgc_plan_of`)."""
    return json.dumps(qgc_plan_of(track, altitude, **kw), indent=1, allow_nan=False) + "\n"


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
    check_scenario(scenario)
    check_altitude(altitude)
    _check_speeds(kw.get("cruise_speed", 15.0), kw.get("hover_speed", 5.0))
    track = build_track(scenario, points, detail=detail)
    return atomic_write_text(path, qgc_file_text(track, altitude, **kw))
