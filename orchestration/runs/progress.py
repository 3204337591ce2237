"""Progress of a long command (many walks): one helper for every study command.

On a terminal it is a tqdm bar. Off a terminal (a log file, a pipe, CI) a bar would be either silent or a stream
of carriage returns, so it prints one plain line every `interval_s` seconds instead, with the time left once one
unit has finished:

    reflexwalk robustness: 7/21 runs, 1 min 05 s elapsed, about 2 min 10 s left

and a last line when it closes. The lines go to stderr, so the command's own output on stdout stays clean.
"""

from __future__ import annotations

import contextlib
import sys
import threading
import time
from collections.abc import Callable, Iterator
from types import TracebackType
from typing import Any, TextIO

INTERVAL_S = 20.0
"""Seconds between two progress lines off a terminal."""


def duration_text(seconds: float) -> str:
    """12 s, 3 min 05 s, 1 h 02 min."""
    seconds = max(0, round(seconds))
    if seconds < 60:
        return f"{seconds} s"
    minutes, secs = divmod(seconds, 60)
    if minutes < 60:
        return f"{minutes} min {secs:02d} s"
    hours, minutes = divmod(minutes, 60)
    return f"{hours} h {minutes:02d} min"


class Progress:
    """`total` units of work (walks, cells, trials) of the command `what`; call `update(n)` as they finish.

    `done`: units already finished before this start (resumed from an earlier, stopped run): they count in the
    fraction, not in the rate. `stream` (default stderr) decides: a terminal gets a tqdm bar, anything else a
    line every `interval_s`.
    """

    def __init__(self, total: int, what: str, *, unit: str = "runs", done: int = 0, interval_s: float | None = None,
                 stream: TextIO | None = None, clock: Callable[[], float] = time.monotonic) -> None:
        self.total = total
        self.what = what
        self.unit = unit
        self.done = done
        self.interval_s = INTERVAL_S if interval_s is None else interval_s
        self.stream = stream if stream is not None else sys.stderr
        self.clock = clock
        self._start_done = done
        self._shown_done = done  # the count of the last line printed
        self._started = clock()
        self._last_line = self._started
        self._bar: Any = None
        if _is_terminal(self.stream):
            from tqdm import tqdm

            self._bar = tqdm(total=total, initial=done, desc=what, unit=f" {unit}", file=self.stream, leave=False)

    def update(self, n: int = 1) -> None:
        self.done += n
        if self._bar is not None:
            self._bar.update(n)
            return
        now = self.clock()
        if now - self._last_line >= self.interval_s:
            self._last_line = now
            self._shown_done = self.done
            self._print(self.line(now))

    def line(self, now: float | None = None) -> str:
        """'what: done/total unit, elapsed, time left' (the time left once a unit has finished here)."""
        now = self.clock() if now is None else now
        elapsed = now - self._started
        text = f"{self.what}: {self.done}/{self.total} {self.unit}, {duration_text(elapsed)} elapsed"
        finished_here = self.done - self._start_done
        if 0 < finished_here and self.done < self.total:
            text += f", about {duration_text(elapsed / finished_here * (self.total - self.done))} left"
        return text

    def close(self, *, quiet: bool = False) -> None:
        """End the bar; off a terminal print the last line if any unit finished since the last one (not when
        `quiet`: a stopped command says itself where it stopped)."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None
        elif not quiet and self.done != self._shown_done:
            self._print(self.line())
        self._shown_done = self.done  # closing twice prints once

    def _print(self, text: str) -> None:
        print(text, file=self.stream, flush=True)

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, kind: type[BaseException] | None, value: BaseException | None,
                 traceback: TracebackType | None) -> None:
        self.close(quiet=kind is not None)


@contextlib.contextmanager
def heartbeat(what: str, *, interval_s: float | None = None, stream: TextIO | None = None,
              done: Callable[[], tuple[float, float]] | None = None) -> Iterator[None]:
    """For one long step whose progress is not counted here (one walk: on a terminal `simulate` shows its own
    bar): off a terminal, a line 'what: 40 s elapsed' every `interval_s` while the block runs; nothing on one.
    `done()` -> (done, total), e.g. simulated seconds of a walk, adds how far it is and the time left."""
    stream = stream if stream is not None else sys.stderr
    if _is_terminal(stream):
        yield
        return
    interval = INTERVAL_S if interval_s is None else interval_s
    started = time.monotonic()
    stop = threading.Event()

    def beat() -> None:
        while not stop.wait(interval):
            elapsed = time.monotonic() - started
            line = f"{what}: {duration_text(elapsed)} elapsed"
            if done is not None:
                part, total = done()
                line += f", {part:.0f} of {total:.0f} s simulated"
                if 0 < part < total:
                    line += f", about {duration_text(elapsed * (total - part) / part)} left"
            print(line, file=stream, flush=True)

    thread = threading.Thread(target=beat, name="progress heartbeat", daemon=True)
    thread.start()
    try:
        yield
    finally:
        stop.set()
        thread.join()


def _is_terminal(stream: TextIO) -> bool:
    try:
        return stream.isatty()
    except (AttributeError, ValueError):
        return False
