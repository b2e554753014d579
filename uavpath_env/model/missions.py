"""The paper's two missions and three weight presets (Table 3), as scenario variants.

The paper plans for two missions (§1, §3): *shortest path* (Obj1, ``w6 = 0``)
and *line of sight* (Obj2, "a flight envelope in a given line of sight",
``w6 > 0``: term f6 counts the curve samples the observer cannot see).  Its
Table 3 crosses the mission with three objective-weight presets
(:data:`PAPER_PRESETS`), the first of which already carries ``w6 = 0.05``.
The reading used here (:func:`mission_weights`): a preset's ``w1..w5`` keep
their proportions; *shortest path* scales them to sum to 1 and sets
``w6 = 0``; *line of sight* scales them to sum to ``1 - LOS_WEIGHT`` (0.95)
and sets ``w6 = LOS_WEIGHT`` (0.05, the paper's only ``w6``).  So preset 1
under line of sight is exactly the paper's ``(0.30, 0.10, 0.30, 0.15, 0.10,
0.05)`` and presets 2 and 3 under shortest path are exactly the paper's.

The observer.  The paper's f6 is "the line of sight between the source point
of the terrain and the curve points" (§3.1).  The line-of-sight variants put
the observer at the terrain point of the source, :data:`OBSERVER_CLEARANCE`
(2 m) above the ground (:func:`ground_observer`): a ground station at the
launch site.  The scenario default, the source itself (20 m up on the
benchmark terrains), sees nearly every sample of C-rough and D-rough, so
the mission would hardly change anything there (measured on 50 initial
paths each: mean hidden samples of 50, source observer vs ground station:
A 9.0 vs 42.4, B 31.7 vs 35.9, C 0.7 vs 40.8, D 0.0 vs 1.4).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from uavpath_env.model.scenario import WEIGHT_PRESETS, Scenario

__all__ = [
    "LOS_SUFFIX",
    "LOS_WEIGHT",
    "MISSIONS",
    "OBSERVER_CLEARANCE",
    "PAPER_PRESETS",
    "ground_observer",
    "los_variant",
    "mission_of",
    "mission_scenario",
    "mission_weights",
]

#: The paper's missions (Table 3, factor "Mission").
MISSIONS = ("shortest_path", "line_of_sight")
#: The paper's Table 3 objective-weight presets, in its order (W1, W2, W3).
PAPER_PRESETS: dict[str, tuple[float, ...]] = {
    "W1": WEIGHT_PRESETS["line_of_sight"],
    "W2": WEIGHT_PRESETS["shortest_path"],
    "W3": WEIGHT_PRESETS["equal"],
}
#: ``w6`` of the line-of-sight mission (the paper's only non-zero ``w6``).
LOS_WEIGHT = 0.05
#: Height of the line-of-sight observer above the terrain at the source, metres.
OBSERVER_CLEARANCE = 2.0
#: Name suffix of a line-of-sight variant.
LOS_SUFFIX = "-los"


def mission_weights(preset: str | tuple[float, ...], mission: str) -> tuple[float, ...]:
    """The six weights of ``preset`` under ``mission`` (see the module docstring).

    Parameters
    ----------
    preset : str or tuple of float
        A key of :data:`PAPER_PRESETS` or six weights.
    mission : str
        One of :data:`MISSIONS`.

    Returns
    -------
    tuple of float
        ``(w1, ..., w6)``, summing to 1.

    Raises
    ------
    ValueError
        For an unknown preset or mission, or weights with ``w1..w5`` all zero.
    """
    if isinstance(preset, str):
        if preset not in PAPER_PRESETS:
            raise ValueError(f"preset must be one of {list(PAPER_PRESETS)}, got {preset!r}")
        w = np.asarray(PAPER_PRESETS[preset], dtype=np.float64)
    else:
        w = np.asarray(preset, dtype=np.float64)
        if w.shape != (6,):
            raise ValueError(f"preset must be six weights, got {preset!r}")
    if mission not in MISSIONS:
        raise ValueError(f"mission must be one of {list(MISSIONS)}, got {mission!r}")
    head = w[:5]
    if not head.sum() > 0:
        raise ValueError(f"preset weights w1..w5 must not all be 0, got {w.tolist()}")
    share = 1.0 if mission == "shortest_path" else 1.0 - LOS_WEIGHT
    out = head * (share / head.sum())
    w6 = 0.0 if mission == "shortest_path" else LOS_WEIGHT
    if isinstance(preset, str) and np.allclose([*out, w6], w):
        return tuple(float(v) for v in w)  # the paper's own numbers, not a rounding of them
    return (*(round(float(v), 12) for v in out), w6)


def ground_observer(scenario: Scenario, clearance: float = OBSERVER_CLEARANCE) -> np.ndarray:
    """The line-of-sight observer: ``clearance`` metres above the terrain at the source.

    Returns
    -------
    numpy.ndarray
        ``(3,)`` metres.
    """
    x, y = float(scenario.source[0]), float(scenario.source[1])
    return np.array([x, y, float(scenario.terrain.height(x, y)) + float(clearance)])


def mission_of(scenario: Scenario) -> str:
    """``"line_of_sight"`` if the scenario weighs f6 (``w6 > 0``), else ``"shortest_path"``."""
    return "line_of_sight" if float(scenario.weights[5]) > 0 else "shortest_path"


def mission_scenario(
    scenario: Scenario, preset: str | tuple[float, ...], mission: str, **changes: Any
) -> Scenario:
    """``scenario`` with the weights of ``preset`` under ``mission``.

    The line-of-sight mission also gets the ground observer
    (:func:`ground_observer`); the shortest-path mission keeps the
    scenario's observer (f6 is counted but weighs nothing).  ``changes`` are
    further fields (``name``, ``constraints``).
    """
    kw: dict[str, Any] = {"weights": mission_weights(preset, mission), **changes}
    if mission == "line_of_sight":
        kw.setdefault("observer", ground_observer(scenario))
    return scenario.with_(**kw)


def los_variant(scenario: Scenario, preset: str = "W1") -> Scenario:
    """The line-of-sight variant of a shipped scenario: name ``+ "-los"``, preset W1.

    Preset W1 under line of sight is the paper's ``(0.30, 0.10, 0.30, 0.15,
    0.10, 0.05)`` (``WEIGHT_PRESETS["line_of_sight"]``); the observer is the
    ground station at the source.
    """
    return mission_scenario(scenario, preset, "line_of_sight", name=f"{scenario.name}{LOS_SUFFIX}")
