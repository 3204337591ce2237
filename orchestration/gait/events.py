"""Gait events from the vertical ground force of one foot, and cycle normalisation.

API::

    events = detect_events(time, force)            # GaitEvents(touchdown=..., takeoff=...), times in s
    spans = cycles(events)                         # (n_cycles, 2): touchdown -> next touchdown
    curves = normalise_cycles(time, signal, spans) # (n_cycles, 101): 0 %, 1 %, ..., 100 % of each cycle

Detection (the idea of SCONE's GaitCycle: threshold the vertical load, merge bumps): a Schmitt trigger
on the force (N, up positive, heel + ball of one foot; docs/conventions.md): the foot becomes loaded when
the force reaches ``on_threshold_n`` and unloaded when it drops below ``off_threshold_n``. Event times
are interpolated linearly between the two samples around the threshold crossing. Then
1. an unloading shorter than ``min_swing_s`` (a foot bouncing on the ground) is merged into the stance,
2. a loading shorter than ``min_stance_s`` (a toe scuffing the ground in swing) is dropped.
A trace that starts in stance has no touchdown for that stance, one that ends in stance no takeoff.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# Defaults, in the units of the ground force (N) and of time (s). The force threshold is a few percent
# of body weight (m g = 784.8 N): high enough to ignore contact chatter, low enough that the event lies
# within a millisecond or two of first contact with the stiff ground model. Human stance lasts ~0.6 s
# and swing ~0.4 s at 1.3 m/s, so 0.1 s / 0.05 s separate real phases from bumps with margin.
ON_THRESHOLD_N = 20.0
OFF_THRESHOLD_N = 10.0
MIN_STANCE_S = 0.1
MIN_SWING_S = 0.05
CYCLE_POINTS = 101  # 0 % ... 100 % in steps of 1 %


@dataclass
class GaitEvents:
    touchdown: np.ndarray  # s, sorted
    takeoff: np.ndarray  # s, sorted

    def stance_phases(self) -> list[tuple[float, float]]:
        """(touchdown, takeoff) pairs of the complete stances."""
        pairs = []
        for td in self.touchdown:
            later = self.takeoff[self.takeoff > td]
            if later.size:
                pairs.append((float(td), float(later[0])))
        return pairs


def _crossing_time(time: np.ndarray, force: np.ndarray, i: int, level: float) -> float:
    """Time between samples i-1 and i where the force passes ``level`` (linear interpolation)."""
    f0, f1 = force[i - 1], force[i]
    if f1 == f0:
        return float(time[i])
    return float(time[i - 1] + (level - f0) / (f1 - f0) * (time[i] - time[i - 1]))


def detect_events(time: np.ndarray, vertical_force: np.ndarray, *, on_threshold_n: float = ON_THRESHOLD_N,
                  off_threshold_n: float = OFF_THRESHOLD_N, min_stance_s: float = MIN_STANCE_S,
                  min_swing_s: float = MIN_SWING_S) -> GaitEvents:
    """Touchdowns and takeoffs of one foot (see the module docstring for the rules)."""
    time = np.asarray(time, dtype=np.float64)
    force = np.asarray(vertical_force, dtype=np.float64)
    if time.shape != force.shape or time.ndim != 1:
        raise ValueError(f"time {time.shape} and vertical_force {force.shape} must be 1-D of equal length")
    if off_threshold_n > on_threshold_n:
        raise ValueError(f"off_threshold_n {off_threshold_n} is above on_threshold_n {on_threshold_n}; "
                         "expected off <= on (hysteresis)")
    if time.size == 0:
        return GaitEvents(np.empty(0), np.empty(0))
    # Schmitt trigger: the state changes at the first sample past the other threshold
    loaded = bool(force[0] >= on_threshold_n)
    touchdowns: list[float] = []
    takeoffs: list[float] = []
    i = 1
    n = force.size
    while i < n:
        if loaded:
            below = np.flatnonzero(force[i:] < off_threshold_n)
            if not below.size:
                break
            i += int(below[0])
            takeoffs.append(_crossing_time(time, force, i, off_threshold_n))
        else:
            above = np.flatnonzero(force[i:] >= on_threshold_n)
            if not above.size:
                break
            i += int(above[0])
            touchdowns.append(_crossing_time(time, force, i, on_threshold_n))
        loaded = not loaded
        i += 1
    # stances as (start, end) with None for "outside the trace"
    starts: list[float | None] = list(touchdowns)
    ends: list[float | None] = list(takeoffs)
    if force[0] >= on_threshold_n:
        starts.insert(0, None)
    if len(ends) < len(starts):
        ends.append(None)
    stances = list(zip(starts, ends, strict=True))
    # 1. merge stances separated by a short unloading
    merged: list[list[float | None]] = []
    for start, end in stances:
        if merged and merged[-1][1] is not None and start is not None and start - merged[-1][1] < min_swing_s:
            merged[-1][1] = end
        else:
            merged.append([start, end])
    # 2. drop short loadings (an open stance at the trace end counts only once it lasted min_stance_s)
    t_end = float(time[-1])
    kept = []
    for start, end in merged:
        if start is not None and (end if end is not None else t_end) - start < min_stance_s:
            continue
        kept.append((start, end))
    return GaitEvents(touchdown=np.array([s for s, _ in kept if s is not None], dtype=np.float64),
                      takeoff=np.array([e for _, e in kept if e is not None], dtype=np.float64))


def cycles(events: GaitEvents, *, require_takeoff: bool = True) -> np.ndarray:
    """(n_cycles, 2) start/end times, touchdown -> next touchdown of the same foot.

    With ``require_takeoff`` a cycle needs a takeoff between its touchdowns (a stance and a swing).
    """
    td = np.asarray(events.touchdown, dtype=np.float64)
    if td.size < 2:
        return np.empty((0, 2))
    spans = np.column_stack([td[:-1], td[1:]])
    if require_takeoff:
        to = np.asarray(events.takeoff, dtype=np.float64)
        has = np.array([bool(np.any((to > a) & (to < b))) for a, b in spans], dtype=bool)
        spans = spans[has]
    return spans


def normalise_cycles(time: np.ndarray, signal: np.ndarray, starts_ends: np.ndarray,
                     n_points: int = CYCLE_POINTS) -> np.ndarray:
    """Each cycle resampled at n_points equally spaced instants from start to end (linear in time)."""
    time = np.asarray(time, dtype=np.float64)
    signal = np.asarray(signal, dtype=np.float64)
    spans = np.asarray(starts_ends, dtype=np.float64).reshape(-1, 2)
    if n_points < 2:
        raise ValueError(f"n_points {n_points} is too small; expected at least 2")
    if spans.size and (spans[:, 0].min() < time[0] or spans[:, 1].max() > time[-1]):
        raise ValueError(f"cycles span {spans[:, 0].min()}..{spans[:, 1].max()} s, outside the signal's "
                         f"time {time[0]}..{time[-1]} s")
    if spans.size and np.any(spans[:, 1] <= spans[:, 0]):
        raise ValueError("every cycle must end after it starts")
    phase = np.linspace(0.0, 1.0, n_points)
    instants = spans[:, :1] + phase[None, :] * (spans[:, 1:] - spans[:, :1])
    return np.interp(instants.ravel(), time, signal).reshape(spans.shape[0], n_points)
