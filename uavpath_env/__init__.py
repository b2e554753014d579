"""uavpath_env: 3-D UAV path planning over terrain (Oz, Topcuoglu & Ermis, 2012).

The problem model (terrain, scenarios, B-spline paths, the cost of SPEC §4)
and, on top of it, the ``UAVPath-v0`` Gymnasium environment whose actions are
the paper's twelve low-level heuristics, and ``UAVPathWide-v0``
(:mod:`uavpath_env.wide_env`), whose agent also picks the acceptance, the
intensity and a CMA-ES refinement move.
"""

from uavpath_env.certificate import FlownCheck
from uavpath_env.cost import (
    TERM_NAMES,
    BatchCost,
    Cost,
    CostDetail,
    CostModel,
    population_normalized,
    search_model,
)
from uavpath_env.datasets import DATA_DIR, benchmark_scenarios, data_path, default_scenario
from uavpath_env.generators import (
    band_floor,
    lift_to_band,
    place_threats,
    random_endpoints,
    random_instance,
    random_scenario,
)
from uavpath_env.paths import curve, design_matrix, initial_path
from uavpath_env.scenario import WEIGHT_PRESETS, Scenario, ScenarioSet, Threat
from uavpath_env.scenario_io import load_scenario_set, read_mapping, write_mapping
from uavpath_env.terrain import Terrain

__version__ = "0.1.0"

import gymnasium as _gym  # noqa: E402

if "UAVPath-v0" not in _gym.registry:
    from uavpath_env.env import MAX_EPISODE_STEPS

    _gym.register(
        id="UAVPath-v0",
        entry_point="uavpath_env.env:UAVPathEnv",
        max_episode_steps=MAX_EPISODE_STEPS,
    )
if "UAVPathWide-v0" not in _gym.registry:
    from uavpath_env.env import MAX_EPISODE_STEPS

    _gym.register(
        id="UAVPathWide-v0",
        entry_point="uavpath_env.wide_env:UAVPathWideEnv",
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
