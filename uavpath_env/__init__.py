"""uavpath_env: 3-D UAV path planning over terrain (Oz, Topcuoglu & Ermis, 2012).

The package has four layers, each a sub-package (``docs/architecture.md``):

- :mod:`uavpath_env.envs`: the Gymnasium environments ``UAVPath-v0`` (the
  paper's twelve low-level heuristics, one a step) and ``UAVPathWide-v0``
  (the acceptance, the intensity and a CMA-ES refinement move too);
- :mod:`uavpath_env.search` (the low-level heuristics, the acceptance rules,
  the path box, the certificate repair) and, beside it and independent of
  it, the outputs: :mod:`uavpath_env.views` (pictures, the 3-D view) and
  :mod:`uavpath_env.export` (``path.json``, waypoints, GeoJSON, KML,
  QGroundControl);
- :mod:`uavpath_env.model`: terrain, scenarios and their files, B-spline
  paths, the cost of SPEC §4 and the flown check.

This module is the public surface (SPEC §9): ``ue.Terrain``, ``ue.Scenario``,
``ue.CostModel``, ..., and importing it registers the two env ids.
"""

from uavpath_env.envs.env import MAX_EPISODE_STEPS
from uavpath_env.model.certificate import FlownCheck
from uavpath_env.model.cost import (
    TERM_NAMES,
    BatchCost,
    Cost,
    CostDetail,
    CostModel,
    population_normalized,
    search_model,
)
from uavpath_env.model.datasets import DATA_DIR, benchmark_scenarios, data_path, default_scenario
from uavpath_env.model.generators import random_instance, random_scenario
from uavpath_env.model.paths import curve, design_matrix, initial_path
from uavpath_env.model.placement import band_floor, lift_to_band, place_threats, random_endpoints
from uavpath_env.model.scenario import WEIGHT_PRESETS, Scenario, ScenarioSet
from uavpath_env.model.scenario_io import load_scenario_set, read_mapping, write_mapping
from uavpath_env.model.terrain import Terrain
from uavpath_env.model.threat import Threat

__version__ = "0.1.0"

import gymnasium as _gym  # noqa: E402

if "UAVPath-v0" not in _gym.registry:
    _gym.register(
        id="UAVPath-v0",
        entry_point="uavpath_env.envs.env:UAVPathEnv",
        max_episode_steps=MAX_EPISODE_STEPS,
    )
if "UAVPathWide-v0" not in _gym.registry:
    _gym.register(
        id="UAVPathWide-v0",
        entry_point="uavpath_env.envs.wide_env:UAVPathWideEnv",
        max_episode_steps=MAX_EPISODE_STEPS,
    )

__all__ = [
    "DATA_DIR",
    "benchmark_scenarios",
    "data_path",
    "default_scenario",
    "TERM_NAMES",
    "WEIGHT_PRESETS",
    "BatchCost",
    "Cost",
    "CostDetail",
    "CostModel",
    "FlownCheck",
    "Scenario",
    "ScenarioSet",
    "Terrain",
    "Threat",
    "band_floor",
    "curve",
    "design_matrix",
    "initial_path",
    "lift_to_band",
    "load_scenario_set",
    "place_threats",
    "population_normalized",
    "random_endpoints",
    "random_instance",
    "random_scenario",
    "read_mapping",
    "search_model",
    "write_mapping",
]
