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
from .errors import ParamsError, ScenarioError
from .fmu_interface import read_interface
from .gait.metrics import AnalysisSignals, summarise
from .params import check_params
from .resources import default_fmu_path  # noqa: F401  (re-exported: where the FMU is lives in resources)
from .runs import channels as ch
from .runs import interrupt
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
    interrupted: bool = False  # Ctrl-C or SIGTERM stopped it: a partial run, never a result

    @property
    def fell(self) -> bool:
        return bool(self.summary["fell"])


class _Recorder:
    """Preallocated trace buffer; one row every `every` exchange steps, written block by block in place.

    The recorded channels are a selection of the concatenation of the source blocks (FMU inputs, FMU Real
    outputs, limb states, mechanics channels), in that order, so each block fills one contiguous range of a
    row: a slice copy when the whole block is selected (the default, every channel), a gather otherwise, and
    nothing for an unselected block."""

    def __init__(self, blocks: list[list[str]], patterns: list[str], n_rows: int, every: int) -> None:
        self.names: list[str] = []
        self.every = every
        self._copies: list[tuple[int, int, np.ndarray | None]] = []  # per block: dest start, stop, picks
        for block in blocks:
            picks = [i for i, name in enumerate(block) if any(fnmatch.fnmatchcase(name, p) for p in patterns)]
            start = len(self.names)
            self.names += [block[i] for i in picks]
            whole = len(picks) == len(block)
            self._copies.append((start, len(self.names), None if whole else np.array(picks, dtype=int)))
        self.time = np.empty(n_rows)
        self.values = np.empty((n_rows, len(self.names)))
        self.rows = 0

    def add(self, t: float, *sources: np.ndarray | list[float]) -> None:
        """Append one row from the current values of the blocks (same order as in the constructor)."""
        r = self.rows
        row = self.values[r]
        for (start, stop, picks), source in zip(self._copies, sources, strict=True):
            if picks is None:
                row[start:stop] = source
            elif stop > start:
                row[start:stop] = np.asarray(source)[picks]
        self.time[r] = t
        self.rows = r + 1

    def trace(self) -> Trace:
        return Trace(time=self.time[: self.rows].copy(), names=list(self.names),
                     values=self.values[: self.rows].copy())


class RunInterrupted(KeyboardInterrupt):
    """Ctrl-C (or SIGTERM, which the CLI turns into one) stopped `simulate`; `result` is the partial run."""

    def __init__(self, result: RunResult) -> None:
        super().__init__(result.stop_reason)
        self.result = result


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
    source = str(scenario.source or scenario.name)
    params = check_params(scenario.params, interface, f"{scenario.params_file} (via {source})")
    if overrides:  # checked on their own, so that an error names where the value came from
        params.update(check_params(overrides, interface, f"parameter override (--set) of {source}"))

    terrain = scenario.terrain
    if hasattr(terrain, "seed"):
        terrain = dataclasses.replace(terrain, seed=scenario.seed)
    try:  # the fields were checked when the scenario was read; what is left is the placement on the ground
        mech = Mechanics(MechanicsConfig(terrain=terrain, pushes=list(scenario.pushes), initial=scenario.initial,
                                         contact=scenario.contact))
    except ValueError as exc:
        raise ScenarioError(f"{source} [initial]: {exc}") from None

    real_outputs = [v.name for v in interface.by_causality("output") if v.type == "Real"]
    # read only what the loop needs and the trace records (fmi2GetReal reads; the FMU computes the same either way)
    patterns = scenario.record.channels if record else []
    outputs = ch.TORQUES + [n for n in real_outputs if n not in ch.TORQUES and (
        n == ch.METABOLIC_ENERGY or any(fnmatch.fnmatchcase(n, p) for p in patterns))]
    i_energy = outputs.index(ch.METABOLIC_ENERGY)
    h = EXCHANGE_STEP_S
    n_steps = scenario.n_steps
    inputs = list(ch.FMU_INPUTS)
    schedule = None
    if scenario.supraspinal:  # 3FBL: omega and mu driven every exchange step (docs/cpg.md)
        inputs += ch.SUPRASPINAL_INPUTS
        schedule = np.column_stack(supraspinal_series(scenario.resolved_supraspinal(), np.arange(n_steps + 1) * h))

    recorder = None
    if record:
        every = scenario.record.every_n_steps
        blocks = [inputs, outputs, ch.LIMB_STATES, ch.MECHANICS_CHANNELS]
        recorder = _Recorder(blocks, scenario.record.channels, n_steps // every + 1, every)
        if not recorder.names:
            n_all = len(inputs) + len(real_outputs) + len(ch.LIMB_STATES) + len(ch.MECHANICS_CHANNELS)
            raise ScenarioError(f"{source} [record]: channels = {scenario.record.channels!r} match none of the "
                                f"{n_all} channels (docs/outputs.md lists them)")
    fmu = ControllerFmu(fmu_path, inputs, outputs)
    if recorder is not None:
        limb_states = fmu.watch_integers(ch.LIMB_STATES)

    signals = AnalysisSignals.allocate(n_steps + 1)
    stop_reason: str | None = None
    fall_reason: str | None = None
    initialized = interrupted = False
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
            recorder.add(t, u, y, limb_states, mech.channel_values())
        fall_reason = mech.fall_reason()
        if fall_reason is not None:
            stop_reason = f"fell at t = {t:.3f} s: {fall_reason}"
            return False
        return True

    def exchange() -> list[float] | None:
        """One exchange step, called by Mechanics.run before every body step: record, FMU step from t_n to
        t_n + h; returns the torques to hold during the body step, or None to end the run."""
        nonlocal stop_reason, fmu_time, mech_time, mark, interrupted
        if interrupt.requested is not None:  # Ctrl-C or SIGTERM in the CLI (runs/interrupt.py)
            stop_reason = f"interrupted by {interrupt.requested} at t = {mech.step_index * h:.3f} s"
            interrupted = True
            return None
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
        torques = y[:6].tolist()  # a list of 6 floats: Mechanics takes it as it is
        if not all(map(math.isfinite, torques)):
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
        initialized = True
        mark = clock()
        # the body advances inside one solver call and asks exchange() for the torques before every step
        with interrupt.deferred():
            mech.run(exchange, n_steps)
        if stop_reason is None:  # all n_steps done: the final state
            values = mech.controller_values()
            mech_time += clock() - mark
            observe(mech.step_index, values)
    except MechanicsError as exc:
        stop_reason = f"mechanics solver failed at t = {mech.time:.3f} s: {exc}"
    except ControllerError as exc:
        if not initialized:  # the FMU refused these parameters (e.g. delays not whole neural steps)
            raise ParamsError(f"{scenario.params_file} (via {source}): the controller FMU refused the "
                              f"parameters: {exc}") from None
        stop_reason = f"controller FMU error at t = {mech.time:.3f} s: {exc}"
    except KeyboardInterrupt as exc:
        stop_reason = f"interrupted by {exc.args[0] if exc.args else 'SIGINT'} at t = {mech.time:.3f} s"
        interrupted = True
    except SystemError as exc:  # a KeyboardInterrupt raised inside the solver's binding (runs/interrupt.py)
        if not isinstance(exc.__cause__ or exc.__context__, KeyboardInterrupt):
            raise
        stop_reason = f"interrupted at t = {mech.time:.3f} s"
        interrupted = True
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
    result = RunResult(summary=summary, trace=trace, stop_reason=stop_reason, fmu_messages=messages,
                       provenance=provenance, timing=timing, interrupted=interrupted)
    if interrupted:
        raise RunInterrupted(result)
    return result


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
