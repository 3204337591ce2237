"""The exported walker run by each tool, as a Trace with the channels the gait analysis reads (for the gait
comparisons of the slow tests and the real-time factors of docs/fmu_walker.md)."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from reflexwalk.runs import channels as ch
from reflexwalk.runs.trace_io import Trace

STEP_NS = 1_000_000
BODY_CHANNELS = [*ch.FMU_INPUTS, "body.com.x", "body.com.y", "body.com.vx", "body.hip.height", "pose.HAT.y"]
CONTROLLER_CHANNELS = [*ch.TORQUES, ch.METABOLIC_ENERGY]


def libcosim_run(ssp: Path, duration_s: float) -> tuple[Trace, float]:
    """The SSP in libcosim, every 1 ms step recorded; (trace, wall seconds of the stepping alone)."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.ERROR)
    execution = CosimExecution.from_ssp_file(ssp_path=str(ssp))
    index = {info.name.decode(): info.index for info in execution.slave_infos()}
    refs = {slave: {v.name.decode(): v.reference for v in execution.slave_variables(i)}
            for slave, i in index.items()}
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer=observer)
    body_refs = [refs["body"][n] for n in BODY_CHANNELS]
    ctrl_refs = [refs["controller"][n] for n in CONTROLLER_CHANNELS]
    n = round(duration_s * 1000)
    rows = np.empty((n, len(BODY_CHANNELS) + len(CONTROLLER_CHANNELS)))
    started = time.perf_counter()
    for k in range(n):
        if not execution.step():
            rows = rows[:k]
            break
        rows[k, :len(BODY_CHANNELS)] = observer.last_real_values(index["body"], body_refs)
        rows[k, len(BODY_CHANNELS):] = observer.last_real_values(index["controller"], ctrl_refs)
    wall = time.perf_counter() - started
    times = (np.arange(len(rows)) + 1) * 1e-3
    return Trace(times, BODY_CHANNELS + CONTROLLER_CHANNELS, rows, source=f"libcosim {ssp.name}"), wall


def container_run(fmu: Path, duration_s: float) -> tuple[Trace, float]:
    """The container FMU in fmpy.simulate_fmu, output every 1 ms; (trace, wall seconds of the whole call)."""
    import fmpy

    names = BODY_CHANNELS + CONTROLLER_CHANNELS
    started = time.perf_counter()
    result = fmpy.simulate_fmu(str(fmu), stop_time=duration_s, output=names, output_interval=0.001)
    wall = time.perf_counter() - started
    values = np.column_stack([result[n] for n in names])
    return Trace(result["time"], names, values, source=f"fmpy {fmu.name}"), wall
