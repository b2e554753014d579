"""A planned path checked and georeferenced once: the :class:`Track` every format writes.

:func:`build_track` checks the scenario and the control points, evaluates the
path (its cost detail at the constraint samples, SPEC §4) and its flown-check
certificate, and computes, once, what the formats of
:mod:`uavpath_env.export.formats` need: the samples in the world frame and in
the DEM's CRS, the distance along the curve, the ground under each sample and
the heights above ground and above sea, the C1–C4 violations of each sample.
The WGS84 coordinates (pyproj) are computed on first use and kept, so a plan
with only ``path.json`` and ``waypoints.csv`` never needs pyproj.
"""

from __future__ import annotations

from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from uavpath_env.model import geo
from uavpath_env.model.certificate import FlownCheck
from uavpath_env.model.cost import CostDetail, CostModel
from uavpath_env.model.paths import as_control_points
from uavpath_env.model.scenario import Scenario

__all__ = [
    "ALTITUDE_MODES",
    "CONSTRAINTS",
    "Track",
    "arc_length",
    "build_track",
    "check_altitude",
    "check_scenario",
    "cost_detail",
    "ground_heights",
    "violation_mask",
]

#: Constraint labels of terms 1-4 (SPEC §4), as reports name them.
CONSTRAINTS = (("C1", "collision"), ("C2", "clearance"), ("C3", "curvature"), ("C4", "threat"))

#: Altitude references of the WGS84 outputs.
ALTITUDE_MODES = ("terrain", "amsl")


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


class Track:
    """One planned path, checked and transformed once (build it with :func:`build_track`).

    Attributes
    ----------
    scenario : Scenario
    points : (n, 3) float64 ndarray
        The control points (world frame, metres).
    detail : CostDetail
        ``CostModel(scenario).evaluate_detailed(points)``.
    samples : (m, 3) float64 ndarray
        The curve's constraint samples (world frame, metres): the waypoints.
    distance : (m,) float64 ndarray
        Chord length along the samples from the first (metres).
    ground : (m,) float64 ndarray
        The DEM's height under each sample (metres, the DEM's vertical datum).
    agl : (m,) float64 ndarray
        Height above ground, ``samples[:, 2] - ground`` (metres).
    amsl : (m,) float64 ndarray
        The world ``z`` of each sample (metres above the DEM's datum, usually sea level).
    violations : (m, 4) bool ndarray
        Sample ``i`` violates C1..C4.
    easting_northing : (m, 2) float64 ndarray or None
        The samples in the DEM's CRS (``None`` for a terrain in a local frame).
    ends : (2, 3) float64 ndarray
        Source and destination (world frame).
    ends_ground : (2,) float64 ndarray
        The ground under them (metres).
    home_ground : float
        The ground under the source (metres), a QGroundControl plan's home.
    crs : str or None
        The DEM's CRS.
    """

    def __init__(
        self,
        scenario: Scenario,
        points: np.ndarray,
        detail: CostDetail,
        flown: FlownCheck | None = None,
    ) -> None:
        s = scenario
        self.scenario = s
        self.points = points
        self.detail = detail
        self._flown = flown
        S = detail.samples
        self.samples = S
        self.distance = arc_length(S)
        self.ground = ground_heights(s, S)
        self.agl = S[:, 2] - self.ground
        self.amsl = S[:, 2].copy()
        self.violations = violation_mask(detail)
        georef = s.terrain.georef
        self.crs: str | None = None if georef is None else georef.crs
        self.easting_northing = geo.to_crs(s.terrain, S[:, :2]) if georef is not None else None
        self.ends = np.vstack([s.source, s.destination])
        self.ends_ground = ground_heights(s, self.ends)
        self.home_ground = float(s.terrain.height(s.source[0], s.source[1]))

    # ------------------------------------------------------------------ the certificate
    @property
    def flown(self) -> FlownCheck:
        """The flown-check certificate of the path (SPEC §4), computed once."""
        if self._flown is None:
            self._flown = CostModel(self.scenario).flown_check(self.points)
        return self._flown

    # ------------------------------------------------------------------ heights
    def altitudes(self, altitude: str) -> np.ndarray:
        """``(m,)`` sample heights: above ground (``"terrain"``) or the world z (``"amsl"``)."""
        return self.agl if check_altitude(altitude) == "terrain" else self.amsl

    def ends_altitudes(self, altitude: str) -> np.ndarray:
        """``(2,)`` heights of source and destination, as :meth:`altitudes`."""
        if check_altitude(altitude) == "terrain":
            return self.ends[:, 2] - self.ends_ground
        return self.ends[:, 2].copy()

    # ------------------------------------------------------------------ WGS84 (pyproj)
    def wgs84_problem(self) -> str:
        """Why the WGS84 formats cannot be written (a local frame, pyproj missing), or ``""``."""
        g = self.scenario.terrain.georef
        if g is None:
            return (
                "the terrain is in a local frame (no GeoTIFF georeferencing or .npz "
                "origin), so there are no WGS84 coordinates"
            )
        if g.crs is None:
            return f"the terrain's CRS is unknown ({g.note}), so there are no WGS84 coordinates"
        if not geo.pyproj_available():
            return f"WGS84 coordinates need pyproj: {geo.GEO_INSTALL_HINT}"
        return ""

    def require_wgs84(self, what: str) -> np.ndarray:
        """:attr:`wgs84`, or ``ValueError`` naming ``what`` for a terrain in a local frame."""
        geo.require_georef(self.scenario.terrain, what)
        return self.wgs84

    @cached_property
    def wgs84(self) -> np.ndarray:
        """``(m, 3)`` longitude, latitude (degrees) and world z of the samples."""
        return geo.to_wgs84(self.scenario.terrain, self.samples)

    @cached_property
    def ends_wgs84(self) -> np.ndarray:
        """``(2, 3)`` WGS84 longitude, latitude and z of source and destination."""
        return geo.to_wgs84(self.scenario.terrain, self.ends)

    @cached_property
    def home_wgs84(self) -> np.ndarray:
        """``(3,)`` WGS84 longitude, latitude and height of the ground under the source."""
        s = self.scenario
        return geo.to_wgs84(s.terrain, [[s.source[0], s.source[1], self.home_ground]])[0]

    @cached_property
    def threat_rings(self) -> list[np.ndarray]:
        """Each threat's ground footprint as a closed counter-clockwise WGS84 ring, ``(65, 2)``."""
        return [
            _ring(self.scenario, t.centre[0], t.centre[1], t.radius) for t in self.scenario.threats
        ]


def _ring(s: Scenario, cx: float, cy: float, r: float, k: int = 64) -> np.ndarray:
    a = np.linspace(0.0, 2.0 * np.pi, k + 1)
    a[-1] = 0.0  # closed ring: the last position equals the first exactly
    pts = np.column_stack([cx + r * np.cos(a), cy + r * np.sin(a), np.zeros(k + 1)])
    ll = geo.to_wgs84(s.terrain, pts)[:, :2]
    # RFC 7946 rings run counter-clockwise; a north-down raster mirrors them
    area = np.sum(ll[:-1, 0] * ll[1:, 1] - ll[1:, 0] * ll[:-1, 1])
    return ll if area > 0 else ll[::-1]


def build_track(
    scenario: Scenario,
    points: ArrayLike,
    *,
    detail: CostDetail | None = None,
    flown: FlownCheck | None = None,
) -> Track:
    """Check ``scenario`` and ``points`` (``(n, 3)`` control points) and build their :class:`Track`.

    ``detail`` and ``flown`` are the path's cost detail and certificate when
    the caller has them already (they are computed otherwise; the
    certificate on first use).  ``ValueError`` naming the field for bad input.
    """
    s = check_scenario(scenario)
    P = as_control_points(points, "points")
    d = detail if detail is not None else CostModel(s).evaluate_detailed(P)
    return Track(s, P, d, flown)
