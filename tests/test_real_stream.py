"""The real-terrain training stream: validation-half models only, the documented ranges, seeds."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uavpath_env.envs.env import UAVPathEnv
from uavpath_env.model import real_stream
from uavpath_env.model.datasets import data_path
from uavpath_env.model.missions import MISSIONS, mission_of
from uavpath_env.model.scenario_io import read_mapping


def test_the_stream_uses_no_test_half_model():
    test_files = {
        Path(s["terrain"]["file"]).name
        for s in read_mapping(data_path("scenarios", "real_test.yaml"))["scenarios"]
    }
    assert not set(real_stream.STREAM_MODELS) & test_files
    val_files = {
        Path(s["terrain"]["file"]).name
        for s in read_mapping(data_path("scenarios", "real_validation.yaml"))["scenarios"]
    }
    assert set(real_stream.STREAM_MODELS) == val_files


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_draws_stay_in_the_documented_ranges(seed):
    s = real_stream.real_instance(np.random.default_rng(seed), max_nodes=128 * 128)
    t = s.terrain
    lo, hi = real_stream.CELL_RANGE
    assert lo <= t.cell_size <= hi
    assert t.ny * t.nx <= 128 * 128
    assert min(t.shape) >= real_stream.MIN_WINDOW
    band = s.d_max - s.d_min
    ratio = (t.max_height - t.min_height) / band
    r_lo, r_hi = real_stream.RELIEF_RANGE
    # the ratio is halved on ground too steep for certifiable endpoints, never raised
    low = r_lo / 2**real_stream.RELIEF_HALVINGS
    assert low * (1 - 1e-9) <= ratio <= r_hi * (1 + 1e-9) or t.max_height == t.min_height
    assert t.min_height == 0.0
    assert s.n_max_auto and s.constraints == "feasibility_first"
    assert 1 <= len(s.threats) <= 3
    assert s.endpoint_margins() == {"source": {}, "destination": {}}
    assert all(not v for v in s.endpoint_tests().values())


def test_the_window_is_real_structure_rescaled():
    """A stream terrain with no upsampling is an affine image of a window of its model."""
    rng = np.random.default_rng(5)
    models = {m: real_stream._model(m) for m in real_stream.STREAM_MODELS}
    found = 0
    for _ in range(60):
        s = real_stream.real_instance(rng)
        if "x1-c" not in s.name:
            continue
        stem, rest = s.name.split("-", 2)[1], s.name.split("-", 2)[2]
        model = next(m for m in models if m.startswith(stem))
        oy, ox, dims = rest.split("-")[0].split(".")
        wy, wx, _up = dims.split("x")
        w = models[model][int(oy) : int(oy) + int(wy), int(ox) : int(ox) + int(wx)]
        z = s.terrain.heights
        assert z.shape == w.shape
        if np.ptp(w) > 0:
            scaled = (w - w.min()) * (np.ptp(z) / np.ptp(w))
            assert np.allclose(z, scaled, rtol=1e-9, atol=1e-9)
        found += 1
    assert found >= 3


def test_the_stream_covers_both_missions_shapes_and_route_scales():
    rng = np.random.default_rng(0)
    items = [real_stream.real_instance(rng) for _ in range(40)]
    assert {mission_of(s) for s in items} == set(MISSIONS)
    assert {th.shape for s in items for th in s.threats} == {"sphere", "cylinder"}
    cells = [s.straight_length / s.terrain.cell_size for s in items]
    assert min(cells) < 60 and max(cells) > 400
    spacing = [s.terrain.cell_size for s in items]
    assert min(spacing) < 5 and max(spacing) > 100


def test_same_seed_same_scenario_and_the_env_streams_it():
    a = real_stream.real_instance(np.random.default_rng(11))
    b = real_stream.real_instance(np.random.default_rng(11))
    assert a.name == b.name and np.array_equal(a.terrain.heights, b.terrain.heights)
    assert np.array_equal(a.source, b.source) and a.threats == b.threats
    env = UAVPathEnv("real_stream", budget=60)
    names = []
    for seed in (3, 3, 4):
        env.reset(seed=seed)
        names.append(env.scenario.name)
        env.step(0)
    assert names[0] == names[1] and names[0].startswith("real-")
    with pytest.raises(ValueError, match="real_stream"):
        env.reset(seed=0, options={"scenario_id": 0})


def test_bad_max_nodes_names_the_field():
    with pytest.raises(ValueError, match="max_nodes"):
        real_stream.real_instance(0, max_nodes=10)
    largest = max(real_stream._model(m).size for m in real_stream.STREAM_MODELS)
    assert real_stream.MIN_MAX_NODES == largest
    rng = np.random.default_rng(2)
    for _ in range(10):  # at the smallest cap no terrain is upsampled past it
        s = real_stream.real_instance(rng, max_nodes=largest)
        assert s.terrain.heights.size <= largest
