"""Ctrl-C and SIGTERM mean stop: the CLI's signal handling.

A KeyboardInterrupt raised while the body solver (C++, exudyn) is calling back into Python can surface as
a SystemError from the binding instead. So while a run steps, the CLI's handler only records the request
(`requested`); the stepping loop looks at it once per exchange step and ends the run cleanly, marked
interrupted. Outside the stepping loop (reading files, writing outputs) and on a second signal the handler
raises KeyboardInterrupt at once. `simulate` raises RunInterrupted in both cases; the CLI exits with 130
(SIGINT) or 143 (SIGTERM) and leaves the output folder as it was (runs/folder.py).
"""

from __future__ import annotations

import contextlib
import signal
from collections.abc import Iterator
from types import FrameType
from typing import Any

EXIT_STATUS = {"SIGINT": 130, "SIGTERM": 143}

requested: str | None = None
"""The signal name once a stop was requested during a deferred section (read by the stepping loop)."""
_deferring = False
_received: str | None = None


def _handler(signum: int, frame: FrameType | None) -> None:
    global requested, _received
    name = signal.Signals(signum).name
    _received = _received or name
    if _deferring and requested is None:
        requested = name
        return
    raise KeyboardInterrupt(name)


@contextlib.contextmanager
def installed() -> Iterator[None]:
    """Install the handler for SIGTERM, and for SIGINT unless it is ignored (a background job)."""
    global requested, _received
    requested = _received = None
    previous = {}
    with contextlib.suppress(ValueError):  # only the main thread can set handlers
        for sig in (signal.SIGINT, signal.SIGTERM):
            if signal.getsignal(sig) is not signal.SIG_IGN:
                previous[sig] = signal.signal(sig, _handler)
    try:
        yield
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)


@contextlib.contextmanager
def deferred() -> Iterator[None]:
    """While inside, a first signal only sets `requested` (the stepping loop polls it)."""
    global _deferring
    outer = _deferring
    _deferring = True
    try:
        yield
    finally:
        _deferring = outer


@contextlib.contextmanager
def held() -> Iterator[None]:
    """Ctrl-C and SIGTERM wait until the block is done: a step that must finish once begun (the swap of an
    output folder, creating a temporary file and naming it). A signal that arrived is then acted on by the
    handler that was there before (raising KeyboardInterrupt; the default action for SIGTERM).

    Blocking the signals (pthread_sigmask) is not enough: it blocks them in this thread only, and in a process
    with other threads (NumPy's BLAS pool, exudyn's) the kernel hands them to another thread, after which
    Python runs the handler here, at any line (issue 28: a run said "stopped" after its swap, and left half a
    temporary folder). So the handlers themselves are replaced for the block.
    """
    caught: list[int] = []

    def hold(signum: int, frame: FrameType | None) -> None:
        caught.append(signum)

    previous: dict[int, Any] = {}
    try:
        with contextlib.suppress(ValueError):  # not the main thread: Python never runs a handler here
            for sig in (signal.SIGINT, signal.SIGTERM):
                previous[sig] = signal.signal(sig, hold)
        yield
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)
        if caught:
            _deliver(caught[0], previous.get(caught[0]))


def _deliver(signum: int, handler: Any) -> None:
    """Act on a held signal as its handler would have when it arrived."""
    if callable(handler):
        handler(signum, None)
    elif handler != signal.SIG_IGN:  # SIG_DFL, or a handler not set from Python: the default action
        signal.raise_signal(signum)


def exit_status() -> int:
    """130 after Ctrl-C, 143 after SIGTERM."""
    return EXIT_STATUS.get(_received or "SIGINT", 130)


def received() -> str | None:
    """The first stop signal the handler saw, if any."""
    return _received
