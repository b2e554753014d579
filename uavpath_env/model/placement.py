"""Where endpoints and threats go: the clearance floor, the flown check's margins, placement.

- :func:`band_floor`, :func:`point_margins`, :func:`certifiable_floor`,
  :func:`lift_to_band`: the lowest altitude at a point that passes the 3 x 3
  clearance test of SPEC §4 and, at the flown spacing ``r``, keeps the flown
  check's margins (an endpoint below it can be in no certified path);
- :func:`place_threats`: threats across the straight route, never covering
  an endpoint;
- :func:`random_endpoints`: seeded source and destination near opposite
  corners.

Every function draws from the ``numpy.random.Generator`` it is given, in a
fixed order.  Whole random scenarios are drawn by
:mod:`uavpath_env.model.generators`.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from uavpath_env.model import _csamples, _kernels
from uavpath_env.model.terrain import Terrain
from uavpath_env.model.threat import Threat

if TYPE_CHECKING:
    from uavpath_env.model.scenario import Scenario

__all__ = [
    "band_floor",
    "certifiable_floor",
    "lift_to_band",
    "place_route_threats",
    "place_threats",
    "point_margins",
    "random_endpoints",
]


def band_floor(terrain: Terrain, d_min: float, x: float, y: float) -> float:
    """Lowest altitude at ``(x, y)`` that passes term 2's 3 x 3 test with ``d_min``, metres.

    ``h(x, y) + d_min``, raised until the point is above every grid node of
    the 3 x 3 neighbourhood of SPEC §4 and at least ``d_min`` away from each
    (plus a rounding margin of about 1e-7 relative).

    Parameters
    ----------
    terrain : Terrain
        The terrain.
    d_min : float
        The safety distance, metres.
    x, y : float
        The point, metres.

    Returns
    -------
    float
        The altitude, metres.
    """
    return float(
        _kernels.band_floor(terrain.heights, terrain.cell_size, float(d_min), float(x), float(y))
    )


def point_margins(
    terrain: Terrain, d_min: float, d_max: float, x: float, y: float, z: float, r: float
) -> tuple[float, float]:
    """How far ``(x, y, z)`` is below the flown check's requirements at spacing ``r``, metres.

    Returns ``(low, high)``: how much the point must rise (clearance, node gap,
    floor and height, SPEC §4) and how much it must sink (the band's top) to
    keep the margins a certified path needs there; 0 where it has them.
    """
    out = np.empty((1, 7))
    _csamples.point_margins(
        np.array([[x, y, z]], dtype=np.float64),
        terrain.heights,
        terrain.cell_size,
        float(d_min),
        float(d_max),
        np.zeros((0, _kernels.THREAT_COLS)),
        float(r),
        out,
    )
    clear, gap, floor, band, _thr, height, G = out[0].tolist()
    half, need = 0.5 * r, (1.0 + G) * 0.5 * r
    low = max(0.0, half - clear, half - gap, need - floor, need - height)
    return low, max(0.0, need - band)


def certifiable_floor(terrain: Terrain, d_min: float, x: float, y: float, r: float) -> float:
    """Lowest altitude at ``(x, y)`` with the flown check's margins at spacing ``r``, metres.

    :func:`band_floor`, raised until the point keeps ``r / 2`` from ``d_min``
    to every node that the 3 x 3 test of a point within ``r / 2`` can reach
    and ``(1 + G) r / 2`` above ``h + d_min`` (SPEC §4): an endpoint below it
    can be in no certified path.  ``r = 0`` gives :func:`band_floor`.
    """
    z = band_floor(terrain, d_min, x, y)
    if r <= 0.0:
        return z
    for _ in range(60):
        low, _ = point_margins(terrain, d_min, math.inf, x, y, z, r)
        if low <= 0.0:
            break
        z += low + 1e-9 * (1.0 + abs(z))
    return z


def lift_to_band(
    terrain: Terrain,
    d_min: float,
    d_max: float,
    x: float,
    y: float,
    z: float,
    r: float = 0.0,
) -> float:
    """``z`` raised to :func:`certifiable_floor` where it is below it.

    With ``r = 0`` that is :func:`band_floor`, the 3 x 3 clearance test; with
    the flown spacing ``r`` (``resolution / 8``) the margins a certified path
    needs at its endpoints too.  Never above the band's top less its margin
    ``(1 + G) r / 2`` unless the 3 x 3 test needs it, and never above the top
    itself (on slopes steeper than the band allows, the top wins).

    Parameters
    ----------
    terrain : Terrain
        The terrain.
    d_min, d_max : float
        The clearance band, metres.
    x, y, z : float
        The point, metres.
    r : float
        The flown check's spacing, metres (0: the sample's own tests only).

    Returns
    -------
    float
        The altitude, metres.
    """
    h = float(terrain.height(x, y))
    top = h + d_max * (1.0 - 1e-12)  # just inside the band's top, whatever the rounding
    if r <= 0.0:
        return min(max(float(z), band_floor(terrain, d_min, x, y)), top)
    lo = certifiable_floor(terrain, d_min, x, y, r)
    _, high = point_margins(terrain, d_min, d_max, x, y, top, r)
    if high > 0.0:
        high += 1e-9 * (1.0 + abs(top))  # clear of the rounding of the margin itself
    z = max(float(z), lo)
    if z > top - high:  # both margins cannot hold: keep the point feasible at least
        z = max(top - high, band_floor(terrain, d_min, x, y))
    return min(z, top)


def place_threats(
    scenario: Scenario, count: int, rng: np.random.Generator, shape: str = "sphere"
) -> list[Threat]:
    """Place ``count`` threats where they matter: across the straight route.

    Each centre lies near the segment source–destination at a fraction drawn
    from ``[0.3, 0.7]`` of its length, moved sideways by up to a third of
    its radius, with radius ``[0.06, 0.12]`` of the terrain's diagonal.
    Sphere centres sit at the altitude of the straight route there.  A
    radius that would cover an endpoint is shrunk to leave it 10 % of the
    distance outside (no draw changes), so every endpoint stays feasible.

    Parameters
    ----------
    scenario : Scenario
        Gives the terrain and the endpoints.
    count : int
        Number of threats, >= 0.
    rng : numpy.random.Generator
        Draws three numbers per threat.
    shape : {"sphere", "cylinder"}
        The threats' shape.

    Returns
    -------
    list of Threat
        At most ``count`` (a threat shrunk to radius 0 is left out).
    """
    diag = math.hypot(scenario.terrain.x_max, scenario.terrain.y_max)
    return _across_route(scenario, count, rng, shape, diag, (0.06, 0.12))


def _across_route(
    scenario: Scenario,
    count: int,
    rng: np.random.Generator,
    shape: str,
    basis: float,
    radius: tuple[float, float],
) -> list[Threat]:
    """Threats across the straight route, radius ``U(radius) * basis`` (see the two callers).

    Draws, per threat: the fraction along the route, the radius, the sideways offset.
    """
    if count < 0:
        raise ValueError(f"threats count must be >= 0, got {count}")
    t = scenario.terrain
    a, b = scenario.source, scenario.destination
    d = b[:2] - a[:2]
    norm = float(np.hypot(*d)) or 1.0
    perp = np.array([-d[1], d[0]]) / norm
    out = []
    for _ in range(count):
        f = rng.uniform(0.3, 0.7)
        r = rng.uniform(*radius) * basis
        off = rng.uniform(-1.0, 1.0) * r / 3.0
        cxy = np.clip(a[:2] + f * d + off * perp, 0.0, [t.x_max, t.y_max])
        cz = float(a[2] + f * (b[2] - a[2])) if shape == "sphere" else 0.0
        c = np.array([cxy[0], cxy[1], cz])
        for e in (a, b):
            dist = (
                float(np.hypot(*(e[:2] - c[:2])))
                if shape == "cylinder"
                else float(np.linalg.norm(e - c))
            )
            if dist < 1.1 * r:
                r = dist / 1.1
        if r <= 0.0:
            continue
        out.append(Threat(centre=(float(cxy[0]), float(cxy[1]), cz), radius=float(r), shape=shape))
    return out


def random_endpoints(
    terrain: Terrain, rng: np.random.Generator, d_min: float = 5.0, d_max: float = 40.0
) -> tuple[np.ndarray, np.ndarray]:
    """Source and destination near opposite corners, at a feasible height.

    A random diagonal and direction, each point 5–15 % in from the edges,
    ``z = h(x, y) + U(d_min, d_max)``, raised where the 3 x 3 clearance test
    of term 2 or the flown check's margins need it (:func:`lift_to_band` at
    the flown spacing of the default resolution, a cell: ``cell / 8``), so
    each endpoint passes its own sample's clearance tests and can be in a
    certified path.

    Parameters
    ----------
    terrain : Terrain
        The terrain.
    rng : numpy.random.Generator
        The draws.
    d_min, d_max : float
        The clearance band, metres.

    Returns
    -------
    source, destination : (3,) numpy.ndarray
        Metres.
    """
    ext = np.array([terrain.x_max, terrain.y_max])
    lo = rng.uniform(0.05, 0.15, 2) * ext
    hi = ext - rng.uniform(0.05, 0.15, 2) * ext
    if rng.random() < 0.5:  # the other diagonal
        lo[1], hi[1] = hi[1], lo[1]
    if rng.random() < 0.5:  # the other direction
        lo, hi = hi, lo
    c = rng.uniform(d_min, d_max, 2)
    r = terrain.cell_size / _csamples.FLOWN_FRACTION
    z = [
        lift_to_band(terrain, d_min, d_max, p[0], p[1], float(terrain.height(p[0], p[1])) + ci, r)
        for p, ci in ((lo, c[0]), (hi, c[1]))
    ]
    return np.array([lo[0], lo[1], z[0]]), np.array([hi[0], hi[1], z[1]])


def place_route_threats(
    scenario: Scenario, count: int, rng: np.random.Generator, shape: str = "sphere"
) -> list[Threat]:
    """Place ``count`` threats across the straight route, sized by the route (real terrain).

    As :func:`place_threats`, but the radius is ``[0.08, 0.16]`` of the
    route's length, not of the terrain's diagonal (on a real elevation model
    routes differ a hundredfold in length, and a diagonal-sized threat would
    swallow a short one): each centre at a fraction ``[0.3, 0.7]`` of the
    route, sideways up to a third of its radius; sphere centres at the
    straight route's altitude; a radius shrunk to leave each endpoint 10 %
    outside.  Draws three numbers per threat, in that order.
    """
    a, b = scenario.source, scenario.destination
    length = float(math.hypot(*(b[:2] - a[:2]))) or 1.0
    return _across_route(scenario, count, rng, shape, length, (0.08, 0.16))
