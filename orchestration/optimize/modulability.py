"""Modulability objective (issue 17): how far the supraspinal signals alone (omega, mu) move a 3FBL gait's speed.

The paper's 3FBL models reach 0.75 to 1.35 m/s by omega and mu with fixed reflex gains (Dzeladini et al. 2014,
sections 3.3.2 and 4: "larger range of speed could be obtained through optimization", and co-optimizing the
feedback part could widen it). This module turns that into an objective for `reflexwalk optimize`:

- **Decision variables** (fixed during a run, listed in the CONFIG's `[parameters]`): the mixing of each 3FBL
  pathway, `cpg.<pathway>.alpha` (the FMU parameter), and optionally its kind, `cpg.<pathway>.cst` (a design
  variable of this module, not an FMU parameter: below 0.5 the pathway's predictor is an oscillator, from 0.5 on
  a constant, FMU `type` 1 or 2), and for the co-optimization any reflex gain (`reflex.G_*`).
- **One evaluation** is one walk on flat ground through a command path (`commands`, slowest intended first):
  the nominal omega and mu until `settle_s` (the CPGs engage at `cpg.engage_time`), then for each command a
  linear ramp of `ramp_s` to it and a hold of `hold_s`; the last command is then held `tail_s` longer. The
  steady speed of a command is the CoM displacement over the last `measure_s` of its hold divided by
  `measure_s`. The walk thereby also tests the transitions between neighbouring commands, and the tail that the
  gait at the last command lasts (a fall in the tail counts as a fall in the last command: without a tail, a
  design that falls just after the walk ends looks as fit as one that keeps walking).
- **The sweep back and the jump** (optional, `return_path`, `jump_s`): after the tail the walk goes down the
  commands again to the first (a ramp and a hold each), and then jumps to the last command in a ramp of `jump_s`
  and holds it `jump_hold_s`: the shape of `scenarios/speed_sweep.toml`, so that a design that passes stage 1
  walks its own sweep. `head_s` holds the first command longer (the slow end of the span lasts, as the tail
  makes the fast end last). The speeds measured on the way down and after the jump must repeat the speeds of the
  way up within `hysteresis_m_s`; the excess counts against the span (below).
- **Direct starts** (optional, `direct_commands`): each such command is also walked on its own, from the start at
  that command (as a cell of `reflexwalk cpg grid` is, the CPGs engaging at `cpg.engage_time`), for `direct_s`.
  The path alone never starts a command from the FBL gait, and a design can walk a whole path yet fall when
  started at one of its commands (studies/cpg_speed_coopt/check_speeds.py). The direct starts are walked only
  once the path is walked to the end.
- **Staged fitness** (the optimizer's lexicographic order, `fitness.py`): the evaluator computes (stage, value)
  itself and returns them as `objective_stage` / `objective_value` in its summary.

| stage | value (maximised) | passed when |
|---|---|---|
| 1 walks | segments held to the end + the fraction of the one it fell in (0..N) (*) | two segments walked (*) |
| 2 span | monotone span of the commands walked (below) [m/s] | all walked, no fall, span >= `target_span_m_s` |
| 3 smooth | -(coefficient of variation of the K - 1 speed steps) | <= `smooth_limit` |
| 4 steady | -(largest within-hold speed spread, max - min of 1 s windows over the measured part) [m/s] | (last stage) |

A segment is one command of the walk: the K commands of the way up, and with `return_path` the K - 1 of the way
down and with `jump_s` the jump (N segments in all). (*) With direct starts, the way down or the jump, stage 1 passes
only when all N segments and every direct start are walked; each direct start adds the fraction of `direct_s` it
walked before a fall.

The monotone span is v_last - v_1 - 2 x (sum of the drops between neighbouring commands) over the commands of the
way up held before a fall, minus 2 x (sum over the way down and the jump of the excess of |v - v_up| over
`hysteresis_m_s`, v_up the speed of the same command on the way up). Stage 2 rewards the span of steady
speeds reached without falling (issue 17), also for a design that falls further along the path; only a design
that walks the whole path passes it. A speed drop counts twice, so a path whose speed goes down and up again
scores less than one whose speed only rises. Stage 3 rewards evenly spaced speeds (an invertible, nearly linear
speed map along the path); stage 4 a gait that is steady at every command.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .evaluation import EvaluationRequest

STAGE_NAMES = ("failed", "walks", "span", "smooth", "steady")
#: Typical sizes of the stage values (only for the squashing of the optimizer's loss; the order is exact).
STAGE_SCALES = {1: 1.0, 2: 0.5, 3: 0.5, 4: 0.05}
KIND_SUFFIX = ".cst"  # design variable: < 0.5 -> osc (type 1), >= 0.5 -> cst (type 2)
CST_THRESHOLD = 0.5
RECORD_INTERVAL_S = 0.01
SPREAD_WINDOW_S = 1.0


@dataclasses.dataclass(frozen=True)
class PathSettings:
    """The command path of one evaluation and its timing [s]; omega in Hz, mu dimensionless."""

    commands: tuple[tuple[float, float], ...]
    settle_s: float = 8.0
    ramp_s: float = 1.0
    hold_s: float = 6.0
    measure_s: float = 3.0
    target_span_m_s: float = 1.0
    smooth_limit: float = 0.5
    tail_s: float = 0.0
    direct_commands: tuple[tuple[float, float], ...] = ()
    direct_s: float = 20.0
    head_s: float = 0.0
    return_path: bool = False
    jump_s: float = 0.0
    jump_hold_s: float = 10.0
    hysteresis_m_s: float = 0.05

    def __post_init__(self) -> None:
        if len(self.commands) < 2:
            raise ValueError(f"commands = {self.commands!r}; expected at least two [omega, mu] pairs")
        for omega, mu in (*self.commands, *self.direct_commands):
            if not (0.05 <= omega <= 10.0 and 0.0 < mu <= 10.0):
                raise ValueError(f"command [{omega}, {mu}]; expected omega in [0.05, 10] Hz, mu in (0, 10]")
        if self.direct_commands and not self.direct_s > 0.0:
            raise ValueError(f"direct_s = {self.direct_s}; expected a duration > 0 s")
        if not 0.0 < self.measure_s <= self.hold_s:
            raise ValueError(f"measure_s = {self.measure_s}; expected 0 < measure_s <= hold_s = {self.hold_s}")
        for name in ("tail_s", "head_s", "jump_s", "hysteresis_m_s"):
            if not getattr(self, name) >= 0.0:
                raise ValueError(f"{name} = {getattr(self, name)}; expected a value >= 0")
        if self.jump_s > 0.0 and not self.jump_hold_s >= self.measure_s:
            raise ValueError(f"jump_hold_s = {self.jump_hold_s}; expected at least measure_s = {self.measure_s}")

    def way_up_index(self) -> list[int]:
        """The walk's segments in order, each as the index of its command on the way up: the way up, then
        (options) the way down and the jump."""
        k = len(self.commands)
        return (list(range(k)) + (list(range(k - 2, -1, -1)) if self.return_path else [])
                + ([k - 1] if self.jump_s > 0.0 else []))

    def walk_commands(self) -> list[tuple[float, float, float, float, float]]:
        """(omega, mu, ramp_s, hold_s, extra_s) of each segment of the walk (`way_up_index`). extra_s holds the
        command on after its measured hold (head, tail)."""
        k, order = len(self.commands), self.way_up_index()
        out = []
        for position, i in enumerate(order):
            omega, mu = self.commands[i]
            if position < k:  # the way up
                extra = (self.head_s if i == 0 else 0.0) + (self.tail_s if i == k - 1 else 0.0)
                out.append((omega, mu, self.ramp_s, self.hold_s, extra))
            elif self.jump_s > 0.0 and position == len(order) - 1:
                out.append((omega, mu, self.jump_s, self.jump_hold_s, 0.0))
            else:  # the way down
                out.append((omega, mu, self.ramp_s, self.hold_s, 0.0))
        return out

    @property
    def duration_s(self) -> float:
        return self.settle_s + sum(ramp + hold + extra for _, _, ramp, hold, extra in self.walk_commands())

    def segments(self) -> list[tuple[float, float, float, float]]:
        """(start of the ramp, start of the measuring window, end of the hold, end of the segment) of each
        segment; the segment ends after its extra hold (head, tail)."""
        out, t = [], self.settle_s
        for _, _, ramp, hold, extra in self.walk_commands():
            hold_end = t + ramp + hold
            out.append((t, hold_end - self.measure_s, hold_end, hold_end + extra))
            t = hold_end + extra
        return out

    def schedule(self, nominal: tuple[float, float]) -> list[tuple[float, float, float]]:
        """(time_s, omega, mu) points of the piecewise linear supraspinal schedule."""
        points = [(0.0, *nominal), (self.settle_s, *nominal)]
        t = self.settle_s
        for omega, mu, ramp, hold, extra in self.walk_commands():
            points.append((t + ramp, omega, mu))
            t += ramp + hold + extra
            points.append((t, omega, mu))
        return points


def split_design(values: Mapping[str, Any]) -> dict[str, Any]:
    """FMU parameters of a design: every `cpg.<p>.cst` design variable becomes `cpg.<p>.type` (1 osc, 2 cst),
    whatever `cpg.<p>.type` the base file had (the design variable wins, in any key order)."""
    kinds = {name[: -len(KIND_SUFFIX)] + ".type": 2 if float(value) >= CST_THRESHOLD else 1
             for name, value in values.items() if name.startswith("cpg.") and name.endswith(KIND_SUFFIX)}
    out = {name: value for name, value in values.items()
           if not (name.startswith("cpg.") and name.endswith(KIND_SUFFIX))}
    out.update(kinds)
    return out


def plateau_speeds(time: np.ndarray, com_x: np.ndarray, segments: Sequence[tuple[float, float, float, float]],
                   fall_time_s: float | None) -> tuple[list[float], list[float], float]:
    """Per segment (`PathSettings.segments`): mean speed over its measuring window and spread (max - min of the
    1 s window speeds in it), and the number of segments walked (whole segments before the fall, plus the fraction
    of the segment the fall happened in). A fall after the hold, in the segment's extra time (the tail), leaves
    the segment unwalked."""
    speeds, spreads = [], []
    walked = 0.0
    for start, a, b, end in segments:
        if fall_time_s is not None and fall_time_s < end:
            walked += max(0.0, min(1.0, (fall_time_s - start) / (end - start)))
            break
        sel = (time >= a - 1e-9) & (time <= b + 1e-9)
        t, x = time[sel], com_x[sel]
        speeds.append(float((x[-1] - x[0]) / (t[-1] - t[0])))
        n = max(1, round(SPREAD_WINDOW_S / RECORD_INTERVAL_S))
        windowed = (x[n:] - x[:-n]) / (t[n:] - t[:-n]) if len(x) > n else np.array([speeds[-1]])
        spreads.append(float(windowed.max() - windowed.min()))
        walked += 1.0
    return speeds, spreads, walked


def modulability_fitness(speeds: Sequence[float], spreads: Sequence[float], walked: float, n_segments: int,
                         settings: PathSettings, direct_walked: float = 0.0) -> tuple[int, float]:
    """(stage, value) of one command walk (and its direct starts), as in the module's table."""
    if len(speeds) < 2:
        return 1, float(walked)
    n_direct, k = len(settings.direct_commands), len(settings.commands)
    # with direct starts, the way down or the jump, only a design that walks all of it leaves stage 1: else the
    # span of the way up alone would outrank a design that also walks the rest
    if (n_direct or n_segments > k) and not (len(speeds) == n_segments and direct_walked >= n_direct):
        return 1, float(walked) + (float(direct_walked) if len(speeds) == n_segments else 0.0)
    v = np.asarray(speeds[:k], dtype=float)
    steps = np.diff(v)
    span = float(v[-1] - v[0] - 2.0 * np.clip(-steps, 0.0, None).sum())
    if len(speeds) > k:  # the way down and the jump repeat the way up's speeds
        up = np.asarray([speeds[i] for i in settings.way_up_index()[k:len(speeds)]], dtype=float)
        excess = np.clip(np.abs(np.asarray(speeds[k:], dtype=float) - up) - settings.hysteresis_m_s, 0.0, None)
        span -= 2.0 * float(excess.sum())
    if not (len(speeds) == n_segments and span >= settings.target_span_m_s):
        return 2, span
    mean_step = float(steps.mean())
    cv = float(steps.std() / mean_step) if mean_step > 0 else math.inf
    if not cv <= settings.smooth_limit:
        return 3, -cv
    return 4, -float(max(spreads))


def evaluate(request: EvaluationRequest, *, commands: Sequence[Sequence[float]], settle_s: float = 8.0,
             ramp_s: float = 1.0, hold_s: float = 6.0, measure_s: float = 3.0, target_span_m_s: float = 1.0,
             smooth_limit: float = 0.5, tail_s: float = 0.0, direct_commands: Sequence[Sequence[float]] = (),
             direct_s: float = 20.0, head_s: float = 0.0, return_path: bool = False, jump_s: float = 0.0,
             jump_hold_s: float = 10.0, hysteresis_m_s: float = 0.05) -> dict[str, Any]:
    """Walk the command path (and the direct starts) with the request's design; summary with the objective's
    stage and value."""
    from reflexwalk.scenario import RecordConfig, SupraspinalPoint, load_scenario
    from reflexwalk.simulation import simulate

    settings = PathSettings(tuple((float(o), float(m)) for o, m in commands), settle_s, ramp_s, hold_s,
                            measure_s, target_span_m_s, smooth_limit, tail_s,
                            tuple((float(o), float(m)) for o, m in direct_commands), float(direct_s),
                            float(head_s), bool(return_path), float(jump_s), float(jump_hold_s),
                            float(hysteresis_m_s))
    if request.scenario is None:
        raise ValueError("the modulability evaluator needs a scenario (CONFIG key 'scenario'): the flat walk")
    overrides = split_design(request.overrides)
    nominal = (float(overrides.get("supraspinal.frequency_start", 0.95)),
               float(overrides.get("supraspinal.amplitude_start", 1.0)))
    scenario = dataclasses.replace(
        load_scenario(Path(request.scenario)), duration_s=settings.duration_s,
        record=RecordConfig(interval_s=RECORD_INTERVAL_S, channels=["body.com.x"]),
        supraspinal=tuple(SupraspinalPoint(t, o, m) for t, o, m in settings.schedule(nominal)))
    result = simulate(scenario, overrides=overrides, fmu_path=request.fmu_path, record=True)
    summary = dict(result.summary)
    fall_time = summary.get("fall_time_s") if summary.get("fell") else None
    trace = result.trace
    segments = settings.segments()
    speeds, spreads, walked = plateau_speeds(trace.time, trace["body.com.x"], segments,
                                             None if fall_time is None else float(fall_time))
    direct: list[float] = []
    if settings.direct_commands and len(speeds) == len(segments):
        base = load_scenario(Path(request.scenario))
        for omega, mu in settings.direct_commands:
            # as a grid cell: the scenario's own schedule (none on flat ground), the command as the start values
            start = dataclasses.replace(base, duration_s=settings.direct_s)
            outcome = simulate(start, overrides={**overrides, "supraspinal.frequency_start": omega,
                                                 "supraspinal.amplitude_start": mu},
                               fmu_path=request.fmu_path, record=False).summary
            fell_at = outcome.get("fall_time_s") if outcome.get("fell") else None
            direct.append(1.0 if fell_at is None else max(0.0, min(1.0, float(fell_at) / settings.direct_s)))
    stage, value = modulability_fitness(speeds, spreads, walked, len(segments), settings, sum(direct))
    summary.update({"objective_stage": stage, "objective_value": value, "command_speeds_m_s": speeds,
                    "command_spreads_m_s": spreads, "commands_walked": walked})
    if settings.direct_commands:
        summary["objective_measures"] = {"direct_walked": direct}
    return summary
