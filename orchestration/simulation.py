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
from collections.abc import Callable, Mapping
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
    fmu_s: float | None  # fmi2SetReal + fmi2DoStep + fmi2GetReal (None: the native step, not split)
    mechanics_s: float | None  # Mechanics.step + Mechanics.sensors

    def per_step_us(self) -> dict[str, float]:
        """Microseconds per step: total, and for the Python path its split (NaN for the native step)."""
        n = max(1, self.n_steps)
        if self.fmu_s is None or self.mechanics_s is None:
            return {"total": 1e6 * self.wall_s / n, "fmu": math.nan, "mechanics": math.nan, "master": math.nan}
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
        self._block_sizes = [len(block) for block in blocks]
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

    def column_sources(self) -> list[int]:
        """Per trace column, its index in the concatenation of the source blocks (the compiled step's row)."""
        sources, offset = [], 0
        for (start, stop, picks), size in zip(self._copies, self._block_sizes, strict=True):
            sources += [offset + i for i in (range(stop - start) if picks is None else picks.tolist())]
            offset += size
        return sources

    def trace(self) -> Trace:
        return Trace(time=self.time[: self.rows].copy(), names=list(self.names),
                     values=self.values[: self.rows].copy())


class RunInterrupted(KeyboardInterrupt):
    """Ctrl-C (or SIGTERM, which the CLI turns into one) stopped `simulate`; `result` is the partial run."""

    def __init__(self, result: RunResult) -> None:
        super().__init__(result.stop_reason)
        self.result = result


class _ProgressCall:
    """simulate(progress=function): the function, called with the simulated time; update(1) as a bar's."""

    def __init__(self, report: Callable[[float], None]) -> None:
        self.report = report
        self.seconds = 0

    def at(self, simulated_s: float) -> None:
        self.report(simulated_s)

    def update(self, seconds: int) -> None:  # the Python path's once-per-second call
        self.seconds += seconds
        self.report(float(self.seconds))

    def close(self) -> None:
        pass


MASTERS = ("native", "python")
"""The two implementations of the exchange step: the compiled one (orchestration/native, the default) and the
Python reference path below. Both give the same trace, bit for bit (tests/orchestration/test_native_master.py)."""


@dataclass
class _Setup:
    """Everything one run needs, built and checked before the first step."""

    scenario: Scenario
    source: str
    params: dict[str, Any]
    interface: Any
    mech: Mechanics
    fmu: ControllerFmu
    inputs: list[str]
    outputs: list[str]
    i_energy: int
    schedule: np.ndarray | None
    recorder: _Recorder | None
    limb_states: np.ndarray | None
    signals: AnalysisSignals


@dataclass
class _Outcome:
    """What the stepping loop leaves: why it ended (None: the whole duration), and the wall times."""

    stop_reason: str | None = None
    fall_reason: str | None = None
    interrupted: bool = False
    initialized: bool = False
    fmu_s: float | None = None
    mechanics_s: float | None = None


def simulate(
    scenario: Scenario,
    *,
    overrides: Mapping[str, float | int | bool] | None = None,
    fmu_path: Path | None = None,
    record: bool = True,
    progress: bool | Callable[[float], None] = False,
    master: str = "native",
) -> RunResult:
    """Run one scenario and return its summary (always) and trace (if `record`).

    `progress`: True shows a progress bar; a function is called with the simulated time (s) as the walk goes
    (every 0.1 s simulated on the native step, every 1 s on the Python path). `master` chooses the
    implementation of the exchange step (MASTERS); "native" falls back to "python" where the compiled step
    cannot be built (no C compiler), and the provenance says which one ran."""
    if master not in MASTERS:
        raise ValueError(f"simulate(master={master!r}): expected one of {MASTERS}")
    fmu_path = Path(fmu_path) if fmu_path is not None else default_fmu_path()
    setup = _prepare(scenario, overrides, fmu_path, record)
    master_used = master
    if master == "native":
        from .native.library import available

        why_not = available()
        if why_not is not None:
            master_used = f"python (the compiled step is unavailable: {why_not})"
    bar: Any = None
    if callable(progress):
        bar = _ProgressCall(progress)
    elif progress:
        from tqdm import tqdm

        bar = tqdm(total=round(scenario.duration_s), unit="s", desc=scenario.name, leave=False)
    outcome = _Outcome()
    started = wallclock.perf_counter()
    try:
        _initialize(setup, outcome)
        with interrupt.deferred():
            if master_used == "native":
                _step_native(setup, outcome, bar)
            else:
                _step_python(setup, outcome, bar)
    except MechanicsError as exc:
        outcome.stop_reason = f"mechanics solver failed at t = {setup.mech.time:.3f} s: {exc}"
    except ControllerError as exc:
        if not outcome.initialized:  # the FMU refused these parameters (e.g. delays not whole neural steps)
            raise ParamsError(f"{scenario.params_file} (via {setup.source}): the controller FMU refused the "
                              f"parameters: {exc}") from None
        outcome.stop_reason = f"controller FMU error at t = {setup.mech.time:.3f} s: {exc}"
    except KeyboardInterrupt as exc:
        outcome.stop_reason = f"interrupted by {exc.args[0] if exc.args else 'SIGINT'} at t = {setup.mech.time:.3f} s"
        outcome.interrupted = True
    except SystemError as exc:  # a KeyboardInterrupt raised inside the solver's binding (runs/interrupt.py)
        if not isinstance(exc.__cause__ or exc.__context__, KeyboardInterrupt):
            raise
        outcome.stop_reason = f"interrupted at t = {setup.mech.time:.3f} s"
        outcome.interrupted = True
    finally:
        if bar is not None:
            bar.close()
        messages = list(setup.fmu.messages)
        setup.fmu.close()
    wall = wallclock.perf_counter() - started
    return _result(setup, outcome, wall, messages, fmu_path, master_used)


def _prepare(scenario: Scenario, overrides: Mapping[str, float | int | bool] | None, fmu_path: Path,
             record: bool) -> _Setup:
    """Check the parameters, build the body, choose the exchanged and recorded channels, load the FMU."""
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
    n_steps = scenario.n_steps
    inputs = list(ch.FMU_INPUTS)
    schedule = None
    if scenario.supraspinal:  # 3FBL: omega and mu driven every exchange step (docs/cpg.md)
        inputs += ch.SUPRASPINAL_INPUTS
        schedule = np.column_stack(supraspinal_series(scenario.resolved_supraspinal(),
                                                      np.arange(n_steps + 1) * EXCHANGE_STEP_S))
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
    limb_states = fmu.watch_integers(ch.LIMB_STATES) if recorder is not None else None
    return _Setup(scenario, source, params, interface, mech, fmu, inputs, outputs,
                  outputs.index(ch.METABOLIC_ENERGY), schedule, recorder, limb_states,
                  AnalysisSignals.allocate(n_steps + 1))


def _initialize(setup: _Setup, outcome: _Outcome) -> None:
    """Parameters and the first inputs into the FMU, which computes its initial muscle equilibrium from them."""
    u = setup.fmu.inputs
    u[:N_BODY_INPUTS] = setup.mech.controller_values()[:N_BODY_INPUTS]
    if setup.schedule is not None:
        u[ch.I_SUPRASPINAL] = setup.schedule[0]
    setup.fmu.initialize(setup.params, u.copy(), stop_time=setup.scenario.n_steps * EXCHANGE_STEP_S)
    outcome.initialized = True


def _step_python(setup: _Setup, outcome: _Outcome, bar: Any) -> None:
    """The reference exchange step in Python: Mechanics.run calls exchange() before every 1 ms body step."""
    mech, fmu, recorder, signals = setup.mech, setup.fmu, setup.recorder, setup.signals
    h, schedule, i_energy, limb_states = EXCHANGE_STEP_S, setup.schedule, setup.i_energy, setup.limb_states
    u, y = fmu.inputs, fmu.outputs
    clock = wallclock.perf_counter
    outcome.fmu_s = outcome.mechanics_s = 0.0
    mark = clock()  # clock at the end of the last exchange: the body steps from there to the next one

    def observe(n: int, values: list[float]) -> bool:
        """Signals, trace row and fall check at t_n = n h; False (with the stop reason set) if the run ends."""
        t = n * h
        _store_signals(signals, n, t, values, float(y[i_energy]))
        if recorder is not None and n % recorder.every == 0:
            fmu.read_integers()
            recorder.add(t, u, y, limb_states, mech.channel_values())
        outcome.fall_reason = mech.fall_reason()
        if outcome.fall_reason is not None:
            outcome.stop_reason = f"fell at t = {t:.3f} s: {outcome.fall_reason}"
            return False
        return True

    def exchange() -> list[float] | None:
        """One exchange step, called by Mechanics.run before every body step: record, FMU step from t_n to
        t_n + h; returns the torques to hold during the body step, or None to end the run."""
        nonlocal mark
        if interrupt.requested is not None:  # Ctrl-C or SIGTERM in the CLI (runs/interrupt.py)
            outcome.stop_reason = f"interrupted by {interrupt.requested} at t = {mech.step_index * h:.3f} s"
            outcome.interrupted = True
            return None
        values = mech.controller_values()
        c1 = clock()
        outcome.mechanics_s += c1 - mark  # the body step since the last exchange, and reading its sensors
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
        outcome.fmu_s += mark - c2
        if status == FMI2_DISCARD:
            outcome.stop_reason = f"controller FMU discarded the step at t = {t:.3f} s"
            return None
        torques = y[:6].tolist()  # a list of 6 floats: Mechanics takes it as it is
        if not all(map(math.isfinite, torques)):
            outcome.stop_reason = f"controller FMU returned non-finite torques at t = {t:.3f} s"
            return None
        if bar is not None and n % 1000 == 999:
            bar.update(1)
        return torques

    mark = clock()
    # the body advances inside one solver call and asks exchange() for the torques before every step
    mech.run(exchange, setup.scenario.n_steps)
    if outcome.stop_reason is None:  # all n_steps done: the final state
        values = mech.controller_values()
        outcome.mechanics_s += clock() - mark
        observe(mech.step_index, values)


def _step_native(setup: _Setup, outcome: _Outcome, bar: Any) -> None:
    """The compiled exchange step (orchestration/native): the same work as _step_python, in one C call per step."""
    from .native.master import STOP_FMU_ERROR, STOP_MECHANICS, NativeExchange

    recorder = setup.recorder

    def tick() -> bool:  # every 0.1 s simulated: Ctrl-C or SIGTERM (runs/interrupt.py), and the progress
        if isinstance(bar, _ProgressCall):
            bar.at(exchange.step_index * EXCHANGE_STEP_S)
        elif bar is not None and exchange.step_index % 1000 == 999:
            bar.update(1)
        return interrupt.requested is not None

    columns: list[int] = []
    if recorder is not None:
        columns = recorder.column_sources()
    signals = setup.signals
    exchange = NativeExchange(
        setup.mech, setup.fmu.native_handles(), i_energy=setup.i_energy, schedule=setup.schedule,
        signals=[signals.time, signals.com_x, signals.grf_left, signals.grf_right, signals.knee_left,
                 signals.knee_right, signals.energy],
        record=recorder is not None, every=recorder.every if recorder is not None else 1, column_source=columns,
        trace_time=recorder.time if recorder is not None else None,
        trace_values=recorder.values if recorder is not None else None, tick=tick)
    try:
        setup.mech.run_compiled(exchange, setup.scenario.n_steps)
        if recorder is not None:
            recorder.rows = exchange.rows
        stop = exchange.stop
        if stop == STOP_FMU_ERROR:
            call, status = exchange.failed_call()
            setup.fmu.raise_for(status, call)
        if stop == STOP_MECHANICS:
            raise MechanicsError(exchange.message)
        if stop:
            outcome.stop_reason = exchange.message
            outcome.fall_reason = exchange.fall_reason or None
        elif interrupt.requested is not None and setup.mech.step_index < setup.scenario.n_steps:
            outcome.stop_reason = f"interrupted by {interrupt.requested} at t = {setup.mech.time:.3f} s"
            outcome.interrupted = True
    finally:
        exchange.close()


def _result(setup: _Setup, outcome: _Outcome, wall: float, messages: list[str], fmu_path: Path,
            master: str) -> RunResult:
    """Summary, timing, provenance and trace of a finished (or stopped) run."""
    n = setup.mech.step_index
    h = EXCHANGE_STEP_S
    summary = summarise(setup.signals.upto(n), stop_reason=outcome.stop_reason, fall_reason=outcome.fall_reason)
    summary["wall_time_s"] = wall
    summary["realtime_factor"] = (n * h) / wall if wall > 0 else math.inf
    timing = StepTiming(n_steps=n, wall_s=wall, fmu_s=outcome.fmu_s, mechanics_s=outcome.mechanics_s)
    provenance = {
        "scenario": setup.scenario.to_provenance(),
        "parameters": setup.params,
        "fmu": {"path": str(fmu_path), "guid": setup.interface.guid},
        "exchange_step_s": h,
        "master": master,
        "mechanics": setup.mech.engine(),
    }
    trace = setup.recorder.trace() if setup.recorder is not None else None
    result = RunResult(summary=summary, trace=trace, stop_reason=outcome.stop_reason, fmu_messages=messages,
                       provenance=provenance, timing=timing, interrupted=outcome.interrupted)
    if outcome.interrupted:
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
