"""Human-likeness measures of a walk for the optimizer (issue 13), in the spirit of SCONE's gait measures
(a ground-force penalty above a threshold, joint angles against norm bands, trunk stability, knee
overextension); the definitions and code here are this project's own.

All are computed over the steady window (`reflexwalk.gait.metrics.steady_window`) from a 1 kHz trace:

| key | definition | unit |
|---|---|---|
| `grf_excess_bw` | mean over the stances of both feet of max(0, stance peak F_y / (m g) - GRF_LIMIT_BW) | BW |
| `peak_grf_bw` | the largest vertical-force sample of either foot | BW |
| `band_deviation_deg` | per joint: mean distance of the left mean cycle outside the band (101 points) | deg |
| `r` | per joint: the Pearson correlation with the norm's mean curve | - |
| `hip_rom_ratio` | hip range of motion / the norm's | - |
| `stance_pct` | stance / stride time of the left cycles | % |
| `trunk_pitch_sd_deg` | standard deviation of the trunk pitch | deg |

The optimizer's human stage (`reflexwalk.optimize.fitness.human_cost`) weighs them into one number.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..runs.trace_io import Trace
from .cycles import CycleView, stance_percent
from .events import detect_events
from .metrics import BODY_WEIGHT_N, steady_window
from .norm_score import joint_score
from .norms import DEFAULT_NORM, JOINTS, geyer_to_clinical_deg, norm_band

GRF_LIMIT_BW = 1.5  # issue 13 target: no vertical ground force above 1.5 body weights in steady walking
# The channels these measures need (the optimizer's evaluator records only these).
CHANNELS = ["left.ground_force", "right.ground_force", "left.hip.angle", "left.knee.angle", "left.ankle.angle",
            "trunk.pitch"]


def band_deviation(model: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> float:
    """Mean distance of a curve outside [lower, upper] (0 where inside)."""
    outside = np.maximum(lower - model, 0.0) + np.maximum(model - upper, 0.0)
    return float(np.mean(outside))


def human_measures(trace: Trace, norm: str = DEFAULT_NORM) -> dict[str, Any]:
    t_end = float(trace.time[-1])
    t0 = steady_window(t_end)
    inside = trace.time >= t0
    nan = math.nan
    out: dict[str, Any] = {"norm": norm}
    if np.count_nonzero(inside) < 2:
        return out | {"grf_excess_bw": nan, "peak_grf_bw": nan, "band_deviation_deg": {}, "r": {},
                      "hip_rom_ratio": nan, "stance_pct": nan, "trunk_pitch_sd_deg": nan}
    forces = [trace[f"{s}.ground_force"][inside] / BODY_WEIGHT_N for s in ("left", "right")]
    out["peak_grf_bw"] = float(max(np.max(f) for f in forces))
    excess = []
    for side in ("left", "right"):
        force = trace[f"{side}.ground_force"] / BODY_WEIGHT_N
        for td, off in detect_events(trace.time, trace[f"{side}.ground_force"]).stance_phases():
            if td >= t0:
                stance = (trace.time >= td) & (trace.time <= off)
                excess.append(max(float(np.max(force[stance])) - GRF_LIMIT_BW, 0.0))
    out["grf_excess_bw"] = float(np.mean(excess)) if excess else nan
    view = CycleView.of(trace, "left", t0)
    deviation, r = {}, {}
    hip_rom = nan
    for joint in JOINTS:
        band = norm_band(joint, norm)
        cycles = view.normalised(trace, f"left.{joint}.angle")
        if len(cycles) == 0:
            deviation[joint], r[joint] = nan, nan
            continue
        model = geyer_to_clinical_deg(joint, cycles.mean(axis=0))
        deviation[joint] = band_deviation(model, band.lower, band.upper)
        score = joint_score(model, band)
        r[joint] = score.r
        if joint == "hip":
            hip_rom = score.rom_ratio
    out["band_deviation_deg"] = deviation
    out["r"] = r
    out["hip_rom_ratio"] = hip_rom
    out["stance_pct"] = stance_percent(view)
    out["trunk_pitch_sd_deg"] = float(np.degrees(np.std(trace["trunk.pitch"][inside])))
    return out
