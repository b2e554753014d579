"""Fuzzing scenario files: one field of a shipped scenario replaced by an adversarial value.

Run by tests/test_bounded_input.py in a child process (so a hang is a timeout,
not a stuck suite): ``python tests/scenario_fuzz.py N`` draws N cases with
hypothesis and exits 0 when every case gave a Scenario or a ValueError naming
the replaced field within 2 s.
"""

from __future__ import annotations

import copy
import signal
import sys
import time
import warnings
from pathlib import Path
from typing import Any

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import uavpath_env as ue

#: Seconds a case may take.
CASE_SECONDS = 2.0
#: The adversarial values of the issue: non-finite, huge, negative, wrong types, nested lists.
BAD_VALUES: list[Any] = [
    float("nan"),
    float("inf"),
    -float("inf"),
    1e308,
    -1e308,
    10**20,
    -(10**20),
    -1,
    -0.5,
    0,
    "x",
    "",
    [],
    [[]],
    [[1.0, 2.0], [3.0]],
    {},
    None,
    True,
]


def shipped_mappings() -> dict[str, tuple[dict[str, Any], Path]]:
    """Scenario mappings from the shipped files: a generated terrain, a DEM, the test set."""
    folder = Path(ue.data_path("scenarios", "benchmark.yaml")).parent
    out: dict[str, tuple[dict[str, Any], Path]] = {}
    for fname, pick in (("benchmark.yaml", 0), ("benchmark.yaml", 2), ("test.yaml", 0)):
        data = yaml.safe_load((folder / fname).read_text(encoding="utf-8"))
        item = {**(data.get("defaults") or {}), **data["scenarios"][pick]}
        out[f"{fname}[{pick}]"] = (item, folder)
    out["christmas.yaml"] = (yaml.safe_load((folder / "christmas.yaml").read_text()), folder)
    return out


def field_paths(obj: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every path to a value inside ``obj`` (dict keys and list indices)."""
    out = [prefix] if prefix else []
    if isinstance(obj, dict):
        for k, v in obj.items():
            out += field_paths(v, (*prefix, k))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            out += field_paths(v, (*prefix, i))
    return out


def replaced(obj: dict[str, Any], path: tuple[Any, ...], value: Any) -> dict[str, Any]:
    """A deep copy of ``obj`` with the value at ``path`` replaced."""
    new = copy.deepcopy(obj)
    cur: Any = new
    for k in path[:-1]:
        cur = cur[k]
    cur[path[-1]] = value
    return new


def field_names(path: tuple[Any, ...]) -> list[str]:
    """The names a message may hold: the replaced field or a field that encloses it.

    ``("terrain", "n_hills")`` -> ``["terrain", "n_hills"]``; a terrain field
    may also be answered by the endpoint it puts out of the new terrain or
    under its ground (``"source"``, ``"destination"``: a valid value that
    makes another field wrong).
    """
    names = [k for k in path if isinstance(k, str)]
    if names[0] == "terrain":
        names += ["source", "destination"]
    return names


class CaseTimeout(Exception):
    """A case ran past :data:`CASE_SECONDS`."""


def _alarm(signum: int, frame: Any) -> None:
    raise CaseTimeout


def check_case(base: dict[str, Any], folder: Path, path: tuple[Any, ...], value: Any) -> str:
    """``"scenario"`` or ``"error"``; AssertionError for anything else (with why)."""
    d = replaced(base, path, value)
    signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, CASE_SECONDS)
    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            ue.Scenario.from_dict(d, base_dir=folder)
        outcome = "scenario"
    except ValueError as exc:
        names = field_names(path)
        assert any(n in str(exc) for n in names), (
            f"{path} = {value!r}: names none of {names}: {exc}"
        )
        outcome = "error"
    except CaseTimeout:
        raise AssertionError(f"{path} = {value!r}: no answer within {CASE_SECONDS} s") from None
    except Exception as exc:  # noqa: BLE001 - what the fuzzing is looking for
        raise AssertionError(f"{path} = {value!r}: {type(exc).__name__}: {exc}") from exc
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
    dt = time.perf_counter() - t0
    assert dt <= CASE_SECONDS, f"{path} = {value!r}: {dt:.2f} s"
    return outcome


def main(n: int) -> int:
    bases = shipped_mappings()
    cases = [(k, p) for k, (b, _f) in bases.items() for p in field_paths(b)]

    @settings(
        max_examples=n,
        deadline=None,
        derandomize=True,
        suppress_health_check=list(HealthCheck),
        database=None,
    )
    @given(case=st.sampled_from(cases), value=st.sampled_from(BAD_VALUES))
    def fuzz(case: tuple[str, tuple[Any, ...]], value: Any) -> None:
        key, path = case
        base, folder = bases[key]
        check_case(base, folder, path, value)

    fuzz()
    print(f"ok: {n} cases over {len(cases)} fields x {len(BAD_VALUES)} values")
    return 0


if __name__ == "__main__":
    sys.exit(main(int(sys.argv[1]) if len(sys.argv) > 1 else 200))
