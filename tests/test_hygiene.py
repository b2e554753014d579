"""The conftest fixture that checks signal handlers: it catches a leak, and restores the handler."""

from __future__ import annotations

from pathlib import Path

pytest_plugins = ["pytester"]

LEAKY = """
import signal

def test_leaks():
    signal.signal(signal.SIGINT, lambda *a: None)

def test_after_the_leak_sees_the_default():
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler

def test_restores():
    old = signal.signal(signal.SIGTERM, lambda *a: None)
    signal.signal(signal.SIGTERM, old)
"""


def test_fixture_fails_a_leaking_test_and_restores(pytester):
    pytester.makeconftest((Path(__file__).parent / "conftest.py").read_text(encoding="utf-8"))
    pytester.makepyfile(test_leaky=LEAKY)
    res = pytester.runpytest_subprocess("-p", "no:cacheprovider")
    res.assert_outcomes(passed=3, errors=1)
    res.stdout.fnmatch_lines(["*test_leaks left signal handlers changed: SIGINT*"])
