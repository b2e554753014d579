"""Getting a planned path out: path.json, waypoints.csv, GeoJSON, KML, a QGroundControl plan.

- ``path.json`` holds everything needed to check or reopen a plan: the control
  points, the curve samples, every cost field (``Cost.as_dict()``), each
  sample's clearance, ground height and C1–C4 violations, the scenario
  (``Scenario.to_dict``), the georeferencing and package versions.  Floats
  are written with ``repr`` precision, so :func:`read_path_json` gives back
  the same numbers and ``CostModel(scenario).evaluate(points).total`` equals
  the stored total to the last bit.
- ``waypoints.csv``: the curve samples in the local frame, the DEM's CRS
  easting/northing where the terrain is georeferenced, ground height and
  altitude above ground.
- ``path.geojson`` (RFC 7946: WGS84 longitude/latitude, a LineString with Z),
  ``mission.kml`` and ``mission.plan`` (QGroundControl): only for a
  georeferenced terrain, and they need pyproj (``pip install 'uavpath[geo]'``).

Altitudes in WGS84 outputs are the world ``z`` (metres in the DEM's vertical
datum, usually mean sea level) for ``altitude="amsl"``, or the height above
the DEM's ground for ``altitude="terrain"``.  Every file is written
atomically.  The waypoints are the curve samples (the path that is flown),
not the B-spline control points (which the curve does not pass through).
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import platform
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any
from xml.sax.saxutils import escape

import numpy as np
from numpy.typing import ArrayLike

from uavpath_env import geo
from uavpath_env.atomic import atomic_write_text, prepare_output_dir
from uavpath_env.cost import CostDetail, CostModel
from uavpath_env.paths import as_control_points
from uavpath_env.scenario import Scenario

__all__ = [
    "ALTITUDE_MODES",
    "CONSTRAINTS",
    "FORMAT",
    "PlanFiles",
    "describe_violations",
    "geojson_dict",
    "kml_text",
    "path_record",
    "qgc_plan_dict",
    "read_path_json",
    "waypoints_csv",
    "write_geojson",
    "write_kml",
    "write_path_json",
    "write_plan",
    "write_qgc_plan",
    "write_waypoints_csv",
]

#: ``format`` field of ``path.json``.
FORMAT = "uavpath-path"
FORMAT_VERSION = 1

#: Constraint labels of terms 1-4 (SPEC §4), as reports name them.
CONSTRAINTS = (("C1", "collision"), ("C2", "clearance"), ("C3", "curvature"), ("C4", "threat"))

#: Altitude references of the WGS84 outputs.
ALTITUDE_MODES = ("terrain", "amsl")

#: File names :func:`write_plan` uses.
FILE_NAMES = {
    "json": "path.json",
    "csv": "waypoints.csv",
    "geojson": "path.geojson",
    "kml": "mission.kml",
    "qgc": "mission.plan",
}


@dataclass
class PlanFiles:
    """What :func:`write_plan` wrote.

    Attributes
    ----------
    written : dict
        Format key (``"json"``, ``"csv"``, ``"geojson"``, ``"kml"``, ``"qgc"``)
        to the file written.
    skipped : dict
        Format key to the reason it was not written (a local-frame terrain,
        pyproj missing), for a command line to print.
    detail : CostDetail
        The evaluation the files describe.
    """

    written: dict[str, Path] = field(default_factory=dict)
    skipped: dict[str, str] = field(default_factory=dict)
    detail: CostDetail | None = None


# ------------------------------------------------------------------------------ helpers
def _check_scenario(scenario: Any) -> Scenario:
    if not isinstance(scenario, Scenario):
        raise ValueError(f"scenario must be a uavpath_env.Scenario, got {type(scenario).__name__}")
    return scenario


def _check_altitude(altitude: str) -> str:
    if altitude not in ALTITUDE_MODES:
        raise ValueError(f"altitude must be one of {ALTITUDE_MODES}, got {altitude!r}")
    return altitude


def _jsonable(v: Any, where: str) -> Any:
    """Plain JSON values; floats kept exactly (``repr``), non-finite refused."""
    if isinstance(v, Mapping):
        return {str(k): _jsonable(x, f"{where}.{k}") for k, x in v.items()}
    if isinstance(v, np.ndarray):
        return _jsonable(v.tolist(), where)
    if isinstance(v, (list, tuple)):
        return [_jsonable(x, f"{where}[{i}]") for i, x in enumerate(v)]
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


def _versions() -> dict[str, str]:
    from importlib import metadata

    out = {"python": platform.python_version()}
    for pkg in ("uavpath", "numpy", "scipy", "numba", "tifffile", "pyproj", "plotly"):
        try:
            out[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            continue
    return out


def _detail(scenario: Scenario, points: ArrayLike) -> CostDetail:
    return CostModel(scenario).evaluate_detailed(as_control_points(points, "points"))


def _violation_mask(detail: CostDetail) -> np.ndarray:
    """``(m, 4)`` bool: sample ``i`` violates C1..C4."""
    return np.asarray(detail.sample_terms[:, :4] > 0.0)


def _ranges(idx: np.ndarray) -> list[list[int]]:
    out: list[list[int]] = []
    for i in idx.tolist():
        if out and i == out[-1][1] + 1:
            out[-1][1] = i
        else:
            out.append([i, i])
    return out


def describe_violations(detail: CostDetail) -> list[dict[str, Any]]:
    """Which constraints fail where: one entry per failing constraint.

    Each entry: ``constraint`` (``"C1"``..``"C4"``), ``name``, ``samples``
    (indices), ``ranges`` (runs of consecutive samples, ``[first, last]``)
    and ``text``, a one-line description (with the world x, y of each run).
    An empty list for a path that violates nothing.
    """
    mask = _violation_mask(detail)
    S = detail.samples
    out = []
    for q, (label, name) in enumerate(CONSTRAINTS):
        idx = np.flatnonzero(mask[:, q])
        if idx.size == 0:
            continue
        rng = _ranges(idx)
        where = ", ".join(
            (
                f"sample {a} (x {S[a, 0]:.0f}, y {S[a, 1]:.0f} m)"
                if a == b
                else (
                    f"samples {a}-{b} (x {S[a, 0]:.0f}..{S[b, 0]:.0f}, "
                    f"y {S[a, 1]:.0f}..{S[b, 1]:.0f} m)"
                )
            )
            for a, b in rng
        )
        out.append(
            {
                "constraint": label,
                "name": name,
                "samples": idx.tolist(),
                "ranges": rng,
                "text": f"{label} {name}: {where}",
            }
        )
    return out


def _scenario_dict(scenario: Scenario, out_dir: Path) -> tuple[dict[str, Any] | None, str]:
    try:
        return scenario.to_dict(base_dir=out_dir), ""
    except ValueError as exc:
        return None, (
            f"the scenario cannot be described ({exc}); read_path_json needs "
            "scenario= to evaluate this path"
        )


def _ground(scenario: Scenario, xyz: np.ndarray) -> np.ndarray:
    return scenario.terrain.height(xyz[:, 0], xyz[:, 1])


def _arc_length(S: np.ndarray) -> np.ndarray:
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(S, axis=0), axis=1))])


# ------------------------------------------------------------------------------ path.json
def _check_meta(agent: Any, seed: Any, budget: Any, extra: Any) -> None:
    if agent is not None and not isinstance(agent, str):
        raise ValueError(f"agent must be a string, got {agent!r}")
    for name, v in (("seed", seed), ("budget", budget)):
        if v is not None and (not isinstance(v, (int, np.integer)) or isinstance(v, bool)):
            raise ValueError(f"{name} must be an integer, got {v!r}")
    if extra is not None and not isinstance(extra, Mapping):
        raise ValueError(f"extra must be a mapping, got {type(extra).__name__}")


def path_record(
    scenario: Scenario,
    points: ArrayLike,
    *,
    out_dir: str | os.PathLike[str] = ".",
    cost: Any = None,
    agent: str | None = None,
    seed: int | None = None,
    budget: int | None = None,
    extra: Mapping[str, Any] | None = None,
    detail: CostDetail | None = None,
) -> dict[str, Any]:
    """The mapping that ``path.json`` holds (see :func:`write_path_json`)."""
    s = _check_scenario(scenario)
    P = as_control_points(points, "points")
    _check_meta(agent, seed, budget, extra)
    d = detail if detail is not None else _detail(s, P)
    samples = d.samples  # the curve samples (paths.curve) that the cost measured
    mask = _violation_mask(d)
    scen, note = _scenario_dict(s, Path(out_dir))
    rec: dict[str, Any] = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "scenario_name": s.name,
        "agent": agent,
        "seed": None if seed is None else int(seed),
        "budget": None if budget is None else int(budget),
        "cost": d.cost.as_dict(),
        "violations": [{k: v for k, v in e.items()} for e in describe_violations(d)],
        "control_points": P.tolist(),
        "samples": samples.tolist(),
        "clearance": d.clearance.tolist(),
        "ground": _ground(s, samples).tolist(),
        "sample_violations": {
            label: mask[:, q].tolist() for q, (label, _n) in enumerate(CONSTRAINTS)
        },
        "scenario": scen,
        "scenario_base_dir": str(Path(out_dir).resolve()),
        "georef": None if s.terrain.georef is None else s.terrain.georef.to_dict(),
        "versions": _versions(),
    }
    if note:
        rec["scenario_note"] = note
    if cost is not None:
        given = cost.as_dict() if hasattr(cost, "as_dict") else dict(cost)
        if given.get("total") != rec["cost"]["total"]:
            rec["planner_cost"] = given
            rec["planner_cost_note"] = (
                "the planner reported another cost (for example a "
                "population-normalized one); 'cost' is CostModel's"
            )
    if extra:
        rec["extra"] = dict(extra)
    return _jsonable(rec, "path.json")


def write_path_json(
    path: str | os.PathLike[str], scenario: Scenario, points: ArrayLike, **kw: Any
) -> Path:
    """Write ``path.json`` (atomically); keywords as :func:`path_record`."""
    p = Path(path)
    rec = path_record(scenario, points, out_dir=p.parent, **kw)
    return atomic_write_text(p, json.dumps(rec, indent=1, allow_nan=False) + "\n")


def read_path_json(
    path: str | os.PathLike[str], *, scenario: Scenario | None = None
) -> tuple[Scenario | None, np.ndarray, dict[str, Any]]:
    """Read ``path.json``: ``(scenario or None, control points (n, 3), stored cost)``.

    The scenario is rebuilt from the file (its terrain file relative to the
    ``path.json`` folder, or to the folder it was written in); ``None`` where
    the file holds none.  A ``scenario`` argument is returned as it is
    instead.  ``ValueError`` naming the field for a missing, unreadable or
    malformed file.
    """
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"path file not found: {p}")
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError(f"path file {p} is not valid JSON: {exc}") from exc
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise ValueError(f"path file {p}: format must be {FORMAT!r} (not a uavpath path.json)")
    if "control_points" not in data:
        raise ValueError(f"path file {p}: control_points is missing")
    P = as_control_points(data["control_points"], f"path file {p}: control_points")
    cost = data.get("cost")
    if not isinstance(cost, dict) or not isinstance(cost.get("total"), (int, float)):
        raise ValueError(f"path file {p}: cost must be a mapping with a numeric total")
    if scenario is not None:
        return _check_scenario(scenario), P, cost
    spec = data.get("scenario")
    if spec is None:
        return None, P, cost
    if not isinstance(spec, dict):
        raise ValueError(f"path file {p}: scenario must be a mapping")
    bases = [p.parent]
    if isinstance(data.get("scenario_base_dir"), str):
        bases.append(Path(data["scenario_base_dir"]))
    base = bases[0]
    tf = spec.get("terrain", {}).get("file") if isinstance(spec.get("terrain"), dict) else None
    if tf is not None and not Path(tf).is_absolute():
        base = next((b for b in bases if (b / tf).is_file()), bases[0])
    try:
        s = Scenario.from_dict(spec, base_dir=base, where=f"path file {p}: scenario")
    except ValueError as exc:
        msg = str(exc)
        raise ValueError(msg if str(p) in msg else f"path file {p}: scenario: {msg}") from exc
    return s, P, cost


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
    s = _check_scenario(scenario)
    d = detail if detail is not None else _detail(s, points)
    S = d.samples
    ground = _ground(s, S)
    mask = _violation_mask(d)
    dist = _arc_length(S)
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
    s = _check_scenario(scenario)
    d = detail if detail is not None else _detail(s, points)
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
    return _jsonable({"type": "FeatureCollection", "features": feats}, "geojson")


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
    return S[:, 2] - _ground(s, S) if altitude == "terrain" else S[:, 2].copy()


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
    s = _check_scenario(scenario)
    mode = {"terrain": "relativeToGround", "amsl": "absolute"}[_check_altitude(altitude)]
    d = detail if detail is not None else _detail(s, points)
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
    s = _check_scenario(scenario)
    _check_altitude(altitude)
    for name, v in (("cruise_speed", cruise_speed), ("hover_speed", hover_speed)):
        if not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
            raise ValueError(f"{name} must be a positive number, got {v!r}")
    d = detail if detail is not None else _detail(s, points)
    S = d.samples
    ll = _wgs84_samples(s, S, "A QGroundControl plan")
    agl = S[:, 2] - _ground(s, S)
    home_ground = float(s.terrain.height(s.source[0], s.source[1]))
    items: list[dict[str, Any]] = []

    def item(
        cmd: int,
        frame: int,
        mode: int,
        alt: float,
        amsl: float | None,
        lat: float,
        lon: float,
        p7: float,
    ) -> None:
        items.append(
            {
                "AMSLAltAboveTerrain": amsl,
                "Altitude": alt,
                "AltitudeMode": mode,
                "autoContinue": True,
                "command": cmd,
                "doJumpId": len(items) + 1,
                "frame": frame,
                "params": [0, 0, 0, None, lat, lon, p7],
                "type": "SimpleItem",
            }
        )

    if takeoff:
        h = float(s.source[2]) - home_ground
        item(
            _MAV_CMD_NAV_TAKEOFF,
            _MAV_FRAME_GLOBAL_RELATIVE_ALT,
            _QGC_ALT_RELATIVE,
            h,
            None,
            float(ll[0, 1]),
            float(ll[0, 0]),
            h,
        )
    for i in range(S.shape[0]):
        z = float(S[i, 2])
        if altitude == "amsl":
            item(
                _MAV_CMD_NAV_WAYPOINT,
                _MAV_FRAME_GLOBAL,
                _QGC_ALT_ABSOLUTE,
                z,
                None,
                float(ll[i, 1]),
                float(ll[i, 0]),
                z,
            )
        else:
            item(
                _MAV_CMD_NAV_WAYPOINT,
                _MAV_FRAME_GLOBAL,
                _QGC_ALT_CALC_ABOVE_TERRAIN,
                float(agl[i]),
                z,
                float(ll[i, 1]),
                float(ll[i, 0]),
                z,
            )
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
    return _jsonable(plan, "mission.plan")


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


# ------------------------------------------------------------------------------ all at once
def write_plan(
    out_dir: str | os.PathLike[str],
    scenario: Scenario,
    points: ArrayLike,
    *,
    cost: Any = None,
    agent: str | None = None,
    seed: int | None = None,
    budget: int | None = None,
    extra: Mapping[str, Any] | None = None,
    altitude: str = "terrain",
    formats: tuple[str, ...] = ("json", "csv", "geojson", "kml", "qgc"),
) -> PlanFiles:
    """Write a plan's files into ``out_dir`` (created).

    ``path.json`` and ``waypoints.csv``, and for a georeferenced terrain with
    pyproj installed ``path.geojson``, ``mission.kml`` and ``mission.plan``.

    Formats that cannot be written are listed in :attr:`PlanFiles.skipped`
    with the reason (a local frame, pyproj missing).  ``ValueError`` naming
    the field for invalid input (``out``, ``points``, ``altitude``,
    ``formats``, ...), before anything is written.
    """
    s = _check_scenario(scenario)
    _check_altitude(altitude)
    bad = [f for f in formats if f not in FILE_NAMES]
    if bad:
        raise ValueError(f"formats: unknown {bad}; valid: {list(FILE_NAMES)}")
    P = as_control_points(points, "points")
    _check_meta(agent, seed, budget, extra)
    out = prepare_output_dir(out_dir, "out")
    d = _detail(s, P)
    rec = path_record(
        s, P, out_dir=out, cost=cost, agent=agent, seed=seed, budget=budget, extra=extra, detail=d
    )
    res = PlanFiles(detail=d)
    if "json" in formats:
        res.written["json"] = atomic_write_text(
            out / FILE_NAMES["json"], json.dumps(rec, indent=1, allow_nan=False) + "\n"
        )
    if "csv" in formats:
        res.written["csv"] = write_waypoints_csv(out / FILE_NAMES["csv"], s, P, detail=d)
    wgs = [f for f in ("geojson", "kml", "qgc") if f in formats]
    reason = ""
    g = s.terrain.georef
    if g is None:
        reason = (
            "the terrain is in a local frame (no GeoTIFF georeferencing or .npz "
            "origin), so there are no WGS84 coordinates"
        )
    elif g.crs is None:
        reason = f"the terrain's CRS is unknown ({g.note}), so there are no WGS84 coordinates"
    elif not geo.pyproj_available():
        reason = f"WGS84 coordinates need pyproj: {geo.GEO_INSTALL_HINT}"
    for f in wgs:
        if reason:
            res.skipped[f] = reason
            continue
        target = out / FILE_NAMES[f]
        if f == "geojson":
            res.written[f] = write_geojson(target, s, P, detail=d)
        elif f == "kml":
            res.written[f] = write_kml(target, s, P, altitude=altitude, detail=d)
        else:
            res.written[f] = write_qgc_plan(target, s, P, altitude=altitude, detail=d)
    return res
