"""The master's FMU driver: FMU log lines reach error messages; fmpy's own callbacks stay intact."""

import gc
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from reflexwalk.controller import ControllerError, ControllerFmu
from reflexwalk.runs import channels as ch
from reflexwalk.simulation import default_fmu_path


@pytest.fixture(scope="module")
def fmu() -> Path:
    return default_fmu_path()


def _first_inputs() -> np.ndarray:
    u = np.zeros(len(ch.FMU_INPUTS))
    u[ch.I_ANGLES] = [3.05, 3.05, 1.48, 2.44, 3.05, 1.57]
    u[ch.I_GRF_LEFT] = 784.8
    return u


def test_refused_parameter_reports_the_fmu_log_line(fmu: Path) -> None:
    with ControllerFmu(fmu, ch.FMU_INPUTS, ch.TORQUES) as c, pytest.raises(ControllerError) as info:
        c.initialize({"muscle.SOL.F_max": -1.0}, _first_inputs())
    message = str(info.value)
    assert "muscle.SOL.F_max" in message and "-1" in message


def test_step_returns_finite_torques(fmu: Path) -> None:
    with ControllerFmu(fmu, ch.FMU_INPUTS, ch.TORQUES) as c:
        c.initialize({}, _first_inputs())
        for n in range(20):
            assert c.step(n * 1e-3, 1e-3) == 0
        assert np.all(np.isfinite(c.outputs)) and np.any(c.outputs != 0.0)


def test_fmpy_default_logger_still_works_after_a_driver_is_gone(fmu: Path) -> None:
    """Regression: the driver once registered fmpy's process-wide logger proxy, and a later wrong-GUID
    instantiation with fmpy's default callbacks then called a freed Python callback (segfault)."""
    ControllerFmu(fmu, ch.FMU_INPUTS, ch.TORQUES).close()
    gc.collect()
    md = read_model_description(str(fmu))
    slave = FMU2Slave(guid="{00000000-0000-0000-0000-000000000000}", unzipDirectory=extract(str(fmu)),
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="x")
    with pytest.raises(Exception, match="instantiate"):
        slave.instantiate()
