"""Bounded input: every count or size from a file or a command line has a limit (issue 22)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import uavpath_env as ue
from agents import make_agent, run_agent
from experiments.runs.evaluation import EvalConfig
from uavpath_env.envs.env import UAVPathEnv
from uavpath_env.model.validation import (
    LIMITS,
    MAX_BUDGET,
    MAX_HILLS,
    MAX_SEED,
    MAX_THREATS,
    check_seed,
)

HERE = Path(__file__).resolve().parent


def _scenario_dict(**over):
    d = {
        "name": "x",
        "terrain": {"generator": "hills", "size": 33, "n_hills": 5, "max_height": 20.0, "seed": 1},
        "source": {"xy": [3.0, 3.0], "clearance": 10.0},
        "destination": {"xy": [29.0, 29.0], "clearance": 10.0},
        "d_min": 2.0,
        "d_max": 30.0,
    }
    d.update(over)
    return d


@pytest.mark.parametrize("count", [1e20, 1e308, 10**20, MAX_THREATS + 1])
def test_threat_count_is_bounded(count):
    """Before: threats: {seed: 1, count: 1e20} never returned."""
    with pytest.raises(ValueError, match="threats count"):
        ue.Scenario.from_dict(_scenario_dict(threats={"seed": 1, "count": count}))


def test_threat_list_is_bounded():
    many = [{"centre": [16.0, 16.0, 5.0], "radius": 1.0}] * (MAX_THREATS + 1)
    with pytest.raises(ValueError, match="threats"):
        ue.Scenario.from_dict(_scenario_dict(threats=many))
    s = ue.Scenario.from_dict(_scenario_dict(threats=many[:3]))
    assert len(s.threats) == 3


@pytest.mark.parametrize("n", [1e20, 10**20, MAX_HILLS + 1])
def test_hill_count_is_bounded(n):
    """Before: terrain: {generator: hills, n_hills: 1e20} never returned."""
    t = _scenario_dict()["terrain"]
    with pytest.raises(ValueError, match="n_hills"):
        ue.Scenario.from_dict(_scenario_dict(terrain={**t, "n_hills": n}))


@pytest.mark.parametrize("size", [10**6, [float("inf"), 33], [33, -float("inf")], 1e308])
def test_terrain_size_is_bounded(size):
    t = _scenario_dict()["terrain"]
    with pytest.raises(ValueError, match="size"):
        ue.Scenario.from_dict(_scenario_dict(terrain={**t, "size": size}))


def test_max_height_is_bounded():
    t = _scenario_dict()["terrain"]
    with pytest.raises(ValueError, match="max_height"):
        ue.Scenario.from_dict(_scenario_dict(terrain={**t, "max_height": 1e308}))


def test_seed_limit():
    assert check_seed(MAX_SEED) == MAX_SEED
    with pytest.raises(ValueError, match="seed"):
        check_seed(MAX_SEED + 1)
    with pytest.raises(ValueError, match="seed"):
        ue.Terrain.hills(17, 3, seed=2**64)


@pytest.mark.parametrize("field", ["n_samples", "n_max"])
def test_sample_and_point_counts_are_bounded(field):
    with pytest.raises(ValueError, match=field):
        ue.Scenario.from_dict(_scenario_dict(**{field: 10**20}))


def test_budgets_are_bounded_everywhere():
    scen = ue.benchmark_scenarios().get("A-smooth")
    for name in ("SR-IE", "GA", "CMA-ES"):
        with pytest.raises(ValueError, match="budget"):
            make_agent(name).solve(scen, 0, budget=MAX_BUDGET + 1)
    with pytest.raises(ValueError, match="budget"):
        run_agent("SR-IE", scen, 0, budget=10**20)
    with pytest.raises(ValueError, match="budget"):
        UAVPathEnv(scen, budget=MAX_BUDGET + 1)
    for field, value in (("budget", 10**10), ("seeds", 10**9), ("n_jobs", 10**6)):
        with pytest.raises(ValueError, match=field):
            EvalConfig(**{field: value})
    assert set(LIMITS) >= {"seed", "threats count", "n_hills", "budget", "seeds", "n_jobs"}


def test_uavpath_plan_rejects_a_huge_budget(tmp_path):
    p = subprocess.run(
        [sys.executable, "-m", "experiments.runs.app", "plan", "A-smooth", "--budget", "1e20"],
        capture_output=True,
        text=True,
        cwd=HERE.parent,
        timeout=120,
    )
    assert p.returncode == 2 and "budget" in p.stderr and "Traceback" not in p.stderr


def test_fuzz_helpers(monkeypatch):
    import scenario_fuzz as fz

    d = {"a": [1, {"b": 2}], "c": 3}
    assert fz.field_paths(d) == [("a",), ("a", 0), ("a", 1), ("a", 1, "b"), ("c",)]
    assert fz.replaced(d, ("a", 1, "b"), "x") == {"a": [1, {"b": "x"}], "c": 3}
    assert d["a"][1]["b"] == 2  # a copy
    assert fz.field_names(("terrain", "n_hills")) == ["terrain", "n_hills", "source", "destination"]
    assert fz.field_names(("threats", 0, "centre", 1)) == ["threats", "centre"]
    bases = fz.shipped_mappings()
    base, folder = bases["benchmark.yaml[0]"]
    assert fz.check_case(base, folder, ("d_min",), 3.0) == "scenario"
    assert fz.check_case(base, folder, ("d_min",), float("nan")) == "error"

    def raising(exc):
        def from_dict(*a, **k):
            raise exc

        return staticmethod(from_dict)

    monkeypatch.setattr(fz.ue.Scenario, "from_dict", raising(ValueError("nope")))
    with pytest.raises(AssertionError, match="names none"):
        fz.check_case(base, folder, ("d_min",), np.float64(1.0))
    monkeypatch.setattr(fz.ue.Scenario, "from_dict", raising(TypeError("bad")))
    with pytest.raises(AssertionError, match="TypeError"):
        fz.check_case(base, folder, ("d_min",), 1.0)


@pytest.mark.slow  # heavy end-to-end; kept out of make test's 10-minute budget
def test_fuzzed_scenario_files_answer_in_time():
    """Hypothesis fuzz (issue 22): any shipped scenario with one field made adversarial is a
    Scenario or a ValueError naming the field, within 2 s a case; run in a child process,
    so that a hang fails this test by its timeout instead of stopping the suite."""
    p = subprocess.run(
        [sys.executable, str(HERE / "scenario_fuzz.py"), "600"],
        capture_output=True,
        text=True,
        cwd=HERE,
        timeout=600,
    )
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    assert "ok: 600 cases" in p.stdout
