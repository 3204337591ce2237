"""Gait-cycle comparison of two walking traces.

A walk is a limit cycle: tiny numeric changes shift its phase, so comparing walks sample by sample
fails even when the gait is the same. Here both traces are cut at touchdowns (reflexwalk.gait.events),
every cycle is normalised to 0..100 %, and the comparison is between cycle-averaged curves and scalar
gait measures (docs/compare.md; Baker et al. 2009 for RMS differences of normalised cycles).

API::

    walk = analyse_walk(trace)                     # events, cycles, scalar metrics (Walk)
    result = compare_walks(base_trace, new_trace, channels, CycleTolerances())  # -> GaitComparison
    result.passed, result.channels[name], result.metrics[name], result.events[side], result.notes
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from reflexwalk.gait.events import GaitEvents, cycles, detect_events, normalise_cycles
from reflexwalk.gait.metrics import BODY_MASS_KG  # CoT = E / (m d), [SEED] 3.1.1
from reflexwalk.runs.trace_io import Trace

SIDES = ("left", "right")
FORCE_COLUMN = "{side}.ground_force"  # vertical ground force per foot, N (docs/conventions.md)
COM_X_COLUMN = "body.com.x"  # forward position of the centre of mass, m
ENERGY_COLUMN = "metabolic.energy"  # J, cumulative (FMU output)


@dataclass(frozen=True)
class CycleTolerances:
    """Pass criteria of the gait-cycle comparison."""

    band_k_sd: float = 2.0  # NEW's mean cycle within BASE's mean +- k SD over cycles ...
    band_abs_fraction: float = 0.05  # ... or within this fraction of the range of BASE's mean curve
    band_nominal: float = 1e-3  # floor of that range (like csv-compare's nominal), signal units
    speed_rel: float = 0.02
    stride_length_rel: float = 0.02
    stride_time_rel: float = 0.02
    duty_factor_rel: float = 0.02
    cot_rel: float = 0.05
    event_s: float = 0.02  # largest touchdown/takeoff time difference, s

    def metric_rel(self, name: str) -> float:
        return {"speed": self.speed_rel, "stride_length": self.stride_length_rel,
                "stride_time": self.stride_time_rel, "duty_factor": self.duty_factor_rel,
                "cot": self.cot_rel}[name]


@dataclass
class Walk:
    """Gait events, cycles and scalar metrics of one trace."""

    events: dict[str, GaitEvents]
    spans: dict[str, np.ndarray]  # (n_cycles, 2) per side
    metrics: dict[str, float]  # speed (m/s), stride_length (m), stride_time (s), duty_factor (1), cot (J/(kg m))
    notes: list[str] = field(default_factory=list)


@dataclass
class ChannelComparison:
    name: str
    side: str
    base_mean: np.ndarray  # (101,)
    base_sd: np.ndarray
    new_mean: np.ndarray
    new_sd: np.ndarray
    rmse: float
    max_difference: float
    correlation: float | None  # None when a mean curve is constant
    band: np.ndarray  # (101,) allowed |new_mean - base_mean|
    n_outside_band: int
    passed: bool

    def as_json(self) -> dict[str, object]:
        return {"side": self.side, "rmse": self.rmse, "max_difference": self.max_difference,
                "correlation": self.correlation, "n_outside_band": self.n_outside_band,
                "passed": self.passed}


@dataclass
class MetricComparison:
    name: str
    base: float
    new: float
    relative_difference: float
    tolerance: float
    passed: bool

    def as_json(self) -> dict[str, object]:
        return {"base": self.base, "new": self.new, "relative_difference": self.relative_difference,
                "tolerance": self.tolerance, "passed": self.passed}


@dataclass
class EventComparison:
    side: str
    kind: str  # "touchdown" or "takeoff"
    n_base: int
    n_new: int
    n_matched: int
    mean_abs_difference: float
    max_abs_difference: float
    passed: bool

    def as_json(self) -> dict[str, object]:
        return {"n_base": self.n_base, "n_new": self.n_new, "n_matched": self.n_matched,
                "mean_abs_difference": self.mean_abs_difference,
                "max_abs_difference": self.max_abs_difference, "passed": self.passed}


@dataclass
class GaitComparison:
    channels: dict[str, ChannelComparison]
    metrics: dict[str, MetricComparison]
    events: list[EventComparison]
    notes: list[str]
    base_walk: Walk
    new_walk: Walk

    @property
    def passed(self) -> bool:
        return (all(c.passed for c in self.channels.values()) and all(m.passed for m in self.metrics.values())
                and all(e.passed for e in self.events))

    def as_json(self) -> dict[str, object]:
        return {"passed": self.passed,
                "channels": {n: c.as_json() for n, c in self.channels.items()},
                "metrics": {n: m.as_json() for n, m in self.metrics.items()},
                "events": {f"{e.side}.{e.kind}": e.as_json() for e in self.events},
                "n_cycles": {"base": {s: len(self.base_walk.spans[s]) for s in SIDES},
                             "new": {s: len(self.new_walk.spans[s]) for s in SIDES}},
                "notes": self.notes}


def is_walk(trace: Trace) -> bool:
    """Both feet have a ground-force column and at least one complete gait cycle."""
    if not all(trace.has(FORCE_COLUMN.format(side=s)) for s in SIDES):
        return False
    return all(len(cycles(detect_events(trace.time, trace[FORCE_COLUMN.format(side=s)]))) for s in SIDES)


def side_of(channel: str) -> str:
    """Cycles of which foot normalise a channel: its own for left.*/right.*, else the left foot's."""
    return "right" if channel.startswith("right.") else "left"


def analyse_walk(trace: Trace) -> Walk:
    """Events per foot, cycles, and the scalar gait metrics the trace allows (notes say what is missing)."""
    events: dict[str, GaitEvents] = {}
    spans: dict[str, np.ndarray] = {}
    for side in SIDES:
        column = FORCE_COLUMN.format(side=side)
        if not trace.has(column):
            raise ValueError(f"{trace.source}: no column {column!r}; a gait comparison needs the vertical "
                             "ground force of both feet")
        events[side] = detect_events(trace.time, trace[column])
        spans[side] = cycles(events[side])
    notes: list[str] = []
    metrics: dict[str, float] = {}
    all_spans = np.vstack([spans[s] for s in SIDES])
    if not all_spans.size:
        return Walk(events, spans, metrics, [f"{trace.source}: no complete gait cycle"])
    metrics["stride_time"] = float(np.mean(all_spans[:, 1] - all_spans[:, 0]))
    duty = [(to - td) / (end - td) for s in SIDES for td, to in events[s].stance_phases()
            for start, end in spans[s] if start == td]
    if duty:
        metrics["duty_factor"] = float(np.mean(duty))
    t0, t1 = float(all_spans[:, 0].min()), float(all_spans[:, 1].max())
    if trace.has(COM_X_COLUMN):
        x = trace[COM_X_COLUMN]
        x0, x1 = np.interp([t0, t1], trace.time, x)
        metrics["speed"] = float((x1 - x0) / (t1 - t0))
        strides = np.interp(all_spans[:, 1], trace.time, x) - np.interp(all_spans[:, 0], trace.time, x)
        metrics["stride_length"] = float(np.mean(strides))
        if trace.has(ENERGY_COLUMN):
            e0, e1 = np.interp([t0, t1], trace.time, trace[ENERGY_COLUMN])
            distance = x1 - x0
            if distance > 0:
                metrics["cot"] = float((e1 - e0) / (BODY_MASS_KG * distance))
            else:
                notes.append(f"{trace.source}: no forward progress; cost of transport undefined")
        else:
            notes.append(f"{trace.source}: no column {ENERGY_COLUMN!r}; cost of transport skipped")
    else:
        notes.append(f"{trace.source}: no column {COM_X_COLUMN!r}; speed, stride length and cost of "
                     "transport skipped")
    return Walk(events, spans, metrics, notes)


def _compare_channel(name: str, base: Trace, new: Trace, base_walk: Walk, new_walk: Walk,
                     tol: CycleTolerances) -> ChannelComparison:
    side = side_of(name)
    b = normalise_cycles(base.time, base[name], base_walk.spans[side])
    n = normalise_cycles(new.time, new[name], new_walk.spans[side])
    b_mean, b_sd = b.mean(axis=0), b.std(axis=0)
    n_mean, n_sd = n.mean(axis=0), n.std(axis=0)
    diff = n_mean - b_mean
    scale = max(float(np.ptp(b_mean)), tol.band_nominal)
    band = np.maximum(tol.band_k_sd * b_sd, tol.band_abs_fraction * scale)
    outside = int(np.count_nonzero(np.abs(diff) > band))
    if np.ptp(b_mean) > 0 and np.ptp(n_mean) > 0:
        correlation: float | None = float(np.corrcoef(b_mean, n_mean)[0, 1])
    else:
        correlation = None
    return ChannelComparison(name=name, side=side, base_mean=b_mean, base_sd=b_sd, new_mean=n_mean,
                             new_sd=n_sd, rmse=float(np.sqrt(np.mean(diff**2))),
                             max_difference=float(np.max(np.abs(diff))), correlation=correlation,
                             band=band, n_outside_band=outside, passed=outside == 0)


def _compare_events(side: str, kind: str, base_times: np.ndarray, new_times: np.ndarray,
                    stride_time: float, tol: CycleTolerances, t_common: tuple[float, float]) -> EventComparison:
    """Pair events both ways with the nearest one of the other trace (a pair is within half a stride).

    Only events inside the common time range (less the tolerance at both ends) must find a partner.
    """
    lo, hi = t_common[0] + tol.event_s, t_common[1] - tol.event_s
    b = base_times[(base_times >= lo) & (base_times <= hi)]
    n = new_times[(new_times >= lo) & (new_times <= hi)]

    def nearest(times: np.ndarray, others: np.ndarray) -> np.ndarray:
        if not others.size:
            return np.full(times.size, math.inf)
        return np.min(np.abs(times[:, None] - others[None, :]), axis=1)

    d_base, d_new = nearest(b, new_times), nearest(n, base_times)
    matched = d_base[d_base <= 0.5 * stride_time]
    mean_d = float(np.mean(matched)) if matched.size else math.nan
    max_d = float(np.max(matched)) if matched.size else math.nan
    passed = bool(np.all(d_base <= tol.event_s) and np.all(d_new <= tol.event_s))
    return EventComparison(side=side, kind=kind, n_base=int(b.size), n_new=int(n.size),
                           n_matched=int(matched.size), mean_abs_difference=mean_d,
                           max_abs_difference=max_d, passed=passed)


def compare_walks(base: Trace, new: Trace, channels: list[str],
                  tol: CycleTolerances | None = None) -> GaitComparison:
    """Cycle-normalised channels, scalar gait metrics and event timing of NEW against BASE."""
    tol = tol or CycleTolerances()
    base_walk, new_walk = analyse_walk(base), analyse_walk(new)
    notes = base_walk.notes + new_walk.notes
    for label, walk, trace in (("BASE", base_walk, base), ("NEW", new_walk, new)):
        for side in SIDES:
            if not len(walk.spans[side]):
                raise ValueError(f"{label} {trace.source}: no complete gait cycle of the {side} foot "
                                 f"({len(walk.events[side].touchdown)} touchdowns found in "
                                 f"{FORCE_COLUMN.format(side=side)!r})")
    result_channels = {name: _compare_channel(name, base, new, base_walk, new_walk, tol) for name in channels}
    metrics = {}
    for name, b in base_walk.metrics.items():
        if name not in new_walk.metrics:
            continue
        v = new_walk.metrics[name]
        rel = abs(v - b) / abs(b) if b != 0 else (0.0 if v == 0 else math.inf)
        metrics[name] = MetricComparison(name=name, base=b, new=v, relative_difference=rel,
                                         tolerance=tol.metric_rel(name), passed=rel <= tol.metric_rel(name))
    t_common = (max(base.time[0], new.time[0]), min(base.time[-1], new.time[-1]))
    events = [
        _compare_events(side, kind, getattr(base_walk.events[side], kind), getattr(new_walk.events[side], kind),
                        base_walk.metrics["stride_time"], tol, t_common)
        for side in SIDES for kind in ("touchdown", "takeoff")
    ]
    return GaitComparison(channels=result_channels, metrics=metrics, events=events, notes=notes,
                          base_walk=base_walk, new_walk=new_walk)
