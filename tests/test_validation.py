"""uavpath_env.model.validation: the shared argument checks, and the messages they give."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uavpath_env.model.validation import (
    check_bool,
    check_choice,
    check_int,
    check_number,
    check_positive_int,
    check_seed,
    is_int,
)


@pytest.mark.parametrize(
    "value, expected",
    [
        (3, True),
        (np.int64(3), True),
        (np.uint8(0), True),
        (-1, True),
        (True, False),
        (np.bool_(True), False),
        (3.0, False),
        ("3", False),
        (None, False),
        (np.array(3), False),
    ],
)
def test_is_int(value, expected):
    assert is_int(value) is expected


@pytest.mark.parametrize("value", [2, np.int32(7), 11])
def test_check_int_returns_a_python_int(value):
    out = check_int(value, "n", low=2, high=11)
    assert out == value and type(out) is int


@pytest.mark.parametrize("value", [True, False, np.bool_(True), 2.0, 2.5, "2", None, [2]])
def test_check_int_rejects_non_integers(value):
    with pytest.raises(ValueError, match=r"^n must be an integer, got "):
        check_int(value, "n")


@pytest.mark.parametrize(
    "kw, value, text",
    [
        ({"low": 2}, 1, "n must be an integer >= 2, got 1"),
        ({"high": 5}, 6, "n must be an integer <= 5, got 6"),
        ({"low": 0, "high": 11}, 12, "n must be an integer in [0, 11], got 12"),
        ({"low": 0, "high": 11}, -1, "n must be an integer in [0, 11], got -1"),
        (
            {"low": 2, "expected": "an integer >= 2 or 'auto'"},
            "x",
            "n must be an integer >= 2 or 'auto', got 'x'",
        ),
    ],
)
def test_check_int_range_messages(kw, value, text):
    with pytest.raises(ValueError) as ei:
        check_int(value, "n", **kw)
    assert str(ei.value) == text


def test_check_int_integral_float():
    assert check_int(50.0, "n_samples", integral_float=True) == 50
    assert type(check_int(np.float64(4.0), "n", integral_float=True)) is int
    for bad in (50.5, math.inf, math.nan, True):
        with pytest.raises(ValueError, match="n must be an integer"):
            check_int(bad, "n", integral_float=True)


def test_check_positive_int():
    assert check_positive_int(1, "budget") == 1
    for bad in (0, -3, True, 1.0):
        with pytest.raises(ValueError, match=r"^budget must be a positive integer, got "):
            check_positive_int(bad, "budget")
    with pytest.raises(ValueError) as ei:
        check_positive_int(0, "budget", expected="a positive number of evaluations")
    assert str(ei.value) == "budget must be a positive number of evaluations, got 0"


@pytest.mark.parametrize("value", [1, 2.5, np.float32(0.5), np.int64(3), np.array(1.5)])
def test_check_number_returns_a_python_float(value):
    out = check_number(value, "x")
    assert type(out) is float and out == pytest.approx(float(value))


@pytest.mark.parametrize("value", [True, np.bool_(False), "1.0", b"1", None, [1.0], object()])
def test_check_number_rejects_non_numbers(value):
    with pytest.raises(ValueError, match=r"^x must be a finite number, got "):
        check_number(value, "x")


def test_check_number_finite():
    for bad in (math.inf, -math.inf, math.nan):
        with pytest.raises(ValueError, match="x must be a finite number"):
            check_number(bad, "x")
    assert check_number(math.inf, "x", finite=False) == math.inf


@pytest.mark.parametrize(
    "kw, good, bad, text",
    [
        ({"low": 0.0}, 0.0, -0.5, "x must be a finite number >= 0, got -0.5"),
        ({"low": 0.0, "strict": True}, 1e-9, 0.0, "x must be a finite number > 0, got 0.0"),
        ({"high": 1.5}, 1.5, 2, "x must be a finite number <= 1.5, got 2"),
        (
            {"low": 0, "high": 1, "strict": True},
            0.5,
            1.0,
            "x must be a finite number in (0, 1), got 1.0",
        ),
        (
            {"low": 0, "high": 180, "strict": True, "expected": "in (0, 180) degrees"},
            90,
            180,
            "x must be in (0, 180) degrees, got 180",
        ),
    ],
)
def test_check_number_bounds(kw, good, bad, text):
    assert check_number(good, "x", **kw) == good
    with pytest.raises(ValueError) as ei:
        check_number(bad, "x", **kw)
    assert str(ei.value) == text


def test_check_bool():
    assert check_bool(True, "flag") is True
    assert check_bool(np.bool_(False), "flag") is False
    for bad in (0, 1, "True", None, np.int64(1)):
        with pytest.raises(ValueError, match=r"^flag must be True or False, got "):
            check_bool(bad, "flag")


def test_check_choice():
    choices = ("sphere", "cylinder")
    assert check_choice("cylinder", "shape", choices) == "cylinder"
    assert check_choice(np.str_("sphere"), "shape", choices) == "sphere"
    with pytest.raises(ValueError) as ei:
        check_choice("cube", "shape", choices)
    assert str(ei.value) == "shape must be one of ('sphere', 'cylinder'), got 'cube'"
    for bad in ([1], np.array(["sphere"]), None):
        with pytest.raises(ValueError, match="shape must be one of"):
            check_choice(bad, "shape", choices)


def test_check_choice_bool_only_where_meant():
    with pytest.raises(ValueError, match="k must be one of"):
        check_choice(True, "k", (1, 2))
    assert check_choice(1, "k", (1, 2)) == 1
    assert check_choice(True, "k", (True, "auto")) is True


def test_check_seed():
    assert check_seed(0) == 0
    assert type(check_seed(np.uint32(5))) is int
    assert check_seed(None, allow_none=True) is None
    with pytest.raises(ValueError) as ei:
        check_seed(None)
    assert str(ei.value) == "seed must be a non-negative integer below 2**63, got None"
    for bad in (-1, True, 1.0, "1"):
        with pytest.raises(ValueError, match=r"^seed must be None or a non-negative integer"):
            check_seed(bad, allow_none=True)
    with pytest.raises(
        ValueError, match=r"^rng must be a non-negative integer below 2\*\*63, got -2"
    ):
        check_seed(-2, "rng")


def test_messages_of_the_callers():
    """The package's checks reject bools and keep their wording."""
    import uavpath_env as ue
    from uavpath_env.model.paths import knot_vector
    from uavpath_env.model.terrain import as_generator

    with pytest.raises(ValueError, match=r"n must be an integer >= 2, got True"):
        knot_vector(True)
    with pytest.raises(ValueError, match=r"n_hills must be an integer in \[1, 100,000\], got True"):
        ue.Terrain.hills(16, n_hills=True, seed=0)
    with pytest.raises(
        ValueError,
        match=r"seed must be None, a non-negative integer or a "
        r"numpy.random.Generator, got -1",
    ):
        as_generator(-1)
    with pytest.raises(ValueError, match=r"seed must be None, a non-negative"):
        as_generator(True)
    t = ue.Terrain.hills(16, n_hills=3, max_height=5.0, seed=0)
    base = {"terrain": t, "source": (1.0, 1.0, 20.0), "destination": (14.0, 14.0, 20.0)}
    for field, value, text in (
        ("d_min", True, "d_min must be a finite number > 0"),
        ("d_max", 1.0, r"d_max must be a finite number > d_min \(5.0\)"),
        ("theta_min", 180, r"theta_min must be in \(0, 180\) degrees"),
        ("n_samples", True, "n_samples must be an integer >= 2"),
        ("n_max", 2, r"n_max must be an integer >= n_min \(3\)"),
        ("constraints", "soft", "constraints must be one of"),
    ):
        with pytest.raises(ValueError, match=text):
            ue.Scenario(**base, **{field: value})
    with pytest.raises(ValueError, match="threat radius must be a finite number > 0"):
        ue.Threat(centre=(1, 1, 1), radius=True)
