"""Any positive communication step (docs/controller.md "Time stepping"): the FMU advances its fixed internal
grid through every grid point inside (t, t + h] and holds its outputs in between.

- 1 ms steps split into random pieces (tiny ones included) give bitwise the 1 ms outputs at every 1 ms point;
- the final 2.19e-13 s step that OMSimulator takes to land on stopTime is a legal no-op;
- fmpy.simulate_fmu with a 0.3 ms step runs;
- a walk's body signals replayed at 0.3 ms and at a random mix of step sizes give the same gait cycles as
  at 1 ms (reflexwalk.compare's cycle comparison, docs/compare.md).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmu_driver import INPUTS, Controller, H, scripted_inputs

from reflexwalk.compare.gait import compare_walks
from reflexwalk.resources import scenarios_dir
from reflexwalk.runs.trace_io import Trace
from reflexwalk.scenario import load_scenario
from reflexwalk.simulation import simulate


def test_random_splits_of_1_ms_steps_are_bitwise_the_1_ms_outputs(fmu_path) -> None:  # noqa: ANN001
    u = scripted_inputs(300)
    ref = Controller(fmu_path, name="ref")
    ref.start(u[0])
    split = Controller(fmu_path, unzip_dir=ref.unzip_dir, name="split")
    split.start(u[0])
    rng = np.random.default_rng(11)
    pieces = 0
    # metabolic power is the mean over the grid steps of the last step that crossed any, so it differs when
    # the 1 ms is split; the energy (its integral) and every other output are bitwise the same
    names = split.outputs_real + split.outputs_int
    same = np.array(["metabolic_power" not in n and n != "metabolic.power" for n in names])
    for n in range(len(u)):
        expected = ref.step(u[n])
        split.fmu.setReal(split.in_vrs, list(map(float, u[n])))
        t, end = n * H, (n + 1) * H
        while True:
            h = float(rng.choice([2e-13, 1e-4, 3e-4, 4.9e-4, 5e-4, 7e-4]))
            if t + h >= end - 1e-12:
                h = end - t  # the last piece lands on the 1 ms point
            split.fmu.doStep(t, h)
            pieces += 1
            t = end if h == end - t else t + h
            if t >= end - 1e-12:
                break
        np.testing.assert_array_equal(split.outputs()[same], expected[same])
    assert pieces > 3 * len(u)  # the steps really were split
    ref.close()
    split.close()


def test_omsimulator_final_tiny_step_is_a_no_op(fmu_path) -> None:  # noqa: ANN001
    u = scripted_inputs(2000)
    ref = Controller(fmu_path, name="ref")
    ref.start(u[0])
    c = Controller(fmu_path, unzip_dir=ref.unzip_dir, name="oms")
    c.fmu.setupExperiment(startTime=0.0, stopTime=2.0)
    c.fmu.enterInitializationMode()
    c.fmu.setReal(c.in_vrs, list(map(float, u[0])))
    c.fmu.exitInitializationMode()
    t = 0.0
    for n in range(len(u)):  # an accumulating master: t += h, as OMSimulator does
        expected = ref.step(u[n])
        c.fmu.setReal(c.in_vrs, list(map(float, u[n])))
        c.fmu.doStep(t, H)
        t += H
        np.testing.assert_array_equal(c.outputs(), expected)
    assert 0.0 < 2.0 - t < 1e-12  # the accumulated time falls short of stopTime
    held = c.outputs()
    c.fmu.doStep(t, 2.0 - t)
    np.testing.assert_array_equal(c.outputs(), held)  # no grid point inside: outputs held
    assert c.fmu.getRealStatus(2) == 2.0  # fmi2LastSuccessfulTime
    ref.close()
    c.close()


def test_fmpy_simulate_with_a_0_3_ms_step(fmu_path) -> None:  # noqa: ANN001
    result = simulate_fmu(str(fmu_path), stop_time=0.5, step_size=0.0003, output_interval=0.0003,
                          output=["left.hip.torque"])
    assert len(result) > 1000
    assert np.all(np.isfinite(result["left.hip.torque"]))


# --- gait level: a walk's body signals replayed at other step sizes ------------------------------------
WALK_S = 5.0
COMPARED = ["left.hip.torque", "left.knee.torque", "left.ankle.torque", "right.hip.torque", "right.knee.torque",
            "right.ankle.torque", "left.SOL.activation", "left.VAS.activation", "left.HF.activation",
            "right.SOL.activation", "right.VAS.activation", "right.HF.activation", "metabolic.energy"]


@pytest.fixture(scope="module")
def walk(fmu_path):  # noqa: ANN001, ANN201
    """A 5 s closed-loop walk at 1 ms: the body signals the FMU saw and its outputs."""
    scenario = load_scenario(scenarios_dir() / "walk_flat.toml")
    scenario = dataclasses.replace(scenario, duration_s=WALK_S)
    result = simulate(scenario, fmu_path=fmu_path)
    assert result.stop_reason is None, result.stop_reason
    trace = result.trace
    # row n + 1 holds the inputs set at t_n (the trace row n records the inputs of the step that ended at t_n)
    inputs = np.column_stack([trace[name][1:] for name in INPUTS])
    return trace, inputs


def _replay(fmu_path, inputs: np.ndarray, points: np.ndarray, name: str) -> Trace:  # noqa: ANN001
    """Drive the FMU open loop through the communication points `points` (from 0), with the body signals
    linearly interpolated at each point."""
    t_body = np.arange(len(inputs)) * H
    c = Controller(fmu_path, name=name)
    c.start(inputs[0])
    times, rows = [], []
    names = c.outputs_real + c.outputs_int
    cols = [names.index(n) for n in COMPARED]
    u = np.column_stack([np.interp(points, t_body, inputs[:, j]) for j in range(inputs.shape[1])])
    forces = u[:, [INPUTS.index(f"{s}.ground_force") for s in ("left", "right")]]
    for k in range(len(points) - 1):
        t = float(points[k])
        c.fmu.setReal(c.in_vrs, u[k].tolist())
        c.fmu.doStep(t, float(points[k + 1]) - t)
        t = float(points[k + 1])
        times.append(t)
        rows.append(np.concatenate([c.outputs()[cols], forces[k + 1]]))
    c.close()
    return Trace(time=np.array(times), names=COMPARED + ["left.ground_force", "right.ground_force"],
                 values=np.array(rows), source=name)


@pytest.fixture(scope="module")
def replay_1ms(fmu_path, walk) -> Trace:  # noqa: ANN001
    _, inputs = walk
    return _replay(fmu_path, inputs, np.arange(len(inputs)) * H, "1 ms")


def test_1_ms_replay_reproduces_the_closed_loop_run_bitwise(walk, replay_1ms: Trace) -> None:  # noqa: ANN001
    trace, inputs = walk
    n = len(inputs) - 1
    replay = replay_1ms
    for name in ("left.knee.torque", "right.ankle.torque", "left.SOL.activation"):
        np.testing.assert_array_equal(replay[name], trace[name][1:n + 1], err_msg=name)


def _points_to(total: float, pick) -> np.ndarray:  # noqa: ANN001
    """Communication points from 0 to total, accumulated as a master does (t += h)."""
    points, t = [0.0], 0.0
    while t < total - 1e-9:
        t += min(pick(), total - t)
        points.append(t)
    return np.array(points)


@pytest.mark.parametrize("kind", ["0.3 ms", "random mix"])
def test_other_step_sizes_give_the_same_gait_cycles(fmu_path, walk, replay_1ms: Trace, kind: str) -> None:  # noqa: ANN001
    _, inputs = walk
    total = (len(inputs) - 1) * H
    base = replay_1ms
    rng = np.random.default_rng(5)
    if kind == "0.3 ms":
        points = _points_to(total, lambda: 3e-4)
    else:  # 0.05 to 1.7 ms, with tiny steps like a master landing on event times
        points = _points_to(total, lambda: float(rng.choice([2e-13, rng.uniform(5e-5, 1.7e-3)], p=[0.05, 0.95])))
    new = _replay(fmu_path, inputs, points, kind)
    result = compare_walks(base, new, COMPARED)
    failed = [c.name for c in result.channels.values() if not c.passed]
    failed += [m.name for m in result.metrics.values() if not m.passed]
    failed += [f"{e.side}.{e.kind}" for e in result.events if not e.passed]
    assert not failed, failed
    assert min(len(s) for s in result.base_walk.spans.values()) >= 2  # at least two full cycles per foot
