"""Scenarios: one planning problem each (SPEC §2), scenario files (SPEC §10).

A scenario holds the terrain, the endpoints, the threat zones, the observer
for line of sight, the clearance band, the curvature limit, the number of
curve samples, the weights of the six cost terms and the thresholds on the
number of control points.  All lengths are metres in world coordinates.
"""

from __future__ import annotations

import json
import math
import os
import warnings
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from numpy.typing import ArrayLike

from uavpath_env import _kernels
from uavpath_env.atomic import atomic_write, atomic_write_text
from uavpath_env.terrain import SeedLike, Terrain, as_generator

__all__ = [
    "WEIGHT_PRESETS",
    "Scenario",
    "ScenarioSet",
    "Threat",
    "load_scenario_set",
    "random_endpoints",
    "random_scenario",
]

#: Weight presets of the paper's Table 3 (w1..w6).
WEIGHT_PRESETS: dict[str, tuple[float, ...]] = {
    "line_of_sight": (0.30, 0.10, 0.30, 0.15, 0.10, 0.05),
    "shortest_path": (0.30, 0.15, 0.30, 0.15, 0.10, 0.0),
    "equal": (0.2, 0.2, 0.2, 0.2, 0.2, 0.0),
}

THREAT_SHAPES = ("sphere", "cylinder")
GENERATORS = ("diamond_square", "hills")
#: Constraint handling modes (SPEC §4 "Total cost"); the first is the default.
CONSTRAINTS = ("feasibility_first", "weighted")
#: Most curve samples a scenario may ask for (the cost of one evaluation grows with it).
MAX_SAMPLES = 10_000


def _point(value: ArrayLike, field: str, dim: int = 3) -> np.ndarray:
    try:
        p = np.array(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{field} must be {dim} numbers, got {value!r}") from exc
    if p.shape != (dim,):
        raise ValueError(f"{field} must be {dim} numbers, got {value!r}")
    if not np.isfinite(p).all():
        raise ValueError(f"{field} must be finite, got {value!r}")
    p.setflags(write=False)
    return p


def _number(value: Any, field: str) -> float:
    if isinstance(value, bool):
        raise ValueError(f"{field} must be a number, got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{field} must be a number, got {value!r}") from exc
    if not math.isfinite(v):
        raise ValueError(f"{field} must be finite, got {value!r}")
    return v


def _integer(value: Any, field: str) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        if isinstance(value, float) and value.is_integer():
            return int(value)
        raise ValueError(f"{field} must be an integer, got {value!r}")
    return int(value)


@dataclass(frozen=True)
class Threat:
    """A threat zone (paper C4).

    Parameters
    ----------
    centre : (x, y, z)
        Metres.  For a cylinder only ``x, y`` matter.
    radius : float
        Metres, > 0.
    shape : {"sphere", "cylinder"}
        A sphere, or a vertical cylinder unbounded in height (a no-fly zone).
    """

    centre: tuple[float, float, float]
    radius: float
    shape: str = "sphere"

    def __post_init__(self) -> None:
        c = np.array(self.centre, dtype=np.float64).reshape(-1) if _is_seq(self.centre) else None
        if c is not None and c.shape == (2,):
            c = np.append(c, 0.0)
        if c is None or c.shape != (3,) or not np.isfinite(c).all():
            raise ValueError(f"threat centre must be finite (x, y, z), got {self.centre!r}")
        object.__setattr__(self, "centre", tuple(float(v) for v in c))
        r = _number(self.radius, "threat radius")
        if r <= 0.0:
            raise ValueError(f"threat radius must be > 0, got {self.radius!r}")
        object.__setattr__(self, "radius", r)
        if self.shape not in THREAT_SHAPES:
            raise ValueError(f"threat shape must be one of {THREAT_SHAPES}, got {self.shape!r}")

    def to_dict(self) -> dict[str, Any]:
        """Plain mapping for scenario files."""
        return {"centre": list(self.centre), "radius": self.radius, "shape": self.shape}


def _is_seq(v: Any) -> bool:
    return isinstance(v, (Sequence, np.ndarray)) and not isinstance(v, str)


@dataclass(frozen=True, eq=False)
class Scenario:
    """One planning problem (SPEC §2).

    Parameters
    ----------
    terrain : Terrain
    source, destination : (x, y, z)
        World points in metres; ``x, y`` inside the terrain extent.
    threats : sequence of Threat
    observer : (x, y, z), optional
        Line-of-sight observer; the source when omitted.
    d_min : float
        Safety distance above the terrain, metres (> 0).
    d_max : float
        Maximum distance above the terrain, metres (> d_min).
    theta_min : float
        Minimum interior angle at a curve sample, degrees, in (0, 180).
    n_samples : int
        Curve samples ``m`` used by the cost (>= 2).
    weights : six floats or a preset name
        ``w1..w6``, non-negative, not all zero; or one of
        :data:`WEIGHT_PRESETS`.
    n_min, n_max : int
        Thresholds on the number of control points (``2 <= n_min <= n_max``).
    name : str
        A label used in reports.
    constraints : {"feasibility_first", "weighted"}
        How the total cost treats the constraints C1–C4 (SPEC §4):
        feasible paths first (default), or the paper's weighted sum.

    Raises
    ------
    ValueError
        Naming the invalid field: among others a source or destination
        below the ground, source == destination, ``n_samples`` above
        :data:`MAX_SAMPLES`, an unknown ``constraints``.

    Warns
    -----
    UserWarning
        An endpoint that fails its own curve sample's constraint tests
        (clearance band with the 3 x 3 test, threats): no path can be
        feasible.  In ``feasibility_first``, weights with ``w5 = w6 = 0`` or
        with a constraint weight of 0.
    """

    terrain: Terrain
    source: Any
    destination: Any
    threats: Any = ()
    observer: Any = None
    d_min: float = 5.0
    d_max: float = 40.0
    theta_min: float = 50.0
    n_samples: int = 50
    weights: Any = (0.2, 0.2, 0.2, 0.2, 0.2, 0.0)
    n_min: int = 3
    n_max: int = 15
    name: str = "scenario"
    constraints: str = "feasibility_first"
    _cache: dict[str, Any] = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        setv = object.__setattr__
        if not isinstance(self.terrain, Terrain):
            raise ValueError(f"terrain must be a uavpath_env.Terrain, got {type(self.terrain)}")
        t = self.terrain
        for fname in ("source", "destination"):
            p = _point(getattr(self, fname), fname)
            if not bool(t.contains(p[0], p[1])):
                raise ValueError(f"{fname} {tuple(p)} is outside the terrain extent "
                                 f"[0, {t.x_max}] x [0, {t.y_max}]")
            setv(self, fname, p)
        if self.observer is not None:
            setv(self, "observer", _point(self.observer, "observer"))
        threats = self.threats
        if isinstance(threats, Threat):
            threats = (threats,)
        try:
            threats = tuple(threats)
        except TypeError as exc:
            raise ValueError(f"threats must be a sequence of Threat, got {threats!r}") from exc
        for th in threats:
            if not isinstance(th, Threat):
                raise ValueError(f"threats must hold Threat objects, got {th!r}")
        setv(self, "threats", threats)
        d_min = _number(self.d_min, "d_min")
        if d_min <= 0.0:
            raise ValueError(f"d_min must be > 0, got {self.d_min!r}")
        d_max = _number(self.d_max, "d_max")
        if d_max <= d_min:
            raise ValueError(f"d_max must be > d_min ({d_min}), got {self.d_max!r}")
        theta = _number(self.theta_min, "theta_min")
        if not (0.0 < theta < 180.0):
            raise ValueError(f"theta_min must be in (0, 180) degrees, got {self.theta_min!r}")
        m = _integer(self.n_samples, "n_samples")
        if m < 2:
            raise ValueError(f"n_samples must be >= 2, got {self.n_samples!r}")
        if m > MAX_SAMPLES:
            raise ValueError(f"n_samples must be <= {MAX_SAMPLES:,} (each evaluation samples "
                             f"the curve that often), got {self.n_samples!r}")
        setv(self, "d_min", d_min)
        setv(self, "d_max", d_max)
        setv(self, "theta_min", theta)
        setv(self, "n_samples", m)
        setv(self, "weights", _weights(self.weights))
        n_min = _integer(self.n_min, "n_min")
        n_max = _integer(self.n_max, "n_max")
        if n_min < 2:
            raise ValueError(f"n_min must be >= 2, got {self.n_min!r}")
        if n_max < n_min:
            raise ValueError(f"n_max must be >= n_min ({n_min}), got {self.n_max!r}")
        setv(self, "n_min", n_min)
        setv(self, "n_max", n_max)
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"name must be a non-empty string, got {self.name!r}")
        if not isinstance(self.constraints, str) or self.constraints not in CONSTRAINTS:
            raise ValueError(f"constraints must be one of {CONSTRAINTS}, got "
                             f"{self.constraints!r}")
        if np.array_equal(self.source, self.destination):
            raise ValueError(f"source and destination must differ (the length term divides by "
                             f"|destination - source|), both are {self.source.tolist()}")
        self._check_endpoints()
        if self.constraints == "feasibility_first":
            _warn_weights(self.weights)

    def endpoint_tests(self) -> dict[str, list[str]]:
        """The constraint tests each endpoint fails as a curve sample (SPEC §4).

        Returns ``{"source": [...], "destination": [...]}`` with test names
        among ``"collision"``, ``"clearance (3 x 3 within d_min)"``,
        ``"clearance (above d_max)"`` and ``"threat"``; empty lists when the
        endpoints pass.
        """
        out = _point_tests(self, np.stack([self.source, self.destination]))
        return {"source": out[0], "destination": out[1]}

    def _check_endpoints(self) -> None:
        t = self.terrain
        for fname in ("source", "destination"):
            p = getattr(self, fname)
            h = float(t.height(p[0], p[1]))
            if p[2] < h:
                raise ValueError(f"{fname} is below the ground: z = {p[2]:g} m under the "
                                 f"terrain height {h:g} m at ({p[0]:g}, {p[1]:g})")
        for fname, failed in self.endpoint_tests().items():
            if failed:
                warnings.warn(f"scenario {self.name!r}: the {fname} fails its own sample's "
                              f"test{'s' if len(failed) > 1 else ''} {', '.join(failed)}, so no "
                              "path can be feasible", UserWarning, stacklevel=4)

    # -------------------------------------------------------------- derived
    @property
    def observer_point(self) -> np.ndarray:
        """The line-of-sight observer, ``(3,)`` metres (the source by default)."""
        return self.source if self.observer is None else self.observer

    @property
    def ceiling(self) -> float:
        """Highest altitude an operator may give a control point, metres.

        ``max(max ground height + d_max, source z, destination z)``.
        """
        return float(max(self.terrain.max_height + self.d_max, self.source[2],
                         self.destination[2]))

    @property
    def objective_bound(self) -> float:
        """``J_max = w5 + w6``: every feasible path costs at most this (SPEC §4)."""
        return float(self.weights[4] + self.weights[5])

    @property
    def straight_length(self) -> float:
        """``L0 = |destination - source|``, metres."""
        return float(np.linalg.norm(self.destination - self.source))

    @property
    def threat_array(self) -> np.ndarray:
        """Threats as a ``(T, 5)`` float64 array ``(cx, cy, cz, R, is_cylinder)``."""
        if "threat_array" not in self._cache:
            arr = np.zeros((len(self.threats), _kernels.THREAT_COLS))
            for i, th in enumerate(self.threats):
                arr[i, :3] = th.centre
                arr[i, 3] = th.radius
                arr[i, 4] = 1.0 if th.shape == "cylinder" else 0.0
            arr.setflags(write=False)
            self._cache["threat_array"] = arr
        return self._cache["threat_array"]

    @property
    def visibility(self) -> np.ndarray:
        """Minimum visible height raster ``V`` (ny, nx), metres (SPEC §4, f6).

        Computed once, on first use, and cached with the scenario.  Rasters
        of large terrains (more than 65,536 nodes) are also cached on disk,
        in ``$UAVPATH_CACHE`` (default ``~/.cache/uavpath``), keyed by a hash
        of the heights, cell size and observer.
        """
        if "visibility" not in self._cache:
            self._cache["visibility"] = _visibility(self.terrain, self.observer_point)
        return self._cache["visibility"]

    def with_(self, **changes: Any) -> Scenario:
        """A copy with some fields replaced (validated again)."""
        kw = {f: getattr(self, f) for f in _FIELDS}
        kw.update(changes)
        return Scenario(**kw)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Scenario):
            return NotImplemented
        for f in _FIELDS:
            a, b = getattr(self, f), getattr(other, f)
            if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
                if a is None or b is None or not np.array_equal(a, b):
                    return False
            elif a != b:
                return False
        return True

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return (f"Scenario(name={self.name!r}, terrain={self.terrain!r}, "
                f"source={self.source.tolist()}, destination={self.destination.tolist()}, "
                f"threats={len(self.threats)})")

    # ---------------------------------------------------------------- files
    def to_dict(self, base_dir: str | os.PathLike[str] | None = None) -> dict[str, Any]:
        """A plain mapping in the scenario-file format (SPEC §10).

        A terrain read from a file is written as a path relative to
        ``base_dir``; a generated one as its generator and parameters.  A
        terrain with no known origin cannot be described and raises
        ``ValueError`` (use :meth:`to_file`, which writes its heights beside
        the scenario file).
        """
        d: dict[str, Any] = {"name": self.name, "terrain": _terrain_spec(self.terrain, base_dir)}
        d["source"] = [float(v) for v in self.source]
        d["destination"] = [float(v) for v in self.destination]
        d["threats"] = [th.to_dict() for th in self.threats]
        d["observer"] = None if self.observer is None else [float(v) for v in self.observer]
        d["d_min"] = self.d_min
        d["d_max"] = self.d_max
        d["theta_min"] = self.theta_min
        d["n_samples"] = self.n_samples
        d["weights"] = [float(w) for w in self.weights]
        d["n_min"] = self.n_min
        d["n_max"] = self.n_max
        d["constraints"] = self.constraints
        return d

    def to_file(self, path: str | os.PathLike[str]) -> None:
        """Write this scenario as YAML (``.yaml``/``.yml``) or JSON (``.json``), atomically.

        A terrain with no file or generator behind it is saved as
        ``<stem>.terrain.npz`` next to ``path`` and referenced from it.
        """
        p = Path(path)
        base = p.parent
        terrain = self.terrain
        if terrain.origin is None or (terrain.origin.get("generator")
                                      and terrain.origin.get("seed") is None):
            npz = p.with_name(p.stem + ".terrain.npz")
            atomic_write(npz, lambda f: np.savez(f, heights=terrain.heights,
                                                        cell_size=terrain.cell_size))
            terrain = Terrain(terrain.heights, terrain.cell_size, origin={"file": str(npz)})
            d = self.with_(terrain=terrain).to_dict(base)
        else:
            d = self.to_dict(base)
        write_mapping(p, d)

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], base_dir: str | os.PathLike[str] = ".",
                  where: str = "scenario") -> Scenario:
        """Build a scenario from a scenario-file mapping (SPEC §10).

        ``base_dir`` resolves relative terrain paths.  ``where`` prefixes error
        messages (e.g. the file name).
        """
        return _scenario_from_mapping(d, Path(base_dir), where, terrain_cache={})

    @classmethod
    def from_file(cls, path: str | os.PathLike[str], name: str | None = None) -> Scenario:
        """Read a scenario file, or one scenario (by ``name``, default the first) of a set."""
        sset = load_scenario_set(path)
        if name is None:
            return sset[0]
        return sset.get(name)


_FIELDS = ("terrain", "source", "destination", "threats", "observer", "d_min", "d_max",
           "theta_min", "n_samples", "weights", "n_min", "n_max", "name", "constraints")


_TEST_NAMES = ("collision", "clearance (3 x 3 within d_min)", "clearance (above d_max)",
               "threat")


def _point_tests(s: Scenario, pts: np.ndarray) -> list[list[str]]:
    """For each point ``(k, 3)``, the names of the sample tests of SPEC §4 it fails."""
    t = s.terrain
    out = np.empty((pts.shape[0], 4))
    _kernels.point_terms(np.ascontiguousarray(pts, dtype=np.float64), t.heights, t.cell_size,
                         s.d_min, s.d_max, s.threat_array, out)
    fails = np.column_stack([out[:, 0] <= 0.0, out[:, 1] > 0.0, out[:, 2] > 0.0,
                             out[:, 3] > 0.0])
    return [[_TEST_NAMES[q] for q in range(4) if row[q]] for row in fails]


def _warn_weights(w: np.ndarray) -> None:
    """SPEC §4: weights that leave ``feasibility_first`` without an objective or a
    constraint gradient build with a warning naming them."""
    if w[4] == 0.0 and w[5] == 0.0:
        warnings.warn(f"weights {w.tolist()}: w5 = w6 = 0 leaves no objective under "
                      "constraints='feasibility_first' (every feasible path costs 0)",
                      UserWarning, stacklevel=5)
    zero = [f"w{q + 1}" for q in range(4) if w[q] == 0.0]
    if len(zero) == 4:
        warnings.warn(f"weights {w.tolist()}: every constraint weight (w1..w4) is 0, so under "
                      "constraints='feasibility_first' all infeasible paths cost the same "
                      "and the search gets no pull towards feasibility; give the "
                      "constraints weights or use constraints='weighted'",
                      UserWarning, stacklevel=5)
    elif zero:
        warnings.warn(f"weights {w.tolist()}: {', '.join(zero)} = 0, so that constraint gives "
                      "no gradient under constraints='feasibility_first' (it still decides "
                      "feasibility)", UserWarning, stacklevel=5)


#: Visibility rasters computed in this process, by content key (heights, cell, observer):
#: scenario sets loaded again (one per vectorised env, validation, evaluation
#: workers) share them instead of tracing every ray again.  Bounded in bytes.
_VIS_MEMO: dict[tuple[int, int, str], np.ndarray] = {}
_VIS_MEMO_BYTES = 256 * 2**20


def _visibility(t: Terrain, o: np.ndarray) -> np.ndarray:
    import hashlib

    h = hashlib.sha1(t.heights.tobytes())
    h.update(np.array([t.cell_size, *o], dtype=np.float64).tobytes())
    key = (t.ny, t.nx, h.hexdigest())
    V = _VIS_MEMO.get(key)
    if V is None:
        V = _visibility_uncached(t, o, key[2])
        while _VIS_MEMO and sum(v.nbytes for v in _VIS_MEMO.values()) + V.nbytes > _VIS_MEMO_BYTES:
            del _VIS_MEMO[next(iter(_VIS_MEMO))]  # oldest first
        _VIS_MEMO[key] = V
    return V


def _visibility_uncached(t: Terrain, o: np.ndarray, digest: str) -> np.ndarray:
    big = t.heights.size > 65536
    path = None
    if big:
        root = Path(os.environ.get("UAVPATH_CACHE", Path.home() / ".cache" / "uavpath"))
        path = root / f"visibility-{t.ny}x{t.nx}-{digest[:20]}.npy"
        if path.is_file():
            try:
                V = np.load(path, allow_pickle=False)
                if V.shape == t.shape and V.dtype == np.float64:
                    V.setflags(write=False)
                    return V
            except (OSError, ValueError):
                pass
    V = np.empty(t.shape)
    _kernels.visibility_raster(t.heights, t.cell_size, float(o[0]), float(o[1]), float(o[2]), V)
    V.setflags(write=False)
    if path is not None:
        try:
            atomic_write(path, lambda f: np.save(f, V))
        except OSError:
            pass  # a read-only cache is no error
    return V


def _weights(w: Any) -> np.ndarray:
    if isinstance(w, str):
        if w not in WEIGHT_PRESETS:
            raise ValueError(f"weights preset must be one of {sorted(WEIGHT_PRESETS)}, got {w!r}")
        w = WEIGHT_PRESETS[w]
    try:
        arr = np.array(w, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"weights must be six numbers, got {w!r}") from exc
    if arr.shape != (6,):
        raise ValueError(f"weights must be six numbers (w1..w6), got {arr.size}")
    if not np.isfinite(arr).all():
        raise ValueError("weights must be finite")
    if (arr < 0).any():
        raise ValueError(f"weights must be non-negative, got {arr.tolist()}")
    if not (arr > 0).any():
        raise ValueError("weights must not all be zero")
    arr.setflags(write=False)
    return arr


# --------------------------------------------------------------------- files
_SCENARIO_KEYS = {"name", "terrain", "source", "destination", "threats", "observer", "d_min",
                  "d_max", "theta_min", "n_samples", "weights", "n_min", "n_max", "seed",
                  "constraints"}
_TERRAIN_KEYS = {
    "diamond_square": {"generator", "size", "roughness", "max_height", "seed", "cell_size"},
    "hills": {"generator", "size", "n_hills", "max_height", "seed", "radius_range", "cell_size"},
    "file": {"file", "cell_size"},
}


def _terrain_spec(t: Terrain, base_dir: str | os.PathLike[str] | None) -> dict[str, Any]:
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
        raise ValueError("terrain was generated from a Generator, not a seed; use "
                         "Scenario.to_file")
    if t.cell_size != 1.0:
        spec["cell_size"] = t.cell_size
    return spec


def _terrain_from_spec(spec: Any, base: Path, where: str) -> Terrain:
    if not isinstance(spec, Mapping):
        raise ValueError(f"{where}: terrain must be a mapping with 'generator' or 'file'")
    if "file" in spec:
        kind = "file"
    elif "generator" in spec:
        kind = spec["generator"]
        if kind not in GENERATORS:
            raise ValueError(f"{where}: terrain generator must be one of {GENERATORS}, "
                             f"got {kind!r}")
    else:
        raise ValueError(f"{where}: terrain needs 'generator' or 'file'")
    unknown = set(spec) - _TERRAIN_KEYS[kind]
    if unknown:
        raise ValueError(f"{where}: unknown terrain keys {sorted(unknown)} "
                         f"(allowed: {sorted(_TERRAIN_KEYS[kind])})")
    cell = spec.get("cell_size")
    if kind == "file":
        fp = Path(spec["file"])
        if not fp.is_absolute():
            fp = base / fp
        try:
            return Terrain.load(fp, cell_size=None if cell is None else _number(cell, "cell_size"))
        except ValueError as exc:
            raise ValueError(f"{where}: terrain: {exc}") from exc
    kw = {k: v for k, v in spec.items() if k not in ("generator", "cell_size")}
    if "seed" not in kw:
        raise ValueError(f"{where}: a generated terrain needs a 'seed'")
    if "size" in kw and _is_seq(kw["size"]):
        kw["size"] = tuple(kw["size"])
    if "radius_range" in kw:
        kw["radius_range"] = tuple(kw["radius_range"])
    gen = Terrain.diamond_square if kind == "diamond_square" else Terrain.hills
    try:
        return gen(**kw, cell_size=1.0 if cell is None else _number(cell, "cell_size"))
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{where}: terrain: {exc}") from exc


def _endpoint(v: Any, terrain: Terrain, field: str, where: str, d_min: float | None = None
              ) -> np.ndarray:
    """``[x, y, z]`` or ``{xy: [x, y], clearance: c}``.

    With a mapping, ``z = h(x, y) + c``, raised where needed to the lowest
    altitude that passes the 3 x 3 clearance test with ``d_min``
    (:func:`band_floor`), so that a generated endpoint is a feasible sample.
    """
    if isinstance(v, Mapping):
        unknown = set(v) - {"xy", "clearance"}
        if unknown or "xy" not in v or "clearance" not in v:
            raise ValueError(f"{where}: {field} mapping needs exactly 'xy' and 'clearance'")
        xy = _point(v["xy"], f"{where}: {field} xy", dim=2)
        c = _number(v["clearance"], f"{where}: {field} clearance")
        z = float(terrain.height(xy[0], xy[1])) + c
        if d_min is not None and d_min > 0 and c >= d_min:
            z = max(z, band_floor(terrain, d_min, xy[0], xy[1]))
        return np.array([xy[0], xy[1], z])
    return _point(v, f"{where}: {field}")


def band_floor(terrain: Terrain, d_min: float, x: float, y: float) -> float:
    """Lowest altitude at ``(x, y)`` that passes term 2's 3 x 3 test with ``d_min``, metres.

    ``h(x, y) + d_min``, raised until the point is above every grid node of
    the 3 x 3 neighbourhood of SPEC §4 and at least ``d_min`` away from each
    (plus a rounding margin of about 1e-7 relative).
    """
    return float(_kernels.band_floor(terrain.heights, terrain.cell_size, float(d_min),
                                     float(x), float(y)))


def _scenario_from_mapping(d: Any, base: Path, where: str,
                           terrain_cache: dict[str, Terrain],
                           defaults: Mapping[str, Any] | None = None) -> Scenario:
    if not isinstance(d, Mapping):
        raise ValueError(f"{where}: a scenario must be a mapping, got {type(d).__name__}")
    if defaults:
        d = {**defaults, **d}
    unknown = set(d) - _SCENARIO_KEYS
    if unknown:
        raise ValueError(f"{where}: unknown keys {sorted(unknown)} (allowed: "
                         f"{sorted(_SCENARIO_KEYS)})")
    if "terrain" not in d:
        raise ValueError(f"{where}: missing terrain")
    key = json.dumps(d["terrain"], sort_keys=True, default=str)
    if key not in terrain_cache:
        terrain_cache[key] = _terrain_from_spec(d["terrain"], base, where)
    terrain = terrain_cache[key]
    kw: dict[str, Any] = {k: d[k] for k in ("d_min", "d_max", "theta_min", "n_samples",
                                          "weights", "n_min", "n_max", "name", "constraints")
                          if k in d}
    if "source" not in d or "destination" not in d:
        if "seed" not in d:
            missing = "source" if "source" not in d else "destination"
            raise ValueError(f"{where}: missing {missing} (or a 'seed' to draw the endpoints)")
        try:
            rng = as_generator(d["seed"], f"{where}: seed")
            src, dst = random_endpoints(terrain, rng, _number(d.get("d_min", 5.0), "d_min"),
                                        _number(d.get("d_max", 40.0), "d_max"))
        except ValueError as exc:
            raise ValueError(f"{where}: {exc}") from exc
        kw["source"], kw["destination"] = src, dst
    dmin = _number(d.get("d_min", 5.0), f"{where}: d_min")
    if "source" in d:
        kw["source"] = _endpoint(d["source"], terrain, "source", where, dmin)
    if "destination" in d:
        kw["destination"] = _endpoint(d["destination"], terrain, "destination", where, dmin)
    if d.get("observer") is not None:
        kw["observer"] = _endpoint(d["observer"], terrain, "observer", where)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # said once, by the full scenario
            probe = Scenario(terrain=terrain, **kw)
    except ValueError as exc:
        raise ValueError(f"{where}: {exc}") from exc
    threats = d.get("threats", [])
    if isinstance(threats, Mapping):
        threats = _random_threats_spec(threats, probe, where)
    elif isinstance(threats, Sequence) and not isinstance(threats, str):
        threats = [_threat_from_spec(t, f"{where}: threats[{i}]") for i, t in enumerate(threats)]
    else:
        raise ValueError(f"{where}: threats must be a list or a {{seed, count}} mapping")
    return probe.with_(threats=threats)


def _threat_from_spec(t: Any, where: str) -> Threat:
    if not isinstance(t, Mapping):
        raise ValueError(f"{where}: a threat must be a mapping")
    unknown = set(t) - {"centre", "center", "radius", "shape"}
    if unknown:
        raise ValueError(f"{where}: unknown threat keys {sorted(unknown)}")
    centre = t.get("centre", t.get("center"))
    if centre is None or "radius" not in t:
        raise ValueError(f"{where}: a threat needs 'centre' and 'radius'")
    try:
        return Threat(centre=tuple(centre), radius=t["radius"], shape=t.get("shape", "sphere"))
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{where}: {exc}") from exc


def _random_threats_spec(spec: Mapping[str, Any], scenario: Scenario, where: str) -> list[Threat]:
    unknown = set(spec) - {"seed", "count", "shape"}
    if unknown or "seed" not in spec:
        raise ValueError(f"{where}: random threats need 'seed' (and optional 'count', "
                         f"'shape'); unknown keys {sorted(unknown)}")
    count = _integer(spec.get("count", 1), f"{where}: threats count")
    shape = spec.get("shape", "sphere")
    if shape not in THREAT_SHAPES:
        raise ValueError(f"{where}: threat shape must be one of {THREAT_SHAPES}, got {shape!r}")
    return place_threats(scenario, count, as_generator(spec["seed"], f"{where}: threats seed"),
                         shape=shape)


def read_mapping(path: str | os.PathLike[str]) -> Any:
    """Read a YAML (safe loader) or JSON file into plain Python objects."""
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


def write_mapping(path: str | os.PathLike[str], data: Any) -> None:
    """Write ``data`` as YAML or JSON (by suffix), atomically."""
    p = Path(path)
    if p.suffix.lower() == ".json":
        text = json.dumps(data, indent=2) + "\n"
    elif p.suffix.lower() in (".yaml", ".yml"):
        text = yaml.safe_dump(data, sort_keys=False, default_flow_style=None)
    else:
        raise ValueError(f"scenario file must end in .yaml, .yml or .json, got {p.name}")
    atomic_write_text(p, text)


# ---------------------------------------------------------------- scenario sets
class ScenarioSet(Sequence[Scenario]):
    """A named, ordered list of scenarios (one file, SPEC §10)."""

    def __init__(self, scenarios: Sequence[Scenario], name: str = "scenarios") -> None:
        scenarios = list(scenarios)
        if not scenarios:
            raise ValueError("scenario set is empty")
        names = [s.name for s in scenarios]
        dup = {n for n in names if names.count(n) > 1}
        if dup:
            raise ValueError(f"scenario names must be unique in a set, repeated: {sorted(dup)}")
        self._items = scenarios
        self.name = name

    def __len__(self) -> int:
        return len(self._items)

    def __getitem__(self, i):  # type: ignore[override]
        return self._items[i]

    def __iter__(self) -> Iterator[Scenario]:
        return iter(self._items)

    @property
    def names(self) -> list[str]:
        """Scenario names, in order."""
        return [s.name for s in self._items]

    def get(self, name: str) -> Scenario:
        """The scenario called ``name``; ``ValueError`` listing the names otherwise."""
        for s in self._items:
            if s.name == name:
                return s
        raise ValueError(f"unknown scenario_id {name!r}; valid: {self.names}")

    def split(self, test_fraction: float = 0.25, seed: SeedLike = 0
              ) -> tuple[ScenarioSet, ScenarioSet]:
        """A seeded train / test split of the set.

        ``round(test_fraction * len)`` scenarios (at least one, and at least
        one left for training) drawn without replacement by
        ``numpy.random.default_rng(seed)`` form the test set; both keep the
        set's order.  Raises ``ValueError`` for a set of one scenario or a
        fraction outside (0, 1).
        """
        f = _number(test_fraction, "test_fraction")
        if not 0.0 < f < 1.0:
            raise ValueError(f"test_fraction must be in (0, 1), got {test_fraction!r}")
        n = len(self._items)
        if n < 2:
            raise ValueError("a scenario set of one scenario cannot be split")
        k = min(max(1, round(f * n)), n - 1)
        test_idx = set(as_generator(seed).choice(n, size=k, replace=False).tolist())
        train = [s for i, s in enumerate(self._items) if i not in test_idx]
        test = [s for i, s in enumerate(self._items) if i in test_idx]
        return (ScenarioSet(train, name=f"{self.name}-train"),
                ScenarioSet(test, name=f"{self.name}-test"))

    def to_file(self, path: str | os.PathLike[str]) -> None:
        """Write the set as one YAML or JSON file (``{name, scenarios: [...]}``)."""
        base = Path(path).parent
        write_mapping(path, {"name": self.name,
                             "scenarios": [s.to_dict(base) for s in self._items]})

    def __repr__(self) -> str:
        return f"ScenarioSet(name={self.name!r}, scenarios={self.names})"


def load_scenario_set(path: str | os.PathLike[str]) -> ScenarioSet:
    """Read a scenario file or a scenario-set file.

    A set file is a list of scenario mappings, or a mapping with
    ``scenarios:`` (that list), optional ``name:`` and optional
    ``defaults:`` (fields merged into each scenario).  A plain scenario file
    gives a set of one.  A scenario without ``source``/``destination`` but
    with a ``seed`` has its endpoints drawn by :func:`random_endpoints`.
    """
    p = Path(path)
    data = read_mapping(p)
    base = p.parent
    cache: dict[str, Terrain] = {}
    if isinstance(data, list):
        data = {"name": p.stem, "scenarios": data}
    if isinstance(data, Mapping) and "scenarios" in data:
        unknown = set(data) - {"name", "scenarios", "defaults"}
        if unknown:
            raise ValueError(f"{p.name}: unknown keys {sorted(unknown)} "
                             "(allowed: name, scenarios, defaults)")
        items = data["scenarios"]
        if not isinstance(items, Sequence) or isinstance(items, str):
            raise ValueError(f"{p.name}: 'scenarios' must be a list")
        if not items:
            raise ValueError(f"{p.name}: scenario set is empty")
        defaults = data.get("defaults") or {}
        if not isinstance(defaults, Mapping):
            raise ValueError(f"{p.name}: 'defaults' must be a mapping")
        scen = []
        for i, item in enumerate(items):
            where = f"{p.name}: scenarios[{i}]"
            s = _scenario_from_mapping(item, base, where, cache, defaults)
            if not (isinstance(item, Mapping) and "name" in item) and "name" not in defaults:
                s = s.with_(name=f"{p.stem}-{i}")
            scen.append(s)
        return ScenarioSet(scen, name=str(data.get("name", p.stem)))
    s = _scenario_from_mapping(data, base, p.name, cache)
    if not (isinstance(data, Mapping) and "name" in data):
        s = s.with_(name=p.stem)
    return ScenarioSet([s], name=p.stem)


# ------------------------------------------------------------------ random
def place_threats(scenario: Scenario, count: int, rng: np.random.Generator,
                  shape: str = "sphere") -> list[Threat]:
    """Place ``count`` threats where they matter: across the straight route.

    Each centre lies near the segment source–destination at a fraction drawn
    from ``[0.3, 0.7]`` of its length, moved sideways by up to a third of
    its radius, with radius ``[0.06, 0.12]`` of the terrain's diagonal.
    Sphere centres sit at the altitude of the straight route there.  A
    radius that would cover an endpoint is shrunk to leave it 10 % of the
    distance outside (no draw changes), so every endpoint stays feasible.
    """
    if count < 0:
        raise ValueError(f"threats count must be >= 0, got {count}")
    t = scenario.terrain
    a, b = scenario.source, scenario.destination
    diag = math.hypot(t.x_max, t.y_max)
    d = b[:2] - a[:2]
    norm = float(np.hypot(*d)) or 1.0
    perp = np.array([-d[1], d[0]]) / norm
    out = []
    for _ in range(count):
        f = rng.uniform(0.3, 0.7)
        r = rng.uniform(0.06, 0.12) * diag
        off = rng.uniform(-1.0, 1.0) * r / 3.0
        cxy = a[:2] + f * d + off * perp
        cxy = np.clip(cxy, 0.0, [t.x_max, t.y_max])
        cz = float(a[2] + f * (b[2] - a[2])) if shape == "sphere" else 0.0
        c = np.array([cxy[0], cxy[1], cz])
        for e in (a, b):
            dist = float(np.hypot(*(e[:2] - c[:2]))) if shape == "cylinder" else \
                float(np.linalg.norm(e - c))
            if dist < 1.1 * r:
                r = dist / 1.1
        if r <= 0.0:
            continue
        out.append(Threat(centre=(float(cxy[0]), float(cxy[1]), cz), radius=float(r),
                          shape=shape))
    return out


def random_endpoints(terrain: Terrain, rng: np.random.Generator, d_min: float = 5.0,
                     d_max: float = 40.0) -> tuple[np.ndarray, np.ndarray]:
    """Source and destination near opposite corners, at a feasible height.

    A random diagonal and direction, each point 5–15 % in from the edges,
    ``z = h(x, y) + U(d_min, d_max)``, raised where the 3 x 3 clearance test
    of term 2 needs it (:func:`lift_to_band`), so each endpoint passes its
    own sample's clearance tests.  Returns two ``(3,)`` arrays, metres.
    """
    ext = np.array([terrain.x_max, terrain.y_max])
    lo = rng.uniform(0.05, 0.15, 2) * ext
    hi = ext - rng.uniform(0.05, 0.15, 2) * ext
    if rng.random() < 0.5:  # the other diagonal
        lo[1], hi[1] = hi[1], lo[1]
    if rng.random() < 0.5:  # the other direction
        lo, hi = hi, lo
    c = rng.uniform(d_min, d_max, 2)
    z = [lift_to_band(terrain, d_min, d_max, p[0], p[1], float(terrain.height(p[0], p[1])) + ci)
         for p, ci in ((lo, c[0]), (hi, c[1]))]
    return np.array([lo[0], lo[1], z[0]]), np.array([hi[0], hi[1], z[1]])


def lift_to_band(terrain: Terrain, d_min: float, d_max: float, x: float, y: float,
                 z: float) -> float:
    """``z`` raised to :func:`band_floor` where it fails the 3 x 3 clearance test, but
    not above ``h(x, y) + d_max`` (on slopes steeper than the band allows), metres."""
    lo = band_floor(terrain, d_min, x, y)
    h = float(terrain.height(x, y))
    hi = h + d_max * (1.0 - 1e-12)  # just inside the band's top, whatever the rounding
    return min(max(float(z), lo), hi)


def random_scenario(rng: SeedLike = None, size: int = 128, kind: str = "smooth",
                    n_threats: int = 1, threat_shape: str = "sphere",
                    max_height: float = 60.0, name: str | None = None,
                    **overrides: Any) -> Scenario:
    """A seeded random scenario.

    The terrain is ``hills`` (``kind="smooth"``) or ``diamond_square``
    (``kind="rough"``) with a seed drawn from ``rng``; the endpoints lie near
    opposite corners (a random diagonal and direction, 5–15 % in from the
    edges) at a feasible height (``h + U(d_min, d_max)``); threats are placed
    across the straight route (:func:`place_threats`).  ``overrides`` are
    further :class:`Scenario` fields (``d_min``, ``weights``, ...).
    """
    rng = as_generator(rng, "rng")
    if kind not in ("smooth", "rough"):
        raise ValueError(f"kind must be 'smooth' or 'rough', got {kind!r}")
    tseed = int(rng.integers(0, 2**31 - 1))
    if kind == "smooth":
        terrain = Terrain.hills(size, n_hills=40, max_height=max_height, seed=tseed)
    else:
        terrain = Terrain.diamond_square(size, roughness=0.6, max_height=max_height, seed=tseed)
    src, dst = random_endpoints(terrain, rng, float(overrides.get("d_min", 5.0)),
                                float(overrides.get("d_max", 40.0)))
    base = Scenario(terrain=terrain, source=src, destination=dst,
                    name=name or f"random-{kind}-{tseed}", **overrides)
    return base.with_(threats=place_threats(base, n_threats, rng, shape=threat_shape))
