"""Argument checks shared by the package: one place for "an integer, not a bool".

Each ``check_*`` function returns the value in its plain Python type
(``int``, ``float``, ``bool``) or raises :class:`ValueError` with one
message, ``"<field> must be <expected>, got <value!r>"``.  ``<expected>``
describes the whole contract (type and range, e.g. ``"an integer >= 2"``);
a caller may pass its own wording as ``expected`` (e.g. ``"a positive
number of evaluations"``).  ``bool`` (and ``numpy.bool_``) is rejected
wherever a number is meant, although Python counts it as an ``int``.
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Sequence
from typing import Any, TypeGuard

import numpy as np

__all__ = [
    "LIMITS",
    "MAX_BUDGET",
    "MAX_HILLS",
    "MAX_JOBS",
    "MAX_SEED",
    "MAX_SEEDS",
    "MAX_THREATS",
    "as_point",
    "check_bool",
    "check_choice",
    "check_int",
    "check_number",
    "check_positive_int",
    "check_seed",
    "is_int",
    "is_sequence",
]

# ---------------------------------------------------------------------------- limits
# Every count or size a scenario file or a command line gives has an upper
# limit, so a mistaken or hostile value (count: 1e20) is a ValueError naming
# the field, never a hang.  The terrain's cell limit is terrain.MAX_TERRAIN_CELLS,
# n_samples' scenario.MAX_SAMPLES and n_max's rules.AUTO_N_MAX_LIMIT.

#: Largest seed (a seed is a non-negative integer below 2**63).
MAX_SEED = 2**63 - 1
#: Most threats of one scenario (each is tested at every constraint sample).
MAX_THREATS = 1_000
#: Most hills of a hill-algorithm terrain (each adds one full grid).
MAX_HILLS = 100_000
#: Largest budget of one run (cost evaluations, iterations or generations).
MAX_BUDGET = 10**9
#: Most seeds (runs per agent and scenario) of one evaluation.
MAX_SEEDS = 100_000
#: Most worker processes of one evaluation or training.
MAX_JOBS = 4_096
#: The limits by field name, as the README lists them.
LIMITS: dict[str, int] = {
    "seed": MAX_SEED,
    "threats count": MAX_THREATS,
    "n_hills": MAX_HILLS,
    "budget": MAX_BUDGET,
    "seeds": MAX_SEEDS,
    "n_jobs": MAX_JOBS,
}


def is_int(value: Any) -> TypeGuard[int | np.integer]:
    """Whether ``value`` is an integer (``int`` or a NumPy integer), ``bool`` excluded.

    Parameters
    ----------
    value : object
        Anything.

    Returns
    -------
    bool
        ``True`` for ``3`` or ``numpy.int64(3)``; ``False`` for ``True``,
        ``3.0`` or ``"3"``.
    """
    return isinstance(value, (int, np.integer)) and not isinstance(value, bool)


def is_sequence(value: Any) -> bool:
    """Whether ``value`` is a sequence or an array (and not a string)."""
    return isinstance(value, (Sequence, np.ndarray)) and not isinstance(value, str)


def as_point(value: Any, field: str, dim: int = 3) -> np.ndarray:
    """``value`` as a read-only float64 ``(dim,)`` array of finite numbers (metres).

    Raises ``ValueError`` naming ``field`` for anything else.
    """
    try:
        p = np.array(value, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{field} must be {dim} numbers, got {value!r}") from exc
    if p.shape != (dim,):
        raise ValueError(f"{field} must be {dim} numbers, got {value!r}")
    if not np.isfinite(p).all():
        raise ValueError(f"{field} must be finite, got {value!r}")
    p.setflags(write=False)
    return p


def _fail(field: str, expected: str, value: Any) -> ValueError:
    return ValueError(f"{field} must be {expected}, got {value!r}")


def _fmt(bound: float) -> str:
    return f"{bound:g}" if isinstance(bound, float) else str(bound)


def _range(low: float | None, high: float | None, strict: bool) -> str:
    if low is not None and high is not None:
        left, right = ("(", ")") if strict else ("[", "]")
        return f" in {left}{_fmt(low)}, {_fmt(high)}{right}"
    if low is not None:
        return f" {'>' if strict else '>='} {_fmt(low)}"
    if high is not None:
        return f" {'<' if strict else '<='} {_fmt(high)}"
    return ""


def _in_range(v: float, low: float | None, high: float | None, strict: bool) -> bool:
    if strict:
        return (low is None or v > low) and (high is None or v < high)
    return (low is None or v >= low) and (high is None or v <= high)


def check_int(
    value: Any,
    field: str,
    *,
    low: int | None = None,
    high: int | None = None,
    integral_float: bool = False,
    expected: str | None = None,
) -> int:
    """Check an integer in ``[low, high]`` (either bound optional).

    Parameters
    ----------
    value : object
        The value to check.
    field : str
        Its name in the error message.
    low, high : int, optional
        Inclusive bounds.
    integral_float : bool
        Also accept a float with an integer value (``50.0``), as YAML and
        JSON files may write one.
    expected : str, optional
        The message's description of a valid value; by default
        ``"an integer"`` followed by the range (``">= 2"``, ``"in [0, 11]"``).

    Returns
    -------
    int
        ``int(value)``.

    Raises
    ------
    ValueError
        For a bool, a non-integer or a value out of range.
    """
    if is_int(value):
        v = int(value)
    elif integral_float and isinstance(value, (float, np.floating)) and float(value).is_integer():
        v = int(value)
    else:
        v = None
    if v is None or not _in_range(v, low, high, False):
        raise _fail(field, expected or f"an integer{_range(low, high, False)}", value)
    return v


def check_positive_int(
    value: Any, field: str, *, high: int | None = None, expected: str | None = None
) -> int:
    """Check an integer ``>= 1`` (and ``<= high``, if given); see :func:`check_int`.

    Parameters
    ----------
    value : object
        The value to check.
    field : str
        Its name in the error message.
    expected : str, optional
        The message's description of a valid value; default
        ``"a positive integer"``.

    Returns
    -------
    int
        ``int(value)``.

    Raises
    ------
    ValueError
        For a bool, a non-integer or a value below 1.
    """
    if high is not None:
        return check_int(
            value, field, low=1, high=high, expected=expected or f"an integer in [1, {high:,}]"
        )
    return check_int(value, field, low=1, expected=expected or "a positive integer")


def check_number(
    value: Any,
    field: str,
    *,
    finite: bool = True,
    low: float | None = None,
    high: float | None = None,
    strict: bool = False,
    expected: str | None = None,
) -> float:
    """Check a real number, optionally finite and within bounds.

    Parameters
    ----------
    value : object
        The value to check: anything ``float()`` takes except ``bool`` and
        strings (NumPy scalars and 0-d arrays included).
    field : str
        Its name in the error message.
    finite : bool
        Reject NaN and infinities.
    low, high : float, optional
        Bounds, inclusive unless ``strict``.
    strict : bool
        Make both bounds exclusive (``> low``, ``< high``).
    expected : str, optional
        The message's description of a valid value; by default ``"a
        number"`` or ``"a finite number"`` followed by the range.

    Returns
    -------
    float
        ``float(value)``.

    Raises
    ------
    ValueError
        For a bool, a string, something ``float()`` refuses, a NaN or
        infinity (with ``finite``) or a value out of range.
    """
    desc = expected or f"a {'finite ' if finite else ''}number{_range(low, high, strict)}"
    if isinstance(value, (bool, np.bool_, str, bytes)):
        raise _fail(field, desc, value)
    try:
        v = float(value)
    except (TypeError, ValueError) as exc:
        raise _fail(field, desc, value) from exc
    if (finite and not math.isfinite(v)) or not _in_range(v, low, high, strict):
        raise _fail(field, desc, value)
    return v


def check_bool(value: Any, field: str) -> bool:
    """Check ``True`` or ``False`` (a ``numpy.bool_`` too), not ``0``/``1``.

    Parameters
    ----------
    value : object
        The value to check.
    field : str
        Its name in the error message.

    Returns
    -------
    bool
        ``bool(value)``.

    Raises
    ------
    ValueError
        For anything else.
    """
    if not isinstance(value, (bool, np.bool_)):
        raise _fail(field, "True or False", value)
    return bool(value)


def check_choice(value: Any, field: str, choices: Sequence[Any]) -> Any:
    """Check that ``value`` is one of ``choices``.

    Parameters
    ----------
    value : object
        The value to check (an unhashable one, such as an array, is never
        a choice, and a bool is none unless ``choices`` holds bools).
    field : str
        Its name in the error message.
    choices : sequence
        The valid values, listed in the message.

    Returns
    -------
    object
        ``value`` unchanged.

    Raises
    ------
    ValueError
        Listing the choices.
    """
    bool_meant = any(isinstance(c, (bool, np.bool_)) for c in choices)
    if (
        not isinstance(value, Hashable)
        or value not in choices
        or (isinstance(value, (bool, np.bool_)) and not bool_meant)
    ):
        raise _fail(field, f"one of {tuple(choices)}", value)
    return value


def check_seed(
    value: Any, field: str = "seed", *, allow_none: bool = False, expected: str | None = None
) -> int | None:
    """Check a seed: a non-negative integer (or ``None`` with ``allow_none``).

    Parameters
    ----------
    value : object
        The value to check.
    field : str
        Its name in the error message.
    allow_none : bool
        Accept ``None`` (and return it).
    expected : str, optional
        The message's description of a valid value; default ``"a
        non-negative integer"``, with ``"None or "`` before it when
        ``allow_none``.

    Returns
    -------
    int or None
        ``int(value)``, or ``None``.

    Raises
    ------
    ValueError
        For a bool, a non-integer, a negative integer or one above :data:`MAX_SEED`.
    """
    if value is None and allow_none:
        return None
    desc = expected or f"{'None or ' if allow_none else ''}a non-negative integer below 2**63"
    return check_int(value, field, low=0, high=MAX_SEED, expected=desc)
