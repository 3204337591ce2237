"""Golden (reference) traces: a trimmed, down-sampled copy of a trace, small enough to commit.

API::

    golden = make_golden(trace, channels=["left.*", "trunk.pitch"], t_end=6.0, every_n=2)
    write_trace_object(path, golden)

Down-sampling keeps every n-th sample from the first one (no filtering: the values stay the simulated
ones, so a fresh run of the same binary reproduces them exactly at those instants). The tube test
interpolates the golden trace, so keep it finer than the signals' features: csv-compare's advice is a
reference at least as fine as the compared trace (the csv-compare tube, docs/compare.md).
"""

from __future__ import annotations

from collections.abc import Sequence
from fnmatch import fnmatchcase

import numpy as np

from reflexwalk.runs.trace_io import Trace


def select_columns(names: Sequence[str], patterns: Sequence[str] | None) -> list[str]:
    """Names matching any shell-style pattern (fnmatch, case-sensitive), in trace order; all if None."""
    if not patterns:
        return list(names)
    return [n for n in names if any(fnmatchcase(n, p) for p in patterns)]


def make_golden(trace: Trace, channels: Sequence[str] | None = None, t_end: float | None = None,
                every_n: int = 1) -> Trace:
    """Columns matching ``channels`` (patterns; None = all), samples with time <= t_end, every n-th."""
    if every_n < 1:
        raise ValueError(f"every_n {every_n} is invalid; expected a positive integer")
    names = select_columns(trace.names, channels)
    if channels and not names:
        raise ValueError(f"{trace.source}: no column matches {list(channels)}")
    missing = [p for p in (channels or []) if not select_columns(trace.names, [p])]
    if missing:
        raise ValueError(f"{trace.source}: no column matches {missing}")
    keep = np.ones(trace.time.size, dtype=bool) if t_end is None else trace.time <= t_end
    if not np.any(keep):
        raise ValueError(f"{trace.source}: no sample at or before t_end = {t_end} s "
                         f"(the trace starts at {trace.time[0]} s)")
    rows = np.flatnonzero(keep)[::every_n]
    columns = [trace.names.index(n) for n in names]
    return Trace(time=trace.time[rows].copy(), names=names, values=trace.values[np.ix_(rows, columns)],
                 source=f"golden of {trace.source}")
