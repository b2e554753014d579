"""Seeded random scenarios: :func:`random_scenario` and the instance stream :func:`random_instance`.

Endpoints and threats are placed by :mod:`uavpath_env.model.placement`.
Every function draws from the ``numpy.random.Generator`` it is given, in a
fixed order, so a seed gives the same scenario on every machine (the
shipped train / validation / test sets are drawn this way, see
``tools/make_scenario_sets.py``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from uavpath_env.model.placement import place_threats, random_endpoints
from uavpath_env.model.scenario import Scenario
from uavpath_env.model.terrain import SeedLike, Terrain, as_generator
from uavpath_env.model.validation import check_choice

__all__ = [
    "INSTANCE_SIZES",
    "INSTANCE_THREATS",
    "random_instance",
    "random_scenario",
]


def random_scenario(
    rng: SeedLike = None,
    size: int = 128,
    kind: str = "smooth",
    n_threats: int = 1,
    threat_shape: str = "sphere",
    max_height: float = 60.0,
    name: str | None = None,
    **overrides: Any,
) -> Scenario:
    """Draw a seeded random scenario.

    The terrain is ``hills`` (``kind="smooth"``) or ``diamond_square``
    (``kind="rough"``) with a seed drawn from ``rng``; the endpoints lie near
    opposite corners (a random diagonal and direction, 5–15 % in from the
    edges) at a feasible height (``h + U(d_min, d_max)``); threats are placed
    across the straight route (:func:`place_threats`).

    Parameters
    ----------
    rng : int, numpy.random.Generator or None
        The seed or generator.
    size : int
        Grid nodes per side.
    kind : {"smooth", "rough"}
        The terrain generator.
    n_threats : int
        Threats placed by :func:`place_threats`.
    threat_shape : {"sphere", "cylinder"}
        Their shape.
    max_height : float
        The terrain's highest point, metres.
    name : str, optional
        Default ``random-<kind>-<terrain seed>``.
    **overrides
        Further :class:`Scenario` fields (``d_min``, ``weights``, ...).

    Returns
    -------
    Scenario
        The scenario.
    """
    rng = as_generator(rng, "rng")
    check_choice(kind, "kind", ("smooth", "rough"))
    tseed = int(rng.integers(0, 2**31 - 1))
    if kind == "smooth":
        terrain = Terrain.hills(size, n_hills=40, max_height=max_height, seed=tseed)
    else:
        terrain = Terrain.diamond_square(size, roughness=0.6, max_height=max_height, seed=tseed)
    return _scenario_on(
        terrain, rng, name or f"random-{kind}-{tseed}", n_threats, threat_shape, **overrides
    )


def _scenario_on(
    terrain: Terrain,
    rng: np.random.Generator,
    name: str,
    n_threats: int,
    shape: str,
    **fields: Any,
) -> Scenario:
    """Endpoints (:func:`random_endpoints`), the scenario, then its threats, drawn from ``rng``."""
    src, dst = random_endpoints(
        terrain, rng, float(fields.get("d_min", 5.0)), float(fields.get("d_max", 40.0))
    )
    base = Scenario(terrain=terrain, source=src, destination=dst, name=name, **fields)
    return base.with_(threats=place_threats(base, n_threats, rng, shape=shape))


#: The ranges :func:`random_instance` draws from (the instance stream of training).
INSTANCE_SIZES = (96, 128, 160)
INSTANCE_THREATS = (1, 2, 3)


def random_instance(rng: SeedLike = None, name: str | None = None) -> Scenario:
    """Draw one scenario of the training instance stream (issue 12).

    Wider than :func:`random_scenario`'s defaults, so that a policy trained on
    the stream meets the kinds of the held-out test set and more: the draws,
    in order, from ``rng``:

    1. the kind, smooth (hills) or rough (diamond-square), each 1/2;
    2. the grid, 96, 128 or 160 nodes a side (uniform);
    3. the terrain's parameter: 20–80 hills, or a roughness in [0.45, 0.75];
    4. its highest point, uniform in [40, 100] m;
    5. the threats: 1, 2 or 3 (uniform), spheres or cylinders (each 1/2);
    6. the clearance band: ``d_min`` uniform in [3, 8] m, ``d_max = d_min +
       U(25, 45)`` m;

    then :func:`random_scenario`'s own draws (terrain seed, endpoints,
    threats).  Same generator state, same scenario.

    Parameters
    ----------
    rng : int, numpy.random.Generator or None
        The seed or generator.
    name : str, optional
        Default ``stream-<kind>-<terrain seed>``.

    Returns
    -------
    Scenario
        The scenario, with the default weights and ``constraints``.
    """
    rng = as_generator(rng, "rng")
    kind = "smooth" if rng.random() < 0.5 else "rough"
    size = int(INSTANCE_SIZES[int(rng.integers(len(INSTANCE_SIZES)))])
    param = float(rng.uniform(0.0, 1.0))
    max_height = float(rng.uniform(40.0, 100.0))
    n_threats = int(INSTANCE_THREATS[int(rng.integers(len(INSTANCE_THREATS)))])
    shape = "sphere" if rng.random() < 0.5 else "cylinder"
    d_min = float(rng.uniform(3.0, 8.0))
    d_max = d_min + float(rng.uniform(25.0, 45.0))
    tseed = int(rng.integers(0, 2**31 - 1))
    if kind == "smooth":
        n_hills = 20 + int(round(60 * param))
        terrain = Terrain.hills(size, n_hills=n_hills, max_height=max_height, seed=tseed)
    else:
        roughness = 0.45 + 0.3 * param
        terrain = Terrain.diamond_square(
            size, roughness=roughness, max_height=max_height, seed=tseed
        )
    return _scenario_on(
        terrain, rng, name or f"stream-{kind}-{tseed}", n_threats, shape, d_min=d_min, d_max=d_max
    )
