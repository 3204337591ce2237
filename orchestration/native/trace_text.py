"""The data rows of trace.csv formatted by trace_text.c: the same bytes as trace_io.format_trace's Python
formatting, about 3 to 5 times faster (docs/performance.md, "The native step")."""

from __future__ import annotations

import ctypes
from functools import cache

import numpy as np

from .library import NativeUnavailable, load_library

_LONG_P = ctypes.POINTER(ctypes.c_long)
_DOUBLE_P = ctypes.POINTER(ctypes.c_double)


@cache
def _functions() -> tuple | None:
    try:
        lib = load_library()
    except (NativeUnavailable, OSError):
        return None
    rows, capacity, one = lib.rw_trace_rows, lib.rw_trace_rows_capacity, lib.rw_format_g10
    rows.restype = ctypes.c_long
    rows.argtypes = [ctypes.c_char_p, _LONG_P, _DOUBLE_P, ctypes.c_long, ctypes.c_int, ctypes.c_char_p,
                     ctypes.c_long]
    capacity.restype = ctypes.c_long
    capacity.argtypes = [ctypes.c_long, ctypes.c_long, ctypes.c_int]
    one.restype = ctypes.c_int
    one.argtypes = [ctypes.c_double, ctypes.c_char_p]
    return rows, capacity, one


def available() -> bool:
    return _functions() is not None


def format_rows(time: np.ndarray, values: np.ndarray) -> bytes | None:
    """The rows "repr(time),%.10g,...\\n" of a (samples, signals) float64 table, or None without the library."""
    functions = _functions()
    if functions is None:
        return None
    rows_fn, capacity_fn, _ = functions
    texts = [repr(t) for t in time.tolist()]
    time_text = "".join(texts).encode("ascii")
    time_end = np.cumsum([len(t) for t in texts], dtype=ctypes.c_long) if texts else np.zeros(0, ctypes.c_long)
    values = np.ascontiguousarray(values, dtype=np.float64)
    rows, columns = values.shape
    capacity = capacity_fn(len(time_text), rows, columns)
    out = ctypes.create_string_buffer(capacity)
    written = rows_fn(time_text, time_end.ctypes.data_as(_LONG_P), values.ctypes.data_as(_DOUBLE_P), rows, columns,
                      out, capacity)
    if written < 0:
        raise RuntimeError(f"rw_trace_rows: buffer of {capacity} bytes too small")
    return ctypes.string_at(out, written)


def format_value(x: float) -> str:
    """One value as trace_text.c formats it (for the tests)."""
    functions = _functions()
    if functions is None:
        raise NativeUnavailable("the native library is not available here")
    out = ctypes.create_string_buffer(32)
    n = functions[2](x, out)
    return ctypes.string_at(out, n).decode("ascii")
