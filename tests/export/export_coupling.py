"""A small fmpy master for the two FMUs, as simulation.py couples the controller and the body: per 1 ms step,
the body's outputs at t_n into the controller, the controller's doStep, its torques into the body, the body's
doStep (docs/conventions.md, "One exchange step")."""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import (
    FMU2Slave,
    calloc,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    free,
)

from reflexwalk.runs import channels as ch

H = 0.001


@dataclass
class CoupledRun:
    time: np.ndarray
    torques: np.ndarray  # (n, 6): the controller's torques of step n (held during the body's step n)
    sensors: np.ndarray  # (n, 16): the body's outputs at t_n, the controller's inputs of step n
    outputs: dict[str, np.ndarray] = field(default_factory=dict)  # the extra body outputs at t_n
    messages: list[str] = field(default_factory=list)


class Fmu:
    """One FMU instance through fmpy's FMU2Slave, with its log lines kept."""

    def __init__(self, path: Path, instance: str, messages: list[str]) -> None:
        self.folder = tempfile.mkdtemp(prefix="rw-export-test-")
        extract(str(path), self.folder)
        self.md = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.slave = FMU2Slave(guid=self.md.guid, unzipDirectory=self.folder,
                               modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=instance)

        def log(component, name, status, category, message) -> None:  # noqa: ANN001
            messages.append(f"{name.decode()}: {message.decode()}")

        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = fmi2CallbackLoggerTYPE(log)
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self.slave.instantiate(loggingOn=True, callbacks=self.callbacks)

    def refs(self, names: list[str]) -> list[int]:
        return [self.vr[n] for n in names]

    def close(self) -> None:
        try:
            self.slave.terminate()
        except Exception:  # noqa: BLE001 - an instance in the error state refuses fmi2Terminate
            pass
        self.slave.freeInstance()
        shutil.rmtree(self.folder, ignore_errors=True)


class CouplingError(RuntimeError):
    """An FMU call failed; the message ends with the FMUs' log lines."""


def run_coupled(controller_fmu: Path, body_fmu: Path, params: Mapping[str, float | int | bool], n_steps: int,
                extra: list[str] = (), connect: Mapping[str, str] | None = None) -> CoupledRun:
    """`n_steps` exchange steps of the two FMUs; `connect` maps controller input -> body output (default: by
    name), to test wrong connections."""
    messages: list[str] = []
    ctrl = Fmu(controller_fmu, "controller", messages)
    body = Fmu(body_fmu, "body", messages)
    connect = dict(connect or {name: name for name in ch.FMU_INPUTS})
    try:
        vr_sensors_out = body.refs([connect[n] for n in ch.FMU_INPUTS])
        vr_sensors_in = ctrl.refs(ch.FMU_INPUTS)
        vr_torques_out = ctrl.refs(ch.TORQUES)
        vr_torques_in = body.refs(ch.TORQUES)
        vr_extra = body.refs(list(extra))
        stop = n_steps * H
        body.slave.setupExperiment(startTime=0.0, stopTime=stop)
        body.slave.enterInitializationMode()
        body.slave.exitInitializationMode()
        ctrl.slave.setupExperiment(startTime=0.0, stopTime=stop)
        ctrl.slave.enterInitializationMode()
        iface = {v.name: v for v in ctrl.md.modelVariables}
        for name, value in params.items():
            vr = [iface[name].valueReference]
            kind = iface[name].type
            if kind == "Real":
                ctrl.slave.setReal(vr, [float(value)])
            elif kind == "Integer" or kind == "Enumeration":
                ctrl.slave.setInteger(vr, [int(value)])
            elif kind == "Boolean":
                ctrl.slave.setBoolean(vr, [bool(value)])
        ctrl.slave.setReal(vr_sensors_in, body.slave.getReal(vr_sensors_out))
        ctrl.slave.exitInitializationMode()
        time = np.arange(n_steps) * H
        torques = np.empty((n_steps, 6))
        sensors = np.empty((n_steps, 16))
        extras = np.empty((n_steps, len(vr_extra)))
        for n in range(n_steps):
            t = n * H
            s = body.slave.getReal(vr_sensors_out)
            sensors[n] = s
            extras[n] = body.slave.getReal(vr_extra) if vr_extra else []
            ctrl.slave.setReal(vr_sensors_in, s)
            ctrl.slave.doStep(currentCommunicationPoint=t, communicationStepSize=H)
            tau = ctrl.slave.getReal(vr_torques_out)
            torques[n] = tau
            body.slave.setReal(vr_torques_in, tau)
            body.slave.doStep(currentCommunicationPoint=t, communicationStepSize=H)
        return CoupledRun(time, torques, sensors, {name: extras[:, i] for i, name in enumerate(extra)}, messages)
    except Exception as exc:
        raise CouplingError("\n".join([str(exc), *messages])) from exc
    finally:
        body.close()
        ctrl.close()
