"""The co-simulation master: controller FMU (fmpy) + exudyn body, coupled at 1 ms exchange steps.

One exchange step (docs/conventions.md): read the body's sensors at t_n, set the FMU inputs, `fmi2DoStep(t_n,
h)`, read the muscle torques, advance the body from t_n to t_n+1 with the torques held. Time is t_n = n h,
never accumulated. A fall, an FMU discard or error, or a solver failure ends the run early; the trace up to
that point is kept and the reason is reported.
"""

from __future__ import annotations

import dataclasses
import fnmatch
import math
import time as wallclock
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from reflexwalk.mechanics import Mechanics, MechanicsConfig, MechanicsError

from .controller import FMI2_DISCARD, ControllerError, ControllerFmu
from .fmu_interface import read_interface
from .gait.metrics import AnalysisSignals, summarise
from .params import check_params
from .resources import default_fmu_path  # noqa: F401  (re-exported: where the FMU is lives in resources)
from .runs import channels as ch
from .runs.trace_io import Trace
from .scenario import EXCHANGE_STEP_S, Scenario, supraspinal_series


@dataclass(frozen=True)
class StepTiming:
    """Where the wall time of the stepping loop went (for the benchmark; measured on every run)."""

    n_steps: int
    wall_s: float
    fmu_s: float  # fmi2SetReal + fmi2DoStep + fmi2GetReal
    mechanics_s: float  # Mechanics.step + Mechanics.sensors

    def per_step_us(self) -> dict[str, float]:
        n = max(1, self.n_steps)
        master = self.wall_s - self.fmu_s - self.mechanics_s
        return {"total": 1e6 * self.wall_s / n, "fmu": 1e6 * self.fmu_s / n,
                "mechanics": 1e6 * self.mechanics_s / n, "master": 1e6 * master / n}


@dataclass
class RunResult:
    summary: dict[str, Any]
    trace: Trace | None
    stop_reason: str | None  # None when the run reached its duration
    fmu_messages: list[str] = field(default_factory=list)
    provenance: dict[str, Any] = field(default_factory=dict)
    timing: StepTiming | None = None

    @property
    def fell(self) -> bool:
        return bool(self.summary["fell"])


class _Recorder:
    """Preallocated trace buffer; one row every `every` exchange steps."""

    def __init__(self, names: list[str], n_rows: int, every: int) -> None:
        self.names = names
        self.every = every
        self.time = np.empty(n_rows)
        self.values = np.empty((n_rows, len(names)))
        self.rows = 0

    def trace(self) -> Trace:
        return Trace(time=self.time[: self.rows].copy(), names=list(self.names),
                     values=self.values[: self.rows].copy())


def _select(names: list[str], patterns: list[str]) -> list[str]:
    return [n for n in names if any(fnmatch.fnmatchcase(n, p) for p in patterns)]


def simulate(
    scenario: Scenario,
    *,
    overrides: Mapping[str, float | int | bool] | None = None,
    fmu_path: Path | None = None,
    record: bool = True,
    progress: bool = False,
) -> RunResult:
    """Run one scenario and return its summary (always) and trace (if `record`)."""
    fmu_path = Path(fmu_path) if fmu_path is not None else default_fmu_path()
    interface = read_interface(fmu_path)
    params = dict(scenario.params)
    params.update(overrides or {})
    source = str(scenario.source or scenario.name)
    params = check_params(params, interface, f"{scenario.params_file} (via {source})")

    terrain = scenario.terrain
    if hasattr(terrain, "seed"):
        terrain = dataclasses.replace(terrain, seed=scenario.seed)
    mech = Mechanics(MechanicsConfig(terrain=terrain, pushes=list(scenario.pushes), initial=scenario.initial))

    real_outputs = [v.name for v in interface.by_causality("output") if v.type == "Real"]
    outputs = ch.TORQUES + [n for n in real_outputs if n not in ch.TORQUES]
    i_energy = outputs.index(ch.METABOLIC_ENERGY)
    h = EXCHANGE_STEP_S
    n_steps = scenario.n_steps
    inputs = list(ch.FMU_INPUTS)
    schedule = None
    if scenario.supraspinal:  # 3FBL: omega and mu driven every exchange step (docs/cpg.md)
        inputs += ch.SUPRASPINAL_INPUTS
        schedule = np.column_stack(supraspinal_series(scenario.supraspinal, np.arange(n_steps + 1) * h))
    fmu = ControllerFmu(fmu_path, inputs, outputs)

    recorder = None
    if record:
        all_names = inputs + outputs + ch.LIMB_STATES + ch.MECHANICS_CHANNELS
        names = _select(all_names, scenario.record.channels)
        every = scenario.record.every_n_steps
        recorder = _Recorder(names, n_steps // every + 1, every)
        col = {n: i for i, n in enumerate(all_names)}
        picks = np.array([col[n] for n in names], dtype=int)
        row_buffer = np.empty(len(all_names))
        n_in, n_fmu = len(inputs), len(inputs) + len(outputs)
        limb_states = fmu.watch_integers(ch.LIMB_STATES)

    signals = AnalysisSignals.allocate(n_steps + 1)
    stop_reason: str | None = None
    fall_reason: str | None = None
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=round(scenario.duration_s), unit="s", desc=scenario.name, leave=False)
    clock = wallclock.perf_counter
    fmu_time = mech_time = 0.0
    started = clock()
    u = fmu.inputs
    y = fmu.outputs
    mark = started  # clock at the end of the last exchange: the body steps from there to the next one

    def observe(n: int, values: list[float]) -> bool:
        """Signals, trace row and fall check at t_n = n h; False (with the stop reason set) if the run ends."""
        nonlocal stop_reason, fall_reason
        t = n * h
        _store_signals(signals, n, t, values, float(y[i_energy]))
        if recorder is not None and n % recorder.every == 0:
            fmu.read_integers()
            row_buffer[:n_in] = u
            row_buffer[n_in:n_fmu] = y
            row_buffer[n_fmu:n_fmu + 2] = limb_states
            _mechanics_row(row_buffer[n_fmu + 2:], mech.sensors(), mech)
            recorder.time[recorder.rows] = t
            recorder.values[recorder.rows] = row_buffer[picks]
            recorder.rows += 1
        fall_reason = mech.fall_reason()
        if fall_reason is not None:
            stop_reason = f"fell at t = {t:.3f} s: {fall_reason}"
            return False
        return True

    def exchange() -> np.ndarray | None:
        """One exchange step, called by Mechanics.run before every body step: record, FMU step from t_n to
        t_n + h; returns the torques to hold during the body step, or None to end the run."""
        nonlocal stop_reason, fmu_time, mech_time, mark
        values = mech.controller_values()
        c1 = clock()
        mech_time += c1 - mark  # the body step since the last exchange, and reading its sensors
        n = mech.step_index
        if not observe(n, values):
            return None
        t = n * h
        u[:N_BODY_INPUTS] = values[:N_BODY_INPUTS]
        if schedule is not None:
            u[ch.I_SUPRASPINAL] = schedule[n]
        c2 = clock()
        status = fmu.step(t, h)
        mark = clock()
        fmu_time += mark - c2
        if status == FMI2_DISCARD:
            stop_reason = f"controller FMU discarded the step at t = {t:.3f} s"
            return None
        torques = y[:6]
        if not all(map(math.isfinite, torques.tolist())):
            stop_reason = f"controller FMU returned non-finite torques at t = {t:.3f} s"
            return None
        if bar is not None and n % 1000 == 999:
            bar.update(1)
        return torques

    try:
        u[:N_BODY_INPUTS] = mech.controller_values()[:N_BODY_INPUTS]
        if schedule is not None:
            u[ch.I_SUPRASPINAL] = schedule[0]
        fmu.initialize(params, u.copy(), stop_time=n_steps * h)
        mark = clock()
        # the body advances inside one solver call and asks exchange() for the torques before every step
        mech.run(exchange, n_steps)
        if stop_reason is None:  # all n_steps done: the final state
            values = mech.controller_values()
            mech_time += clock() - mark
            observe(mech.step_index, values)
    except MechanicsError as exc:
        stop_reason = f"mechanics solver failed at t = {mech.time:.3f} s: {exc}"
    except ControllerError as exc:
        stop_reason = f"controller FMU error at t = {mech.time:.3f} s: {exc}"
    except KeyboardInterrupt:
        stop_reason = f"interrupted by the user at t = {mech.time:.3f} s"
    finally:
        if bar is not None:
            bar.close()
        messages = list(fmu.messages)
        fmu.close()
    wall = wallclock.perf_counter() - started
    n = mech.step_index

    summary = summarise(signals.upto(n), stop_reason=stop_reason, fall_reason=fall_reason)
    summary["wall_time_s"] = wall
    summary["realtime_factor"] = (n * h) / wall if wall > 0 else math.inf
    timing = StepTiming(n_steps=n, wall_s=wall, fmu_s=fmu_time, mechanics_s=mech_time)
    provenance = {
        "scenario": scenario.to_provenance(),
        "parameters": params,
        "fmu": {"path": str(fmu_path), "guid": interface.guid},
        "exchange_step_s": h,
    }
    trace = recorder.trace() if recorder is not None else None
    return RunResult(summary=summary, trace=trace, stop_reason=stop_reason, fmu_messages=messages,
                     provenance=provenance, timing=timing)


N_BODY_INPUTS = 16
"""The FMU inputs that come from the body: the first 16 of Mechanics.controller_values(), in the order of
ch.FMU_INPUTS (joint angles, joint velocities, trunk pitch and rate, left and right vertical ground force)."""


def _store_signals(signals: AnalysisSignals, n: int, t: float, values: list[float], energy: float) -> None:
    """AnalysisSignals.store from Mechanics.controller_values() (the same numbers as from its Sensors)."""
    signals.time[n] = t
    signals.com_x[n] = values[16]
    signals.grf_left[n] = values[14]
    signals.grf_right[n] = values[15]
    signals.knee_left[n] = values[1]
    signals.knee_right[n] = values[4]
    signals.energy[n] = energy


def _mechanics_row(row: np.ndarray, s: Any, mech: Mechanics) -> None:
    """Write the values of ch.MECHANICS_CHANNELS, in order, into `row`."""
    row[0:2] = s.com_position
    row[2:4] = s.com_velocity
    row[4] = s.grf[0, 0]
    row[5] = s.grf[1, 0]
    row[6:14] = s.contact_points.ravel()
    row[14] = s.kinetic_energy
    row[15] = s.potential_energy
    row[16:37] = mech.segment_poses().ravel()
