"""Gait events on synthetic forces with known crossing times; cycles; normalisation."""

from __future__ import annotations

import numpy as np
import pytest
from walk_factory import crossing_delay, stance_force, walk

from reflexwalk.gait.events import GaitEvents, cycles, detect_events, normalise_cycles

DT = 0.001


def test_events_are_interpolated_threshold_crossings() -> None:
    tr = walk(duration=6.0, stride_s=1.1, duty=0.6, first_td=0.2)
    ev = detect_events(tr.time, tr["left.ground_force"], on_threshold_n=20.0, off_threshold_n=10.0)
    stance, peak = 0.6 * 1.1, 1.2 * 784.8
    true_td = 0.2 + 1.1 * np.arange(6)  # left touchdowns inside [0, 6] s (0.2 ... 5.7)
    expected_td = true_td + crossing_delay(stance, peak, 20.0)
    # the first stance (-0.9 ... -0.24 s) ends before the trace: no event from it
    expected_to = (true_td + stance - crossing_delay(stance, peak, 10.0))[true_td + stance < 6.0]
    # linear interpolation of a sine near its zero at 1 ms sampling: error << 1 us
    assert ev.touchdown == pytest.approx(expected_td, abs=1e-6)
    assert ev.takeoff == pytest.approx(expected_to, abs=1e-6)


def test_trace_starting_in_stance_has_a_takeoff_first() -> None:
    tr = walk(duration=3.0, first_td=-0.1)
    ev = detect_events(tr.time, tr["left.ground_force"])
    assert ev.takeoff[0] < ev.touchdown[0]
    assert ev.takeoff[0] == pytest.approx(-0.1 + 0.66 - crossing_delay(0.66, 1.2 * 784.8, 10.0), abs=1e-6)


def test_bumps_are_merged_and_dropped() -> None:
    t = np.arange(0, 3, DT)
    f = stance_force(t, np.array([0.5]), 0.6, 800.0)
    f[(t > 0.8) & (t < 0.82)] = 0.0  # 20 ms unloading inside the stance: merged
    f[(t > 1.6) & (t < 1.64)] = 100.0  # 40 ms tap in swing: dropped
    ev = detect_events(t, f)
    assert ev.touchdown.size == 1 and ev.takeoff.size == 1
    assert 0.5 < ev.touchdown[0] < 0.51 and 1.09 < ev.takeoff[0] < 1.1
    # with the merging switched off the unloading splits the stance
    split = detect_events(t, f, min_swing_s=0.0, min_stance_s=0.0)
    assert split.touchdown.size == 3 and split.takeoff.size == 3


def test_hysteresis_ignores_chatter_between_thresholds() -> None:
    t = np.arange(0, 2, DT)
    f = stance_force(t, np.array([0.2]), 1.0, 800.0)
    chatter = (t > 1.3) & (t < 1.5)
    f[chatter] = 15.0 + 4.0 * np.sin(t[chatter] * 2000)  # 11..19 N: above off (10), below on (20)
    ev = detect_events(t, f)
    assert ev.touchdown.size == 1 and ev.takeoff.size == 1


def test_rejects_inconsistent_arguments() -> None:
    with pytest.raises(ValueError, match="off_threshold_n"):
        detect_events(np.arange(3.0), np.zeros(3), on_threshold_n=5, off_threshold_n=10)
    with pytest.raises(ValueError, match="equal length"):
        detect_events(np.arange(3.0), np.zeros(4))


def test_cycles_are_touchdown_to_touchdown_with_a_takeoff_between() -> None:
    ev = GaitEvents(touchdown=np.array([0.1, 1.2, 2.3, 2.5]), takeoff=np.array([0.8, 1.9]))
    assert cycles(ev).tolist() == [[0.1, 1.2], [1.2, 2.3]]  # 2.3 -> 2.5 has no takeoff
    assert len(cycles(ev, require_takeoff=False)) == 3
    assert cycles(GaitEvents(np.array([1.0]), np.array([]))).shape == (0, 2)


def test_normalise_cycles_is_linear_in_time() -> None:
    t = np.arange(0, 5, DT)
    spans = np.array([[0.25, 1.25], [1.25, 3.25]])
    curves = normalise_cycles(t, 2.0 * t + 1.0, spans)
    assert curves.shape == (2, 101)
    assert curves[0] == pytest.approx(2 * np.linspace(0.25, 1.25, 101) + 1, abs=1e-12)
    assert curves[1, 50] == pytest.approx(2 * 2.25 + 1)
    with pytest.raises(ValueError, match="outside"):
        normalise_cycles(t, t, np.array([[4.0, 6.0]]))
