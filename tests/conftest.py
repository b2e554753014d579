"""Test hygiene shared by every test: signal handlers are left as they were found."""

from __future__ import annotations

import signal
from collections.abc import Iterator

import pytest

#: The handlers a test (or a library it starts: Ray, a training run) may install.
WATCHED = (signal.SIGINT, signal.SIGTERM)


def pytest_configure(config: pytest.Config) -> None:
    """Run with Python's default SIGINT handler even when started with SIGINT ignored.

    A background job of a non-interactive shell (``make test &``, a cluster
    job, ``nohup``) inherits SIGINT ignored; the tests of the Ctrl-C deferral
    expect what a terminal gives, Python's ``default_int_handler``.
    """
    if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)


@pytest.fixture(autouse=True)
def signal_handlers_restored(request: pytest.FixtureRequest) -> Iterator[None]:
    """Fail a test that leaves a SIGINT or SIGTERM handler other than the one it found.

    The handler is put back first, so one leaking test does not change the
    next ones (the SIGINT deferral of a training run takes over only from
    Python's default handler, as in a fresh ``train.py`` process).
    """
    before = {s: signal.getsignal(s) for s in WATCHED}
    yield
    leaked = []
    for s, handler in before.items():
        now = signal.getsignal(s)
        if now is not handler:
            leaked.append(f"{signal.Signals(s).name}: {handler!r} -> {now!r}")
            if handler is not None:
                signal.signal(s, handler)
    if leaked:
        pytest.fail(
            f"{request.node.nodeid} left signal handlers changed: " + "; ".join(leaked),
            pytrace=False,
        )
