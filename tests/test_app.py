"""The ``uavpath`` command: plan, view, and their errors (one line, exit 2)."""

from __future__ import annotations

import csv
import json
import subprocess
import sys

import numpy as np
import pytest

import uavpath_env as ue
from experiments.runs import app
from uavpath_env.export.plan import read_path_json

CHRISTMAS = ue.data_path("scenarios", "christmas.yaml")
BENCH = ue.data_path("scenarios", "benchmark.yaml")


def test_plan_writes_every_file_and_the_summary(tmp_path, capsys):
    out = tmp_path / "plan"
    rc = app.main(
        [
            "plan",
            str(BENCH),
            "--scenario",
            "C-rough",
            "--budget",
            "1500",
            "--seed",
            "3",
            "--out",
            str(out),
            "--no-progress",
        ]
    )
    assert rc == 0
    text = capsys.readouterr().out
    for name in ("path.json", "waypoints.csv", "plan.png", "view.html"):
        assert (out / name).is_file(), name
    # the benchmark terrain is a local frame: no GeoJSON, and the summary says why
    assert not (out / "path.geojson").exists()
    assert "no geojson: the terrain is in a local frame" in text
    scen, P, cost = read_path_json(out / "path.json")
    assert scen is not None and scen.name == "C-rough"
    # the same run as agent.solve with the same seed and budget
    r = ue_run("GR-AM", scen, 3, 1500)
    np.testing.assert_array_equal(P, r.best_points)
    # round trip: path.json -> CostModel.evaluate gives the stored total to the last bit
    assert ue.CostModel(scen).evaluate(P).total == cost["total"] == r.best_cost.total
    state = "FEASIBLE" if cost["feasible"] else "INFEASIBLE"
    assert text.splitlines()[0].startswith(f"GR-AM on C-rough, seed 3: {state}")
    rows = list(csv.DictReader(open(out / "waypoints.csv")))
    assert len(rows) == ue.CostModel(scen).constraint_count(
        json.loads((out / "path.json").read_text())["control_points"]
    )


def ue_run(agent: str, scen, seed: int, budget: int):
    from agents.runner import run_agent

    return run_agent(agent, scen, seed, budget=budget, max_steps=20 * budget, record_actions=False)


def test_plan_on_christmas_island_lands_on_the_island(tmp_path):
    out = tmp_path / "xmas"
    assert (
        app.main(["plan", str(CHRISTMAS), "--budget", "2000", "--out", str(out), "--no-progress"])
        == 0
    )
    gj = json.loads((out / "path.geojson").read_text())
    line = next(f for f in gj["features"] if f["geometry"]["type"] == "LineString")
    lon, lat = np.array(line["geometry"]["coordinates"])[:, :2].T
    # the DEM's extent in WGS84 (GDA94 / MGA zone 48, 566710 E / 8842640 N, 5 m pixels)
    assert np.all((105.60 < lon) & (lon < 105.66)) and np.all((-10.51 < lat) & (lat < -10.46))
    # RFC 7946: longitude first, WGS84, and a Z
    assert len(line["geometry"]["coordinates"][0]) == 3
    with open(out / "waypoints.csv") as fh:
        head = fh.readline()
    assert "easting" in head and "northing" in head


def test_view_reopens_a_plan(tmp_path, capsys):
    out = tmp_path / "p"
    app.main(["plan", str(BENCH), "--budget", "300", "--out", str(out), "--no-progress"])
    (out / "view.html").unlink()
    assert app.main(["view", str(out / "path.json")]) == 0
    assert (out / "view.html").stat().st_size > 100_000
    assert "wrote" in capsys.readouterr().out


@pytest.mark.parametrize(
    "argv, words",
    [
        (["plan", "/no/such/file.yaml", "--out", "OUT"], "file not found"),
        (["plan", str(BENCH), "--scenario", "nope", "--out", "OUT"], "unknown scenario"),
        (["plan", str(BENCH), "--budget", "0", "--out", "OUT"], "--budget"),
        (["plan", str(BENCH), "--agent", "XX-YY", "--out", "OUT"], "unknown"),
        (["plan", str(BENCH)], "--out"),
        (["view", "/no/such/path.json"], "path.json"),
        (["frobnicate"], "unknown command"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path, argv, words):
    argv = [a.replace("OUT", str(tmp_path / "o")) for a in argv]
    p = subprocess.run(
        [sys.executable, "-m", "experiments.runs.app", *argv],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert p.returncode == 2, (p.stdout, p.stderr)
    # argparse's usage may come first (as argparse prints it); then one line says what is wrong
    err = [ln for ln in p.stderr.splitlines() if ln.startswith(("error:", "uavpath:"))]
    assert len(err) == 1 and words in err[0], p.stderr
    assert p.stderr.rstrip().splitlines()[-1] == err[0]
    assert "Traceback" not in p.stderr


def test_a_broken_path_file_is_one_line(tmp_path):
    bad = tmp_path / "path.json"
    bad.write_text("{not json")
    p = subprocess.run(
        [sys.executable, "-m", "experiments.runs.app", "view", str(bad)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert p.returncode == 2 and "Traceback" not in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1
