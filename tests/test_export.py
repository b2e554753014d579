"""Plan files (issue 13): path.json round trip, waypoints.csv, GeoJSON, KML, QGroundControl.

Expected values come from the cost model itself (``CostModel.evaluate_detailed``),
from :mod:`uavpath_env.model.geo` and, for WGS84, from pyproj on EPSG:28348 directly.
"""

from __future__ import annotations

import csv
import io
import json
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import uavpath_env as ue
from uavpath_env.export import plan as export
from uavpath_env.model import geo

KML = "{http://www.opengis.net/kml/2.2}"


@pytest.fixture(scope="module")
def christmas():
    s = ue.Scenario.from_file(ue.data_path("scenarios", "christmas.yaml"))
    return s, ue.initial_path(s, 7, np.random.default_rng(0))


@pytest.fixture(scope="module")
def local():
    s = ue.Scenario.from_file(ue.data_path("scenarios", "benchmark.yaml"))
    return s, ue.initial_path(s, 6, np.random.default_rng(3))


@pytest.fixture(scope="module")
def christmas_plan(christmas, tmp_path_factory):
    s, P = christmas
    out = tmp_path_factory.mktemp("plan")
    return out, export.write_plan(
        out, s, P, agent="SR-IE", seed=3, budget=100, extra={"wall_s": 1.5}
    )


def test_write_plan_files(christmas_plan):
    out, res = christmas_plan
    names = sorted(p.name for p in out.iterdir())
    expected = ["mission.kml", "mission.plan", "path.geojson", "path.json", "waypoints.csv"]
    if not geo.pyproj_available():
        expected = ["path.json", "waypoints.csv"]
    assert names == expected  # and no temporary file left behind
    assert set(res.written) | set(res.skipped) == {"json", "csv", "geojson", "kml", "qgc"}


def test_path_json_contents(christmas, christmas_plan):
    s, P = christmas
    out, res = christmas_plan
    d = ue.CostModel(s).evaluate_detailed(P)
    rec = json.loads((out / "path.json").read_text())
    assert rec["format"] == "uavpath-path" and rec["scenario_name"] == "christmas"
    assert (rec["agent"], rec["seed"], rec["budget"]) == ("SR-IE", 3, 100)
    assert rec["extra"] == {"wall_s": 1.5}
    assert rec["cost"] == d.cost.as_dict()
    assert set(rec["cost"]) == {
        "total",
        "violation",
        "objective",
        "feasible",
        "constraint_samples",
        *(f"f{q}" for q in range(1, 7)),
        *(f"n{q}" for q in range(1, 7)),
    }
    np.testing.assert_array_equal(rec["control_points"], P)
    np.testing.assert_array_equal(rec["samples"], d.samples)
    np.testing.assert_allclose(rec["samples"], d.samples, atol=1e-9)
    model = np.asarray(rec["samples"])[rec["model_index"]]
    np.testing.assert_allclose(model, ue.curve(P, s.n_samples), atol=1e-9)
    assert rec["flown_check"] == json.loads(
        json.dumps(ue.CostModel(s).flown_check(P).to_dict(), allow_nan=False)
    )
    np.testing.assert_array_equal(rec["clearance"], d.clearance)
    np.testing.assert_array_equal(rec["ground"], s.terrain.height(d.samples[:, 0], d.samples[:, 1]))
    mask = d.sample_terms[:, :4] > 0
    for q, lab in enumerate(("C1", "C2", "C3", "C4")):
        assert rec["sample_violations"][lab] == mask[:, q].tolist()
    listed = {v["constraint"]: v["samples"] for v in rec["violations"]}
    assert listed == {
        lab: np.flatnonzero(mask[:, q]).tolist()
        for q, lab in enumerate(("C1", "C2", "C3", "C4"))
        if mask[:, q].any()
    }
    assert rec["scenario"]["name"] == "christmas"
    assert rec["georef"]["crs"] == "EPSG:28348"
    assert "numpy" in rec["versions"] and "python" in rec["versions"]


def test_path_json_round_trip_bit_exact(christmas_plan, christmas):
    s, P = christmas
    out, _ = christmas_plan
    s2, P2, stored = export.read_path_json(out / "path.json")
    assert s2 is not None and s2.name == s.name
    np.testing.assert_array_equal(P2, P)
    c = ue.CostModel(s2).evaluate(P2)
    assert c.total == stored["total"]  # to the last bit
    assert c.as_dict() == stored


def test_round_trip_survives_moving_the_folder(christmas_plan, tmp_path):
    out, _ = christmas_plan
    moved = tmp_path / "elsewhere" / "path.json"
    moved.parent.mkdir()
    moved.write_bytes((out / "path.json").read_bytes())
    s2, P2, stored = export.read_path_json(moved)
    assert ue.CostModel(s2).evaluate(P2).total == stored["total"]


def test_local_frame_plan(local, tmp_path):
    s, P = local
    res = export.write_plan(tmp_path, s, P)
    assert set(res.written) == {"json", "csv"}
    for f in ("geojson", "kml", "qgc"):
        assert "local frame" in res.skipped[f]
    s2, P2, stored = export.read_path_json(tmp_path / "path.json")
    assert ue.CostModel(s2).evaluate(P2).total == stored["total"]
    rows = list(csv.DictReader(io.StringIO((tmp_path / "waypoints.csv").read_text())))
    assert "easting" not in rows[0] and len(rows) == ue.CostModel(s).constraint_count(P)


def test_undescribable_scenario(local, tmp_path):
    s, P = local
    s2 = s.with_(terrain=ue.Terrain(s.terrain.heights, s.terrain.cell_size))  # no origin
    res = export.write_plan(tmp_path, s2, P, formats=("json",))
    rec = json.loads(res.written["json"].read_text())
    assert rec["scenario"] is None and "cannot be described" in rec["scenario_note"]
    sc, P2, stored = export.read_path_json(tmp_path / "path.json")
    assert sc is None
    sc, P2, stored = export.read_path_json(tmp_path / "path.json", scenario=s2)
    assert ue.CostModel(sc).evaluate(P2).total == stored["total"]


def test_planner_cost_kept_when_different(local, tmp_path):
    s, P = local
    c = ue.CostModel(s).evaluate(P)
    rec = export.path_record(s, P, cost=c)
    assert "planner_cost" not in rec
    rec = export.path_record(s, P, cost={"total": 0.5})
    assert rec["planner_cost"] == {"total": 0.5}


def test_waypoints_csv_georeferenced(christmas, christmas_plan):
    s, P = christmas
    out, _ = christmas_plan
    d = ue.CostModel(s).evaluate_detailed(P)
    rows = list(csv.DictReader(io.StringIO((out / "waypoints.csv").read_text())))
    assert len(rows) == ue.CostModel(s).constraint_count(P)
    assert list(rows[0]) == [
        "index",
        "distance",
        "x",
        "y",
        "z",
        "easting",
        "northing",
        "ground",
        "agl",
        "violations",
    ]
    xyz = np.array([[float(r[k]) for k in ("x", "y", "z")] for r in rows])
    np.testing.assert_array_equal(xyz, d.samples)
    en = np.array([[float(r["easting"]), float(r["northing"])] for r in rows])
    np.testing.assert_array_equal(en, geo.to_crs(s.terrain, d.samples[:, :2]))
    agl = np.array([float(r["agl"]) for r in rows])
    np.testing.assert_allclose(agl, d.clearance, atol=1e-9)
    assert float(rows[-1]["distance"]) == pytest.approx(d.cost.raw[4], rel=1e-9)
    mask = d.sample_terms[:, :4] > 0
    for i, r in enumerate(rows):
        assert r["violations"] == ";".join(f"C{q + 1}" for q in range(4) if mask[i, q])


def test_geojson_rfc7946_on_christmas_island(christmas, christmas_plan):
    pyproj = pytest.importorskip("pyproj")
    s, P = christmas
    out, _ = christmas_plan
    fc = json.loads((out / "path.geojson").read_text())
    assert fc["type"] == "FeatureCollection"
    line = fc["features"][0]["geometry"]
    M = ue.CostModel(s).constraint_count(P)
    assert line["type"] == "LineString" and len(line["coordinates"]) == M
    ll = np.array(line["coordinates"])
    assert ll.shape == (M, 3)
    assert ((ll[:, 0] > 105.5) & (ll[:, 0] < 105.75)).all()  # longitude first
    assert ((ll[:, 1] > -10.6) & (ll[:, 1] < -10.4)).all()
    d = ue.CostModel(s).evaluate_detailed(P)
    np.testing.assert_array_equal(ll[:, 2], d.samples[:, 2])
    # back to the DEM's CRS: inside its extent
    tr = pyproj.Transformer.from_crs("EPSG:4326", "EPSG:28348", always_xy=True)
    e, n = tr.transform(ll[:, 0], ll[:, 1])
    xmin, ymin, xmax, ymax = geo.crs_bounds(s.terrain)
    assert ((e > xmin) & (e < xmax) & (n > ymin) & (n < ymax)).all()
    np.testing.assert_allclose(np.column_stack([e, n]), geo.to_crs(s.terrain, d.samples), atol=1e-6)
    kinds = [f["geometry"]["type"] for f in fc["features"]]
    assert kinds == ["LineString", "Point", "Point"] + ["Polygon"] * len(s.threats)
    for f in fc["features"][3:]:
        ring = np.array(f["geometry"]["coordinates"][0])
        assert (ring[0] == ring[-1]).all()  # closed
        area = np.sum(ring[:-1, 0] * ring[1:, 1] - ring[1:, 0] * ring[:-1, 1])
        assert area > 0  # counter-clockwise (RFC 7946 §3.1.6)


@pytest.mark.parametrize("altitude", ["terrain", "amsl"])
def test_kml(christmas, altitude, tmp_path):
    pytest.importorskip("pyproj")
    s, P = christmas
    p = export.write_kml(tmp_path / "m.kml", s, P, altitude=altitude)
    root = ET.parse(p).getroot()
    pm = root.find(f"{KML}Document/{KML}Placemark")
    ls = pm.find(f"{KML}LineString")
    mode = ls.find(f"{KML}altitudeMode").text
    assert mode == {"terrain": "relativeToGround", "amsl": "absolute"}[altitude]
    pts = np.array(
        [[float(v) for v in c.split(",")] for c in ls.find(f"{KML}coordinates").text.split()]
    )
    d = ue.CostModel(s).evaluate_detailed(P)
    assert pts.shape == (ue.CostModel(s).constraint_count(P), 3)
    np.testing.assert_allclose(pts[:, :2], geo.to_wgs84(s.terrain, d.samples)[:, :2], atol=1e-12)
    np.testing.assert_allclose(
        pts[:, 2], d.clearance if altitude == "terrain" else d.samples[:, 2], atol=1e-9
    )


@pytest.mark.parametrize("altitude", ["terrain", "amsl"])
def test_qgc_plan(christmas, altitude, tmp_path):
    pytest.importorskip("pyproj")
    s, P = christmas
    p = export.write_qgc_plan(tmp_path / "m.plan", s, P, altitude=altitude)
    plan = json.loads(p.read_text())
    assert plan["fileType"] == "Plan" and plan["version"] == 1
    m = plan["mission"]
    items = m["items"]
    assert len(items) == ue.CostModel(s).constraint_count(P) + 1
    assert [it["doJumpId"] for it in items] == list(range(1, len(items) + 1))
    assert items[0]["command"] == 22 and items[0]["frame"] == 3  # takeoff, relative
    d = ue.CostModel(s).evaluate_detailed(P)
    ll = geo.to_wgs84(s.terrain, d.samples)
    wps = items[1:]
    assert all(it["command"] == 16 and it["type"] == "SimpleItem" for it in wps)
    lat = np.array([it["params"][4] for it in wps])
    lon = np.array([it["params"][5] for it in wps])
    np.testing.assert_allclose(lat, ll[:, 1], atol=1e-12)  # latitude first in MAVLink
    np.testing.assert_allclose(lon, ll[:, 0], atol=1e-12)
    sent = np.array([it["params"][6] for it in wps])
    np.testing.assert_allclose(sent, d.samples[:, 2], atol=1e-9)  # the vehicle gets AMSL
    alt = np.array([it["Altitude"] for it in wps])
    if altitude == "amsl":
        assert {it["AltitudeMode"] for it in wps} == {2} and m["globalPlanAltitudeMode"] == 2
        np.testing.assert_allclose(alt, d.samples[:, 2], atol=1e-9)
    else:
        assert {it["AltitudeMode"] for it in wps} == {3}
        np.testing.assert_allclose(alt, d.clearance, atol=1e-9)
        np.testing.assert_allclose(
            [it["AMSLAltAboveTerrain"] for it in wps], d.samples[:, 2], atol=1e-9
        )
    home = m["plannedHomePosition"]
    assert home[2] == pytest.approx(float(s.terrain.height(*s.source[:2])))


def test_without_pyproj(christmas, tmp_path, monkeypatch):
    s, P = christmas
    monkeypatch.setitem(sys.modules, "pyproj", None)
    res = export.write_plan(tmp_path, s, P)
    assert set(res.written) == {"json", "csv"}
    for f in ("geojson", "kml", "qgc"):
        assert "pip install 'uavpath[geo]'" in res.skipped[f]
    with pytest.raises(ImportError, match=r"uavpath\[geo\]"):
        export.write_kml(tmp_path / "m.kml", s, P)
    with pytest.raises(ImportError, match=r"uavpath\[geo\]"):
        export.write_qgc_plan(tmp_path / "m.plan", s, P)
    assert not (tmp_path / "m.kml").exists()


def test_kml_local_frame_refused(local, tmp_path):
    s, P = local
    with pytest.raises(ValueError, match="georeferenced"):
        export.write_kml(tmp_path / "m.kml", s, P)
    with pytest.raises(ValueError, match="georeferenced"):
        export.geojson_dict(s, P)


def test_invalid_input_names_field(local, tmp_path):
    s, P = local
    with pytest.raises(ValueError, match="points"):
        export.write_plan(tmp_path / "a", s, P[:, :2])
    with pytest.raises(ValueError, match="points"):
        export.write_plan(tmp_path / "a", s, [[0, 0, np.nan], [1, 1, 1]])
    with pytest.raises(ValueError, match="altitude"):
        export.write_plan(tmp_path / "a", s, P, altitude="agl")
    with pytest.raises(ValueError, match="formats"):
        export.write_plan(tmp_path / "a", s, P, formats=("shp",))
    with pytest.raises(ValueError, match="seed"):
        export.write_plan(tmp_path / "a", s, P, seed="3")
    with pytest.raises(ValueError, match="scenario"):
        export.write_plan(tmp_path / "a", "christmas", P)
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(ValueError, match="out"):
        export.write_plan(f, s, P)
    assert not (tmp_path / "a").exists()  # nothing written before the checks


def test_read_path_json_errors(tmp_path):
    with pytest.raises(ValueError, match="not found"):
        export.read_path_json(tmp_path / "none.json")
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(ValueError, match="not valid JSON"):
        export.read_path_json(bad)
    bad.write_text(json.dumps({"format": "other"}))
    with pytest.raises(ValueError, match="format"):
        export.read_path_json(bad)
    bad.write_text(json.dumps({"format": "uavpath-path", "cost": {"total": 1.0}}))
    with pytest.raises(ValueError, match="control_points"):
        export.read_path_json(bad)
    bad.write_text(
        json.dumps({"format": "uavpath-path", "control_points": [[0, 0]], "cost": {"total": 1.0}})
    )
    with pytest.raises(ValueError, match="control_points"):
        export.read_path_json(bad)
    bad.write_text(
        json.dumps(
            {
                "format": "uavpath-path",
                "control_points": [[0, 0, 0], [1, 1, 1]],
                "cost": {"total": 1.0},
                "scenario": {"name": "x", "terrain": {"file": "gone.tif"}},
            }
        )
    )
    with pytest.raises(ValueError, match="scenario"):
        export.read_path_json(bad)


def test_describe_violations(christmas):
    s, P = christmas
    d = ue.CostModel(s).evaluate_detailed(P)
    v = export.describe_violations(d)
    mask = d.sample_terms[:, :4] > 0
    assert [e["constraint"] for e in v] == [f"C{q + 1}" for q in range(4) if mask[:, q].any()]
    for e in v:
        flat = [i for a, b in e["ranges"] for i in range(a, b + 1)]
        assert flat == e["samples"] and e["text"].startswith(e["constraint"])
