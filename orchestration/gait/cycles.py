"""Cycle-normalised views of a recorded walk: per side, per channel, mean and SD over steady strides."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..runs.trace_io import Trace
from .events import GaitEvents, detect_events, normalise_cycles
from .metrics import BODY_WEIGHT_N, steady_window
from .norm_score import score_walk
from .norms import DEFAULT_NORM, JOINTS, correlation, geyer_to_clinical_deg, norm_band


@dataclass
class CycleView:
    """Strides of one side (touchdown to next touchdown) inside the steady window."""

    side: str
    events: GaitEvents
    bounds: np.ndarray  # (n_cycles, 2) start and end times

    @classmethod
    def of(cls, trace: Trace, side: str, t_from: float | None = None) -> CycleView:
        events = detect_events(trace.time, trace[f"{side}.ground_force"])
        t0 = steady_window(float(trace.time[-1])) if t_from is None else t_from
        td = events.touchdown[events.touchdown >= t0]
        bounds = np.column_stack((td[:-1], td[1:])) if len(td) > 1 else np.zeros((0, 2))
        return cls(side, events, bounds)

    @property
    def n(self) -> int:
        return len(self.bounds)

    def normalised(self, trace: Trace, channel: str) -> np.ndarray:
        """(n_cycles, 101) samples of `channel` over the normalised cycle (0..100 %)."""
        if self.n == 0:
            return np.zeros((0, 101))
        return normalise_cycles(trace.time, trace[channel], self.bounds, 101)


def joint_angle_correlation(trace: Trace, norm: str = DEFAULT_NORM) -> dict[str, float]:
    """Correlation of the mean left-leg hip, knee and ankle cycle with a human norm (paper section 2.3);
    the default norm is the adults' (`reflexwalk.gait.norms`)."""
    view = CycleView.of(trace, "left")
    result = {}
    for joint in JOINTS:
        channel = f"left.{joint}.angle"
        cycles = view.normalised(trace, channel) if trace.has(channel) else np.zeros((0, 101))
        if len(cycles) == 0:
            result[joint] = math.nan
            continue
        model = geyer_to_clinical_deg(joint, cycles.mean(axis=0))
        result[joint] = correlation(model, norm_band(joint, norm).mean)
    return result


def stance_percent(view: CycleView) -> float:
    """Mean stance time / stride time of the view's cycles, in % (NaN without a clean cycle)."""
    fractions = []
    for start, end in view.bounds:
        offs = view.events.takeoff[(view.events.takeoff > start) & (view.events.takeoff < end)]
        if len(offs) == 1:
            fractions.append((offs[0] - start) / (end - start))
    return 100.0 * float(np.mean(fractions)) if fractions else math.nan


def impact_bw(trace: Trace, t_from: float | None = None) -> float:
    """The largest vertical ground-force sample of either foot in the steady window, in body weights."""
    t0 = steady_window(float(trace.time[-1])) if t_from is None else t_from
    inside = trace.time >= t0
    if not np.any(inside):
        return math.nan
    return float(max(np.max(trace[f"{s}.ground_force"][inside]) for s in ("left", "right"))) / BODY_WEIGHT_N


def human_norm_scores(trace: Trace, norm: str = DEFAULT_NORM) -> dict[str, Any]:
    """The `human_norm` block of summary.json for the left leg's steady cycles (`reflexwalk.gait.norm_score`)."""
    view = CycleView.of(trace, "left")
    joints = {}
    for joint in JOINTS:
        channel = f"left.{joint}.angle"
        cycles = view.normalised(trace, channel) if trace.has(channel) else np.zeros((0, 101))
        joints[joint] = (geyer_to_clinical_deg(joint, cycles.mean(axis=0)) if len(cycles)
                         else np.full(101, math.nan))
    grf = view.normalised(trace, "left.ground_force")
    grf_mean = grf.mean(axis=0) / BODY_WEIGHT_N if len(grf) else None
    out = score_walk(joints, grf_mean, stance_percent(view), impact_bw(trace), norm)
    out["n_cycles"] = view.n
    return out
