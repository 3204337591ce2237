"""The compiled trace formatter (native/trace_text.c) writes the same bytes as Python's "%r" / "%.10g" formatting
(runs/trace_io.py), on the values where a shortcut could go wrong: every decade a double has, both signs and
zeros, the powers of ten and their neighbours, exact rounding ties and the doubles next to them."""

from __future__ import annotations

import numpy as np
import pytest

from reflexwalk.native import trace_text
from reflexwalk.native.library import available
from reflexwalk.runs.trace_io import format_trace, read_trace, write_trace

pytestmark = pytest.mark.skipif(available() is not None, reason=f"compiled library unavailable: {available()}")


def _python_rows(time: np.ndarray, values: np.ndarray) -> bytes:
    row_format = ",".join(["%r", *["%.10g"] * values.shape[1]])
    return "".join(row_format % tuple(row) + "\n" for row in np.column_stack([time, values]).tolist()).encode()


def _hard_values(rng: np.random.Generator) -> np.ndarray:
    log_uniform = 10.0 ** rng.uniform(-320, 300, 200_000) * rng.choice([-1.0, 1.0], 200_000)
    walking_range = 10.0 ** rng.uniform(-5, 11, 400_000) * rng.choice([-1.0, 1.0], 400_000)
    powers = np.array([10.0 ** k for k in range(-8, 13)])
    near_powers = np.concatenate([np.nextafter(powers, 0.0), powers, np.nextafter(powers, np.inf),
                                  powers * (1 - 4e-11), powers * (1 + 4e-11), 9.9999999995 * powers])
    # exact ties of the tenth digit: x * 10^(9 - e) = k + 0.5 exactly in binary (1e9 <= x < 1e10, and x / 4, x / 8
    # for e = 8 and 7), then the doubles on either side
    k = rng.integers(1_000_000_000, 9_999_999_999, 50_000).astype(np.float64)
    ties = np.concatenate([k + 0.5, (k + 0.5) / 4, (k + 0.5) / 8, (k + 0.5) / 1024])
    near_ties = np.concatenate([np.nextafter(ties, 0.0), np.nextafter(ties, np.inf)])
    specials = np.array([0.0, -0.0, 1.0, -1.0, 0.1, 784.8, 5e-324, -5e-324, 2.2250738585072014e-308,
                         1.7976931348623157e308, 1e-4, 9.999999999e9, 9999999999.5, 0.00012345678905])
    return np.concatenate([log_uniform, walking_range, near_powers, ties, near_ties, specials])


def test_rows_are_pythons_bytes_on_hard_values() -> None:
    values = _hard_values(np.random.default_rng(26)).reshape(-1, 5)
    time = np.arange(len(values)) * 0.001
    assert trace_text.format_rows(time, values) == _python_rows(time, values)


@pytest.mark.parametrize("x", [0.0, -0.0, 1234567890.5, 123456789.25, 1e-5, 1.5e-7, -3.25e12, 0.3])
def test_one_value_is_percent_10g(x: float) -> None:
    assert trace_text.format_value(x) == "%.10g" % x  # noqa: UP031 (the very formatting trace_io uses)


def test_trace_file_is_the_same_with_and_without_the_library(tmp_path) -> None:  # noqa: ANN001
    rng = np.random.default_rng(7)
    time = np.arange(3001) * 0.001 + 100.0
    values = np.column_stack([np.sin(time) * 800.0, rng.normal(0, 1e-6, time.size), np.zeros(time.size),
                              np.round(rng.uniform(0, 3, time.size))])
    names = ["left.ground_force", "tiny", "zero", "left.state"]
    assert format_trace(time, names, values) == format_trace(time, names, values, native=False)
    write_trace(tmp_path / "trace.csv", time, names, values)
    back = read_trace(tmp_path / "trace.csv")
    np.testing.assert_array_equal(back.time, time)  # repr reads back exactly
    np.testing.assert_allclose(back.values, values, rtol=5e-10, atol=0)  # ten significant digits
