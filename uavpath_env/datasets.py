"""The scenario sets and terrains shipped with the package (``uavpath_env/data``)."""

from __future__ import annotations

from pathlib import Path

from uavpath_env.scenario import Scenario, ScenarioSet, load_scenario_set

__all__ = ["DATA_DIR", "benchmark_scenarios", "data_path", "default_scenario"]

#: Folder of the shipped data: ``scenarios/`` (scenario-set files) and
#: ``terrains/`` (elevation models with their licences).
DATA_DIR = Path(__file__).resolve().parent / "data"


def data_path(*parts: str) -> Path:
    """Path of a shipped file, e.g. ``data_path("scenarios", "benchmark.yaml")``.

    Raises
    ------
    ValueError
        If no such file is shipped.
    """
    p = DATA_DIR.joinpath(*parts)
    if not p.exists():
        raise ValueError(f"no shipped data file {'/'.join(parts)!r} (looked in {DATA_DIR})")
    return p


def benchmark_scenarios() -> ScenarioSet:
    """The paper's four benchmark problems: A, B smooth; C, D rough (128 x 128)."""
    return load_scenario_set(data_path("scenarios", "benchmark.yaml"))


def default_scenario() -> Scenario:
    """The default problem: benchmark scenario ``A-smooth``."""
    return benchmark_scenarios()[0]
