"""uavpath_env.model.scenario against SPEC §2, §4 (f6 raster), §9 and §10.

Expected values come from the SPEC's tables, from the naive references of
``tests/reference.py`` (scalar bilinear interpolation, the f6
minimum-visible-height raster with loops) and from files the tests write
themselves.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import reference as ref  # tests/ is on pytest's pythonpath (pyproject.toml)
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

import uavpath_env
from uavpath_env import Scenario, ScenarioSet, Terrain, Threat, load_scenario_set, random_scenario

DATA = Path(uavpath_env.__file__).parent / "data"
BENCHMARK = DATA / "scenarios" / "benchmark.yaml"
CHRISTMAS = DATA / "scenarios" / "christmas.yaml"

# SPEC §2, paper Table 3
SPEC_PRESETS = [
    (0.30, 0.10, 0.30, 0.15, 0.10, 0.05),
    (0.30, 0.15, 0.30, 0.15, 0.10, 0.0),
    (0.2, 0.2, 0.2, 0.2, 0.2, 0.0),
]


# --------------------------------------------------------------------------- references
def seg_point_distance(p, a, b) -> float:
    """Distance from point p to segment ab (any dimension)."""
    p, a, b = (np.asarray(v, dtype=float) for v in (p, a, b))
    d = b - a
    L2 = float(d @ d)
    t = 0.0 if L2 == 0 else min(1.0, max(0.0, float((p - a) @ d) / L2))
    return float(np.linalg.norm(a + t * d - p))


def route_hits_threat(s: Scenario, th: Threat) -> bool:
    if th.shape == "sphere":
        dist = seg_point_distance(th.centre, s.source, s.destination)
    else:
        dist = seg_point_distance(th.centre[:2], s.source[:2], s.destination[:2])
    return dist < th.radius


# --------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def terrain() -> Terrain:
    # 21 x 21 nodes, 2 m cells: extent [0, 40] x [0, 40]
    return Terrain.hills(21, n_hills=10, max_height=30.0, seed=3, cell_size=2.0)


def make(t: Terrain, **kw) -> Scenario:
    base = {"terrain": t, "source": (2.0, 3.0, 40.0), "destination": (38.0, 36.0, 45.0)}
    base.update(kw)
    return Scenario(**base)


def write_yaml(path: Path, data) -> Path:
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


# --------------------------------------------------------------------------- construction
def test_defaults_are_paper_table_1(terrain):
    s = make(terrain)
    assert s.d_min == 5.0
    assert s.d_max == 40.0
    assert s.theta_min == 50.0
    assert s.n_samples == 50
    np.testing.assert_array_equal(s.weights, (0.2, 0.2, 0.2, 0.2, 0.2, 0.0))
    assert (s.n_min, s.n_max) == (3, 15)
    assert s.threats == ()
    assert s.observer is None


def test_endpoints_are_read_only_float_arrays(terrain):
    s = make(terrain, source=[2, 3, 40], destination=np.array([38.0, 36.0, 45.0]))
    for p, want in ((s.source, [2.0, 3.0, 40.0]), (s.destination, [38.0, 36.0, 45.0])):
        assert isinstance(p, np.ndarray)
        assert p.dtype == np.float64 and p.shape == (3,)
        np.testing.assert_array_equal(p, want)
        assert not p.flags.writeable
    assert s.weights.shape == (6,) and not s.weights.flags.writeable


def test_endpoints_on_the_border_are_inside(terrain):
    s = make(terrain, source=(0.0, 0.0, 10.0), destination=(terrain.x_max, terrain.y_max, 10.0))
    assert s.destination[0] == 40.0


INVALID = [
    ("source", {"source": (-0.01, 5.0, 40.0)}),
    ("source", {"source": (40.01, 5.0, 40.0)}),
    ("source", {"source": (5.0, -1.0, 40.0)}),
    ("source", {"source": (5.0, 41.0, 40.0)}),
    ("source", {"source": (5.0, 5.0)}),
    ("source", {"source": (5.0, np.nan, 40.0)}),
    ("source", {"source": (5.0, 5.0, np.inf)}),
    ("source", {"source": "abc"}),
    ("destination", {"destination": (100.0, 5.0, 40.0)}),
    ("destination", {"destination": (5.0, -3.0, 40.0)}),
    ("destination", {"destination": (5.0, 5.0, 1.0, 2.0)}),
    ("observer", {"observer": (1.0, np.nan, 2.0)}),
    ("observer", {"observer": (1.0, 2.0)}),
    ("d_min", {"d_min": 0.0}),
    ("d_min", {"d_min": -1.0}),
    ("d_min", {"d_min": np.nan}),
    ("d_min", {"d_min": "five"}),
    ("d_max", {"d_max": 5.0}),
    ("d_max", {"d_max": 4.0}),
    ("d_max", {"d_min": 10.0, "d_max": 9.99}),
    ("d_max", {"d_max": np.inf}),
    ("theta_min", {"theta_min": 0.0}),
    ("theta_min", {"theta_min": 180.0}),
    ("theta_min", {"theta_min": -5.0}),
    ("theta_min", {"theta_min": 200.0}),
    ("n_samples", {"n_samples": 1}),
    ("n_samples", {"n_samples": 0}),
    ("n_samples", {"n_samples": 2.5}),
    ("weights", {"weights": (0.2, 0.2, -0.1, 0.2, 0.2, 0.0)}),
    ("weights", {"weights": (0, 0, 0, 0, 0, 0)}),
    ("weights", {"weights": (0.2, 0.2, 0.2, 0.2, 0.2)}),
    ("weights", {"weights": (0.2, 0.2, 0.2, 0.2, 0.2, 0.0, 0.1)}),
    ("weights", {"weights": (0.2, 0.2, np.nan, 0.2, 0.2, 0.0)}),
    ("weights", {"weights": (0.2, 0.2, np.inf, 0.2, 0.2, 0.0)}),
    ("weights", {"weights": "no_such_preset"}),
    ("weights", {"weights": ["a", 1, 1, 1, 1, 1]}),
    ("n_min", {"n_min": 1}),
    ("n_min", {"n_min": 0}),
    ("n_max", {"n_min": 5, "n_max": 4}),
    ("n_max", {"n_max": 2}),
    ("threats", {"threats": [(1.0, 2.0, 3.0)]}),
    ("threats", {"threats": 5}),
    ("terrain", {"terrain": np.zeros((3, 3))}),
    ("name", {"name": ""}),
]


@pytest.mark.parametrize("field,kw", INVALID, ids=[f"{f}-{i}" for i, (f, _) in enumerate(INVALID)])
def test_invalid_scenario_names_field(terrain, field, kw):
    with pytest.raises(ValueError, match=field):
        make(terrain, **kw)


@settings(max_examples=30, deadline=None)
@given(
    x=st.floats(-100, 140, allow_nan=False),
    y=st.floats(-100, 140, allow_nan=False),
    which=st.sampled_from(["source", "destination"]),
)
def test_endpoint_inside_iff_in_extent(terrain, x, y, which):
    inside = 0.0 <= x <= terrain.x_max and 0.0 <= y <= terrain.y_max
    if inside:
        s = make(terrain, **{which: (x, y, 50.0)})
        assert getattr(s, which)[0] == x
    else:
        with pytest.raises(ValueError, match=which):
            make(terrain, **{which: (x, y, 50.0)})


@pytest.mark.parametrize(
    "kw,field",
    [
        ({"centre": (1, 2, 3), "radius": 0.0}, "radius"),
        ({"centre": (1, 2, 3), "radius": -2.0}, "radius"),
        ({"centre": (1, 2, 3), "radius": float("nan")}, "radius"),
        ({"centre": (1, 2, 3), "radius": "big"}, "radius"),
        ({"centre": (1, 2, 3), "radius": 2.0, "shape": "cube"}, "shape"),
        ({"centre": (1, 2, 3), "radius": 2.0, "shape": "Sphere"}, "shape"),
        ({"centre": (1, np.nan, 3), "radius": 2.0}, "centre"),
        ({"centre": (1,), "radius": 2.0}, "centre"),
        ({"centre": "abc", "radius": 2.0}, "centre"),
    ],
)
def test_invalid_threat_names_field(kw, field):
    with pytest.raises(ValueError, match=field):
        Threat(**kw)


def test_threat_values():
    t = Threat(centre=[1, 2, 3], radius=4)
    assert t.centre == (1.0, 2.0, 3.0) and t.radius == 4.0 and t.shape == "sphere"
    c = Threat(centre=(5.0, 6.0), radius=1.5, shape="cylinder")
    assert c.centre[:2] == (5.0, 6.0) and c.shape == "cylinder"
    assert Threat((1, 2, 3), 4) == Threat((1.0, 2.0, 3.0), 4.0)
    assert Threat((1, 2, 3), 4) != Threat((1, 2, 3), 4, "cylinder")


def test_single_threat_is_accepted(terrain):
    th = Threat((10.0, 10.0, 30.0), 5.0)
    assert make(terrain, threats=th).threats == (th,)


def test_weight_presets_by_name(terrain):
    w = {
        name: tuple(make(terrain, weights=name).weights)
        for name in ("line_of_sight", "shortest_path", "equal")
    }
    assert w["line_of_sight"] == SPEC_PRESETS[0]
    assert w["shortest_path"] == SPEC_PRESETS[1]
    assert w["equal"] == SPEC_PRESETS[2]
    assert w["line_of_sight"][5] > 0 and w["shortest_path"][5] == 0
    assert sorted(tuple(v) for v in uavpath_env.WEIGHT_PRESETS.values()) == sorted(SPEC_PRESETS)


def test_weights_given_as_numbers(terrain):
    s = make(terrain, weights=[1, 0, 0, 0, 0, 0])
    assert s.weights.dtype == np.float64
    np.testing.assert_array_equal(s.weights, [1.0, 0, 0, 0, 0, 0])


def test_observer_point_defaults_to_source(terrain):
    s = make(terrain)
    np.testing.assert_array_equal(s.observer_point, s.source)
    s2 = make(terrain, observer=(20.0, 20.0, 90.0))
    np.testing.assert_array_equal(s2.observer_point, [20.0, 20.0, 90.0])
    assert s2.observer_point.shape == (3,)


def test_ceiling(terrain):
    top = terrain.max_height
    z0 = float(terrain.height(2, 3)) + 1.0
    z1 = float(terrain.height(38, 36)) + 1.0
    s = make(terrain, source=(2, 3, z0), destination=(38, 36, z1), d_max=25.0)
    assert s.ceiling == pytest.approx(top + 25.0)
    high = top + 100.0
    s = make(terrain, source=(2, 3, z0), destination=(38, 36, high), d_max=25.0)
    assert s.ceiling == pytest.approx(high)
    s = make(terrain, source=(2, 3, high + 1), destination=(38, 36, high), d_max=25.0)
    assert s.ceiling == pytest.approx(high + 1)


def test_straight_length(terrain):
    z = float(terrain.max_height)
    s = make(terrain, source=(0, 0, z), destination=(3, 4, z + 12))
    assert s.straight_length == pytest.approx(13.0)


def test_threat_array_layout(terrain):
    ths = [
        Threat((10.0, 11.0, 12.0), 3.0),
        Threat((20.0, 21.0, 0.0), 4.5, shape="cylinder"),
        Threat((30.0, 5.0, 7.0), 1.0, shape="sphere"),
    ]
    s = make(terrain, threats=ths)
    A = s.threat_array
    assert A.shape == (3, 5) and A.dtype == np.float64
    np.testing.assert_array_equal(
        A,
        [[10, 11, 12, 3, 0], [20, 21, 0, 4.5, 1], [30, 5, 7, 1, 0]],
    )
    assert not A.flags.writeable
    assert make(terrain).threat_array.shape == (0, 5)


def test_with_revalidates_and_keeps_other_fields(terrain):
    s = make(terrain, d_min=3.0, threats=[Threat((1, 1, 1), 1)])
    s2 = s.with_(d_max=50.0)
    assert s2.d_max == 50.0 and s2.d_min == 3.0 and s2.threats == s.threats
    with pytest.raises(ValueError, match="d_min"):
        s.with_(d_min=-1.0)


def test_equality(terrain):
    a = make(terrain, threats=[Threat((1, 1, 1), 1)])
    b = make(terrain, threats=[Threat((1, 1, 1), 1)])
    assert a == b
    assert a != a.with_(threats=[Threat((1, 1, 1), 2)])
    assert a != a.with_(d_min=4.0)
    assert a != a.with_(observer=(1, 1, 1))
    assert a != a.with_(source=(2.0, 3.0, 41.0))


def test_frozen(terrain):
    s = make(terrain)
    with pytest.raises(AttributeError):
        s.d_min = 3.0  # type: ignore[misc]


# --------------------------------------------------------------------------- visibility
@pytest.mark.parametrize("cell", [1.0, 2.5])
@pytest.mark.parametrize("obs", [(3.3, 4.1, 60.0), (0.0, 0.0, 12.5), (1.0, 9.0, 10.0001)])
def test_visibility_flat_terrain_hides_nothing(cell, obs):
    t = Terrain(np.full((9, 11), 10.0), cell_size=cell)
    o = (obs[0] * cell, obs[1] * cell, obs[2])
    s = Scenario(
        terrain=t, source=(0.0, 0.0, 20.0), destination=(t.x_max, t.y_max, 20.0), observer=o
    )
    np.testing.assert_array_equal(s.visibility, t.heights)


@pytest.mark.parametrize("seed", range(4))
def test_visibility_matches_naive_reference(seed):
    rng = np.random.default_rng(seed)
    cell = [1.0, 1.5, 3.0, 0.7][seed]
    H = rng.uniform(-5.0, 25.0, (9, 11))
    t = Terrain(H, cell_size=cell)
    observers = [
        (rng.uniform(0, t.x_max), rng.uniform(0, t.y_max), 30.0),  # above everything
        (rng.uniform(0, t.x_max), rng.uniform(0, t.y_max), 5.0),  # among the hills
        (-2.3 * cell, 4.4 * cell, 12.0),  # outside the extent
    ]
    for o in observers:
        s = Scenario(
            terrain=t, source=(0.5, 0.5, 30.0), destination=(t.x_max, t.y_max, 30.0), observer=o
        )
        V = s.visibility
        assert V.shape == t.shape and V.dtype == np.float64
        np.testing.assert_allclose(V, ref.visibility(H, cell, o)[1], rtol=0, atol=1e-9)
        assert (V >= H).all()


@settings(max_examples=30, deadline=None)
@given(
    seed=st.integers(0, 10_000),
    ny=st.integers(2, 7),
    nx=st.integers(2, 7),
    ofx=st.floats(-0.5, 1.5),
    ofy=st.floats(-0.5, 1.5),
    oz=st.floats(-5.0, 60.0),
)
def test_visibility_matches_naive_reference_hypothesis(seed, ny, nx, ofx, ofy, oz):
    rng = np.random.default_rng(seed)
    H = rng.uniform(0.0, 30.0, (ny, nx))
    t = Terrain(H, cell_size=2.0)
    o = (ofx * t.x_max, ofy * t.y_max, oz)
    s = Scenario(
        terrain=t, source=(0.0, 0.0, 40.0), destination=(t.x_max, t.y_max, 40.0), observer=o
    )
    np.testing.assert_allclose(s.visibility, ref.visibility(H, 2.0, o)[1], rtol=0, atol=1e-9)


def test_visibility_default_observer_is_source_and_cached():
    t = Terrain(np.random.default_rng(1).uniform(0, 20, (8, 10)), cell_size=1.0)
    src = (1.0, 2.0, 25.0)
    s = Scenario(terrain=t, source=src, destination=(9.0, 7.0, 25.0))
    np.testing.assert_allclose(s.visibility, ref.visibility(t.heights, 1.0, src)[1], atol=1e-9)
    s_obs = s.with_(observer=src)
    np.testing.assert_array_equal(s.visibility, s_obs.visibility)
    assert s.visibility is s.visibility
    assert not s.visibility.flags.writeable


def test_visibility_shared_between_loads_of_the_same_terrain(tmp_path: Path):
    """Sets loaded twice share one raster (traced once); other observers get their own."""
    from uavpath_env.model.visibility import compute_visibility

    f = tmp_path / "set.yaml"
    f.write_text("""
scenarios:
- terrain: {generator: hills, size: [24, 20], n_hills: 4, max_height: 15.0, seed: 3}
  source: [1, 1, 20]
  destination: [18, 22, 20]
- terrain: {generator: hills, size: [24, 20], n_hills: 4, max_height: 15.0, seed: 3}
  source: [1, 1, 20]
  destination: [18, 22, 20]
  observer: [10, 10, 30]
""")
    a, b = load_scenario_set(f), load_scenario_set(f)
    assert a[0].terrain is not b[0].terrain
    assert a[0].visibility is b[0].visibility
    assert a[1].visibility is not a[0].visibility
    t = a[0].terrain
    fresh = compute_visibility(t, a[0].observer_point)
    np.testing.assert_array_equal(a[0].visibility, fresh)
    np.testing.assert_allclose(
        a[1].visibility, ref.visibility(t.heights, t.cell_size, (10.0, 10.0, 30.0))[1], atol=1e-9
    )


def test_visibility_behind_a_wall():
    # a wall along x = 5 (column 5), observer low on the west side: the nodes
    # east of it are hidden near the ground, the west side is not.
    H = np.zeros((7, 11))
    H[:, 5] = 20.0
    t = Terrain(H, cell_size=1.0)
    s = Scenario(terrain=t, source=(1.0, 3.0, 2.0), destination=(10.0, 3.0, 2.0))
    V = s.visibility
    assert (V[:, 7:] > H[:, 7:] + 1.0).all()
    np.testing.assert_array_equal(V[:, :4], H[:, :4])
    # the line from O=(1, 3, 2) over the wall top (5, 3, 20) continues with
    # slope 18/4; at node x = 9 on the same row it needs 2 + 18 * 8 / 4 = 38.
    assert V[3, 9] >= 38.0 - 1e-9


# --------------------------------------------------------------------------- files
def _terrain_for(kind: str, tmp_path: Path) -> Terrain:
    if kind == "hills":
        return Terrain.hills(17, n_hills=5, max_height=20.0, seed=4)
    if kind == "hills-radius-cell":
        return Terrain.hills(
            (15, 19), n_hills=5, max_height=20.0, seed=4, radius_range=(2.0, 5.0), cell_size=2.0
        )
    if kind == "diamond_square":
        return Terrain.diamond_square(17, roughness=0.55, max_height=25.0, seed=9, cell_size=1.5)
    if kind == "npy":
        d = tmp_path / "terrains"
        d.mkdir(exist_ok=True)
        np.save(d / "h.npy", np.random.default_rng(0).uniform(-3, 30, (12, 14)))
        return Terrain.load(d / "h.npy", cell_size=2.0)
    if kind == "npy-default-cell":
        np.save(tmp_path / "h1.npy", np.random.default_rng(1).uniform(0, 30, (12, 14)))
        return Terrain.load(tmp_path / "h1.npy")
    if kind == "memory":
        return Terrain(np.random.default_rng(2).uniform(0, 30, (12, 14)), cell_size=1.25)
    if kind == "memory-unit-cell":
        return Terrain(np.random.default_rng(3).uniform(0, 30, (10, 10)))
    if kind == "generator-seed":
        return Terrain.hills(13, seed=np.random.default_rng(5))
    raise AssertionError(kind)


TERRAIN_KINDS = [
    "hills",
    "hills-radius-cell",
    "diamond_square",
    "npy",
    "npy-default-cell",
    "memory",
    "memory-unit-cell",
    "generator-seed",
]


def _full_scenario(t: Terrain) -> Scenario:
    return Scenario(
        terrain=t,
        source=(0.1 * t.x_max, 0.2 * t.y_max, t.max_height + 7.25),
        destination=(0.9 * t.x_max, 0.85 * t.y_max, t.max_height + 3.0 / 7.0),
        threats=[
            Threat((0.5 * t.x_max, 0.4 * t.y_max, 11.1), 2.3),
            Threat((0.3 * t.x_max, 0.6 * t.y_max, 0.0), 1.7, shape="cylinder"),
        ],
        observer=(0.5 * t.x_max, 0.5 * t.y_max, 1.0 / 3.0 + 40.0),
        d_min=3.0,
        d_max=30.5,
        theta_min=61.0,
        n_samples=20,
        weights="line_of_sight",
        n_min=4,
        n_max=9,
        name="round-trip",
    )


@pytest.mark.parametrize("fmt", ["yaml", "json", "yml"])
@pytest.mark.parametrize("kind", TERRAIN_KINDS)
def test_file_round_trip(tmp_path, kind, fmt):
    s = _full_scenario(_terrain_for(kind, tmp_path))
    out = tmp_path / "scen"
    a, b = out / f"a.{fmt}", out / f"b.{fmt}"
    s.to_file(a)
    s2 = Scenario.from_file(a)
    assert s2 == s
    assert s2.terrain == s.terrain and s2.terrain.cell_size == s.terrain.cell_size
    assert s2.threats == s.threats
    np.testing.assert_array_equal(s2.observer, s.observer)
    s2.to_file(b)
    assert b.read_text() == a.read_text()
    assert Scenario.from_file(b) == s
    if kind.startswith("memory") or kind == "generator-seed":
        assert (out / "a.terrain.npz").is_file()
    else:
        assert not list(out.glob("*.npz"))
    # the file parses as plain YAML / JSON
    text = a.read_text()
    d = json.loads(text) if fmt == "json" else yaml.safe_load(text)
    assert d["name"] == "round-trip"
    assert d["weights"] == list(SPEC_PRESETS[0])


def test_file_terrain_path_is_relative(tmp_path):
    s = _full_scenario(_terrain_for("npy", tmp_path))
    s.to_file(tmp_path / "scen" / "a.yaml")
    d = yaml.safe_load((tmp_path / "scen" / "a.yaml").read_text())
    assert d["terrain"]["file"] == "../terrains/h.npy"
    assert d["terrain"]["cell_size"] == 2.0
    # moving the whole tree keeps it loadable
    moved = tmp_path.parent / (tmp_path.name + "-moved")
    shutil.copytree(tmp_path, moved)
    try:
        (tmp_path / "terrains" / "h.npy").unlink()
        assert Scenario.from_file(moved / "scen" / "a.yaml") == s
    finally:
        shutil.rmtree(moved)


def test_memory_terrain_written_beside(tmp_path):
    t = _terrain_for("memory", tmp_path)
    s = _full_scenario(t)
    s.to_file(tmp_path / "x.json")
    d = json.loads((tmp_path / "x.json").read_text())
    assert d["terrain"]["file"] == "x.terrain.npz"
    loaded = Terrain.load(tmp_path / "x.terrain.npz")
    assert loaded == t


def test_to_dict_of_generated_terrain(tmp_path):
    s = _full_scenario(Terrain.diamond_square(17, roughness=0.55, max_height=25.0, seed=9))
    d = s.to_dict()
    assert d["terrain"]["generator"] == "diamond_square"
    assert d["terrain"]["seed"] == 9
    assert Scenario.from_dict(d) == s
    assert Scenario.from_dict(json.loads(json.dumps(d))) == s


def test_to_dict_without_origin_raises(tmp_path):
    s = _full_scenario(_terrain_for("memory", tmp_path))
    with pytest.raises(ValueError, match="to_file"):
        s.to_dict()
    s = _full_scenario(_terrain_for("generator-seed", tmp_path))
    with pytest.raises(ValueError, match="to_file"):
        s.to_dict()


def test_to_file_bad_suffix(tmp_path, terrain):
    with pytest.raises(ValueError, match="yaml"):
        make(terrain).to_file(tmp_path / "s.txt")


def test_round_trip_numpy_integer_seed(tmp_path):
    s = _full_scenario(Terrain.hills(13, seed=np.int64(3)))
    s.to_file(tmp_path / "s.yaml")
    assert Scenario.from_file(tmp_path / "s.yaml") == s


def test_from_dict_relative_terrain_file(tmp_path):
    np.save(tmp_path / "h.npy", np.zeros((5, 5)))
    d = {
        "terrain": {"file": "h.npy", "cell_size": 3.0},
        "source": [1, 1, 10],
        "destination": [11, 11, 10],
    }
    s = Scenario.from_dict(d, base_dir=tmp_path)
    assert s.terrain.cell_size == 3.0 and s.terrain.shape == (5, 5)


# ------------------------------------------------------------------------ scenario sets
def _set_file(tmp_path: Path, scenarios, defaults=None, name="myset") -> Path:
    data = {"name": name}
    if defaults is not None:
        data["defaults"] = defaults
    data["scenarios"] = scenarios
    return write_yaml(tmp_path / "set.yaml", data)


def _item(name=None, **kw):
    d = {
        "terrain": {"generator": "hills", "size": 17, "seed": 1},
        "source": [1, 1, 60],
        "destination": [15, 15, 60],
    }
    if name is not None:
        d["name"] = name
    d.update(kw)
    return d


def test_scenario_set_defaults_names_get(tmp_path):
    p = _set_file(
        tmp_path,
        [_item("a"), _item("b", d_min=4.0), _item("c", weights="shortest_path")],
        defaults={"d_min": 2.0, "d_max": 20.0, "n_samples": 30},
    )
    ss = load_scenario_set(p)
    assert isinstance(ss, ScenarioSet)
    assert len(ss) == 3 and ss.names == ["a", "b", "c"]
    assert ss.name == "myset"
    assert [s.d_min for s in ss] == [2.0, 4.0, 2.0]
    assert all(s.d_max == 20.0 and s.n_samples == 30 for s in ss)
    assert tuple(ss.get("c").weights) == SPEC_PRESETS[1]
    assert ss.get("b") is ss[1]
    assert Scenario.from_file(p) == ss[0]
    assert Scenario.from_file(p, name="b") == ss[1]
    with pytest.raises(ValueError) as ei:
        ss.get("zzz")
    msg = str(ei.value)
    assert "zzz" in msg and all(n in msg for n in ("a", "b", "c"))
    with pytest.raises(ValueError, match="zzz"):
        Scenario.from_file(p, name="zzz")


def test_scenario_set_unnamed_items_get_unique_names(tmp_path):
    ss = load_scenario_set(_set_file(tmp_path, [_item(), _item()]))
    assert len(set(ss.names)) == 2


def test_scenario_set_empty(tmp_path):
    with pytest.raises(ValueError, match="empty"):
        load_scenario_set(_set_file(tmp_path, []))
    with pytest.raises(ValueError, match="empty"):
        ScenarioSet([])


def test_scenario_set_duplicate_names(tmp_path, terrain):
    with pytest.raises(ValueError, match="dup"):
        load_scenario_set(_set_file(tmp_path, [_item("dup"), _item("x"), _item("dup")]))
    with pytest.raises(ValueError, match="twin"):
        ScenarioSet([make(terrain, name="twin"), make(terrain, name="twin")])


def test_scenario_set_unknown_key(tmp_path):
    p = write_yaml(tmp_path / "s.yaml", {"scenarios": [_item("a")], "extra": 1})
    with pytest.raises(ValueError, match="extra"):
        load_scenario_set(p)


def test_scenario_set_to_file_round_trip(tmp_path):
    ss = load_scenario_set(_set_file(tmp_path, [_item("a"), _item("b", d_min=4.0)]))
    ss.to_file(tmp_path / "out" / "copy.json")
    ss2 = load_scenario_set(tmp_path / "out" / "copy.json")
    assert ss2.names == ss.names
    assert all(x == y for x, y in zip(ss, ss2))


def test_single_scenario_file_is_a_set_of_one(tmp_path):
    p = write_yaml(tmp_path / "one.yaml", _item("solo"))
    ss = load_scenario_set(p)
    assert len(ss) == 1 and ss.names == ["solo"]


def test_top_level_list_is_a_scenario_set(tmp_path):
    p = write_yaml(tmp_path / "list.yaml", [_item("a"), _item("b")])
    assert load_scenario_set(p).names == ["a", "b"]


# -------------------------------------------------------------------------- endpoints
def test_clearance_endpoint_form(tmp_path):
    d = _item(
        "c",
        source={"xy": [3.3, 4.7], "clearance": 12.5},
        destination={"xy": [14.0, 2.25], "clearance": 7.0},
        observer={"xy": [8.0, 8.0], "clearance": 100.0},
    )
    s = Scenario.from_file(write_yaml(tmp_path / "c.yaml", d))
    H, c = s.terrain.heights, s.terrain.cell_size
    for p, (x, y, cl) in (
        (s.source, (3.3, 4.7, 12.5)),
        (s.destination, (14.0, 2.25, 7.0)),
        (s.observer, (8.0, 8.0, 100.0)),
    ):
        assert p[0] == x and p[1] == y
        assert p[2] == pytest.approx(ref.bilinear(H, c, x, y) + cl, abs=1e-9)


@pytest.mark.parametrize(
    "bad", [{"xy": [1, 1]}, {"clearance": 3}, {"xy": [1, 1], "clearance": 3, "z": 1}]
)
def test_clearance_endpoint_form_errors(tmp_path, bad):
    p = write_yaml(tmp_path / "c.yaml", _item("c", source=bad))
    with pytest.raises(ValueError, match="source"):
        load_scenario_set(p)


def test_clearance_endpoint_outside_terrain(tmp_path):
    p = write_yaml(tmp_path / "c.yaml", _item("c", destination={"xy": [99, 1], "clearance": 3}))
    with pytest.raises(ValueError, match="destination"):
        load_scenario_set(p)


# ---------------------------------------------------------------------- random threats
def test_random_threats_from_seed(tmp_path):
    def load(seed, count=3, shape="sphere"):
        p = write_yaml(
            tmp_path / f"t{seed}{count}{shape}.yaml",
            _item("t", threats={"seed": seed, "count": count, "shape": shape}),
        )
        return Scenario.from_file(p)

    a, b = load(7), load(7)
    assert len(a.threats) == 3
    assert a.threats == b.threats
    assert a.threats != load(8).threats
    assert len(load(7, count=5).threats) == 5
    assert len(load(7, count=0).threats) == 0
    cyl = load(7, shape="cylinder")
    assert all(t.shape == "cylinder" for t in cyl.threats)
    for s in (a, cyl, load(11, count=4)):
        assert all(route_hits_threat(s, t) for t in s.threats)
        assert all(bool(s.terrain.contains(t.centre[0], t.centre[1])) for t in s.threats)


def test_random_threats_default_count(tmp_path):
    p = write_yaml(tmp_path / "t.yaml", _item("t", threats={"seed": 1}))
    assert len(Scenario.from_file(p).threats) == 1


@pytest.mark.parametrize(
    "spec,needle",
    [
        ({"count": 2}, "seed"),
        ({"seed": 1, "colour": 2}, "colour"),
        ({"seed": 1, "shape": "cube"}, "shape"),
        ({"seed": -1}, "seed"),
    ],
)
def test_random_threats_errors(tmp_path, spec, needle):
    p = write_yaml(tmp_path / "t.yaml", _item("t", threats=spec))
    with pytest.raises(ValueError, match=needle):
        load_scenario_set(p)


def test_explicit_threats_with_center_spelling(tmp_path):
    p = write_yaml(
        tmp_path / "t.yaml",
        _item(
            "t",
            threats=[
                {"center": [5, 5, 20], "radius": 2},
                {"centre": [8, 8, 0], "radius": 3, "shape": "cylinder"},
            ],
        ),
    )
    s = Scenario.from_file(p)
    assert s.threats == (Threat((5, 5, 20), 2), Threat((8, 8, 0), 3, "cylinder"))


# ------------------------------------------------------------------------- file errors
FILE_ERRORS = [
    ("top-level key", lambda d: d.update(colour="red"), "colour"),
    ("terrain key", lambda d: d["terrain"].update(foo=1), "foo"),
    ("file terrain key", lambda d: d.update(terrain={"file": "h.npy", "bar": 2}), "bar"),
    (
        "threat key",
        lambda d: d.update(threats=[{"centre": [1, 1, 1], "radius": 1, "speed": 3}]),
        "speed",
    ),
    ("threat no radius", lambda d: d.update(threats=[{"centre": [1, 1, 1]}]), "radius"),
    (
        "threat bad radius",
        lambda d: d.update(threats=[{"centre": [1, 1, 1], "radius": -1}]),
        "radius",
    ),
    ("threats type", lambda d: d.update(threats="many"), "threats"),
    ("missing terrain", lambda d: d.pop("terrain"), "terrain"),
    ("terrain not mapping", lambda d: d.update(terrain="hills"), "terrain"),
    ("terrain neither", lambda d: d.update(terrain={"size": 5}), "terrain"),
    ("bad generator", lambda d: d["terrain"].update(generator="perlin"), "perlin"),
    ("no seed", lambda d: d["terrain"].pop("seed"), "seed"),
    ("bad generator param", lambda d: d["terrain"].update(size=1), "size"),
    ("missing terrain file", lambda d: d.update(terrain={"file": "nowhere.npy"}), "nowhere.npy"),
    ("missing source", lambda d: d.pop("source"), "source"),
    ("missing destination", lambda d: d.pop("destination"), "destination"),
    ("bad d_min", lambda d: d.update(d_min=-2), "d_min"),
    ("bad weights", lambda d: d.update(weights=[1, 2]), "weights"),
    ("bad preset", lambda d: d.update(weights="fastest"), "weights"),
]


@pytest.mark.parametrize(
    "mutate,needle", [e[1:] for e in FILE_ERRORS], ids=[e[0] for e in FILE_ERRORS]
)
def test_scenario_file_errors(tmp_path, mutate, needle):
    np.save(tmp_path / "h.npy", np.zeros((5, 5)))
    d = _item("e")
    mutate(d)
    p = write_yaml(tmp_path / "err.yaml", d)
    with pytest.raises(ValueError, match=needle):
        Scenario.from_file(p)


def test_scenario_file_error_in_set_names_item(tmp_path):
    p = _set_file(tmp_path, [_item("a"), _item("b", d_max=1.0)])
    with pytest.raises(ValueError, match=r"scenarios\[1\]") as ei:
        load_scenario_set(p)
    assert "d_max" in str(ei.value)


def test_missing_scenario_file(tmp_path):
    with pytest.raises(ValueError, match="not found") as ei:
        Scenario.from_file(tmp_path / "absent.yaml")
    assert "absent.yaml" in str(ei.value)
    with pytest.raises(ValueError, match="absent.json"):
        load_scenario_set(tmp_path / "absent.json")


@pytest.mark.parametrize(
    "name,text",
    [
        ("bad.yaml", "a: [1, 2\nb: {"),
        ("bad.json", '{"terrain": '),
        ("bad2.yaml", "key: value\n\t- tab"),
    ],
)
def test_invalid_file_syntax(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    with pytest.raises(ValueError, match=name):
        Scenario.from_file(p)


@pytest.mark.parametrize("text", ["", "[1, 2, 3]", "42", "just a string"])
def test_file_not_a_mapping(tmp_path, text):
    p = tmp_path / "odd.yaml"
    p.write_text(text)
    with pytest.raises(ValueError):
        Scenario.from_file(p)


def test_non_utf8_file(tmp_path):
    p = tmp_path / "latin.yaml"
    p.write_bytes(b"name: caf\xe9\n")
    with pytest.raises(ValueError, match="latin.yaml"):
        Scenario.from_file(p)


# ------------------------------------------------------------------------ shipped files
def test_shipped_benchmark():
    ss = load_scenario_set(BENCHMARK)
    assert len(ss) == 4
    assert len(set(ss.names)) == 4
    gens = [s.terrain.origin["generator"] for s in ss]
    assert sorted(gens) == ["diamond_square", "diamond_square", "hills", "hills"]
    assert all(s.terrain.shape == (128, 128) for s in ss)
    hills = [s.terrain.ruggedness() for s, g in zip(ss, gens) if g == "hills"]
    ds = [s.terrain.ruggedness() for s, g in zip(ss, gens) if g == "diamond_square"]
    assert max(hills) < min(ds)
    for s in ss:
        assert len(s.threats) >= 1
        assert all(route_hits_threat(s, t) for t in s.threats)
        for p in (s.source, s.destination):
            clearance = p[2] - ref.bilinear(s.terrain.heights, s.terrain.cell_size, p[0], p[1])
            assert s.d_min <= clearance <= s.d_max
    # deterministic
    assert all(a == b for a, b in zip(ss, load_scenario_set(BENCHMARK)))


def test_shipped_christmas():
    s = Scenario.from_file(CHRISTMAS)
    t = s.terrain
    assert t.shape == (879, 1045) and t.cell_size == 5.0
    assert len(s.threats) == 6
    assert all(th.shape == "cylinder" for th in s.threats)
    assert s.d_min == 100.0 and s.d_max == 200.0
    for p in (s.source, s.destination):
        assert p[2] - ref.bilinear(t.heights, 5.0, p[0], p[1]) == pytest.approx(150.0, abs=1e-9)
    np.testing.assert_array_equal(s.source[:2], [1000.0, 500.0])
    np.testing.assert_array_equal(s.destination[:2], [4000.0, 4000.0])


# ------------------------------------------------------------------------ random_scenario
def _check_random(s: Scenario, d_min=5.0, d_max=40.0):
    t = s.terrain
    for p in (s.source, s.destination):
        assert bool(t.contains(p[0], p[1]))
        fx, fy = p[0] / t.x_max, p[1] / t.y_max
        # near a corner: 5-15 % in from the edges
        assert min(fx, 1 - fx) <= 0.15 + 1e-12 and min(fy, 1 - fy) <= 0.15 + 1e-12
        clearance = p[2] - ref.bilinear(t.heights, t.cell_size, p[0], p[1])
        assert d_min - 1e-9 <= clearance <= d_max + 1e-9
    # opposite corners
    assert abs(s.source[0] - s.destination[0]) >= 0.7 * t.x_max - 1e-9
    assert abs(s.source[1] - s.destination[1]) >= 0.7 * t.y_max - 1e-9
    for th in s.threats:
        assert route_hits_threat(s, th)


@settings(max_examples=30, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    kind=st.sampled_from(["smooth", "rough"]),
    n_threats=st.integers(0, 3),
    shape=st.sampled_from(["sphere", "cylinder"]),
)
def test_random_scenario_properties(seed, kind, n_threats, shape):
    s = random_scenario(seed, size=33, kind=kind, n_threats=n_threats, threat_shape=shape)
    assert s.terrain.shape == (33, 33)
    assert len(s.threats) == n_threats
    assert all(th.shape == shape for th in s.threats)
    _check_random(s)


def test_random_scenario_overrides_and_feasible_band():
    s = random_scenario(3, size=40, d_min=10.0, d_max=20.0, n_samples=25, weights="line_of_sight")
    assert (s.d_min, s.d_max, s.n_samples) == (10.0, 20.0, 25)
    assert tuple(s.weights) == SPEC_PRESETS[0]
    _check_random(s, 10.0, 20.0)


def test_random_scenario_deterministic():
    a = random_scenario(42, size=40, n_threats=2)
    b = random_scenario(42, size=40, n_threats=2)
    assert a == b
    assert a.name == b.name
    assert random_scenario(43, size=40, n_threats=2) != a
    g = random_scenario(np.random.default_rng(42), size=40, n_threats=2)
    assert g == random_scenario(np.random.default_rng(42), size=40, n_threats=2)
    rng = np.random.default_rng(0)
    assert random_scenario(rng, size=40) != random_scenario(rng, size=40)


def test_random_scenario_rough_is_rougher():
    for seed in range(4):
        smooth = random_scenario(seed, size=64, kind="smooth").terrain.ruggedness()
        rough = random_scenario(seed, size=64, kind="rough").terrain.ruggedness()
        assert smooth < rough


@pytest.mark.parametrize("kind", ["bumpy", "", "Smooth", None])
def test_random_scenario_invalid_kind(kind):
    with pytest.raises(ValueError, match="kind"):
        random_scenario(0, size=20, kind=kind)


def test_random_scenario_round_trips_through_file(tmp_path):
    s = random_scenario(5, size=33, n_threats=2)
    s.to_file(tmp_path / "r.yaml")
    assert Scenario.from_file(tmp_path / "r.yaml") == s


# ----------------------------------------------------------------- split
def test_split_is_seeded_disjoint_and_complete():
    from uavpath_env.model.datasets import data_path

    sset = load_scenario_set(data_path("scenarios", "train.yaml"))
    train, test = sset.split(0.25, seed=3)
    again_train, again_test = sset.split(0.25, seed=3)
    assert train.names == again_train.names and test.names == again_test.names
    assert len(test) == round(0.25 * len(sset)) and len(train) + len(test) == len(sset)
    assert set(train.names).isdisjoint(test.names)
    assert set(train.names) | set(test.names) == set(sset.names)
    # order kept within each part
    order = {n: i for i, n in enumerate(sset.names)}
    assert [order[n] for n in test.names] == sorted(order[n] for n in test.names)
    other = [sset.split(0.25, seed=s)[1].names for s in range(6)]
    assert len({tuple(o) for o in other}) > 1


@pytest.mark.parametrize("fraction", [0.0, 1.0, -0.1, 1.5])
def test_split_bad_fraction(fraction):
    sset = uavpath_env.benchmark_scenarios()
    with pytest.raises(ValueError, match="test_fraction"):
        sset.split(fraction)


def test_split_needs_two_scenarios():
    sset = ScenarioSet([uavpath_env.benchmark_scenarios()[0]])
    with pytest.raises(ValueError, match="one scenario"):
        sset.split(0.5)
