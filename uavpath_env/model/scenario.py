"""Scenarios: one planning problem each (SPEC §2), and named sets of them.

A scenario holds the terrain, the endpoints, the threat zones, the observer
for line of sight, the clearance band, the curvature limit, the number of
curve samples, the weights of the six cost terms and the thresholds on the
number of control points.  All lengths are metres in world coordinates.

The rest of the scenario layer lives beside this model:
:mod:`uavpath_env.model.threat` (the threat zones),
:mod:`uavpath_env.model.scenario_io` reads and writes scenario files (SPEC
§10) and registers itself as the file format the methods here use
(:func:`use_file_format`), :mod:`uavpath_env.model.visibility` caches the
line-of-sight raster, :mod:`uavpath_env.model.placement` places endpoints and
threats and :mod:`uavpath_env.model.generators` draws random scenarios.
"""

from __future__ import annotations

import math
import os
import warnings
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol, overload

import numpy as np

from uavpath_env.model import _csamples, _kernels, rules
from uavpath_env.model.terrain import SeedLike, Terrain, as_generator
from uavpath_env.model.threat import THREAT_SHAPES, Threat
from uavpath_env.model.validation import (
    MAX_THREATS,
    as_point,
    check_choice,
    check_int,
    check_number,
)
from uavpath_env.model.visibility import lazy_visibility, visibility_raster

if TYPE_CHECKING:
    from collections.abc import Mapping

__all__ = [
    "CONSTRAINTS",
    "MAX_SAMPLES",
    "THREAT_SHAPES",
    "WEIGHT_PRESETS",
    "Scenario",
    "ScenarioSet",
    "Threat",
    "use_file_format",
]

#: Weight presets of the paper's Table 3 (w1..w6).
WEIGHT_PRESETS: dict[str, tuple[float, ...]] = {
    "line_of_sight": (0.30, 0.10, 0.30, 0.15, 0.10, 0.05),
    "shortest_path": (0.30, 0.15, 0.30, 0.15, 0.10, 0.0),
    "equal": (0.2, 0.2, 0.2, 0.2, 0.2, 0.0),
}

#: Constraint handling modes (SPEC §4 "Total cost"); the first is the default.
CONSTRAINTS = ("feasibility_first", "weighted")
#: Most curve samples a scenario may ask for (the cost of one evaluation grows with it).
MAX_SAMPLES = 10_000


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
        Thresholds on the number of control points (``2 <= n_min <= n_max``);
        ``n_max`` may be ``"auto"``: :func:`uavpath_env.model.rules.auto_n_max`
        (``max(15, 2 V)`` with ``V`` the straight route's terrain-following
        demand), resolved to an integer here, with ``n_samples`` raised to
        ``3 n_max`` where it is smaller.
    name : str
        A label used in reports.
    constraints : {"feasibility_first", "weighted"}
        How the total cost treats the constraints C1–C4 (SPEC §4):
        feasible paths first (default), or the paper's weighted sum.
    resolution : float, optional
        Metres: in ``feasibility_first`` the longest stretch of curve between
        two points where C1, C2 and C4 are tested (the constraint samples of
        SPEC §4), and the flown check's spacing times 8 in either mode;
        ``> 0``.  Default (``None``): the terrain's ``cell_size``.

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
    resolution: Any = None
    _cache: dict[str, Any] = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        """Validate and normalise every field; warn about endpoints and weights."""
        if not isinstance(self.terrain, Terrain):
            raise ValueError(f"terrain must be a uavpath_env.Terrain, got {type(self.terrain)}")
        self._set_points()
        self._set_threats()
        self._set_limits()
        object.__setattr__(self, "weights", _weights(self.weights))
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"name must be a non-empty string, got {self.name!r}")
        check_choice(self.constraints, "constraints", CONSTRAINTS)
        self._set_resolution()
        if np.array_equal(self.source, self.destination):
            raise ValueError(
                f"source and destination must differ (the length term divides by "
                f"|destination - source|), both are {self.source.tolist()}"
            )
        self._check_endpoints()
        if self.constraints == "feasibility_first":
            _warn_weights(self.weights)

    def _set_points(self) -> None:
        t = self.terrain
        for fname in ("source", "destination"):
            p = as_point(getattr(self, fname), fname)
            if not bool(t.contains(p[0], p[1])):
                raise ValueError(
                    f"{fname} {tuple(p)} is outside the terrain extent "
                    f"[0, {t.x_max}] x [0, {t.y_max}]"
                )
            object.__setattr__(self, fname, p)
        if self.observer is not None:
            object.__setattr__(self, "observer", as_point(self.observer, "observer"))

    def _set_threats(self) -> None:
        threats = self.threats
        if isinstance(threats, Threat):
            threats = (threats,)
        try:
            threats = tuple(threats)
        except TypeError as exc:
            raise ValueError(f"threats must be a sequence of Threat, got {threats!r}") from exc
        if len(threats) > MAX_THREATS:
            raise ValueError(f"threats: at most {MAX_THREATS:,}, got {len(threats):,}")
        for th in threats:
            if not isinstance(th, Threat):
                raise ValueError(f"threats must hold Threat objects, got {th!r}")
        object.__setattr__(self, "threats", threats)

    def _set_limits(self) -> None:
        """``d_min``, ``d_max``, ``theta_min``, ``n_samples``, ``n_min``, ``n_max``."""
        d_min = check_number(self.d_min, "d_min", low=0.0, strict=True)
        values = {
            "d_min": d_min,
            "d_max": check_number(
                self.d_max,
                "d_max",
                low=d_min,
                strict=True,
                expected=f"a finite number > d_min ({d_min})",
            ),
            "theta_min": check_number(
                self.theta_min,
                "theta_min",
                low=0.0,
                high=180.0,
                strict=True,
                expected="in (0, 180) degrees",
            ),
            "n_samples": check_int(self.n_samples, "n_samples", low=2, integral_float=True),
        }
        if values["n_samples"] > MAX_SAMPLES:
            raise ValueError(
                f"n_samples must be <= {MAX_SAMPLES:,} (each evaluation samples "
                f"the curve that often), got {self.n_samples!r}"
            )
        n_min = values["n_min"] = check_int(self.n_min, "n_min", low=2, integral_float=True)
        auto = isinstance(self.n_max, str) and self.n_max == "auto"
        self._cache["n_max_auto"] = auto
        if auto:  # SPEC §2: the project's rule (uavpath_env.model.rules), resolved now
            values["n_max"] = max(
                n_min,
                rules.auto_n_max(
                    self.terrain, self.source, self.destination, values["d_min"], values["d_max"]
                ),
            )
            values["n_samples"] = min(MAX_SAMPLES, max(values["n_samples"], 3 * values["n_max"]))
        else:
            values["n_max"] = check_int(
                self.n_max,
                "n_max",
                low=n_min,
                integral_float=True,
                expected=f"an integer >= n_min ({n_min}) or 'auto'",
            )
            if values["n_max"] > rules.AUTO_N_MAX_LIMIT:
                raise ValueError(
                    f"n_max must be <= {rules.AUTO_N_MAX_LIMIT:,} (a third of the most "
                    f"samples a scenario may have), got {self.n_max!r}"
                )
        for fname, v in values.items():
            object.__setattr__(self, fname, v)

    def _set_resolution(self) -> None:
        """``resolution``: a positive finite number of metres (default the cell size)."""
        given = self.resolution is not None
        self._cache["resolution_given"] = given
        r = (
            check_number(
                self.resolution,
                "resolution",
                low=0.0,
                strict=True,
                expected="a positive finite number of metres",
            )
            if given
            else float(self.terrain.cell_size)
        )
        object.__setattr__(self, "resolution", r)

    @property
    def n_max_auto(self) -> bool:
        """Whether ``n_max`` was ``"auto"`` (resolved by ``uavpath_env.model.rules.auto_n_max``)."""
        return bool(self._cache.get("n_max_auto", False))

    @property
    def resolution_given(self) -> bool:
        """Whether ``resolution`` was set explicitly (else it follows the terrain's cell size)."""
        return bool(self._cache.get("resolution_given", True))

    @property
    def m0(self) -> int:
        """``M0`` of SPEC §4: the scenario's own count that normalizes terms 1, 2 and 4.

        ``max(m, 1 + ceil(L0 / resolution - 1e-9))`` in ``feasibility_first``,
        ``m`` (the model samples) in ``weighted``.
        """
        m = self.n_samples
        if self.constraints == "weighted":
            return m
        return max(m, 1 + math.ceil(self.straight_length / self.resolution - 1e-9))

    def endpoint_tests(self) -> dict[str, list[str]]:
        """List the constraint tests each endpoint fails as a curve sample (SPEC §4).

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
                raise ValueError(
                    f"{fname} is below the ground: z = {p[2]:g} m under the "
                    f"terrain height {h:g} m at ({p[0]:g}, {p[1]:g})"
                )
        tests = self.endpoint_tests()
        for fname, failed in tests.items():
            if failed:
                warnings.warn(
                    f"scenario {self.name!r}: the {fname} fails its own sample's "
                    f"test{'s' if len(failed) > 1 else ''} {', '.join(failed)}, so no "
                    "path can be feasible",
                    UserWarning,
                    stacklevel=4,
                )
        if self.constraints != "feasibility_first":
            return
        for fname, short in self.endpoint_margins().items():
            if short and not tests[fname]:
                what = ", ".join(f"{k} {v:.3g} m short" for k, v in short.items())
                warnings.warn(
                    f"scenario {self.name!r}: the {fname} lacks the flown check's margins "
                    f"({what}; SPEC §4), so no path can be certified",
                    UserWarning,
                    stacklevel=4,
                )

    def endpoint_margins(self) -> dict[str, dict[str, float]]:
        """How far each endpoint is short of the margins a certified path needs there (SPEC §4).

        The flown check asks every point of a certified path for ``r / 2``
        of clearance to every node a nearby 3 x 3 test can reach, of node gap
        and of threat distance, and ``(1 + G) r / 2`` of floor, band and
        height, with ``r = resolution / 8``.  Returns ``{"source": {...},
        "destination": {...}}``, each mapping the margins it lacks to the
        shortfall in metres (empty when it has them all).
        """
        t = self.terrain
        r = self.resolution / 8.0
        out = np.empty((2, 7))
        _csamples.point_margins(
            np.ascontiguousarray(np.stack([self.source, self.destination])),
            t.heights,
            t.cell_size,
            self.d_min,
            self.d_max,
            self.threat_array,
            r,
            out,
        )
        res: dict[str, dict[str, float]] = {}
        names = ("clearance", "node gap", "floor", "band top", "threat", "height")
        for row, fname in zip(out, ("source", "destination")):
            G = row[6]
            need = [0.5 * r, 0.5 * r, (1 + G) * 0.5 * r, (1 + G) * 0.5 * r, 0.5 * r]
            need.append((1 + G) * 0.5 * r)
            res[fname] = {names[q]: float(need[q] - row[q]) for q in range(6) if row[q] < need[q]}
        return res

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
        return float(max(self.terrain.max_height + self.d_max, self.source[2], self.destination[2]))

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
    def lazy_visibility(self) -> np.ndarray:
        """The visibility raster the cost kernels read: NaN at the nodes not traced yet.

        ``(ny, nx)`` float64, metres; shared by every cost model of this
        terrain and observer, traced node by node as the kernels read it
        (:func:`uavpath_env.model.visibility.lazy_visibility`).  Values are
        those of :attr:`visibility`, bit for bit.
        """
        return lazy_visibility(self.terrain, self.observer_point)

    @property
    def visibility(self) -> np.ndarray:
        """Minimum visible height raster ``V`` (ny, nx), metres (SPEC §4, f6).

        Computed once, on first use, and cached with the scenario.  Rasters
        of large terrains (more than 65,536 nodes) are also cached on disk,
        in ``$UAVPATH_CACHE`` (default ``~/.cache/uavpath``), keyed by a hash
        of the heights, cell size and observer.
        """
        if "visibility" not in self._cache:
            self._cache["visibility"] = visibility_raster(self.terrain, self.observer_point)
        return self._cache["visibility"]

    def with_(self, **changes: Any) -> Scenario:
        """Return a copy with some fields replaced (validated again)."""
        kw = {f: getattr(self, f) for f in _FIELDS}
        if not self.resolution_given:
            kw["resolution"] = None  # the default follows a new terrain's cell size
        if self.n_max_auto:
            kw["n_max"] = "auto"  # resolved again for the new fields
        kw.update(changes)
        return Scenario(**kw)

    def __eq__(self, other: object) -> bool:
        """Compare every field (arrays element-wise)."""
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
        """Name, terrain, endpoints and number of threats."""
        return (
            f"Scenario(name={self.name!r}, terrain={self.terrain!r}, "
            f"source={self.source.tolist()}, destination={self.destination.tolist()}, "
            f"threats={len(self.threats)})"
        )

    # ---------------------------------------------------------------- files
    def to_dict(self, base_dir: str | os.PathLike[str] | None = None) -> dict[str, Any]:
        """Describe the scenario as a plain mapping in the scenario-file format (SPEC §10).

        A terrain read from a file is written as a path relative to
        ``base_dir``; a generated one as its generator and parameters.  A
        terrain with no known origin cannot be described and raises
        ``ValueError`` (use :meth:`to_file`, which writes its heights beside
        the scenario file).  See :func:`uavpath_env.model.scenario_io.scenario_to_dict`.
        """
        return _file_format().scenario_to_dict(self, base_dir)

    def to_file(self, path: str | os.PathLike[str]) -> None:
        """Write this scenario as YAML (``.yaml``/``.yml``) or JSON (``.json``), atomically.

        A terrain with no file or generator behind it is saved as
        ``<stem>.terrain.npz`` next to ``path`` and referenced from it.
        See :func:`uavpath_env.model.scenario_io.scenario_to_file`.
        """
        _file_format().scenario_to_file(self, path)

    @classmethod
    def from_dict(
        cls, d: Mapping[str, Any], base_dir: str | os.PathLike[str] = ".", where: str = "scenario"
    ) -> Scenario:
        """Build a scenario from a scenario-file mapping (SPEC §10).

        ``base_dir`` resolves relative terrain paths.  ``where`` prefixes error
        messages (e.g. the file name).  See
        :func:`uavpath_env.model.scenario_io.scenario_from_dict`.
        """
        return _file_format().scenario_from_dict(d, base_dir, where)

    @classmethod
    def from_file(
        cls,
        path: str | os.PathLike[str],
        name: str | None = None,
        defaults: Mapping[str, Any] | None = None,
    ) -> Scenario:
        """Read a scenario file, or one scenario (by ``name``, default the first) of a set.

        ``defaults`` gives fields the file does not (``{"n_max": "auto"}``).
        """
        sset = _file_format().load_scenario_set(path, defaults)
        if name is None:
            return sset[0]
        return sset.get(name)


class FileFormat(Protocol):
    """What reads and writes scenario files (SPEC §10): :mod:`uavpath_env.model.scenario_io`."""

    def scenario_to_dict(
        self, s: Scenario, base_dir: str | os.PathLike[str] | None = None
    ) -> dict[str, Any]: ...

    def scenario_to_file(self, s: Scenario, path: str | os.PathLike[str]) -> None: ...

    def scenario_from_dict(
        self, d: Mapping[str, Any], base_dir: str | os.PathLike[str] = ".", where: str = "scenario"
    ) -> Scenario: ...

    def load_scenario_set(
        self, path: str | os.PathLike[str], defaults: Mapping[str, Any] | None = None
    ) -> ScenarioSet: ...

    def scenario_set_to_file(self, sset: ScenarioSet, path: str | os.PathLike[str]) -> None: ...


_FORMAT: list[FileFormat] = []


def use_file_format(fmt: FileFormat) -> None:
    """Register the scenario-file format (done by :mod:`uavpath_env.model.scenario_io` on import).

    The file methods of :class:`Scenario` and :class:`ScenarioSet` call it;
    the class does not import its reader, which builds scenarios (the
    dependency runs from the format to the class, never back).
    """
    _FORMAT[:] = [fmt]


def _file_format() -> FileFormat:
    if not _FORMAT:
        raise RuntimeError(
            "no scenario-file format registered: import uavpath_env (or "
            "uavpath_env.model.scenario_io) first"
        )
    return _FORMAT[0]


_FIELDS = (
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
    "name",
    "constraints",
    "resolution",
)


_TEST_NAMES = ("collision", "clearance (3 x 3 within d_min)", "clearance (above d_max)", "threat")


def _point_tests(s: Scenario, pts: np.ndarray) -> list[list[str]]:
    """For each point ``(k, 3)``, the names of the sample tests of SPEC §4 it fails."""
    t = s.terrain
    out = np.empty((pts.shape[0], 4))
    _kernels.point_terms(
        np.ascontiguousarray(pts, dtype=np.float64),
        t.heights,
        t.cell_size,
        s.d_min,
        s.d_max,
        s.threat_array,
        s.constraints == "feasibility_first",
        out,
    )
    fails = np.column_stack([out[:, 0] <= 0.0, out[:, 1] > 0.0, out[:, 2] > 0.0, out[:, 3] > 0.0])
    return [[_TEST_NAMES[q] for q in range(4) if row[q]] for row in fails]


def _warn_weights(w: np.ndarray) -> None:
    """Warn about weights that leave ``feasibility_first`` without a pull (SPEC §4).

    No objective (``w5 = w6 = 0``) or no constraint gradient (a zero among
    ``w1..w4``); the warning names them.
    """
    if w[4] == 0.0 and w[5] == 0.0:
        warnings.warn(
            f"weights {w.tolist()}: w5 = w6 = 0 leaves no objective under "
            "constraints='feasibility_first' (every feasible path costs 0)",
            UserWarning,
            stacklevel=5,
        )
    zero = [f"w{q + 1}" for q in range(4) if w[q] == 0.0]
    if len(zero) == 4:
        warnings.warn(
            f"weights {w.tolist()}: every constraint weight (w1..w4) is 0, so under "
            "constraints='feasibility_first' all infeasible paths cost the same "
            "and the search gets no pull towards feasibility; give the "
            "constraints weights or use constraints='weighted'",
            UserWarning,
            stacklevel=5,
        )
    elif zero:
        warnings.warn(
            f"weights {w.tolist()}: {', '.join(zero)} = 0, so that constraint gives "
            "no gradient under constraints='feasibility_first' (it still decides "
            "feasibility)",
            UserWarning,
            stacklevel=5,
        )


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
        """Return the number of scenarios."""
        return len(self._items)

    @overload
    def __getitem__(self, i: int) -> Scenario: ...

    @overload
    def __getitem__(self, i: slice) -> list[Scenario]: ...

    def __getitem__(self, i: int | slice) -> Scenario | list[Scenario]:
        """Return scenario ``i`` (a list for a slice)."""
        return self._items[i]

    def __iter__(self) -> Iterator[Scenario]:
        """Iterate over the scenarios in order."""
        return iter(self._items)

    @property
    def names(self) -> list[str]:
        """Scenario names, in order."""
        return [s.name for s in self._items]

    def get(self, name: str) -> Scenario:
        """Return the scenario called ``name``; ``ValueError`` listing the names otherwise."""
        for s in self._items:
            if s.name == name:
                return s
        raise ValueError(f"unknown scenario_id {name!r}; valid: {self.names}")

    def split(
        self, test_fraction: float = 0.25, seed: SeedLike = 0
    ) -> tuple[ScenarioSet, ScenarioSet]:
        """Split the set into seeded train and test sets.

        ``round(test_fraction * len)`` scenarios (at least one, and at least
        one left for training) drawn without replacement by
        ``numpy.random.default_rng(seed)`` form the test set; both keep the
        set's order.  Raises ``ValueError`` for a set of one scenario or a
        fraction outside (0, 1).
        """
        f = check_number(test_fraction, "test_fraction", low=0.0, high=1.0, strict=True)
        n = len(self._items)
        if n < 2:
            raise ValueError("a scenario set of one scenario cannot be split")
        k = min(max(1, round(f * n)), n - 1)
        test_idx = set(as_generator(seed).choice(n, size=k, replace=False).tolist())
        train = [s for i, s in enumerate(self._items) if i not in test_idx]
        test = [s for i, s in enumerate(self._items) if i in test_idx]
        return (
            ScenarioSet(train, name=f"{self.name}-train"),
            ScenarioSet(test, name=f"{self.name}-test"),
        )

    def to_file(self, path: str | os.PathLike[str]) -> None:
        """Write the set as one YAML or JSON file (``{name, scenarios: [...]}``)."""
        _file_format().scenario_set_to_file(self, path)

    def __repr__(self) -> str:
        """Name and scenario names."""
        return f"ScenarioSet(name={self.name!r}, scenarios={self.names})"
