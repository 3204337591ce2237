"""Is the GH2010 gait's high hip and knee angle correlation with human data a data-set or method difference?

    .venv/bin/python studies/repro_angle_correlation/angle_correlation.py     # writes the CSVs here

The seed paper (Dzeladini et al. 2014, section 2.3) reports r = 0.6 / 0.7 / 0.9 (hip / knee / ankle) for the
Geyer & Herr 2010 gains in its port, against Winter (2009); this project gets 0.955 / 0.991 / 0.825 against the
adults of Bovi 2011 (docs/reproduction.md, rows fig5.*_angle_r). Winter's tables are not shipped, so the study
asks how much the correlation can move with the choices the paper does not give:

* the human norm: every one shipped (orchestration/gait/norms.py: Bovi 2011 adults; Schwartz 2008 children at
  each of its 5 speed classes), and how well those norms correlate with each other;
* the leg (left, right) and the event that starts the model's cycle (own touchdown, as the human data; own
  take-off; the other leg's touchdown), and a phase shift of the model's cycle against the human one;
* the angle convention: the model's hip is the thigh against the trunk; the thigh against the vertical is the
  alternative (hip flexion minus trunk lean); a constant offset or scale cannot change Pearson's r;
* the resampling: 101 points (here) or 1000 points by cubic spline (the paper's Figure 5 caption);
* the gait: GH2010 as shipped (1.41 m/s), GH2010 with libnmm's signed trunk-balance term (the slow mode,
  1.16 m/s, docs/walking.md) and the optimized solutions params/fbl_paper/sol01.toml, sol02.toml.

Writes correlations.csv (gait, norm, side, start, hip_def, points, shift_pct, r_hip, r_knee, r_ankle) and
phase_shift.csv (gait, shift_pct, r per joint against the default norm), and prints the main table.
"""

from __future__ import annotations

import argparse
import csv
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from scipy.interpolate import CubicSpline

from reflexwalk.gait.events import detect_events, normalise_cycles
from reflexwalk.gait.metrics import steady_window
from reflexwalk.gait.norms import JOINTS, NormBand, correlation, geyer_to_clinical_deg, norm_band
from reflexwalk.gait.norms import _sagittal_band as schwartz_band
from reflexwalk.runs.trace_io import Trace
from reflexwalk.scenario import load_with_options
from reflexwalk.simulation import simulate

HERE = Path(__file__).resolve().parent
SPEEDS = ("VerySlow", "Slow", "Free", "Fast", "VeryFast")  # Schwartz 2008 speed classes
COLUMNS = {"hip": "HipAngles.X", "knee": "KneeAngles.X", "ankle": "AnkleAngles.X"}
GAITS: dict[str, tuple[str, dict[str, Any]]] = {
    "gh2010": ("gh2010", {}),
    "gh2010_signed_trunk": ("gh2010", {"choice.trunk_balance_rectified": False}),
    "sol01": ("fbl_paper/sol01", {}),
    "sol02": ("fbl_paper/sol02", {}),
}


def norms() -> dict[str, NormBand | dict[str, NormBand]]:
    """name -> {joint: band}: Bovi 2011 and every Schwartz 2008 speed class."""
    out: dict[str, Any] = {"bovi2011": {j: norm_band(j, "bovi2011") for j in JOINTS}}
    for speed in SPEEDS:
        out[f"schwartz2008_{speed}"] = {j: schwartz_band(COLUMNS[j], speed) for j in JOINTS}
    return out


def cycle_bounds(trace: Trace, side: str, start: str) -> np.ndarray:
    """(n, 2) cycle spans in the steady window, cut at `start`: own touchdown, own takeoff, other touchdown."""
    other = "right" if side == "left" else "left"
    leg = other if start == "other_touchdown" else side
    events = detect_events(trace.time, trace[f"{leg}.ground_force"])
    cuts = events.takeoff if start == "takeoff" else events.touchdown
    cuts = cuts[cuts >= steady_window(float(trace.time[-1]))]
    return np.column_stack((cuts[:-1], cuts[1:])) if len(cuts) > 1 else np.zeros((0, 2))


def model_curves(trace: Trace, side: str, start: str, hip_def: str) -> dict[str, np.ndarray]:
    """Mean clinical angle cycle (deg, 101 points) of each joint."""
    bounds = cycle_bounds(trace, side, start)
    out = {}
    for joint in JOINTS:
        angle = geyer_to_clinical_deg(joint, trace[f"{side}.{joint}.angle"])
        if joint == "hip" and hip_def == "thigh_vs_vertical":
            angle = angle - np.degrees(trace["trunk.pitch"])  # forward lean positive: thigh flexion from vertical
        out[joint] = normalise_cycles(trace.time, angle, bounds, 101).mean(axis=0)
    return out


def shifted(curve: np.ndarray, pct: int) -> np.ndarray:
    """The cycle (101 points, 0..100 %) started pct % later (periodic)."""
    return np.concatenate((np.roll(curve[:-1], -pct), [np.roll(curve[:-1], -pct)[0]]))


def resampled(curve: np.ndarray, points: int) -> np.ndarray:
    if points == 101:
        return curve
    x = np.linspace(0.0, 1.0, 101)
    return CubicSpline(x, curve)(np.linspace(0.0, 1.0, points))


def r_row(model: dict[str, np.ndarray], norm: dict[str, NormBand], points: int = 101,
          shift: int = 0) -> dict[str, float]:
    return {f"r_{j}": correlation(resampled(shifted(model[j], shift), points), resampled(norm[j].mean, points))
            for j in JOINTS}


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=30.0, help="walk length in s (default 30, as reproduce)")
    parser.add_argument("--out", type=Path, default=HERE)
    args = parser.parse_args(argv)
    all_norms = norms()
    rows: list[dict[str, Any]] = []
    shifts: list[dict[str, Any]] = []
    # the human norms against each other (the spread between data sets)
    for name, norm in all_norms.items():
        rows.append({"gait": "human: bovi2011 (as the model)", "norm": name, "side": "-", "start": "touchdown",
                     "hip_def": "-", "points": 101, "shift_pct": 0,
                     **r_row({j: all_norms["bovi2011"][j].mean for j in JOINTS}, norm)})
    for gait, (params, overrides) in GAITS.items():
        result = simulate(load_with_options("walk_flat", duration_s=args.duration, params=params),
                          overrides=overrides)
        s = result.summary
        print(f"{gait}: fell {s['fell']}, {s['steady_speed_m_s']:.3f} m/s", flush=True)
        if s["fell"]:
            continue
        trace = result.trace
        base = dict(gait=gait, speed_m_s=round(float(s["steady_speed_m_s"]), 3))
        for side in ("left", "right"):
            for start in ("touchdown", "takeoff", "other_touchdown"):
                for hip_def in ("thigh_vs_trunk", "thigh_vs_vertical"):
                    model = model_curves(trace, side, start, hip_def)
                    for name, norm in all_norms.items():
                        if (start, hip_def) != ("touchdown", "thigh_vs_trunk") and name != "bovi2011":
                            continue  # the method variants against the default norm only
                        rows.append({**base, "norm": name, "side": side, "start": start, "hip_def": hip_def,
                                     "points": 101, "shift_pct": 0, **r_row(model, norm)})
        model = model_curves(trace, "left", "touchdown", "thigh_vs_trunk")
        rows.append({**base, "norm": "bovi2011", "side": "left", "start": "touchdown", "hip_def": "thigh_vs_trunk",
                     "points": 1000, "shift_pct": 0, **r_row(model, all_norms["bovi2011"], 1000)})
        for pct in range(-25, 26):
            shifts.append({**base, "shift_pct": pct, **r_row(model, all_norms["bovi2011"], shift=pct)})
    for name, table in (("correlations.csv", rows), ("phase_shift.csv", shifts)):
        fields = list(dict.fromkeys(k for r in table for k in r))
        with open(args.out / name, "w", newline="", encoding="utf-8") as fh:
            writer = csv.DictWriter(fh, fieldnames=fields)
            writer.writeheader()
            for r in table:
                writer.writerow({k: f"{v:.4f}" if isinstance(v, float) and math.isfinite(v) else v
                                 for k, v in r.items()})
    for r in rows:
        if r["start"] == "touchdown" and r["points"] == 101 and r.get("side") in ("left", "-"):
            print(f"{r['gait']:32s} {r['norm']:24s} {r['hip_def']:18s} "
                  + " ".join(f"{r[f'r_{j}']:.3f}" for j in JOINTS))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
