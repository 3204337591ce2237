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
from reflexwalk.mechanics.kinematics import BodyLayout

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

Point = tuple[int, tuple[float, float]]  # (body index in SEGMENTS order, local offset from its centre of mass)


@dataclass(frozen=True)
class BodyPoints:
    """Every point the walker draws, as (body, local position): computed once, shared by all frames.

    A world position is `pose.xy + rotate(pose.angle, local)`, so a frame needs only the 7 poses
    (`world_points`; view.html does the same in the browser).
    """

    segments: tuple[tuple[Point, Point], ...]  # SEGMENTS order: [proximal/top, distal] (foot: heel, ball)
    muscles: dict[str, tuple[Point, Point]]  # "left.GLU" -> (origin, insertion)
    force_origin: dict[str, Point]  # side -> the middle of the heel and ball contact points


def body_points(params: BodyParameters | None = None) -> BodyPoints:
    """The local points of the simulated body (`stick_figure`'s layout) and of the schematic muscle lines."""
    layout = BodyLayout.from_parameters(params or BodyParameters())
    segments = []
    for b, seg in enumerate(SEGMENTS):
        if seg.endswith("foot"):
            ends = (layout.heel, layout.ball)
        else:
            ends = (layout.proximal[b], layout.distal[b])
        segments.append(((b, _pair(ends[0])), (b, _pair(ends[1]))))
    muscles: dict[str, tuple[Point, Point]] = {}
    for side in SIDES:
        for muscle in MUSCLES:
            ends = []
            for segment, offset in MUSCLE_PATHS[muscle]:
                b = SEGMENTS.index(segment if segment == "HAT" else f"{side}_{segment}")
                # offsets are from the proximal joint (HAT: the hip, its distal end; foot: the heel)
                base = layout.heel if segment == "foot" else layout.distal[b] if b == 0 else layout.proximal[b]
                ends.append((b, _pair(base + np.asarray(offset))))
            muscles[f"{side}.{muscle}"] = (ends[0], ends[1])
    force_origin = {side: (SEGMENTS.index(f"{side}_foot"), _pair(0.5 * (layout.heel + layout.ball)))
                    for side in SIDES}
    return BodyPoints(tuple(segments), muscles, force_origin)


def _pair(v: np.ndarray) -> tuple[float, float]:
    return (float(v[0]), float(v[1]))


def world_points(poses: np.ndarray, point: Point) -> np.ndarray:
    """(n, 2) world positions of one body point over n poses (n, 7, 3)."""
    b, (lx, ly) = point
    c, s = np.cos(poses[:, b, 2]), np.sin(poses[:, b, 2])
    return np.column_stack((poses[:, b, 0] + c * lx - s * ly, poses[:, b, 1] + s * lx + c * ly))


@dataclass
class WalkerFrames:
    """Everything to draw at n chosen sample times."""

    time: np.ndarray  # (n,) s
    poses: np.ndarray  # (n, 7, 3): [frame, segment (SEGMENTS order), x|y|angle] (m, rad)
    segments: np.ndarray  # (n, 7, 2, 2): [frame, segment, end, xy]
    muscles: dict[str, np.ndarray]  # "left.GLU" -> (n, 2, 2) line end points
    activation: dict[str, np.ndarray]  # "left.GLU" -> (n,) in [0, 1] (zeros if not recorded)
    force_origin: dict[str, np.ndarray]  # side -> (n, 2)
    force: dict[str, np.ndarray]  # side -> (n, 2) N, (forward, up)
    hip: np.ndarray  # (n, 2) the camera target


REQUIRED = [f"pose.{seg}.{a}" for seg in SEGMENTS for a in ("x", "y", "angle")]


def missing_channels(trace: Trace) -> list[str]:
    """Channels the walker needs that the trace lacks."""
    return [c for c in REQUIRED if not trace.has(c)]


def walker_frames(trace: Trace, times: np.ndarray) -> WalkerFrames:
    """Interpolate the trace at `times` and build the geometry of every frame (vectorised over frames)."""
    missing = missing_channels(trace)
    if missing:
        raise KeyError(f"{trace.source}: the walker needs the pose channels; missing {', '.join(missing[:3])}"
                       + (" ..." if len(missing) > 3 else ""))
    times = np.asarray(times, dtype=float)
    points = body_points()

    def at(name: str) -> np.ndarray:
        return np.interp(times, trace.time, trace[name]) if trace.has(name) else np.zeros(len(times))

    poses = np.stack([np.column_stack([at(f"pose.{seg}.{a}") for a in ("x", "y", "angle")]) for seg in SEGMENTS],
                     axis=1)  # (n, 7, 3)
    segments = np.stack([np.stack([world_points(poses, p) for p in ends], axis=1) for ends in points.segments],
                        axis=1)
    muscles = {name: np.stack([world_points(poses, p) for p in ends], axis=1) for name, ends in points.muscles.items()}
    activation = {name: np.clip(at(f"{name}.activation"), 0.0, 1.0) for name in points.muscles}
    # the heel and ball contact points are points of the foot body, so the arrow starts from the foot pose
    force_origin = {side: world_points(poses, p) for side, p in points.force_origin.items()}
    force = {side: np.column_stack((at(f"{side}.ground_force_x"), at(f"{side}.ground_force"))) for side in SIDES}
    hip = segments[:, 0, 1]  # HAT distal end = hip
    return WalkerFrames(times, poses, segments, muscles, activation, force_origin, force, hip)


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
