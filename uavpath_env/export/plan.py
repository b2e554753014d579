"""Getting a planned path out: path.json, waypoints.csv, GeoJSON, KML, a QGroundControl plan.

- ``path.json`` holds everything needed to check or reopen a plan: the control
  points, the curve's constraint samples (SPEC §4: at most the scenario's
  ``resolution`` apart along the curve in ``feasibility_first``; the model
  samples in ``weighted``) with their parameters ``u`` and the rows of the
  model samples, every cost field (``Cost.as_dict()``), each sample's
  clearance, ground height and C1–C4 violations, the flown-check certificate
  (``flown_check``: ``FlownCheck.to_dict()``), the scenario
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

This module holds ``path.json`` (:func:`path_record`, :func:`read_path_json`)
and :func:`write_plan`, which builds one :class:`~uavpath_env.export.track.Track`
(the path checked, evaluated, certified and georeferenced once) and writes
every format from it; the other formats are in :mod:`uavpath_env.export.formats`
and importable from here too.

Altitudes in WGS84 outputs are the world ``z`` (metres in the DEM's vertical
datum, usually mean sea level) for ``altitude="amsl"``, or the height above
the DEM's ground for ``altitude="terrain"``.  Every file is written
atomically.  The waypoints are the curve's constraint samples (the path that
is flown, at most ``resolution`` apart along it), not the B-spline control
points (which the curve does not pass through).  A straight leg between two
of them strays from the curve by at most half of that spacing; the
certificate covers the curve, not the legs.
"""

from __future__ import annotations

import json
import os
import platform
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from uavpath_env.export.formats import (
    ALTITUDE_MODES,
    CONSTRAINTS,
    check_altitude,
    check_scenario,
    csv_text,
    geojson_dict,
    geojson_file_text,
    jsonable,
    kml_of,
    kml_text,
    qgc_file_text,
    qgc_plan_dict,
    waypoints_csv,
    write_geojson,
    write_kml,
    write_qgc_plan,
    write_waypoints_csv,
)
from uavpath_env.export.track import Track, build_track, violation_mask
from uavpath_env.model.atomic import atomic_write_text, prepare_output_dir
from uavpath_env.model.certificate import FlownCheck
from uavpath_env.model.cost import CostDetail
from uavpath_env.model.paths import as_control_points
from uavpath_env.model.scenario import Scenario
from uavpath_env.model.validation import check_int

__all__ = [
    "ALTITUDE_MODES",
    "CONSTRAINTS",
    "FORMAT",
    "PlanFiles",
    "describe_violations",
    "geojson_dict",
    "kml_text",
    "path_record",
    "track_record",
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
#: 2: samples are the constraint samples; ``u``, ``model_index`` and ``flown_check`` added.
FORMAT_VERSION = 2

#: The formats in WGS84 (they need a georeferenced terrain and pyproj).
WGS84_FORMATS = ("geojson", "kml", "qgc")
#: File names :func:`write_plan` uses, in the order it writes them.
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
    flown : FlownCheck
        The path's flown-check certificate (SPEC §4).
    """

    written: dict[str, Path] = field(default_factory=dict)
    skipped: dict[str, str] = field(default_factory=dict)
    detail: CostDetail | None = None
    flown: FlownCheck | None = None


# ------------------------------------------------------------------------------ helpers
def _versions() -> dict[str, str]:

    out = {"python": platform.python_version()}
    for pkg in ("uavpath", "numpy", "scipy", "numba", "tifffile", "pyproj", "plotly"):
        try:
            out[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            continue
    return out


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
    mask = violation_mask(detail)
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


# ------------------------------------------------------------------------------ path.json
def _check_meta(agent: Any, seed: Any, budget: Any, extra: Any) -> None:
    if agent is not None and not isinstance(agent, str):
        raise ValueError(f"agent must be a string, got {agent!r}")
    for name, v in (("seed", seed), ("budget", budget)):
        if v is not None:
            check_int(v, name)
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
    flown: FlownCheck | None = None,
) -> dict[str, Any]:
    """The mapping that ``path.json`` holds (see :func:`write_path_json`)."""
    check_scenario(scenario)
    _check_meta(agent, seed, budget, extra)
    track = build_track(scenario, points, detail=detail, flown=flown)
    return track_record(
        track, out_dir=out_dir, cost=cost, agent=agent, seed=seed, budget=budget, extra=extra
    )


def track_record(
    track: Track,
    *,
    out_dir: str | os.PathLike[str] = ".",
    cost: Any = None,
    agent: str | None = None,
    seed: int | None = None,
    budget: int | None = None,
    extra: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """The mapping that ``path.json`` holds, of a :class:`~uavpath_env.export.track.Track`."""
    _check_meta(agent, seed, budget, extra)
    s, P, d, f = track.scenario, track.points, track.detail, track.flown
    samples = track.samples  # the constraint samples that the cost measured C1, C2, C4 at
    mask = track.violations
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
        "flown_check": f.to_dict(),
        "samples": samples.tolist(),
        "u": d.u.tolist(),
        "model_index": d.model_index.tolist(),
        "clearance": d.clearance.tolist(),
        "ground": track.ground.tolist(),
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
    return jsonable(rec, "path.json")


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
        return check_scenario(scenario), P, cost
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
    s = check_scenario(scenario)
    check_altitude(altitude)
    bad = [f for f in formats if f not in FILE_NAMES]
    if bad:
        raise ValueError(f"formats: unknown {bad}; valid: {list(FILE_NAMES)}")
    P = as_control_points(points, "points")
    _check_meta(agent, seed, budget, extra)
    out = prepare_output_dir(out_dir, "out")
    track = build_track(s, P)  # checked, evaluated, certified and georeferenced once
    rec = track_record(
        track, out_dir=out, cost=cost, agent=agent, seed=seed, budget=budget, extra=extra
    )
    res = PlanFiles(detail=track.detail, flown=track.flown)
    texts = {
        "json": lambda: json.dumps(rec, indent=1, allow_nan=False) + "\n",
        "csv": lambda: csv_text(track),
        "geojson": lambda: geojson_file_text(track),
        "kml": lambda: kml_of(track, altitude),
        "qgc": lambda: qgc_file_text(track, altitude),
    }
    reason = track.wgs84_problem()
    for f in FILE_NAMES:
        if f not in formats:
            continue
        if f in WGS84_FORMATS and reason:
            res.skipped[f] = reason
            continue
        res.written[f] = atomic_write_text(out / FILE_NAMES[f], texts[f]())
    return res
