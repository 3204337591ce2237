"""`reflexwalk export fmu`: one container FMU (fmu-manipulation-toolbox) holding the controller and the body,
stepped inside at 1 ms controller first; fmpy.simulate_fmu walks the native master's walk bit for bit."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from reflexwalk.runs import channels as ch
from reflexwalk.scenario import Scenario
from reflexwalk.simulation import simulate

pytest.importorskip("fmu_manipulation_toolbox", reason="the container is built with fmu-manipulation-toolbox")


@pytest.fixture(scope="module")
def walker_fmu(tmp_path_factory: pytest.TempPathFactory, walk_flat: Scenario, controller_fmu: Path) -> Path:
    from reflexwalk.export.container import build_container_fmu

    return build_container_fmu(walk_flat, tmp_path_factory.mktemp("container") / "walker.fmu", controller_fmu)


def test_the_container_passes_fmpy_validation_and_exposes_the_cpg_inputs(walker_fmu: Path) -> None:
    from fmpy import read_model_description
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(walker_fmu)) == []
    variables = {v.name: v for v in read_model_description(str(walker_fmu)).modelVariables}
    assert [n for n, v in variables.items() if v.causality == "input"] == ch.SUPRASPINAL_INPUTS
    assert {*ch.TORQUES, *ch.FMU_INPUTS, "body.com.x", "body.hip.height", "metabolic.energy"} <= set(variables)


def test_the_container_passes_the_fmutool_checker(walker_fmu: Path) -> None:
    fmutool = Path(sys.executable).with_name("fmutool")
    out = subprocess.run([str(fmutool), "-input", str(walker_fmu), "-check"], capture_output=True, text=True,
                         timeout=120)
    text = out.stdout + out.stderr
    assert "seems to be compliant with FMI-2.0" in text and "No semantic error" in text, text


def test_fmpy_simulates_it_three_seconds_as_the_native_master(walker_fmu: Path, walk_flat: Scenario) -> None:
    """fmpy records the container's outputs at t_n after its step to t_n: the body's state at t_n (the master's
    trace row n) and the torques the body held from t_n-1 (the master's trace row n). The sensors the controller
    read at t_n are the master's row n + 1 (its inputs are recorded after the step that used them)."""
    import fmpy

    names = [*ch.FMU_INPUTS, *ch.TORQUES, "body.com.x", "body.com.vx", "body.hip.height"]
    result = fmpy.simulate_fmu(str(walker_fmu), stop_time=3.0, output=names, output_interval=0.001)
    reference = simulate(dataclasses.replace(walk_flat, duration_s=3.0), master="python").trace
    n = len(reference.time)
    assert len(result) == n
    assert np.array_equal(result["time"], reference.time)

    def column(name: str) -> np.ndarray:
        return reference.values[:, reference.names.index(name)]

    for name in (*ch.TORQUES, "body.com.x", "body.com.vx"):
        assert np.array_equal(result[name], column(name)), name
    for name in ch.FMU_INPUTS:
        assert np.array_equal(result[name][:-1], column(name)[1:]), name
    assert result["body.hip.height"].min() > 0.8
    assert result["body.com.x"][-1] > 3.0


def test_libcosim_runs_the_container_as_the_native_master(walker_fmu: Path, walk_flat: Scenario) -> None:
    """libcosim steps the FMUs of an SSP in parallel (a 1 ms longer loop delay, docs/fmu_walker.md); the container
    as its one slave keeps the master's order inside, so libcosim walks the native master's walk bit for bit.
    Its observer reads the values after each step: row k is the master's row k + 1."""
    pytest.importorskip("libcosimpy", reason="libcosim runs through libcosimpy")
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.ERROR)
    execution = CosimExecution.from_step_size(step_size=1_000_000)  # ns
    index = execution.add_local_slave(local_slave=CosimLocalSlave(fmu_path=str(walker_fmu), instance_name="walker"))
    refs = {v.name.decode(): v.reference for v in execution.slave_variables(index)}
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer=observer)
    names = [*ch.TORQUES, "body.com.x", "body.com.vx"]
    rows = []
    for _ in range(2000):
        assert execution.step()
        rows.append(observer.last_real_values(index, [refs[n] for n in names]))
    reference = simulate(dataclasses.replace(walk_flat, duration_s=2.0), master="native").trace
    expected = np.column_stack([reference.values[1:, reference.names.index(n)] for n in names])
    assert np.array_equal(np.array(rows), expected)
    assert rows[-1][names.index("body.com.x")] > 2.0
