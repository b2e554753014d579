"""The paper's missions: weight readings, line-of-sight variants and the shipped LOS sets."""

from __future__ import annotations

import numpy as np
import pytest

from uavpath_env.model.datasets import data_path
from uavpath_env.model.missions import (
    LOS_WEIGHT,
    MISSIONS,
    OBSERVER_CLEARANCE,
    PAPER_PRESETS,
    ground_observer,
    los_variant,
    mission_of,
    mission_scenario,
    mission_weights,
)
from uavpath_env.model.scenario import WEIGHT_PRESETS
from uavpath_env.model.scenario_io import load_scenario_set

LOS_FILES = ("benchmark", "train", "validation", "test")


@pytest.mark.parametrize("preset", list(PAPER_PRESETS))
def test_mission_weights_reading(preset: str) -> None:
    sp = np.array(mission_weights(preset, "shortest_path"))
    los = np.array(mission_weights(preset, "line_of_sight"))
    base = np.array(PAPER_PRESETS[preset])
    assert sp[5] == 0 and los[5] == LOS_WEIGHT
    assert sp.sum() == pytest.approx(1.0) and los.sum() == pytest.approx(1.0)
    # w1..w5 keep the preset's proportions in both missions
    np.testing.assert_allclose(sp[:5] / sp[:5].sum(), base[:5] / base[:5].sum(), rtol=1e-9)
    np.testing.assert_allclose(los[:5], sp[:5] * (1 - LOS_WEIGHT), rtol=1e-9)


def test_paper_numbers_kept_exactly() -> None:
    assert mission_weights("W1", "line_of_sight") == WEIGHT_PRESETS["line_of_sight"]
    assert mission_weights("W2", "shortest_path") == WEIGHT_PRESETS["shortest_path"]
    assert mission_weights("W3", "shortest_path") == WEIGHT_PRESETS["equal"]


def test_bad_preset_or_mission() -> None:
    with pytest.raises(ValueError, match="preset"):
        mission_weights("W9", "line_of_sight")
    with pytest.raises(ValueError, match="mission"):
        mission_weights("W1", "sweep")


@pytest.mark.parametrize("stem", LOS_FILES)
def test_shipped_los_sets(stem: str) -> None:
    """Every LOS set mirrors its base set: w6 > 0, the ground observer, all else equal."""
    base = load_scenario_set(data_path("scenarios", f"{stem}.yaml"))
    los = load_scenario_set(data_path("scenarios", f"{stem}_los.yaml"))
    assert len(los) == len(base)
    for b, v in zip(base, los):
        assert v.name == f"{b.name}-los"
        assert mission_of(v) == "line_of_sight" and mission_of(b) == "shortest_path"
        assert tuple(v.weights) == WEIGHT_PRESETS["line_of_sight"]
        obs = v.observer_point
        assert obs[:2] == pytest.approx(b.source[:2])
        ground = float(b.terrain.height(float(b.source[0]), float(b.source[1])))
        assert obs[2] == pytest.approx(ground + OBSERVER_CLEARANCE)
        np.testing.assert_array_equal(v.source, b.source)
        np.testing.assert_array_equal(v.destination, b.destination)
        np.testing.assert_array_equal(v.terrain.heights, b.terrain.heights)
        assert v.constraints == b.constraints


def test_los_variant_changes_f6_weighting() -> None:
    from uavpath_env.model.cost import CostModel
    from uavpath_env.model.paths import initial_path

    s = load_scenario_set(data_path("scenarios", "benchmark.yaml")).get("A-smooth")
    v = los_variant(s)
    np.testing.assert_allclose(v.observer_point, ground_observer(s))
    p = initial_path(s, 5, np.random.default_rng(0))
    hidden = CostModel(v).evaluate(p).as_dict()["f6"]
    assert hidden > 0  # the ground station cannot see everything on this terrain
    for m in MISSIONS:
        assert mission_of(mission_scenario(s, "W2", m)) == m
