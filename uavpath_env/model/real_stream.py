"""A training stream over real terrain: seeded crops of the validation-half elevation models.

:func:`real_instance` draws one scenario on a window of one of
:data:`STREAM_MODELS` (Maunga Whau and Luxembourg, the real-terrain
validation half; never a test-half model: Olinda and Christmas Island are
held out), resampled and rescaled so that one stream covers what the
real-terrain test half and users' own DEMs ask of a selector:

- ground spacing from 1 m to 300 m (:data:`CELL_RANGE`, log-uniform);
- routes from tens to thousands of cells (a window of at least 12 nodes a
  side, upsampled by up to :data:`MAX_UPSAMPLE`, capped at ``max_nodes``);
- relief from flat (3 % of the clearance band's width) to ten times the
  band's width (:data:`RELIEF_RANGE`);
- both missions, both threat shapes, ``n_max: "auto"``.

The draws, in this order, from the generator it is given (same state, same
scenario): the model (uniform); the window's rows and columns and its
offset; the upsampling factor (a power of 2 up to :data:`MAX_UPSAMPLE`,
reduced to fit ``max_nodes``); the spacing; ``d_min`` (uniform 5-50 m) and
the band's width (uniform 25-250 m, at least one cell: the flown check's
margins grow with the resolution, a cell); the relief ratio (log-uniform); the
threat count (1-3) and shape; the mission; then the endpoints
(:func:`~uavpath_env.model.placement.random_endpoints`, drawn again, up to
:data:`ENDPOINT_TRIES` times, until both pass their own tests and the flown
check's margins; on ground too steep for any, the relief ratio is halved
and they are drawn again) and the threats
(:func:`~uavpath_env.model.placement.place_route_threats`).

The terrain is real structure at another scale: the window's heights,
bilinearly upsampled (scipy's ``ndimage.zoom``, ``order=1``), minus their
lowest point, times the relief factor.  That is a change of units, not new
terrain.  The scenario's name records the terrain's draws,
``real-<model>-<row>.<col>.<rows>x<cols>x<upsampling>-c<spacing>-r<relief ratio>``
(``-los`` added for the line-of-sight mission); the band, endpoints and
threats are in the scenario itself.
"""

from __future__ import annotations

import math
import warnings
from functools import lru_cache
from typing import Any, cast

import numpy as np
from scipy import ndimage

from uavpath_env.model.datasets import data_path
from uavpath_env.model.missions import los_variant
from uavpath_env.model.placement import place_route_threats, random_endpoints
from uavpath_env.model.scenario import Scenario
from uavpath_env.model.terrain import SeedLike, Terrain, as_generator
from uavpath_env.model.validation import check_int

__all__ = [
    "CELL_RANGE",
    "MAX_UPSAMPLE",
    "MIN_MAX_NODES",
    "RELIEF_RANGE",
    "STREAM_MODELS",
    "real_instance",
]

#: The validation-half models the stream crops (files under ``data/terrains``).
STREAM_MODELS = ("maunga_whau.tif", "luxembourg_utm32n.tif")
#: Ground spacing of a drawn terrain, metres (log-uniform).
CELL_RANGE = (1.0, 300.0)
#: Relief over the clearance band's width (log-uniform): flat to far above the band.
RELIEF_RANGE = (0.03, 10.0)
#: Largest upsampling factor of a window (a power of 2).
MAX_UPSAMPLE = 32
#: Endpoint draws per relief before the relief is halved (steep ground).
ENDPOINT_TRIES = 8
#: Most halvings of the relief ratio before giving up (never reached: flat ground works).
RELIEF_HALVINGS = 20
#: Smallest window, nodes a side.
MIN_WINDOW = 12
#: Smallest ``max_nodes``: the largest model's node count (Maunga Whau, 87 x 61).
MIN_MAX_NODES = 87 * 61


@lru_cache(maxsize=len(STREAM_MODELS))
def _model(name: str) -> np.ndarray:
    h = Terrain.load(data_path("terrains", name)).heights
    return h


def _log_uniform(rng: np.random.Generator, lo: float, hi: float) -> float:
    return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))


def _with_endpoints(
    terrain: Terrain, rng: np.random.Generator, d_min: float, d_max: float, name: str
) -> Scenario | None:
    """A scenario whose endpoints pass their own tests and flown margins, or ``None``.

    Up to :data:`ENDPOINT_TRIES` draws of
    :func:`~uavpath_env.model.placement.random_endpoints`; on steep ground an
    endpoint's 3 x 3 clearance test can need more than the band allows.
    """
    for _ in range(ENDPOINT_TRIES):
        src, dst = random_endpoints(terrain, rng, d_min, d_max)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # the warning of a failed endpoint
            s = Scenario(
                terrain=terrain,
                source=src,
                destination=dst,
                d_min=d_min,
                d_max=d_max,
                n_max=cast(Any, "auto"),  # the field's "auto" rule (SPEC §2)
                name=name,
            )
        if not any(s.endpoint_tests().values()) and not any(s.endpoint_margins().values()):
            return s
    return None


def real_instance(
    rng: SeedLike = None, name: str | None = None, *, max_nodes: int = 512 * 512
) -> Scenario:
    """Draw one scenario of the real-terrain stream (see the module docstring).

    Raises ``ValueError`` naming ``max_nodes`` below :data:`MIN_MAX_NODES`.

    Parameters
    ----------
    rng : int, numpy.random.Generator or None
        The seed or generator.
    name : str, optional
        Default ``real-<model stem>-<window>-c<spacing>-r<relief ratio>``.
    max_nodes : int
        Most grid nodes of an upsampled terrain (the upsampling is reduced
        to fit; a window is never cropped further, so at least
        :data:`MIN_MAX_NODES`, the largest model's node count).

    Returns
    -------
    Scenario
        ``feasibility_first``, ``n_max: "auto"``; the line-of-sight mission
        (:func:`~uavpath_env.model.missions.los_variant`) half of the time.
    """
    rng = as_generator(rng, "rng")
    check_int(max_nodes, "max_nodes", low=MIN_MAX_NODES)
    model = STREAM_MODELS[int(rng.integers(len(STREAM_MODELS)))]
    full = _model(model)
    ny, nx = full.shape
    wy = int(rng.integers(MIN_WINDOW, ny + 1))
    wx = int(rng.integers(MIN_WINDOW, nx + 1))
    oy = int(rng.integers(0, ny - wy + 1))
    ox = int(rng.integers(0, nx - wx + 1))
    up = 2 ** int(rng.integers(0, int(math.log2(MAX_UPSAMPLE)) + 1))
    while up > 1 and ((wy - 1) * up + 1) * ((wx - 1) * up + 1) > max_nodes:
        up //= 2
    cell = _log_uniform(rng, *CELL_RANGE)
    d_min = float(rng.uniform(5.0, 50.0))
    # at least a cell wide: the flown check's margins grow with the resolution (a cell)
    d_max = d_min + max(float(rng.uniform(25.0, 250.0)), cell)
    ratio = _log_uniform(rng, *RELIEF_RANGE)
    n_threats = int(rng.integers(1, 4))
    shape = "sphere" if rng.random() < 0.5 else "cylinder"
    los = bool(rng.random() < 0.5)

    window = full[oy : oy + wy, ox : ox + wx]
    if up > 1:
        shape_out = ((wy - 1) * up + 1, (wx - 1) * up + 1)
        z = ndimage.zoom(window, (shape_out[0] / wy, shape_out[1] / wx), order=1, grid_mode=False)
    else:
        z = np.array(window)
    z = z - z.min()
    relief = float(z.max())
    stem = model.split(".")[0].split("_utm")[0]
    base = None
    for _ in range(RELIEF_HALVINGS + 1):
        target = ratio * (d_max - d_min)
        terrain = Terrain(z * (target / relief) if relief > 0.0 else z, cell)
        label = name or f"real-{stem}-{oy}.{ox}.{wy}x{wx}x{up}-c{cell:.3g}-r{ratio:.3g}"
        base = _with_endpoints(terrain, rng, d_min, d_max, label)
        if base is not None:
            break
        ratio /= 2.0  # too steep for a certifiable endpoint at this relief: flatter
    if base is None:  # pragma: no cover - a flat terrain always has endpoints
        raise RuntimeError("real_instance: no certifiable endpoints found")
    s = base.with_(threats=place_route_threats(base, n_threats, rng, shape=shape))
    return los_variant(s) if los else s
