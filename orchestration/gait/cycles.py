"""Cycle-normalised views of a recorded walk: per side, per channel, mean and SD over steady strides."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..runs.trace_io import Trace
from .events import GaitEvents, detect_events, normalise_cycles
from .metrics import steady_window
from .norms import correlation, geyer_to_clinical_deg, joint_angle_band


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


def joint_angle_correlation(trace: Trace) -> dict[str, float]:
    """Correlation of the mean left-leg hip, knee and ankle cycle with the human norm (paper section 2.3)."""
    view = CycleView.of(trace, "left")
    result = {}
    for joint in ("hip", "knee", "ankle"):
        cycles = view.normalised(trace, f"left.{joint}.angle")
        if len(cycles) == 0:
            result[joint] = math.nan
            continue
        model = geyer_to_clinical_deg(joint, cycles.mean(axis=0))
        result[joint] = correlation(model, joint_angle_band(joint).mean)
    return result
