"""The real-terrain evaluation set (issue 23): its elevation models, licences, split and files."""

from __future__ import annotations

import hashlib
import math
from pathlib import Path

import numpy as np
import pytest
import tifffile
from tool_loader import load_tool

import uavpath_env as ue
from uavpath_env.model.datasets import DATA_DIR, data_path
from uavpath_env.model.missions import MISSIONS, mission_of
from uavpath_env.model.scenario_io import load_scenario_set, read_mapping

ROOT = Path(__file__).resolve().parent.parent
TERRAINS = DATA_DIR / "terrains"
UPSTREAM = TERRAINS / "upstream"

#: upstream file -> (licence file, sha256 quoted there, the package it came from)
UPSTREAM_FILES = {
    "olinda_dem_utm25s.tif": ("olinda.LICENSE.txt", "r-cran-stars", "Apache License"),
    "luxembourg_elev.tif": ("luxembourg.LICENSE.txt", "r-cran-terra", "GNU GENERAL PUBLIC LICENSE"),
    "maunga_whau_volcano.json": ("maunga_whau.LICENSE.txt", "vega-datasets", "BSD 3-Clause"),
}
#: shipped model -> (true ground spacing, metres; place)
MODELS = {
    "upstream/olinda_dem_utm25s.tif": (89.99406734945116, "Olinda"),
    "luxembourg_utm32n.tif": (750.0, "Luxembourg"),
    "maunga_whau.tif": (10.0, "Maunga Whau"),
    "christmas.tif": (5.0, "Christmas Island"),
}


def _sets():
    return {
        half: load_scenario_set(data_path("scenarios", f"{half}.yaml"))
        for half in ("real_validation", "real_test")
    }


def _terrain_files(half: str) -> set[str]:
    data = read_mapping(data_path("scenarios", f"{half}.yaml"))
    return {Path(s["terrain"]["file"]).name for s in data["scenarios"]}


@pytest.mark.parametrize("name", sorted(UPSTREAM_FILES))
def test_every_upstream_file_has_its_licence_source_and_checksum(name):
    lic, package, licence_text = UPSTREAM_FILES[name]
    text = (TERRAINS / lic).read_text(encoding="utf-8")
    digest = hashlib.sha256((UPSTREAM / name).read_bytes()).hexdigest()
    assert digest in text, f"{lic} quotes another checksum than upstream/{name}'s"
    assert package in text and licence_text in text
    assert len(text) > 1500  # the licence's text itself, not only its name


def test_every_terrain_file_is_covered_by_a_licence():
    texts = " ".join(p.read_text(encoding="utf-8") for p in TERRAINS.glob("*.LICENSE.txt"))
    shipped = [p for p in TERRAINS.rglob("*") if p.is_file() and not p.name.endswith(".txt")]
    assert len(shipped) >= 6
    for p in shipped:
        stem = p.name.split(".")[0]
        assert p.name in texts or f"{stem}.LICENSE.txt" in {
            q.name for q in TERRAINS.glob("*.txt")
        }, f"{p.name} is shipped without a licence naming it"


def test_no_matplotlib_sample_data_is_shipped():
    names = {p.name.lower() for p in (DATA_DIR).rglob("*")}
    for reserved in ("jacksboro_fault_dem.npz", "topobathy.npz", "s1045.ima.gz"):
        assert reserved not in names


@pytest.mark.parametrize(("file", "spacing_place"), sorted(MODELS.items()))
def test_models_load_at_their_true_ground_spacing(file, spacing_place):
    spacing, _ = spacing_place
    t = ue.Terrain.load(TERRAINS / file)
    assert t.cell_size == pytest.approx(spacing, rel=1e-12)
    assert np.isfinite(t.heights).all() and t.max_height - t.min_height > 50.0


def test_derived_models_are_made_again_bit_for_bit():
    pytest.importorskip("pyproj")
    tool = load_tool("make_real_terrains")
    h, tags = tool.luxembourg()
    with tifffile.TiffFile(TERRAINS / "luxembourg_utm32n.tif") as tf:
        shipped = tf.pages[0].asarray()
        tie = tf.pages[0].tags["ModelTiepointTag"].value
    assert np.array_equal(h, shipped)
    assert tuple(tie) == tuple(tags[1][3])
    v = tool.maunga_whau()
    with tifffile.TiffFile(TERRAINS / "maunga_whau.tif") as tf:
        assert np.array_equal(v, tf.pages[0].asarray())


def test_luxembourg_reprojection_matches_a_per_point_bilinear_reference():
    """40 nodes against a bilinear value of the four source cells, pyproj per point."""
    pyproj = pytest.importorskip("pyproj")
    t = ue.Terrain.load(TERRAINS / "luxembourg_utm32n.tif")
    with tifffile.TiffFile(UPSTREAM / "luxembourg_elev.tif") as tf:
        z = tf.pages[0].asarray().astype(float)
        sx, sy, _ = tf.pages[0].tags["ModelPixelScaleTag"].value
        tie = tf.pages[0].tags["ModelTiepointTag"].value
    to_geo = pyproj.Transformer.from_crs("EPSG:32632", "EPSG:4326", always_xy=True)
    g = t.georef
    rng = np.random.default_rng(0)
    for _ in range(40):
        j, i = int(rng.integers(t.ny)), int(rng.integers(t.nx))
        lon, lat = to_geo.transform(g.origin_x + i * g.pixel_x, g.origin_y + j * g.pixel_y)
        # pixel-centre coordinates of the source: centre of (r, c) at tie + (c + 0.5) * s
        fc = (lon - tie[3]) / sx - 0.5
        fr = (tie[4] - lat) / sy - 0.5
        c, r = int(np.floor(fc)), int(np.floor(fr))
        u, v = fc - c, fr - r
        corners = z[r : r + 2, c : c + 2]
        assert (corners > -30000).all()
        ref = (
            corners[0, 0] * (1 - u) * (1 - v)
            + corners[0, 1] * u * (1 - v)
            + corners[1, 0] * (1 - u) * v
            + corners[1, 1] * u * v
        )
        assert t.heights[j, i] == pytest.approx(ref, abs=1e-3)  # float32 storage


def test_the_halves_share_no_place_and_christmas_is_held_out():
    val, test = _terrain_files("real_validation"), _terrain_files("real_test")
    assert not val & test
    assert len(val | test) >= 3
    assert "christmas.tif" in test and "christmas.tif" not in val
    # and no validation scenario sits on a test-half model under another name
    shipped_val = {ue.Terrain.load(TERRAINS / f).heights.tobytes() for f in val}
    for f in test:
        path = TERRAINS / f if (TERRAINS / f).exists() else UPSTREAM / f
        assert ue.Terrain.load(path).heights.tobytes() not in shipped_val


def test_the_set_covers_both_missions_shapes_and_route_scales():
    sets = _sets()
    every = [s for half in sets.values() for s in half]
    assert len(every) >= 8
    lengths = [s.straight_length for s in every]
    assert min(lengths) < 1000.0 and max(lengths) > 20_000.0
    for half, items in sets.items():
        shapes = {th.shape for s in items for th in s.threats}
        assert shapes == {"sphere", "cylinder"}, half
        assert {mission_of(s) for s in items} == set(MISSIONS), half
        for s in items:
            assert s.n_max_auto, s.name
            assert s.constraints == "feasibility_first"
            assert math.isfinite(s.resolution) and s.resolution == s.terrain.cell_size


def test_endpoints_pass_their_own_tests_and_flown_margins():
    for items in _sets().values():
        for s in items:
            assert s.endpoint_margins() == {"source": {}, "destination": {}}, s.name
            assert all(not v for v in s.endpoint_tests().values()), (s.name, s.endpoint_tests())


def test_real_sets_are_regenerated_identically(tmp_path):
    tool = load_tool("make_scenario_sets")
    scen = tmp_path / "scenarios"
    scen.mkdir()
    (tmp_path / "terrains").symlink_to(TERRAINS)
    (scen / "christmas.yaml").write_text(
        data_path("scenarios", "christmas.yaml").read_text(encoding="utf-8"), encoding="utf-8"
    )
    tool.real_sets(scen)

    def plain(path):
        data = read_mapping(path)
        for s in data["scenarios"]:
            s["terrain"]["file"] = Path(s["terrain"]["file"]).name  # written relative to it
        return data

    for half in ("real_validation", "real_test"):
        assert plain(scen / f"{half}.yaml") == plain(data_path("scenarios", f"{half}.yaml"))
