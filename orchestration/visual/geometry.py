"""What the animation and the HTML view draw, computed once from a trace: segments, muscle lines, ground forces.

Segment end points come from the recorded poses (`pose.<segment>.x|y|angle`, docs/outputs.md) through the
body's own layout (`reflexwalk.mechanics.kinematics.stick_figure`), so the proportions are the simulated ones.

Muscle lines are **schematic**: the Geyer & Herr 2010 muscles act through constant or angle-dependent moment
arms, not through a path geometry, so there is no attachment point in the model. Each line joins a point on
its origin segment to one on its insertion segment (table `MUSCLE_PATHS`, offsets in the segment's local frame:
x forward and y from the distal to the proximal joint for HAT, thigh and shank; x heel -> ball and y up for the
foot), only to show where the muscle is and how active it is.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from reflexwalk.mechanics import BodyParameters
from reflexwalk.mechanics.kinematics import BodyLayout, rotate, stick_figure

from ..runs.channels import MUSCLES, SEGMENTS, SIDES
from ..runs.trace_io import Trace

# muscle -> ((segment, local point), (segment, local point)); segment "thigh" etc. means the muscle's side.
# Local points are offsets (m) from the segment's proximal joint (HAT: from the hip, which is its distal end).
MUSCLE_PATHS: dict[str, tuple[tuple[str, tuple[float, float]], tuple[str, tuple[float, float]]]] = {
    "GLU": (("HAT", (-0.07, 0.10)), ("thigh", (-0.04, -0.18))),
    "HF": (("HAT", (0.06, 0.12)), ("thigh", (0.04, -0.14))),
    "HAM": (("HAT", (-0.05, 0.03)), ("shank", (-0.035, -0.07))),
    "VAS": (("thigh", (0.045, -0.20)), ("shank", (0.03, -0.06))),
    "GAS": (("thigh", (-0.035, -0.44)), ("foot", (0.0, 0.0))),
    "SOL": (("shank", (-0.04, -0.20)), ("foot", (0.0, 0.0))),
    "TA": (("shank", (0.035, -0.15)), ("foot", (0.10, 0.02))),
}
FORCE_SCALE_M_PER_N = 0.5 / 785.0  # an arrow of 0.5 m is one body weight (80 kg * 9.81)


@dataclass
class WalkerFrames:
    """Everything to draw at n chosen sample times."""

    time: np.ndarray  # (n,) s
    segments: np.ndarray  # (n, 7, 2, 2): [frame, segment (SEGMENTS order), end, xy]
    muscles: dict[str, np.ndarray]  # "left.GLU" -> (n, 2, 2) line end points
    activation: dict[str, np.ndarray]  # "left.GLU" -> (n,) in [0, 1] (zeros if not recorded)
    force_origin: dict[str, np.ndarray]  # side -> (n, 2)
    force: dict[str, np.ndarray]  # side -> (n, 2) N, (forward, up)
    hip: np.ndarray  # (n, 2) the camera target


REQUIRED = [f"pose.{seg}.{a}" for seg in SEGMENTS for a in ("x", "y", "angle")]


def missing_channels(trace: Trace) -> list[str]:
    """Channels the walker needs that the trace lacks."""
    return [c for c in REQUIRED if not trace.has(c)]


def _point(pose: np.ndarray, layout: BodyLayout, body: int, offset: tuple[float, float]) -> np.ndarray:
    """(n, 2) world position of a point given relative to the body's proximal joint (HAT: the hip)."""
    base = layout.distal[body] if body == 0 else layout.proximal[body]
    if SEGMENTS[body].endswith("foot"):
        base = layout.heel  # foot offsets are from the heel
    local = base + np.asarray(offset)
    out = np.empty((len(pose), 2))
    for k in range(len(pose)):
        out[k] = pose[k, :2] + rotate(pose[k, 2], local)
    return out


def walker_frames(trace: Trace, times: np.ndarray) -> WalkerFrames:
    """Interpolate the trace at `times` and build the geometry of every frame."""
    missing = missing_channels(trace)
    if missing:
        raise KeyError(f"{trace.source}: the walker needs the pose channels; missing {', '.join(missing[:3])}"
                       + (" ..." if len(missing) > 3 else ""))
    times = np.asarray(times, dtype=float)
    layout = BodyLayout.from_parameters(BodyParameters())

    def at(name: str) -> np.ndarray:
        return np.interp(times, trace.time, trace[name]) if trace.has(name) else np.zeros(len(times))

    poses = np.stack([np.column_stack([at(f"pose.{seg}.{a}") for a in ("x", "y", "angle")]) for seg in SEGMENTS],
                     axis=1)  # (n, 7, 3)
    segments = np.stack([stick_figure(layout, poses[k]) for k in range(len(times))])
    muscles: dict[str, np.ndarray] = {}
    activation: dict[str, np.ndarray] = {}
    for side in SIDES:
        for muscle in MUSCLES:
            ends = []
            for segment, offset in MUSCLE_PATHS[muscle]:
                body = SEGMENTS.index(segment if segment == "HAT" else f"{side}_{segment}")
                ends.append(_point(poses[:, body], layout, body, offset))
            muscles[f"{side}.{muscle}"] = np.stack(ends, axis=1)
            activation[f"{side}.{muscle}"] = np.clip(at(f"{side}.{muscle}.activation"), 0.0, 1.0)
    force_origin, force = {}, {}
    for side in SIDES:
        heel = np.column_stack((at(f"{side}.heel.x"), at(f"{side}.heel.y")))
        ball = np.column_stack((at(f"{side}.ball.x"), at(f"{side}.ball.y")))
        if not trace.has(f"{side}.heel.x"):  # fall back on the foot line
            f = SEGMENTS.index(f"{side}_foot")
            heel, ball = segments[:, f, 0], segments[:, f, 1]
        force_origin[side] = 0.5 * (heel + ball)
        force[side] = np.column_stack((at(f"{side}.ground_force_x"), at(f"{side}.ground_force")))
    hip = segments[:, 0, 1]  # HAT distal end = hip
    return WalkerFrames(times, segments, muscles, activation, force_origin, force, hip)


def frame_times(trace: Trace, fps: float, speed: float, t_from: float | None = None,
                t_to: float | None = None) -> np.ndarray:
    """Sample times of an animation at `fps` frames per second of video played at `speed` x real time."""
    t0 = float(trace.time[0]) if t_from is None else max(float(trace.time[0]), t_from)
    t1 = float(trace.time[-1]) if t_to is None else min(float(trace.time[-1]), t_to)
    if t1 <= t0:
        raise ValueError(f"empty time window [{t0:g}, {t1:g}] s (the trace covers "
                         f"{trace.time[0]:g} to {trace.time[-1]:g} s)")
    step = speed / fps
    return np.arange(t0, t1 + 1e-9, step)
