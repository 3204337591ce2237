"""Gait metrics on synthetic walks whose answers are known in closed form."""

import math

import numpy as np
import pytest

from reflexwalk.gait.metrics import AnalysisSignals, steady_window, summarise

H = 1e-3
SPEED = 1.25  # m/s
STRIDE_T = 1.0  # s
DUTY = 0.6
POWER = 400.0  # W of metabolic power


def _square(t: np.ndarray, phase: float) -> np.ndarray:
    """Vertical force: 800 N during the first DUTY of each stride (starting at `phase`), else 0."""
    s = ((t - phase) / STRIDE_T) % 1.0
    return np.where(s < DUTY, 800.0, 0.0)


def _walk(duration: float) -> AnalysisSignals:
    t = np.arange(round(duration / H) + 1) * H
    return AnalysisSignals(
        time=t, com_x=SPEED * t, grf_left=_square(t, 0.2), grf_right=_square(t, 0.7),
        knee_left=np.full_like(t, 3.0), knee_right=np.where(t < 1.0, math.pi + 0.01, 3.0),
        energy=POWER * t,
    )


def test_metrics_of_a_synthetic_walk() -> None:
    s = summarise(_walk(20.0), stop_reason=None, fall_reason=None)
    assert s["fell"] is False and s["fall_time_s"] is None
    assert s["steady_window_s"] == [5.0, 20.0]
    assert s["distance_m"] == pytest.approx(SPEED * 20.0)
    assert s["steady_speed_m_s"] == pytest.approx(SPEED)
    # Event times fall on the 1 ms grid, so stride quantities are exact to about one sample.
    assert s["stride_time_s"] == pytest.approx(STRIDE_T, abs=2e-3)
    assert s["stride_length_m"] == pytest.approx(SPEED * STRIDE_T, abs=3e-3)
    assert s["cadence_steps_per_min"] == pytest.approx(120.0, rel=3e-3)
    assert s["duty_factor"] == pytest.approx(DUTY, abs=3e-3)
    assert s["gr0"] == pytest.approx(1 / DUTY, rel=1e-2)
    assert s["gr1"] == pytest.approx(DUTY / (1 - DUTY), rel=1e-2)
    # Two double-support periods of 0.1 s per stride: swing 0.4 s / 0.2 s = 2.
    assert s["gr2"] == pytest.approx(2.0, rel=2e-2)
    assert s["n_strides"] >= 26  # 14 full strides per foot inside the steady window
    assert s["metabolic_energy_j"] == pytest.approx(POWER * 20.0)
    assert s["cot_j_per_kg_m"] == pytest.approx(POWER / (80.0 * SPEED))
    # 0.01 rad beyond 180 deg for 1 s on the right knee (1000 samples of 1 ms).
    assert s["knee_overextension_rad_s"] == pytest.approx(0.01, rel=1e-2)


def test_short_runs_use_their_second_half() -> None:
    assert steady_window(6.0) == 3.0
    assert steady_window(30.0) == 5.0


def test_a_fall_is_reported_with_its_time() -> None:
    s = summarise(_walk(3.2), stop_reason="fell at t = 3.200 s: hip low", fall_reason="hip low")
    assert s["fell"] is True
    assert s["fall_time_s"] == pytest.approx(3.2)
    assert s["fall_reason"] == "hip low"


def test_standing_still_has_no_strides() -> None:
    sig = _walk(4.0)
    sig.com_x[:] = 0.0
    sig.grf_left[:] = sig.grf_right[:] = 400.0
    s = summarise(sig, stop_reason=None, fall_reason=None)
    assert s["n_strides"] == 0 and math.isnan(s["stride_time_s"]) and math.isnan(s["cot_j_per_kg_m"])
