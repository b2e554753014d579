"""Scenario files (SPEC §10): YAML or JSON, one scenario or a set.

A scenario mapping names its terrain (``{generator: diamond_square | hills,
size, ..., seed}`` or ``{file: dem.tif, cell_size: 5}``, relative to the
file), its endpoints (``[x, y, z]`` or ``{xy: [x, y], clearance: c}``), its
threats (a list, or ``{seed, count, shape}`` placed by
:func:`~uavpath_env.model.generators.place_threats`) and any further
:class:`~uavpath_env.model.scenario.Scenario` field.  A scenario without
endpoints but with a ``seed`` has them drawn by
:func:`~uavpath_env.model.generators.random_endpoints`.  A set file is a list of
such mappings, or ``{name, scenarios: [...], defaults: {...}}``.
"""

from __future__ import annotations

import json
import os
import sys
import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from uavpath_env.model.atomic import atomic_write, atomic_write_text
from uavpath_env.model.placement import certifiable_floor, place_threats, random_endpoints
from uavpath_env.model.scenario import Scenario, ScenarioSet, use_file_format
from uavpath_env.model.terrain import Terrain, as_generator
from uavpath_env.model.threat import THREAT_SHAPES, Threat
from uavpath_env.model.validation import (
    MAX_THREATS,
    as_point,
    check_choice,
    check_int,
    check_number,
    is_sequence,
)

__all__ = [
    "GENERATORS",
    "endpoint_from_spec",
    "load_scenario_set",
    "read_mapping",
    "scenario_from_dict",
    "scenario_set_to_file",
    "scenario_to_dict",
    "scenario_to_file",
    "terrain_from_spec",
    "terrain_spec",
    "write_mapping",
]

#: Terrain generators a scenario file may name.
GENERATORS = ("diamond_square", "hills")

_SCENARIO_KEYS = {
    "name",
    "terrain",
    "source",
    "destination",
    "threats",
    "observer",
    "d_min",
    "d_max",
    "theta_min",
    "n_samples",
    "weights",
    "n_min",
    "n_max",
    "seed",
    "constraints",
    "resolution",
}
_PLAIN_KEYS = (
    "d_min",
    "d_max",
    "theta_min",
    "n_samples",
    "weights",
    "n_min",
    "n_max",
    "name",
    "constraints",
    "resolution",
)
_TERRAIN_KEYS = {
    "diamond_square": {"generator", "size", "roughness", "max_height", "seed", "cell_size"},
    "hills": {"generator", "size", "n_hills", "max_height", "seed", "radius_range", "cell_size"},
    "file": {"file", "cell_size"},
}

PathLike = str | os.PathLike[str]


# ------------------------------------------------------------------ plain files
def read_mapping(path: PathLike) -> Any:
    """Read a YAML (safe loader) or JSON file into plain Python objects.

    Parameters
    ----------
    path : str or os.PathLike
        ``.json`` is read as JSON, anything else as YAML.

    Returns
    -------
    object
        The file's contents.

    Raises
    ------
    ValueError
        For a missing or unreadable file, naming it.
    """
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"file not found: {p}")
    try:
        text = p.read_text(encoding="utf-8")
        if p.suffix.lower() == ".json":
            return json.loads(text)
        return yaml.safe_load(text)
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, yaml.YAMLError) as exc:
        raise ValueError(f"cannot read {p}: {exc}") from exc


def write_mapping(path: PathLike, data: Any) -> None:
    """Write ``data`` as YAML or JSON (by suffix), atomically.

    Parameters
    ----------
    path : str or os.PathLike
        Ends in ``.yaml``, ``.yml`` or ``.json``.
    data : object
        Plain Python objects.

    Raises
    ------
    ValueError
        For another suffix.
    """
    p = Path(path)
    if p.suffix.lower() == ".json":
        text = json.dumps(data, indent=2) + "\n"
    elif p.suffix.lower() in (".yaml", ".yml"):
        text = yaml.safe_dump(data, sort_keys=False, default_flow_style=None)
    else:
        raise ValueError(f"scenario file must end in .yaml, .yml or .json, got {p.name}")
    atomic_write_text(p, text)


# ------------------------------------------------------------------ terrains
def terrain_spec(t: Terrain, base_dir: PathLike | None) -> dict[str, Any]:
    """Describe a terrain as its scenario-file mapping.

    Parameters
    ----------
    t : Terrain
        A terrain read from a file or generated from a seed.
    base_dir : str or os.PathLike, optional
        A file path is written relative to it (absolute when ``None``).

    Returns
    -------
    dict
        ``{file, cell_size}`` or ``{generator, ..., seed}``.

    Raises
    ------
    ValueError
        For a terrain with no known origin, or generated from a Generator.
    """
    o = t.origin
    if o is None:
        raise ValueError("terrain has no file or generator to describe it; use Scenario.to_file")
    if "file" in o:
        fp = Path(o["file"])
        if base_dir is not None:
            fp = Path(os.path.relpath(fp.resolve(), Path(base_dir).resolve()))
        spec: dict[str, Any] = {"file": fp.as_posix()}
        if t.cell_size != 1.0 or "cell_size" in o:
            spec["cell_size"] = t.cell_size
        return spec
    spec = dict(o)
    if spec.get("seed") is None:
        raise ValueError("terrain was generated from a Generator, not a seed; use Scenario.to_file")
    if t.cell_size != 1.0:
        spec["cell_size"] = t.cell_size
    return spec


def _terrain_kind(spec: Any, where: str) -> str:
    if not isinstance(spec, Mapping):
        raise ValueError(f"{where}: terrain must be a mapping with 'generator' or 'file'")
    if "file" in spec:
        kind = "file"
    elif "generator" in spec:
        kind = spec["generator"]
        if kind not in GENERATORS:
            raise ValueError(
                f"{where}: terrain generator must be one of {GENERATORS}, got {kind!r}"
            )
    else:
        raise ValueError(f"{where}: terrain needs 'generator' or 'file'")
    unknown = set(spec) - _TERRAIN_KEYS[kind]
    if unknown:
        raise ValueError(
            f"{where}: unknown terrain keys {sorted(unknown)} "
            f"(allowed: {sorted(_TERRAIN_KEYS[kind])})"
        )
    return kind


def terrain_from_spec(spec: Any, base: Path, where: str) -> Terrain:
    """Build a terrain from its scenario-file mapping.

    Parameters
    ----------
    spec : mapping
        ``{file, cell_size}`` or ``{generator, ..., seed, cell_size}``.
    base : pathlib.Path
        Resolves a relative file path.
    where : str
        Prefix of error messages.

    Returns
    -------
    Terrain
        The terrain.

    Raises
    ------
    ValueError
        Naming ``where`` and the problem.
    """
    kind = _terrain_kind(spec, where)
    cell = spec.get("cell_size")
    if kind == "file":
        if not isinstance(spec["file"], str) or not spec["file"]:
            raise ValueError(f"{where}: terrain file must be a path, got {spec['file']!r}")
        fp = Path(spec["file"])
        if not fp.is_absolute():
            fp = base / fp
        try:
            return Terrain.load(
                fp, cell_size=None if cell is None else check_number(cell, "cell_size")
            )
        except ValueError as exc:
            raise ValueError(f"{where}: terrain: {exc}") from exc
    kw = {k: v for k, v in spec.items() if k not in ("generator", "cell_size")}
    if "seed" not in kw:
        raise ValueError(f"{where}: a generated terrain needs a 'seed'")
    if "size" in kw and is_sequence(kw["size"]):
        kw["size"] = tuple(kw["size"])
    if "radius_range" in kw:
        kw["radius_range"] = tuple(kw["radius_range"])
    gen = Terrain.diamond_square if kind == "diamond_square" else Terrain.hills
    try:
        return gen(**kw, cell_size=1.0 if cell is None else check_number(cell, "cell_size"))
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{where}: terrain: {exc}") from exc


# ------------------------------------------------------------------ endpoints, threats
def endpoint_from_spec(
    v: Any,
    terrain: Terrain,
    field: str,
    where: str,
    d_min: float | None = None,
    r: float = 0.0,
) -> np.ndarray:
    """Read an endpoint given as ``[x, y, z]`` or ``{xy: [x, y], clearance: c}``.

    With a mapping, ``z = h(x, y) + c``, raised where needed to the lowest
    altitude that passes the 3 x 3 clearance test with ``d_min`` and keeps
    the flown check's margins at spacing ``r`` (``resolution / 8``;
    :func:`~uavpath_env.model.generators.certifiable_floor`), so that a generated
    endpoint is a feasible sample and can be in a certified path.

    Parameters
    ----------
    v : sequence or mapping
        The file's value.
    terrain : Terrain
        Gives ``h(x, y)``.
    field : str
        ``"source"``, ``"destination"`` or ``"observer"``, for messages.
    where : str
        Prefix of error messages.
    d_min : float, optional
        The safety distance; no lift without it.
    r : float
        The flown check's spacing, metres (0: the 3 x 3 test only).

    Returns
    -------
    numpy.ndarray
        ``(3,)``, metres.
    """
    if isinstance(v, Mapping):
        unknown = set(v) - {"xy", "clearance"}
        if unknown or "xy" not in v or "clearance" not in v:
            raise ValueError(f"{where}: {field} mapping needs exactly 'xy' and 'clearance'")
        xy = as_point(v["xy"], f"{where}: {field} xy", dim=2)
        c = check_number(v["clearance"], f"{where}: {field} clearance")
        z = float(terrain.height(xy[0], xy[1])) + c
        if d_min is not None and d_min > 0 and c >= d_min:
            z = max(z, certifiable_floor(terrain, d_min, xy[0], xy[1], r))
        return np.array([xy[0], xy[1], z])
    return as_point(v, f"{where}: {field}")


def _threat_from_spec(t: Any, where: str) -> Threat:
    if not isinstance(t, Mapping):
        raise ValueError(f"{where}: a threat must be a mapping")
    unknown = set(t) - {"centre", "center", "radius", "shape"}
    if unknown:
        raise ValueError(f"{where}: unknown threat keys {sorted(unknown)}")
    centre = t.get("centre", t.get("center"))
    if centre is None or "radius" not in t:
        raise ValueError(f"{where}: a threat needs 'centre' and 'radius'")
    if not is_sequence(centre):
        raise ValueError(f"{where}: threat centre must be finite (x, y, z), got {centre!r}")
    try:
        return Threat(centre=tuple(centre), radius=t["radius"], shape=t.get("shape", "sphere"))
    except (TypeError, ValueError) as exc:
        msg = str(exc)
        if "centre" not in msg and "radius" not in msg and "shape" not in msg:
            msg = f"threat centre must be finite (x, y, z) numbers, got {centre!r} ({msg})"
        raise ValueError(f"{where}: {msg}") from exc


def _random_threats_spec(spec: Mapping[str, Any], scenario: Scenario, where: str) -> list[Threat]:
    unknown = set(spec) - {"seed", "count", "shape"}
    if unknown or "seed" not in spec:
        raise ValueError(
            f"{where}: random threats need 'seed' (and optional 'count', "
            f"'shape'); unknown keys {sorted(unknown)}"
        )
    count = check_int(
        spec.get("count", 1),
        f"{where}: threats count",
        low=0,
        high=MAX_THREATS,
        integral_float=True,
    )
    shape = check_choice(spec.get("shape", "sphere"), f"{where}: threat shape", THREAT_SHAPES)
    return place_threats(
        scenario, count, as_generator(spec["seed"], f"{where}: threats seed"), shape=shape
    )


def _threats(spec: Any, probe: Scenario, where: str) -> list[Threat]:
    if isinstance(spec, Mapping):
        return _random_threats_spec(spec, probe, where)
    if isinstance(spec, Sequence) and not isinstance(spec, str):
        if len(spec) > MAX_THREATS:
            raise ValueError(
                f"{where}: threats: at most {MAX_THREATS:,} threats, got {len(spec):,}"
            )
        return [_threat_from_spec(t, f"{where}: threats[{i}]") for i, t in enumerate(spec)]
    raise ValueError(f"{where}: threats must be a list or a {{seed, count}} mapping")


# ------------------------------------------------------------------ scenarios
def _endpoints(d: Mapping[str, Any], terrain: Terrain, where: str) -> dict[str, Any]:
    """``source``, ``destination`` (given or drawn from ``seed``) and ``observer``."""
    kw: dict[str, Any] = {}
    if "source" not in d or "destination" not in d:
        if "seed" not in d:
            missing = "source" if "source" not in d else "destination"
            raise ValueError(f"{where}: missing {missing} (or a 'seed' to draw the endpoints)")
        try:
            rng = as_generator(d["seed"], f"{where}: seed")
            kw["source"], kw["destination"] = random_endpoints(
                terrain,
                rng,
                check_number(d.get("d_min", 5.0), "d_min"),
                check_number(d.get("d_max", 40.0), "d_max"),
            )
        except ValueError as exc:
            raise ValueError(f"{where}: {exc}") from exc
    dmin = check_number(d.get("d_min", 5.0), f"{where}: d_min")
    res = d.get("resolution")
    res = terrain.cell_size if res is None else check_number(res, f"{where}: resolution")
    r = max(0.0, float(res)) / 8.0  # the flown check's spacing (SPEC §4)
    for fname in ("source", "destination"):
        if fname in d:
            kw[fname] = endpoint_from_spec(d[fname], terrain, fname, where, dmin, r)
    if d.get("observer") is not None:
        kw["observer"] = endpoint_from_spec(d["observer"], terrain, "observer", where)
    return kw


def _scenario_from_mapping(
    d: Any,
    base: Path,
    where: str,
    terrain_cache: dict[str, Terrain],
    defaults: Mapping[str, Any] | None = None,
) -> Scenario:
    if not isinstance(d, Mapping):
        raise ValueError(f"{where}: a scenario must be a mapping, got {type(d).__name__}")
    if defaults:
        d = {**defaults, **d}
    unknown = set(d) - _SCENARIO_KEYS
    if unknown:
        raise ValueError(
            f"{where}: unknown keys {sorted(unknown)} (allowed: {sorted(_SCENARIO_KEYS)})"
        )
    if "terrain" not in d:
        raise ValueError(f"{where}: missing terrain")
    key = json.dumps(d["terrain"], sort_keys=True, default=str)
    if key not in terrain_cache:
        terrain_cache[key] = terrain_from_spec(d["terrain"], base, where)
    terrain = terrain_cache[key]
    kw: dict[str, Any] = {k: d[k] for k in _PLAIN_KEYS if k in d}
    kw.update(_endpoints(d, terrain, where))
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # said once, by the full scenario
            probe = Scenario(terrain=terrain, **kw)
    except ValueError as exc:
        raise ValueError(f"{where}: {exc}") from exc
    return probe.with_(threats=_threats(d.get("threats", []), probe, where))


def scenario_from_dict(
    d: Mapping[str, Any], base_dir: PathLike = ".", where: str = "scenario"
) -> Scenario:
    """Build a scenario from a scenario-file mapping (SPEC §10).

    Parameters
    ----------
    d : mapping
        The scenario's mapping.
    base_dir : str or os.PathLike
        Resolves relative terrain paths.
    where : str
        Prefix of error messages (e.g. the file name).

    Returns
    -------
    Scenario
        The scenario.
    """
    return _scenario_from_mapping(d, Path(base_dir), where, terrain_cache={})


def scenario_to_dict(s: Scenario, base_dir: PathLike | None = None) -> dict[str, Any]:
    """Describe a scenario as a plain mapping in the scenario-file format (SPEC §10).

    Parameters
    ----------
    s : Scenario
        The scenario; its terrain must have a file or a seeded generator
        behind it (see :func:`terrain_spec`).
    base_dir : str or os.PathLike, optional
        A terrain file's path is written relative to it.

    Returns
    -------
    dict
        Every field of the scenario, in plain Python types.
    """
    d: dict[str, Any] = {"name": s.name, "terrain": terrain_spec(s.terrain, base_dir)}
    d["source"] = [float(v) for v in s.source]
    d["destination"] = [float(v) for v in s.destination]
    d["threats"] = [th.to_dict() for th in s.threats]
    d["observer"] = None if s.observer is None else [float(v) for v in s.observer]
    d["d_min"] = s.d_min
    d["d_max"] = s.d_max
    d["theta_min"] = s.theta_min
    d["n_samples"] = s.n_samples
    d["weights"] = [float(w) for w in s.weights]
    d["n_min"] = s.n_min
    d["n_max"] = "auto" if s.n_max_auto else s.n_max
    d["constraints"] = s.constraints
    if s.resolution_given:
        d["resolution"] = s.resolution  # by default it follows the terrain's cell size
    return d


def scenario_to_file(s: Scenario, path: PathLike) -> None:
    """Write a scenario as YAML (``.yaml``/``.yml``) or JSON (``.json``), atomically.

    A terrain with no file or seeded generator behind it is saved as
    ``<stem>.terrain.npz`` next to ``path`` and referenced from it.

    Parameters
    ----------
    s : Scenario
        The scenario.
    path : str or os.PathLike
        The file.
    """
    p = Path(path)
    base = p.parent
    terrain = s.terrain
    if terrain.origin is None or (
        terrain.origin.get("generator") and terrain.origin.get("seed") is None
    ):
        npz = p.with_name(p.stem + ".terrain.npz")
        atomic_write(
            npz, lambda f: np.savez(f, heights=terrain.heights, cell_size=terrain.cell_size)
        )
        terrain = Terrain(terrain.heights, terrain.cell_size, origin={"file": str(npz)})
        d = scenario_to_dict(s.with_(terrain=terrain), base)
    else:
        d = scenario_to_dict(s, base)
    write_mapping(p, d)


# ------------------------------------------------------------------ scenario sets
def scenario_set_to_file(sset: ScenarioSet, path: PathLike) -> None:
    """Write a set as one YAML or JSON file (``{name, scenarios: [...]}``).

    Parameters
    ----------
    sset : ScenarioSet
        The set; each terrain must have a file or a seeded generator behind it.
    path : str or os.PathLike
        The file.
    """
    base = Path(path).parent
    write_mapping(path, {"name": sset.name, "scenarios": [scenario_to_dict(s, base) for s in sset]})


def _set_items(data: Mapping[str, Any], fname: str) -> tuple[Sequence[Any], Mapping[str, Any]]:
    """Check a set mapping; return its ``scenarios`` list and its ``defaults``."""
    unknown = set(data) - {"name", "scenarios", "defaults"}
    if unknown:
        raise ValueError(
            f"{fname}: unknown keys {sorted(unknown)} (allowed: name, scenarios, defaults)"
        )
    items = data["scenarios"]
    if not isinstance(items, Sequence) or isinstance(items, str):
        raise ValueError(f"{fname}: 'scenarios' must be a list")
    if not items:
        raise ValueError(f"{fname}: scenario set is empty")
    defaults = data.get("defaults") or {}
    if not isinstance(defaults, Mapping):
        raise ValueError(f"{fname}: 'defaults' must be a mapping")
    return items, defaults


def load_scenario_set(path: PathLike, defaults: Mapping[str, Any] | None = None) -> ScenarioSet:
    """Read a scenario file or a scenario-set file.

    A set file is a list of scenario mappings, or a mapping with
    ``scenarios:`` (that list), optional ``name:`` and optional
    ``defaults:`` (fields merged into each scenario).  A plain scenario file
    gives a set of one.  A scenario without ``source``/``destination`` but
    with a ``seed`` has its endpoints drawn by
    :func:`~uavpath_env.model.generators.random_endpoints`.  Scenarios without a
    name are called ``<stem>-<i>`` (``<stem>`` alone in a file of one).

    Parameters
    ----------
    path : str or os.PathLike
        A ``.yaml``, ``.yml`` or ``.json`` file.
    defaults : mapping, optional
        Fields for every scenario that the file does not give (under the
        file's own ``defaults:``); ``uavpath plan`` passes ``{"n_max":
        "auto"}``.

    Returns
    -------
    ScenarioSet
        The scenarios, in file order.

    Raises
    ------
    ValueError
        Naming the file, the scenario and the field.
    """
    p = Path(path)
    data = read_mapping(p)
    cache: dict[str, Terrain] = {}
    if isinstance(data, list):
        data = {"name": p.stem, "scenarios": data}
    outer = dict(defaults or {})
    if not (isinstance(data, Mapping) and "scenarios" in data):
        s = _scenario_from_mapping(data, p.parent, p.name, cache, outer)
        if not (isinstance(data, Mapping) and "name" in data):
            s = s.with_(name=p.stem)
        return ScenarioSet([s], name=p.stem)
    items, own = _set_items(data, p.name)
    merged = {**outer, **own}
    scen = []
    for i, item in enumerate(items):
        s = _scenario_from_mapping(item, p.parent, f"{p.name}: scenarios[{i}]", cache, merged)
        if not (isinstance(item, Mapping) and "name" in item) and "name" not in merged:
            s = s.with_(name=f"{p.stem}-{i}")
        scen.append(s)
    return ScenarioSet(scen, name=str(data.get("name", p.stem)))


use_file_format(sys.modules[__name__])  # the methods of Scenario read files here
