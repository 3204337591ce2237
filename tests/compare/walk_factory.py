"""Synthetic walking traces with known events, cycles and metrics (shared by the compare tests)."""

from __future__ import annotations

import math

import numpy as np

from reflexwalk.runs.trace_io import Trace

BODY_WEIGHT_N = 784.8


def stance_force(time: np.ndarray, touchdowns: np.ndarray, stance_s: float, peak_n: float) -> np.ndarray:
    """Half-sine vertical force during each stance [td, td + stance_s], zero in swing."""
    force = np.zeros_like(time)
    for td in touchdowns:
        inside = (time >= td) & (time <= td + stance_s)
        force[inside] = peak_n * np.sin(math.pi * (time[inside] - td) / stance_s)
    return force


def crossing_delay(stance_s: float, peak_n: float, threshold_n: float) -> float:
    """Time after touchdown (and before takeoff) where the half sine passes threshold_n."""
    return stance_s / math.pi * math.asin(threshold_n / peak_n)


def walk(duration: float = 6.0, dt: float = 0.001, stride_s: float = 1.1, duty: float = 0.6,
         speed: float = 1.3, power_w: float = 250.0, first_td: float = 0.2, knee_gain: float = 1.0,
         knee_offset: float = 0.0, phase_shift_s: float = 0.0, peak_n: float = 1.2 * BODY_WEIGHT_N) -> Trace:
    """Left foot touches down at first_td + k stride_s (+ phase_shift_s), the right half a stride later."""
    t = np.arange(0.0, duration + dt / 2, dt)
    stance = duty * stride_s
    left_td = first_td + phase_shift_s + stride_s * np.arange(-1, duration / stride_s + 1)
    right_td = left_td + stride_s / 2
    phase_l = ((t - left_td[0]) % stride_s) / stride_s
    phase_r = ((t - right_td[0]) % stride_s) / stride_s
    def knee(phase: np.ndarray) -> np.ndarray:  # smooth and periodic in the cycle phase, rad
        return 3.0 - knee_gain * (0.3 * np.sin(2 * np.pi * phase) + 0.2 * np.cos(4 * np.pi * phase)) + knee_offset

    names = ["left.ground_force", "right.ground_force", "left.knee.angle", "right.knee.angle",
             "trunk.pitch", "body.com.x", "metabolic.energy"]
    values = np.column_stack([
        stance_force(t, left_td, stance, peak_n),
        stance_force(t, right_td, stance, peak_n),
        knee(phase_l),
        knee(phase_r),
        0.1 + 0.02 * np.sin(4 * np.pi * phase_l),
        speed * t,
        power_w * t,
    ])
    return Trace(time=t, names=names, values=values, source="synthetic walk")
