"""CPG shapes from a recorded FBL walk (paper section 2.5.2.1, eq. 13) and the constant model (2.5.1).

Each interneuron signal `<leg>.interneuron.<name>` is split into cycles at its synchronisation event
(touchdown, or take-off for swing pathways) read from `<leg>.limb_state`, each cycle is resampled on a
normalised time grid, the cycles of both legs are averaged (the shapes are shared by both legs: the
FBL gait is symmetric), and the mean cycle at theta = k / K gives the K knots of the FMU's periodic
cubic spline. omega is the measured gait frequency (1 / mean touchdown-to-touchdown time); the cst
value is the mean of the signal over the samples where its gate is open.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from .pathways import KNOTS, LEGS, PATHWAYS, CpgPathway, SyncEvent, shape_key

SAMPLES_PER_KNOT = 5  # resampling grid of a cycle: K * 5 points on [0, 1)
MIN_CYCLES = 3


class ExtractionError(ValueError):
    """The trace cannot give a CPG pattern (missing channel, too few cycles)."""


@dataclass(frozen=True)
class PathwayPattern:
    name: str
    knots: np.ndarray  # g(k / K), k = 0..K-1
    mean: float  # cst value: mean over the active phase
    n_cycles: int


@dataclass(frozen=True)
class Patterns:
    frequency_hz: float  # omega: measured gait frequency
    pathways: dict[str, PathwayPattern]
    n_cycles: int


def event_indices(limb_state: np.ndarray, event: SyncEvent) -> np.ndarray:
    """Sample indices where the leg touches down (SW -> loaded) or takes off (loaded -> SW)."""
    swing = np.asarray(limb_state) == 0
    if event == "touchdown":
        return np.flatnonzero(swing[:-1] & ~swing[1:]) + 1
    return np.flatnonzero(~swing[:-1] & swing[1:]) + 1


def cycles_on_grid(time: np.ndarray, signal: np.ndarray, starts: np.ndarray, n_points: int) -> np.ndarray:
    """Every complete cycle between consecutive starts, resampled at theta = j / n_points (rows = cycles)."""
    theta = np.arange(n_points) / n_points
    rows = []
    for a, b in zip(starts[:-1], starts[1:], strict=True):
        t0, t1 = time[a], time[b]
        rows.append(np.interp(t0 + theta * (t1 - t0), time[a:b + 1], signal[a:b + 1]))
    return np.array(rows).reshape(-1, n_points)


def periodic_spline(knots: np.ndarray) -> CubicSpline:
    """The FMU's shape function g: the periodic cubic spline through (k / K, knots[k])."""
    knots = np.asarray(knots, dtype=float)
    k = len(knots)
    return CubicSpline(np.arange(k + 1) / k, np.append(knots, knots[0]), bc_type="periodic")


def _active(pathway: CpgPathway, limb_state: np.ndarray) -> np.ndarray:
    if pathway.gate == "stance":
        return limb_state != 0
    if pathway.gate == "swing":
        return limb_state == 0
    if pathway.gate == "stance_end":
        return limb_state == 2
    return np.ones(len(limb_state), dtype=bool)


def extract_patterns(
    time: np.ndarray,
    channels: Mapping[str, np.ndarray],
    *,
    t_from: float = 5.0,
    pathways: Sequence[CpgPathway] = PATHWAYS,
    knots: int = KNOTS,
) -> Patterns:
    """Patterns of `pathways` from a trace given as `time` and `{channel name: samples}`.

    Uses the channels `<leg>.limb_state` and `<leg>.interneuron.<name>` of both legs, samples at and after
    `t_from` (the start-up transient is skipped)."""
    time = np.asarray(time, dtype=float)
    keep = time >= t_from
    t = time[keep]
    n_points = knots * SAMPLES_PER_KNOT

    def channel(name: str) -> np.ndarray:
        if name not in channels:
            raise ExtractionError(f"the trace has no channel {name!r} (record it: [record] channels)")
        return np.asarray(channels[name], dtype=float)[keep]

    states = {leg: channel(f"{leg}.limb_state") for leg in LEGS}
    durations = []
    for leg in LEGS:
        td = event_indices(states[leg], "touchdown")
        durations.extend(np.diff(t[td]))
    if len(durations) < MIN_CYCLES:
        raise ExtractionError(f"only {len(durations)} complete gait cycles after t = {t_from} s; "
                              f"at least {MIN_CYCLES} are needed (did the walk fall?)")
    frequency = 1.0 / float(np.mean(durations))

    out: dict[str, PathwayPattern] = {}
    for p in pathways:
        rows = []
        active_values = []
        for leg in LEGS:
            signal = channel(f"{leg}.interneuron.{p.name}")
            rows.append(cycles_on_grid(t, signal, event_indices(states[leg], p.sync), n_points))
            active_values.append(signal[_active(p, states[leg])])
        cycles = np.vstack(rows)
        if len(cycles) < MIN_CYCLES:
            raise ExtractionError(f"{p.name}: only {len(cycles)} complete cycles at its {p.sync} events")
        mean_cycle = cycles.mean(axis=0)  # eq. 13
        active = np.concatenate(active_values)
        out[p.name] = PathwayPattern(
            name=p.name,
            knots=mean_cycle[::SAMPLES_PER_KNOT].copy(),
            mean=float(active.mean()) if active.size else 0.0,
            n_cycles=len(cycles),
        )
    return Patterns(frequency_hz=frequency, pathways=out, n_cycles=len(durations))


def pattern_parameters(patterns: Patterns) -> dict[str, float]:
    """FMU parameters that carry the patterns: shapes, cst values and the nominal omega."""
    values: dict[str, float] = {"supraspinal.frequency_start": round(patterns.frequency_hz, 6)}
    for name, pat in patterns.pathways.items():
        values[f"cpg.{name}.mean"] = float(pat.mean)
        for k, v in enumerate(pat.knots):
            values[shape_key(name, k)] = float(v)
    return values
