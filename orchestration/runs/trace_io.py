"""Reading and writing traces: the one place where the project touches trace files.

A trace is a table of float64 samples over strictly increasing time, stored as CSV in the FMI
cross-check dialect (the one of ``fmpy.util.read_csv``/``write_csv``):

    "time","left.ground_force","right.ground_force"
    0.0,784.8,0
    0.001,784.2,0

- first column ``time`` (s), then one column per signal; the header names are double-quoted,
  cells are comma separated, one sample per line, ``\\n`` line ends;
- fmpy writes Boolean results as ``True``/``False``; they read as 1.0/0.0.

API::

    trace = read_trace(path)                      # -> Trace, or TraceError saying what is wrong
    trace["left.ground_force"], trace.has(name)   # columns by name
    write_trace(path, time, names, values)        # atomic, deterministic byte for byte

Number format (write): the time column with ``repr`` (the shortest string that reads back to the same
double, so time stays strictly increasing and the sample instants are exact); signal values with
``%.10g``. Why: ten significant digits put the rounding error below 5e-10 of the value, far below the
regression tube (0.2 % of a signal's range) and below what a 1 ms co-simulation resolves; the files
stay readable (``784.8``) and about 35 % smaller than with ``repr``, which also takes 2 to 2.5 times as
long. Measured (20 s at 1 ms, 250 columns, 62 MB; medians of 5 on the shared 2-core machine under
load): formatting 1.2 to 1.3 s CPU, repr 3 s; a NumPy-vectorised exponent-form writer was tried and
gained only 20 % for 30 % larger, less readable files, so it was not kept (docs/compare.md).
Since issue 26 the rows are formatted by the compiled library of the native step (native/trace_text.c, the
same bytes, about 5 times faster: `benchmarks/bench_trace_io.py`); without a C compiler Python formats them.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from reflexwalk.native import trace_text
from reflexwalk.runs.atomic import write_bytes_atomic

TIME_COLUMN = "time"
VALUE_FORMAT = "%.10g"  # see the module docstring for why ten significant digits
_BOOLEAN_CELLS = {"True": 1.0, "False": 0.0, "true": 1.0, "false": 0.0}


class TraceError(ValueError):
    """A trace file that cannot be used; the message names the file, the place and what was expected."""


@dataclass
class Trace:
    """Samples of named signals over strictly increasing time (SI units)."""

    time: np.ndarray  # (n,) s, strictly increasing
    names: list[str]  # column names, without "time"
    values: np.ndarray  # (n, len(names)) float64
    source: str = "<memory>"  # where the trace came from, for messages
    _index: dict[str, int] = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        self.time = np.asarray(self.time, dtype=np.float64)
        self.values = np.asarray(self.values, dtype=np.float64).reshape(len(self.time), len(self.names))
        self.names = list(self.names)
        self._index = {name: i for i, name in enumerate(self.names)}

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.values[:, self._index[name]]
        except KeyError:
            known = ", ".join(self.names[:12]) + (", ..." if len(self.names) > 12 else "")
            raise KeyError(f"{self.source}: no column {name!r}; "
                           f"it has {len(self.names)} columns: {known}") from None

    def has(self, name: str) -> bool:
        return name in self._index

    @property
    def duration(self) -> float:
        return float(self.time[-1] - self.time[0]) if len(self.time) else 0.0


def _check_names(names: Sequence[str], where: str) -> None:
    seen: set[str] = set()
    for i, name in enumerate(names):
        if not name or any(c in name for c in '",\n\r'):
            raise TraceError(f"{where}: column {i + 2} has the name {name!r}; expected a non-empty name "
                             "without quotes, commas or line breaks")
        if name == TIME_COLUMN:
            raise TraceError(f"{where}: column {i + 2} is named {TIME_COLUMN!r}; "
                             "only the first column may be")
        if name in seen:
            raise TraceError(f"{where}: column name {name!r} appears twice; expected unique names")
        seen.add(name)


def _check_time(time: np.ndarray, where: str, first_data_line: int = 2) -> None:
    if time.size == 0:
        raise TraceError(f"{where}: no samples; expected at least one data row after the header")
    steps = np.diff(time)
    bad = np.flatnonzero(~(steps > 0))
    if bad.size:
        i = int(bad[0])
        raise TraceError(f"{where}: time is not strictly increasing at line {i + 1 + first_data_line}: "
                         f"{float(time[i + 1])!r} after {float(time[i])!r}; "
                         "expected every time larger than the one before")


def _check_finite(values: np.ndarray, names: Sequence[str], where: str, first_data_line: int = 2) -> None:
    bad = np.argwhere(~np.isfinite(values))
    if bad.size:
        row, col = (int(v) for v in bad[0])
        name = TIME_COLUMN if col == 0 else names[col - 1]
        raise TraceError(f"{where}: line {row + first_data_line}, column {name!r}: "
                         f"value {float(values[row, col])!r}; expected a finite number (no NaN or inf)")


def _parse_header(line: str, where: str) -> list[str]:
    cells = next(csv.reader([line]))
    names = [c.strip().strip('"') for c in cells]
    if not names or names[0] != TIME_COLUMN:
        first = names[0] if names else ""
        raise TraceError(f"{where}: the first column is {first!r}; expected {TIME_COLUMN!r} "
                         "(FMI cross-check CSV: quoted header, first column time)")
    _check_names(names[1:], where)
    return names[1:]


def _parse_slowly(lines: list[str], n_columns: int, names: list[str], where: str) -> np.ndarray:
    """Cell-by-cell parse: accepts fmpy's True/False, and says exactly which cell is wrong."""
    rows = np.empty((len(lines), n_columns))
    for r, line in enumerate(lines):
        cells = line.split(",")
        if len(cells) != n_columns:
            raise TraceError(f"{where}: line {r + 2} has {len(cells)} cells; expected {n_columns} "
                             "like the header")
        for c, cell in enumerate(cells):
            text = cell.strip()
            try:
                rows[r, c] = _BOOLEAN_CELLS[text] if text in _BOOLEAN_CELLS else float(text)
            except ValueError:
                name = TIME_COLUMN if c == 0 else names[c - 1]
                raise TraceError(f"{where}: line {r + 2}, column {name!r}: {text!r} is not a number; "
                                 "expected a decimal floating-point value") from None
    return rows


def read_trace(path: Path | str) -> Trace:
    """Read a trace CSV; TraceError (a ValueError) names the file, the place and the problem."""
    path = Path(path)
    where = str(path)
    if not path.is_file():
        raise TraceError(f"{where}: no such file; expected a trace CSV")
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise TraceError(f"{where}: not UTF-8 text (byte 0x{exc.object[exc.start]:02x} at offset {exc.start}); "
                         "expected a trace CSV") from None
    if "\0" in text:
        raise TraceError(f"{where}: contains NUL bytes at offset {text.index(chr(0))}; expected a text trace CSV")
    lines = text.splitlines()
    while lines and not lines[-1].strip():
        lines.pop()
    if not lines:
        raise TraceError(f"{where}: the file is empty; "
                         f"expected a header line starting with \"{TIME_COLUMN}\"")
    names = _parse_header(lines[0], where)
    n_columns = len(names) + 1
    body = lines[1:]
    if not body:
        raise TraceError(f"{where}: no samples; expected at least one data row after the header")
    try:
        data = np.loadtxt(io.StringIO("\n".join(body)), delimiter=",", dtype=np.float64, ndmin=2,
                          comments=None)
        if data.shape[1] != n_columns:
            raise ValueError("column count")
    except ValueError:
        data = _parse_slowly(body, n_columns, names, where)
    _check_finite(data, names, where)
    time = np.ascontiguousarray(data[:, 0])
    _check_time(time, where)
    return Trace(time=time, names=names, values=np.ascontiguousarray(data[:, 1:]), source=where)


def format_trace(time: np.ndarray, names: Sequence[str], values: np.ndarray, *, native: bool = True) -> bytes:
    """The exact bytes write_trace puts in a file (deterministic for the same data). The rows come from the
    compiled formatter (native/trace_text.c) when it is available and `native`, else from Python's own
    formatting: the same bytes (tests/orchestration/test_trace_text.py)."""
    time = np.asarray(time, dtype=np.float64)
    values = np.asarray(values, dtype=np.float64)
    if time.ndim != 1:
        raise TraceError(f"time has shape {time.shape}; expected a 1-D array")
    if values.ndim == 1 and len(names) == 1:
        values = values.reshape(-1, 1)
    if values.shape != (time.size, len(names)):
        raise TraceError(f"values have shape {values.shape}; expected ({time.size}, {len(names)}) "
                         "= (samples, names)")
    _check_names(names, "write_trace")
    _check_time(time, "write_trace")
    _check_finite(np.column_stack([time, values]), names, "write_trace (data row numbers + 1)")
    header = ",".join(f'"{n}"' for n in (TIME_COLUMN, *names)).encode("utf-8") + b"\n"
    rows = trace_text.format_rows(time, values) if native else None
    if rows is None:
        row_format = ",".join(["%r", *[VALUE_FORMAT] * len(names)])
        rows = "".join(row_format % tuple(row) + "\n"
                       for row in np.column_stack([time, values]).tolist()).encode("ascii")
    return header + rows


def write_trace(path: Path | str, time: np.ndarray, names: Sequence[str], values: np.ndarray) -> None:
    """Write a trace atomically and deterministically (see the module docstring for the format)."""
    write_bytes_atomic(path, format_trace(time, names, values))


def write_trace_object(path: Path | str, trace: Trace) -> None:
    """write_trace for a Trace."""
    write_trace(path, trace.time, trace.names, trace.values)
