"""The scenario sets and terrains shipped with the package (``uavpath_env/data``)."""

from __future__ import annotations

import os
from pathlib import Path

from uavpath_env.model.scenario import Scenario, ScenarioSet
from uavpath_env.model.scenario_io import load_scenario_set

__all__ = ["DATA_DIR", "benchmark_scenarios", "data_path", "default_scenario", "resolve_scenario"]

#: Folder of the shipped data: ``scenarios/`` (scenario-set files) and
#: ``terrains/`` (elevation models with their licences).
DATA_DIR = Path(__file__).resolve().parent.parent / "data"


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


def resolve_scenario(scenario: Scenario | str | os.PathLike[str] | None) -> Scenario:
    """A :class:`Scenario` from a scenario, a benchmark name, a file path or ``None``.

    ``None`` is the shipped default (A-smooth); a string is first looked up
    among the benchmark names (``"A-smooth"``, ``"B-smooth"``, ``"C-rough"``,
    ``"D-rough"``), then read as a scenario file (its first scenario).
    """
    if scenario is None:
        return default_scenario()
    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, str | os.PathLike):
        bench = benchmark_scenarios()
        if isinstance(scenario, str) and scenario in bench.names:
            return bench.get(scenario)
        if os.path.exists(scenario):
            return Scenario.from_file(scenario)
        raise ValueError(
            f"scenario {scenario!r} is neither a benchmark scenario "
            f"{bench.names} nor an existing scenario file"
        )
    raise ValueError(
        f"scenario must be a Scenario, a benchmark name, a file path or None, "
        f"got {type(scenario).__name__}"
    )
