"""Gait metrics of one run: speed, strides, duty factor, gait-harmony ratios, energy, cost of transport.

Everything is computed from a few signals kept at every 1 ms step (`AnalysisSignals`), so a run without a
trace (the optimizer's) gets the same summary as a recorded one. Gait events come from the vertical ground
force of each foot (`reflexwalk.gait.events`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from reflexwalk.mechanics import GRAVITY, BodyParameters

from .events import GaitEvents, detect_events

BODY_MASS_KG = BodyParameters().total_mass  # 80 kg GH2010 body (model.md 1.1); CoT = E / (m d), paper 3.1.1
BODY_WEIGHT_N = BODY_MASS_KG * GRAVITY  # 784.8 N
STEADY_START_S = 5.0  # steady-state window starts here (issue 4), or at half time for runs < 10 s
GOLDEN_RATIO = (1.0 + math.sqrt(5.0)) / 2.0  # Iosa et al. 2013, paper section 3.1.2


@dataclass
class AnalysisSignals:
    """Signals sampled at every exchange step: time, centre of mass, vertical ground forces, knees, energy."""

    time: np.ndarray
    com_x: np.ndarray
    grf_left: np.ndarray
    grf_right: np.ndarray
    knee_left: np.ndarray
    knee_right: np.ndarray
    energy: np.ndarray

    @classmethod
    def allocate(cls, n: int) -> AnalysisSignals:
        return cls(*(np.zeros(n) for _ in range(7)))

    def store(self, i: int, t: float, sensors: Any, energy: float) -> None:
        self.time[i] = t
        self.com_x[i] = sensors.com_position[0]
        self.grf_left[i] = sensors.grf[0, 1]
        self.grf_right[i] = sensors.grf[1, 1]
        self.knee_left[i] = sensors.joint_angle[1]
        self.knee_right[i] = sensors.joint_angle[4]
        self.energy[i] = energy

    def upto(self, n: int) -> AnalysisSignals:
        """The first n + 1 samples (the run may have stopped early)."""
        return AnalysisSignals(*(a[: n + 1] for a in (self.time, self.com_x, self.grf_left, self.grf_right,
                                                        self.knee_left, self.knee_right, self.energy)))


def steady_window(t_end: float) -> float:
    """Start of the steady-state window: 5 s, or half the run for runs shorter than 10 s."""
    return STEADY_START_S if t_end >= 2 * STEADY_START_S else t_end / 2.0


@dataclass
class StrideStats:
    stride_length_m: float
    stride_time_s: float
    stance_time_s: float
    swing_time_s: float
    double_support_s: float
    n_strides: int


def stride_stats(sig: AnalysisSignals, events: tuple[GaitEvents, GaitEvents], t_from: float) -> StrideStats:
    """Mean stride quantities over complete strides (touchdown to touchdown) starting after `t_from`."""
    lengths, times, stances, swings, doubles = [], [], [], [], []
    loaded = (sig.grf_left > 0.0) & (sig.grf_right > 0.0)
    dt = np.diff(sig.time, append=sig.time[-1])
    for ev in events:
        td = ev.touchdown[ev.touchdown >= t_from]
        for start, end in zip(td[:-1], td[1:], strict=True):
            offs = ev.takeoff[(ev.takeoff > start) & (ev.takeoff < end)]
            if len(offs) != 1:
                continue  # not a clean stance + swing
            x0, x1 = np.interp([start, end], sig.time, sig.com_x)
            lengths.append(x1 - x0)
            times.append(end - start)
            stances.append(offs[0] - start)
            swings.append(end - offs[0])
            inside = (sig.time >= start) & (sig.time < end)
            doubles.append(float(np.sum(dt[inside & loaded])))
    if not times:
        nan = math.nan
        return StrideStats(nan, nan, nan, nan, nan, 0)
    return StrideStats(float(np.mean(lengths)), float(np.mean(times)), float(np.mean(stances)),
                       float(np.mean(swings)), float(np.mean(doubles)), len(times))


def _ratio(a: float, b: float) -> float:
    return a / b if b > 0 and math.isfinite(a) and math.isfinite(b) else math.nan


def summarise(sig: AnalysisSignals, *, stop_reason: str | None, fall_reason: str | None) -> dict[str, Any]:
    """The summary.json keys that do not need the trace (see docs/outputs.md for their definitions)."""
    t = sig.time
    t_end = float(t[-1])
    distance = float(sig.com_x[-1] - sig.com_x[0])
    t0 = steady_window(t_end)
    if t_end > t0:
        x0 = float(np.interp(t0, t, sig.com_x))
        steady = (float(sig.com_x[-1]) - x0) / (t_end - t0)
    else:
        steady = math.nan
    events = (detect_events(t, sig.grf_left), detect_events(t, sig.grf_right))
    strides = stride_stats(sig, events, t0)
    energy = float(sig.energy[-1] - sig.energy[0])
    overextension = float(np.sum(np.maximum(sig.knee_left - math.pi, 0.0)
                                 + np.maximum(sig.knee_right - math.pi, 0.0)) * (t[1] - t[0] if len(t) > 1 else 0))
    return {
        "duration_s": t_end,
        "fell": fall_reason is not None,
        "fall_time_s": t_end if fall_reason is not None else None,
        "fall_reason": fall_reason,
        "stop_reason": stop_reason,
        "distance_m": distance,
        "mean_speed_m_s": distance / t_end if t_end > 0 else math.nan,
        "steady_speed_m_s": steady,
        "steady_window_s": [t0, t_end],
        "stride_length_m": strides.stride_length_m,
        "stride_time_s": strides.stride_time_s,
        "n_strides": strides.n_strides,
        "cadence_steps_per_min": _ratio(120.0, strides.stride_time_s),
        "duty_factor": _ratio(strides.stance_time_s, strides.stride_time_s),
        "gr0": _ratio(strides.stride_time_s, strides.stance_time_s),
        "gr1": _ratio(strides.stance_time_s, strides.swing_time_s),
        "gr2": _ratio(strides.swing_time_s, strides.double_support_s),
        "golden_ratio": GOLDEN_RATIO,
        "metabolic_energy_j": energy,
        "cot_j_per_kg_m": energy / (BODY_MASS_KG * distance) if distance > 0.1 else math.nan,
        "knee_overextension_rad_s": overextension,
        "touchdowns": {"left": events[0].touchdown.tolist(), "right": events[1].touchdown.tolist()},
    }
