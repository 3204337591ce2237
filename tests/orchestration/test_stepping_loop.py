"""The master's stepping loop (Mechanics.run with the exchange in its callback) reads the body through
Mechanics.controller_values(): the same numbers as through Sensors, in the layout of the FMU inputs."""

import dataclasses
import fnmatch
import json
import math
from pathlib import Path

import numpy as np

from reflexwalk.gait.metrics import AnalysisSignals
from reflexwalk.mechanics import Mechanics, MechanicsConfig, Push
from reflexwalk.runs import channels as ch
from reflexwalk.scenario import load_scenario
from reflexwalk.simulation import N_BODY_INPUTS, _store_signals, simulate

FLAT = Path(__file__).resolve().parents[2] / "scenarios" / "walk_flat.toml"


def body_inputs_from_sensors(mech: Mechanics) -> np.ndarray:
    """The FMU inputs filled field by field from a Sensors record, by channel index."""
    s = mech.sensors()
    u = np.zeros(len(ch.FMU_INPUTS))
    u[ch.I_ANGLES] = s.joint_angle
    u[ch.I_VELOCITIES] = s.joint_velocity
    u[ch.I_PITCH] = s.trunk_pitch
    u[ch.I_PITCH_RATE] = s.trunk_pitch_rate
    u[ch.I_GRF_LEFT] = s.grf[0, 1]
    u[ch.I_GRF_RIGHT] = s.grf[1, 1]
    return u


def test_controller_values_fill_the_fmu_inputs_and_signals_like_sensors() -> None:
    assert N_BODY_INPUTS == len(ch.FMU_INPUTS)
    mech = Mechanics(MechanicsConfig(pushes=[Push(40.0, 0.0, 0.05)]))
    a, b = AnalysisSignals.allocate(60), AnalysisSignals.allocate(60)
    rng = np.random.default_rng(1)
    for n in range(60):
        values = mech.controller_values()
        u = np.zeros(len(ch.FMU_INPUTS))
        u[:N_BODY_INPUTS] = values[:N_BODY_INPUTS]
        assert u.tobytes() == body_inputs_from_sensors(mech).tobytes()
        a.store(n, n * 1e-3, mech.sensors(), 1.5 * n)
        _store_signals(b, n, n * 1e-3, values, 1.5 * n)
        mech.step(rng.normal(0.0, 10.0, 6))
    for field in dataclasses.fields(AnalysisSignals):
        assert getattr(a, field.name).tobytes() == getattr(b, field.name).tobytes(), field.name


def test_recorded_and_unrecorded_runs_agree_to_the_bit() -> None:
    # record=True also reads the full Sensors every step; the summary (centre of mass, forces, knees) is the same
    scenario = dataclasses.replace(load_scenario(FLAT), duration_s=1.5)
    recorded, plain = simulate(scenario, record=True), simulate(scenario, record=False)
    assert plain.trace is None and recorded.trace is not None
    for result in (recorded, plain):
        result.summary.pop("wall_time_s")
        result.summary.pop("realtime_factor")
    assert json.dumps(recorded.summary, sort_keys=True) == json.dumps(plain.summary, sort_keys=True)
    assert recorded.stop_reason is None and plain.timing.n_steps == 1500
    # the Python reference path splits its wall time into FMU, mechanics and master; the native step cannot
    assert plain.timing.per_step_us()["total"] > 0.0 and math.isnan(plain.timing.per_step_us()["fmu"])
    split = simulate(scenario, record=False, master="python").timing.per_step_us()
    assert min(split.values()) > 0.0
    assert abs(split["fmu"] + split["mechanics"] + split["master"] - split["total"]) < 1e-6 * split["total"]


def test_channel_values_are_the_sensor_fields_to_the_bit() -> None:
    # the master records Mechanics.channel_values() instead of building Sensors: same numbers, same order
    mech = Mechanics(MechanicsConfig(pushes=[Push(40.0, 0.0, 0.05)]))
    rng = np.random.default_rng(2)
    for n in range(40):
        if n % 2:
            mech.controller_values()  # channel_values reuses its linear maps at the same step
        s = mech.sensors()
        expected = np.concatenate((s.com_position, s.com_velocity, s.grf[:, 0], s.contact_points.ravel(),
                                   [s.kinetic_energy, s.potential_energy], mech.segment_poses().ravel()))
        got = np.array(mech.channel_values())
        assert len(got) == len(ch.MECHANICS_CHANNELS)
        assert got.tobytes() == expected.tobytes()
        mech.step(rng.normal(0.0, 10.0, 6))


def test_a_channel_selection_records_the_same_values_as_the_full_trace() -> None:
    scenario = dataclasses.replace(load_scenario(FLAT), duration_s=0.3)
    patterns = ["*.torque", "body.com.x", "right.limb_state", "left.GAS.*", "pose.HAT.angle", "trunk.pitch"]
    chosen = dataclasses.replace(scenario, record=dataclasses.replace(scenario.record, channels=patterns,
                                                                      interval_s=0.002))
    full, part = simulate(scenario).trace, simulate(chosen).trace
    assert part.names == [n for n in full.names if any(fnmatch.fnmatchcase(n, p) for p in patterns)]
    assert len(part.names) > 9 and part.time.tobytes() == full.time[::2].tobytes()
    for name in part.names:
        assert part[name].tobytes() == full[name][::2].tobytes(), name


def test_progress_function_gets_the_simulated_time_on_both_paths() -> None:
    # simulate(progress=function): the CLI's progress line off a terminal shows how far the walk is and the time left
    scenario = dataclasses.replace(load_scenario(FLAT), duration_s=2.0)
    for master, step in (("native", 0.1), ("python", 1.0)):  # how often each path reports
        seen: list[float] = []
        simulate(scenario, record=False, master=master, progress=seen.append)
        assert seen == sorted(seen) and len(seen) >= 2, master
        assert 2.0 - step <= seen[-1] <= 2.0 and max(np.diff(seen)) <= step + 1e-9, (master, seen)


def test_heartbeat_says_how_far_and_the_time_left() -> None:
    import io
    import time as clock

    from reflexwalk.runs.progress import heartbeat

    class Pipe(io.StringIO):
        def isatty(self) -> bool:
            return False

    stream = Pipe()
    with heartbeat("reflexwalk run: walk_flat", interval_s=0.05, stream=stream, done=lambda: (5.0, 20.0)):
        clock.sleep(0.2)
    line = stream.getvalue().splitlines()[0]
    assert line.startswith("reflexwalk run: walk_flat: ") and ", 5 of 20 s simulated, about " in line
    assert line.endswith(" left")
