"""Left/right gait symmetry of one walk, so that a limp shows in every summary (issue 17).

Three measures, all over the steady window (`metrics.steady_window`):

- **Left/right cycle correlation** per joint: the Pearson r of the left leg's mean hip, knee and ankle cycle
  (touchdown to touchdown of the left foot, 0..100 %) with the right leg's (its own touchdowns). A symmetric
  gait gives r close to 1; issue 17 asks >= 0.95 per joint for a gait that "stays the FBL's".
- **Step-time and step-length symmetry index** (Robinson et al. 1987, J Manipulative Physiol Ther 10:172):
  SI = 200 |X_L - X_R| / (X_L + X_R) %, 0 for a symmetric gait. A left step ends at a left touchdown and starts
  at the right touchdown before it. Its length is the CoM advance over that step: the model records no foot
  position, and on a periodic gait the CoM advance per step equals the step length on average.
- **Stance fraction per leg** (stance time / stride time): a limp lengthens one leg's stance.

Every function is pure; a walk with too few steps gives NaN, never an exception.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..runs.trace_io import Trace
from .events import GaitEvents, detect_events, normalise_cycles
from .metrics import steady_window
from .norms import correlation

JOINTS = ("hip", "knee", "ankle")
SIDES = ("left", "right")
#: Issue 17's acceptance for "the FBL's gait": left/right cycle correlation per joint at least this.
SYMMETRIC_CORRELATION = 0.95


def symmetry_index(left: float, right: float) -> float:
    """Robinson's SI in % (0 = symmetric); NaN when undefined."""
    total = left + right
    if not (math.isfinite(left) and math.isfinite(right)) or total <= 0:
        return math.nan
    return 200.0 * abs(left - right) / total


def steps(time: np.ndarray, com_x: np.ndarray, touchdowns: dict[str, Sequence[float]],
          t_from: float) -> dict[str, dict[str, float]]:
    """Mean step time [s] and step length [m] per side: a `side` step ends at that side's touchdown and starts at
    the other side's latest touchdown before it (steps starting before `t_from` are left out)."""
    out: dict[str, dict[str, float]] = {}
    for side, other in (("left", "right"), ("right", "left")):
        own = np.asarray(touchdowns[side], dtype=float)
        opp = np.asarray(touchdowns[other], dtype=float)
        times, lengths = [], []
        for end in own:
            before = opp[opp < end]
            if not len(before) or before[-1] < t_from:
                continue
            start = float(before[-1])
            if len(own[(own > start) & (own < end)]):
                continue  # two touchdowns of the same foot in a row: not one step
            times.append(end - start)
            x0, x1 = np.interp([start, end], time, com_x)
            lengths.append(float(x1 - x0))
        out[side] = {"step_time_s": float(np.mean(times)) if times else math.nan,
                     "step_length_m": float(np.mean(lengths)) if lengths else math.nan, "n_steps": len(times)}
    return out


def stance_fraction(events: GaitEvents, t_from: float) -> float:
    """Mean stance time / stride time over the clean strides (one take-off between touchdowns) after t_from."""
    td = events.touchdown[events.touchdown >= t_from]
    fractions = []
    for start, end in zip(td[:-1], td[1:], strict=True):
        offs = events.takeoff[(events.takeoff > start) & (events.takeoff < end)]
        if len(offs) == 1:
            fractions.append((offs[0] - start) / (end - start))
    return float(np.mean(fractions)) if fractions else math.nan


def mean_cycles(trace: Trace, t_from: float | None = None) -> dict[str, dict[str, np.ndarray]]:
    """Per side and joint the mean angle cycle (101 samples, 0..100 % of that side's stride), in rad."""
    t0 = steady_window(float(trace.time[-1])) if t_from is None else t_from
    out: dict[str, dict[str, np.ndarray]] = {}
    for side in SIDES:
        events = detect_events(trace.time, trace[f"{side}.ground_force"])
        td = events.touchdown[events.touchdown >= t0]
        bounds = np.column_stack((td[:-1], td[1:])) if len(td) > 1 else np.zeros((0, 2))
        out[side] = {}
        for joint in JOINTS:
            cycles = normalise_cycles(trace.time, trace[f"{side}.{joint}.angle"], bounds, 101) if len(bounds) \
                else np.zeros((0, 101))
            out[side][joint] = cycles.mean(axis=0) if len(cycles) else np.full(101, math.nan)
    return out


def left_right_correlation(cycles: dict[str, dict[str, np.ndarray]]) -> dict[str, float]:
    """Per joint r(left mean cycle, right mean cycle); NaN when a side has no cycle."""
    out = {}
    for joint in JOINTS:
        a, b = cycles["left"][joint], cycles["right"][joint]
        out[joint] = correlation(a, b) if np.all(np.isfinite(a)) and np.all(np.isfinite(b)) else math.nan
    return out


def gait_symmetry(trace: Trace, t_from: float | None = None) -> dict[str, Any]:
    """The `gait_symmetry` entry of summary.json (see the module docstring and docs/outputs.md); {} when the trace
    lacks the ground forces, the CoM or the joint angles (a scenario that records only some channels)."""
    needed = ["body.com.x"] + [f"{s}.ground_force" for s in SIDES] + [f"{s}.{j}.angle" for s in SIDES for j in JOINTS]
    if not all(trace.has(name) for name in needed) or len(trace.time) < 2:
        return {}
    t0 = steady_window(float(trace.time[-1])) if t_from is None else t_from
    events = {side: detect_events(trace.time, trace[f"{side}.ground_force"]) for side in SIDES}
    step = steps(trace.time, trace["body.com.x"], {s: events[s].touchdown for s in SIDES}, t0)
    corr = left_right_correlation(mean_cycles(trace, t0))
    stance = {side: stance_fraction(events[side], t0) for side in SIDES}
    finite = [v for v in corr.values() if math.isfinite(v)]
    return {
        "left_right_correlation": corr,
        "step_time_si_pct": symmetry_index(step["left"]["step_time_s"], step["right"]["step_time_s"]),
        "step_length_si_pct": symmetry_index(step["left"]["step_length_m"], step["right"]["step_length_m"]),
        "step_time_s": {s: step[s]["step_time_s"] for s in SIDES},
        "step_length_m": {s: step[s]["step_length_m"] for s in SIDES},
        "stance_fraction": stance,
        "symmetric": bool(len(finite) == len(JOINTS) and min(finite) >= SYMMETRIC_CORRELATION),
    }


def describe(sym: dict[str, Any]) -> str:
    """One line for the console summary and the report's headline: the correlations and indices of a
    `gait_symmetry` entry and "(ASYMMETRIC)" when it is not symmetric; "n/a" when the walk has no cycles to
    compare (a fall before the steady window), where "asymmetric" would say something the walk cannot show."""
    corr = {j: math.nan if v is None else float(v) for j, v in sym["left_right_correlation"].items()}  # JSON null
    if not any(math.isfinite(v) for v in corr.values()):
        return "n/a (no complete left and right cycles in the steady window)"
    text = ", ".join(f"{j} {v:.2f}" for j, v in corr.items())
    si = {k: math.nan if sym[k] is None else float(sym[k]) for k in ("step_time_si_pct", "step_length_si_pct")}
    return (f"r {text}; step time SI {si['step_time_si_pct']:.1f} %, step length SI "
            f"{si['step_length_si_pct']:.1f} %{'' if sym['symmetric'] else ' (ASYMMETRIC)'}")
