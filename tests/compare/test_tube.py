"""csv-compare tube: synthetic signals with known verdicts, a brute-force check of the closed form,
and error counts recorded from the real tool (modelica-tools/csv-compare v2.1.1, Compare.exe under
mono 6.8, ``--mode=CsvFileCompare --delimiter=, --tolerance=0.002``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from reflexwalk.compare.tube import compare_signal, tube_bounds, tube_size
from reflexwalk.runs.trace_io import read_trace, write_trace

T = np.arange(0.0, 3.0 + 1e-9, 0.001)  # 3 s at 1 ms: delta_x = 0.002 * 3 s = 6 ms


def sine(t: np.ndarray) -> np.ndarray:
    return np.sin(2 * np.pi * 1.3 * t)


def test_tube_size_legacy_base_and_ratio() -> None:
    y = np.array([-2.0, 1.0, 3.0])
    s = tube_size(np.array([1.0, 2.0, 5.0]), y, 0.002)
    assert s.base_x == 4.0 and s.delta_x == pytest.approx(0.008)  # max(5 - 1, |1|)
    assert s.base_y == 5.0 and s.delta_y == pytest.approx(0.01)  # max(3 - -2, |-2|)
    flat = tube_size(T, np.zeros_like(T), 0.002)
    assert flat.base_y == 0.001 and flat.delta_y == pytest.approx(2e-6)  # nominal 0.001 floor
    late = tube_size(np.array([10.0, 11.0]), np.array([5.0, 5.0]), 0.002)
    assert late.base_x == 10.0 and late.base_y == 5.0  # |x_min| and |y_min| when larger than the ranges


def test_identical_signals_are_valid() -> None:
    r = compare_signal("s", T, sine(T), T, sine(T))
    assert r.valid and r.n_errors == 0 and r.max_error == 0.0 and r.n_compared == T.size


@pytest.mark.parametrize(("shift", "valid"), [(0.003, True), (0.0059, True), (0.0065, False), (0.02, False)])
def test_time_shift_within_and_beyond_the_tube(shift: float, valid: bool) -> None:
    # compare only where the shifted signal is defined by the same formula; delta_x = 6 ms
    t = T[T >= 0.05]
    r = compare_signal("s", T, sine(T), t, sine(t - shift))
    assert r.valid is valid
    if not valid:
        assert r.n_errors > 0 and r.max_error > 0


@pytest.mark.parametrize(("offset_fraction", "valid"), [(0.5, True), (0.99, True), (1.01, False), (3.0, False)])
def test_offset_within_and_beyond_the_tube(offset_fraction: float, valid: bool) -> None:
    y = sine(T)
    size = tube_size(T, y)
    r = compare_signal("s", T, y, T, y + offset_fraction * size.delta_y)
    assert r.valid is valid
    if not valid:
        # at the extrema the window adds nothing, so the error is exactly offset - delta_y there
        assert r.max_error == pytest.approx((offset_fraction - 1) * size.delta_y, rel=1e-6)


def test_single_spike_is_one_error_of_known_size() -> None:
    y = sine(T)
    new = y.copy()
    new[1500] += 0.5
    r = compare_signal("s", T, y, T, new)
    lower, upper = tube_bounds(T, y, r.size, T[1500:1501])
    assert r.n_errors == 1 and r.error_times.tolist() == [T[1500]]
    assert r.max_error == pytest.approx(new[1500] - upper[0], rel=1e-12)


def test_step_discontinuity_tolerates_a_shift_below_delta_x_only() -> None:
    step = lambda t: np.where(t > 1.2345, 2.0, -1.0)  # noqa: E731
    assert compare_signal("s", T, step(T), T, step(T - 0.005)).valid
    late = compare_signal("s", T, step(T), T, step(T - 0.010))
    assert not late.valid and late.n_errors == 4  # samples 1.2405..1.2445: after t + delta_x passed the step
    assert late.max_error == pytest.approx(3.0 - late.size.delta_y)


def test_different_lengths_and_sampling() -> None:
    coarse = np.arange(0.0, 2.5, 0.0037)  # shorter, coarser
    assert compare_signal("s", T, sine(T), coarse, sine(coarse)).valid
    long = np.arange(0.0, 3.5, 0.0005)  # longer: the samples after 3 s are dropped
    r = compare_signal("s", T, sine(T), long, sine(long))
    assert r.valid and r.n_compared == np.count_nonzero(long <= T[-1])
    r = compare_signal("s", T, sine(T), long, sine(long) + 1.0)
    assert r.n_errors == r.n_compared  # all kept samples outside, none of the dropped ones


def _brute_force_bounds(t_ref: np.ndarray, y_ref: np.ndarray, dx: float, dy: float,
                        t: float) -> tuple[float, float]:
    lo, hi = max(t - dx, t_ref[0]), min(t + dx, t_ref[-1])
    cand = [np.interp(lo, t_ref, y_ref), np.interp(hi, t_ref, y_ref)]
    cand += [y for x, y in zip(t_ref, y_ref, strict=True) if lo <= x <= hi]
    return min(cand) - dy, max(cand) + dy


def test_closed_form_equals_brute_force_on_a_random_walk() -> None:
    rng = np.random.default_rng(3)
    t_ref = np.cumsum(rng.uniform(0.001, 0.02, 400))
    y_ref = np.cumsum(rng.standard_normal(400))
    size = tube_size(t_ref, y_ref, 0.01)
    t_eval = np.sort(rng.uniform(t_ref[0], t_ref[-1], 300))
    lower, upper = tube_bounds(t_ref, y_ref, size, t_eval)
    for t, lo, up in zip(t_eval, lower, upper, strict=True):
        b_lo, b_up = _brute_force_bounds(t_ref, y_ref, size.delta_x, size.delta_y, t)
        assert lo == pytest.approx(b_lo, abs=1e-12) and up == pytest.approx(b_up, abs=1e-12)


def _ball(t: np.ndarray, e: float = 0.7) -> np.ndarray:
    """Bouncing-ball height (parabolic arcs, restitution e): sharp corners at every bounce."""
    h = np.zeros_like(t)
    start, v = 0.0, 4.4
    while start <= t[-1] and v > 1e-3:
        arc = 2 * v / 9.81
        m = (t >= start) & (t < start + arc)
        s = t[m] - start
        h[m] = v * s - 0.5 * 9.81 * s * s
        start, v = start + arc, v * e
    return h


def _signals(t: np.ndarray, shift: float = 0.0, offset: float = 0.0, e: float = 0.7) -> dict[str, np.ndarray]:
    ts = t - shift
    return {"sin": sine(ts) + offset, "ball": _ball(np.maximum(ts, 0), e) + offset,
            "step": np.where(ts > 1.234, 2.0, -1.0) + offset,
            "wave": np.sin(37 * ts) * np.cos(11 * ts) * 3 + offset, "saw": (ts * 3.7) % 1.0 + offset}


# error counts printed by Compare.exe for these cases ("X is invalid! N errors ..."; 0 = "valid")
TOOL_COUNTS = {
    "shift 6.5 ms": ({"shift": 0.0065}, {"sin": 380, "ball": 87, "step": 0, "wave": 2263, "saw": 13}),
    "shift 10 ms": ({"shift": 0.01}, {"sin": 2760, "ball": 1999, "step": 4, "wave": 2669, "saw": 2869}),
    "offset 0.003": ({"offset": 0.003}, {"sin": 0, "ball": 498, "step": 0, "wave": 0, "saw": 12}),
    "offset 0.01": ({"offset": 0.01}, {"sin": 242, "ball": 1842, "step": 2995, "wave": 0, "saw": 36}),
    "restitution 0.72": ({"e": 0.72}, {"sin": 0, "ball": 1822, "step": 0, "wave": 0, "saw": 0}),
}


@pytest.mark.parametrize("case", sorted(TOOL_COUNTS))
def test_error_counts_equal_the_real_csv_compare(tmp_path: Path, case: str) -> None:
    kwargs, expected = TOOL_COUNTS[case]
    base, new = _signals(T), _signals(T, **kwargs)
    names = list(base)
    # through the files, as the tool saw them (values rounded to 10 digits)
    write_trace(tmp_path / "base.csv", T, names, np.column_stack([base[n] for n in names]))
    write_trace(tmp_path / "new.csv", T, names, np.column_stack([new[n] for n in names]))
    b, n = read_trace(tmp_path / "base.csv"), read_trace(tmp_path / "new.csv")
    counts = {name: compare_signal(name, b.time, b[name], n.time, n[name]).n_errors for name in names}
    assert counts == expected


def test_compare_trace_starting_before_the_reference_is_extrapolated_like_the_tool(tmp_path: Path) -> None:
    # Compare.exe: base from 0.5 s at 10 ms, compare from 0 s at 0.5 ms shifted 1 ms -> sin 1001 errors
    tb, tn = np.arange(0.5, 3.0, 0.01), np.arange(0, 3.5, 0.0005)
    write_trace(tmp_path / "base.csv", tb, ["sin"], sine(tb).reshape(-1, 1))
    write_trace(tmp_path / "new.csv", tn, ["sin"], sine(tn - 0.001).reshape(-1, 1))
    b, n = read_trace(tmp_path / "base.csv"), read_trace(tmp_path / "new.csv")
    assert compare_signal("sin", b.time, b["sin"], n.time, n["sin"]).n_errors == 1001
