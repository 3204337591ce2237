"""libcosimpy master for the interop test: same schedule as fmu_driver (inputs held from t_n)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from fmu_driver import INPUTS

STEP_NS = 1_000_000  # 1 ms


def run_libcosim(fmu_path: Path, inputs: np.ndarray, output_names: list[str]) -> np.ndarray:
    """Runs the FMU in libcosim: initial inputs as initial values, then one override per step."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.ERROR)
    ex = CosimExecution.from_step_size(step_size=STEP_NS)
    idx = ex.add_local_slave(CosimLocalSlave(fmu_path=str(fmu_path), instance_name="controller"))
    vr = {v.name.decode(): v.reference for v in ex.slave_variables(idx)}
    for name, value in zip(INPUTS, inputs[0], strict=True):
        ex.real_initial_value(idx, vr[name], float(value))
    observer = CosimObserver.create_last_value()
    ex.add_observer(observer=observer)
    manipulator = CosimManipulator.create_override()
    ex.add_manipulator(manipulator=manipulator)
    in_vrs = [vr[n] for n in INPUTS]
    out_vrs = [vr[n] for n in output_names]
    rows = []
    for row in inputs:
        manipulator.slave_real_values(idx, in_vrs, [float(x) for x in row])
        assert ex.step()
        rows.append(observer.last_real_values(idx, out_vrs))
    return np.array(rows)
