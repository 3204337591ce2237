"""How close a walk is to a human norm band: per joint and for the vertical ground force (issue 13).

Joint angles (clinical convention, deg) of the mean cycle of the model against the norm's band (lower, mean,
upper) at 101 points of the cycle (heel strike to heel strike):

| key | definition |
|---|---|
| `r` | Pearson correlation of the model's mean curve with the norm's mean curve |
| `rmse_deg` | root mean square of (model - norm mean) over the cycle |
| `rom_ratio` | range of motion (max - min) of the model's mean curve / the norm mean's |
| `mean_offset_deg` | mean of (model - norm mean): a constant shift of the curve |
| `in_band` | fraction of the 101 points where the model's curve lies inside [lower, upper] |

Vertical ground force in body weights (`grf_score`):

| key | definition |
|---|---|
| `first_peak_bw`, `first_peak_pct` | largest value of the mean cycle in the first half of stance, and where (% cycle) |
| `trough_bw` | smallest value of the mean cycle between the two peaks (mid-stance unloading) |
| `second_peak_bw`, `second_peak_pct` | largest value of the mean cycle in the second half of stance |
| `impact_bw` | the largest 1 kHz sample of either foot in the steady window (a transient the mean smooths) |
| `stance_pct` | stance time / stride time, mean over the cycles, in % of the cycle |

The norm's own ground-force figures (`grf_score_of_curve` of its mean curve) stand beside the model's.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from .norms import JOINTS, NORM_LABELS, NormBand, correlation, norm_band

STANCE_LOAD_BW = 0.02  # a cycle point with the mean force above this counts as stance (norm curve only)


@dataclass(frozen=True)
class JointScore:
    r: float
    rmse_deg: float
    rom_ratio: float
    mean_offset_deg: float
    in_band: float


def joint_score(model: np.ndarray, band: NormBand) -> JointScore:
    """Score the model's mean cycle (101 points, deg) against a norm band."""
    model = np.asarray(model, float)
    if model.shape != band.mean.shape or not np.all(np.isfinite(model)):
        nan = math.nan
        return JointScore(nan, nan, nan, nan, nan)
    diff = model - band.mean
    rom_norm = float(np.ptp(band.mean))
    return JointScore(
        r=correlation(model, band.mean),
        rmse_deg=float(np.sqrt(np.mean(diff**2))),
        rom_ratio=float(np.ptp(model)) / rom_norm if rom_norm > 0 else math.nan,
        mean_offset_deg=float(np.mean(diff)),
        in_band=float(np.mean((model >= band.lower) & (model <= band.upper))),
    )


@dataclass(frozen=True)
class GrfScore:
    first_peak_bw: float
    first_peak_pct: float
    trough_bw: float
    second_peak_bw: float
    second_peak_pct: float
    impact_bw: float
    stance_pct: float


def grf_score_of_curve(curve_bw: np.ndarray, stance_pct: float, impact_bw: float = math.nan) -> GrfScore:
    """Both humps and the trough of a mean vertical-force cycle (101 points, BW) with stance ending at
    `stance_pct` (% cycle)."""
    curve = np.asarray(curve_bw, float)
    nan = math.nan
    if curve.size != 101 or not np.all(np.isfinite(curve)) or not (0 < stance_pct <= 100):
        return GrfScore(nan, nan, nan, nan, nan, impact_bw, stance_pct)
    end = int(round(stance_pct))
    mid = max(1, end // 2)
    first = int(np.argmax(curve[:mid + 1]))
    second = mid + int(np.argmax(curve[mid:end + 1]))
    trough = float(np.min(curve[first:second + 1]))
    return GrfScore(float(curve[first]), float(first), trough, float(curve[second]), float(second),
                    impact_bw, stance_pct)


def norm_stance_pct(curve_bw: np.ndarray) -> float:
    """Where the norm's mean force falls to (about) zero after loading: its stance end in % of the cycle."""
    loaded = np.asarray(curve_bw) > STANCE_LOAD_BW
    start = int(np.argmax(loaded))
    unloaded = np.nonzero(~loaded[start:])[0]
    return float(start + unloaded[0]) if unloaded.size else 100.0


def score_walk(joint_means: dict[str, np.ndarray], grf_mean_bw: np.ndarray | None, stance_pct: float,
               impact_bw: float, norm: str) -> dict[str, Any]:
    """The `human_norm` block of summary.json: per-joint scores, ground-force figures, the norm's own."""
    out: dict[str, Any] = {"norm": norm, "label": NORM_LABELS[norm]}
    for joint in JOINTS:
        out[joint] = asdict(joint_score(joint_means.get(joint, np.full(101, math.nan)), norm_band(joint, norm)))
    if grf_mean_bw is not None:
        out["grf"] = asdict(grf_score_of_curve(grf_mean_bw, stance_pct, impact_bw))
    try:
        band = norm_band("grf", norm)
    except KeyError:
        out["grf_norm"] = None
    else:
        out["grf_norm"] = asdict(grf_score_of_curve(band.mean, norm_stance_pct(band.mean)))
    return out
