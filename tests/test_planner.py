"""The certifying planner (experiments.runs.planner) and the repair (uavpath_env.search.repair)."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest

import uavpath_env as ue
from agents.runner import RunResult
from experiments.runs import app, planner
from uavpath_env.search.repair import refit, repair_certificate, shortfall


def _grazing() -> tuple[ue.Scenario, np.ndarray]:
    """A path 3.5 cm off a no-fly cylinder: feasible, not certified (it needs r / 2 = 6 cm)."""
    H = np.zeros((41, 101))
    t = ue.Terrain(H, cell_size=1.0)
    threat = ue.Threat(centre=(50.0, 30.06, 0.0), radius=10.0, shape="cylinder")
    s = ue.Scenario(
        terrain=t,
        source=(5.0, 20.0, 20.0),
        destination=(95.0, 20.0, 20.0),
        threats=[threat],
        name="graze",
    )
    P = np.array([(5.0, 20.0, 20.0), (50.0, 20.05, 20.0), (95.0, 20.0, 20.0)])
    return s, P


def test_the_grazing_path_is_feasible_but_not_certified():
    s, P = _grazing()
    cm = ue.CostModel(s)
    assert cm.evaluate(P).feasible
    f = cm.flown_check(P)
    assert not f.certified and f.failures()[0]["constraint"] == "min_threat_margin"
    assert shortfall(f) > 0


def test_repair_certifies_with_a_small_deterministic_move():
    s, P = _grazing()
    cm = ue.CostModel(s)
    a = repair_certificate(cm, P)
    b = repair_certificate(cm, P)
    assert a.flown.certified and a.cost.feasible and a.steps >= 1
    np.testing.assert_array_equal(a.points, b.points)  # no random draws
    assert a.points.shape == P.shape
    assert np.abs(a.points - P).max() < 2.0  # metres: nothing a pilot would notice
    assert a.cost.raw[4] <= 1.001 * cm.evaluate(P).raw[4]
    np.testing.assert_array_equal(a.points[[0, -1]], P[[0, -1]])  # endpoints fixed


def test_repair_leaves_infeasible_and_certified_paths_alone():
    s, P = _grazing()
    cm = ue.CostModel(s)
    low = P.copy()
    low[1, 2] = -50.0  # under the ground
    r = repair_certificate(cm, low)
    assert not r.cost.feasible and r.tried == 0 and np.array_equal(r.points, low)
    ok = repair_certificate(cm, repair_certificate(cm, P).points)
    assert ok.flown.certified and ok.tried == 0


@pytest.mark.parametrize("n", [3, 4, 6, 9])
def test_refit_keeps_the_curve(n):
    rng = np.random.default_rng(n)
    P = np.cumsum(rng.uniform(0.0, 10.0, (n, 3)), axis=0)
    Q = refit(P, n + 1)
    assert Q.shape == (n + 1, 3)
    np.testing.assert_array_equal(Q[[0, -1]], P[[0, -1]])
    dev = np.abs(ue.curve(Q, 400) - ue.curve(P, 400)).max()
    scale = np.abs(P).max()
    if n == 4:  # one cubic span: the five-point spline space contains it exactly
        assert dev < 1e-9 * scale
    else:
        assert dev < 0.05 * scale


def test_margin_scenario_inflates_threats_narrows_the_band_and_halves_the_spacing():
    s, _ = _grazing()
    m = planner.margin_scenario(s, 0.7, 3.0)
    assert m.threats[0].radius == pytest.approx(10.7)
    assert (m.d_min, m.d_max) == pytest.approx((s.d_min + 3.0, s.d_max - 3.0))
    assert m.resolution == pytest.approx(s.resolution / 2)
    wide = planner.margin_scenario(s, 0.0, 1e6)  # the band keeps half its width
    assert wide.d_max - wide.d_min == pytest.approx(0.5 * (s.d_max - s.d_min))


def _fake_run(points_by_call):
    calls = []

    def run(agent, scenario, seed, budget, start, on_step):
        calls.append((scenario, budget, None if start is None else np.array(start)))
        P = points_by_call[min(len(calls) - 1, len(points_by_call) - 1)]
        return RunResult(
            agent="FAKE",
            scenario=scenario.name,
            seed=seed,
            trace=np.zeros(budget),
            best_points=np.array(P),
            best_cost=ue.CostModel(scenario).evaluate(P),
            steps=1,
            evaluations=budget,
            wall_seconds=0.0,
        )

    return run, calls


def test_plan_repairs_a_grazing_path(monkeypatch):
    s, P = _grazing()
    run, calls = _fake_run([P])
    monkeypatch.setattr(planner, "_run", run)
    out = planner.plan_certified(object(), s, 0, 400)
    assert out.certified and [st.name for st in out.stages] == ["search", "repair"]
    assert not out.stages[0].certified and out.stages[1].certified
    assert len(calls) == 1  # no second search
    assert "repaired the path" in out.actions()[0]
    assert out.result.best_cost.total == ue.CostModel(s).evaluate(out.result.best_points).total
    assert out.evaluations == 400 + out.stages[1].evaluations


def test_plan_searches_again_with_margins_when_the_repair_fails(monkeypatch):
    s, P = _grazing()
    good = P.copy()
    good[1, 1] = 17.0  # 3 m further off the threat
    run, calls = _fake_run([P, good])
    monkeypatch.setattr(planner, "_run", run)
    monkeypatch.setattr(planner, "repair_certificate", _no_repair)
    out = planner.plan_certified(object(), s, 3, 400)
    assert out.certified
    names = [st.name for st in out.stages]
    assert names[0] == "search" and names[2].startswith("margins x1")
    scen2, budget2, start2 = calls[1]
    assert budget2 == 100 and np.array_equal(start2, P)  # warm start, a quarter of the budget
    assert scen2.threats[0].radius > s.threats[0].radius and scen2.d_min > s.d_min
    assert scen2.resolution == s.resolution / 2
    assert any("searched again with margins" in a for a in out.actions())


def _no_repair(model, pts):
    from uavpath_env.search.repair import RepairResult

    P = np.array(pts)
    return RepairResult(P, model.evaluate(P), model.flown_check(P), 0, 0, 0)


def test_plan_without_a_certified_path_keeps_the_best_and_says_so(monkeypatch):
    s, P = _grazing()
    run, calls = _fake_run([P])
    monkeypatch.setattr(planner, "_run", run)
    monkeypatch.setattr(planner, "repair_certificate", _no_repair)
    out = planner.plan_certified(object(), s, 0, 400)
    assert not out.certified and len(calls) == 1 + len(planner.MARGIN_STAGES)
    np.testing.assert_array_equal(out.result.best_points, P)
    line = app.failure_line(out.flown, out.result.best_cost)
    assert "feasible at its constraint samples but fails threat" in line
    assert "at x " in line and "needs" in line


# ----------------------------------------------------------------------------
# uavpath plan
# ----------------------------------------------------------------------------


def test_plan_prints_the_certificate_and_stores_it(tmp_path, capsys):
    out = tmp_path / "p"
    bench = ue.data_path("scenarios", "benchmark.yaml")
    rc = app.main(
        ["plan", str(bench), "--scenario", "B-smooth", "--budget", "1500", "--out", str(out)]
        + ["--no-progress"]
    )
    text = capsys.readouterr().out
    rec = json.loads((out / "path.json").read_text())
    f = rec["flown_check"]
    assert rc == (0 if f["certified"] else 3)
    first = text.splitlines()[0]
    assert ("FEASIBLE" in first) == f["certified"]
    assert text.splitlines()[1].strip() == f["summary"]
    assert "certified at" in f["summary"] and "lowest clearance" in f["summary"]
    assert set(f) >= {"min_clearance_margin", "min_threat_margin", "resolution", "slope"}
    stages = rec["extra"]["planner"]
    assert stages[0]["name"] == "search" and stages[0]["budget"] == 1500
    scen = ue.Scenario.from_dict(rec["scenario"], base_dir=out)
    assert not scen.n_max_auto and scen.n_max == 15  # benchmark.yaml sets n_max


def test_plan_exits_3_when_no_path_can_be_certified(tmp_path, capsys):
    """An endpoint exactly on the clearance floor: no path can keep the certificate's margin."""
    t = ue.Terrain.hills(60, n_hills=10, max_height=30.0, seed=4)
    floor = ue.band_floor(t, 5.0, 50.0, 40.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        s = ue.Scenario(terrain=t, source=(5.0, 5.0, 40.0), destination=(50.0, 40.0, floor))
    assert s.endpoint_margins()["destination"]
    p = tmp_path / "s.yaml"
    s.to_file(p)
    out = tmp_path / "p"
    rc = app.main(["plan", str(p), "--budget", "300", "--out", str(out), "--no-progress"])
    cap = capsys.readouterr()
    assert rc == 3
    last = cap.err.strip().splitlines()[-1]
    assert last.startswith("no certified path found") and "clearance" in last
    assert "at x " in last
    assert "NOT CERTIFIED" in cap.out.splitlines()[0] or "INFEASIBLE" in cap.out.splitlines()[0]
    assert (out / "path.json").is_file()  # the files are written either way
