"""A small fmpy master for the tests: one instance, preallocated value references."""

from __future__ import annotations

import ctypes
import math
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE

H = 0.001
DEG = math.pi / 180.0
INPUTS = [f"{leg}.{joint}.{q}" for leg in ("left", "right") for q in ("angle", "angular_velocity")
          for joint in ("hip", "knee", "ankle")] + ["trunk.pitch", "trunk.pitch_rate", "left.ground_force",
                                                     "right.ground_force"]
COL = {name: i for i, name in enumerate(INPUTS)}


def scripted_inputs(n: int) -> np.ndarray:
    """A deterministic gait-like input sequence (n x 16): legs alternate stance and swing every 0.3 s
    with double support, joint angles oscillate, the trunk sways."""
    t = np.arange(n) * H
    u = np.zeros((n, len(INPUTS)))
    for leg, phase in (("left", 0.0), ("right", math.pi)):
        s = np.sin(2 * math.pi * t / 0.6 + phase)
        c = np.cos(2 * math.pi * t / 0.6 + phase)
        u[:, COL[f"{leg}.hip.angle"]] = (170 + 20 * s) * DEG
        u[:, COL[f"{leg}.knee.angle"]] = (160 + 15 * c) * DEG
        u[:, COL[f"{leg}.ankle.angle"]] = (90 + 10 * s) * DEG
        u[:, COL[f"{leg}.hip.angular_velocity"]] = 20 * DEG * 2 * math.pi / 0.6 * c
        u[:, COL[f"{leg}.knee.angular_velocity"]] = -15 * DEG * 2 * math.pi / 0.6 * s
        u[:, COL[f"{leg}.ankle.angular_velocity"]] = 10 * DEG * 2 * math.pi / 0.6 * c
        u[:, COL[f"{leg}.ground_force"]] = np.where(s > -0.2, 800.0 * (s + 0.2), 0.0)
    u[:, COL["trunk.pitch"]] = 0.1 + 0.05 * np.sin(2 * math.pi * t / 0.3)
    u[:, COL["trunk.pitch_rate"]] = 0.05 * 2 * math.pi / 0.3 * np.cos(2 * math.pi * t / 0.3)
    return u


class Controller:
    """fmpy FMU2Slave wrapper that records the logger messages."""

    def __init__(self, fmu_path: Path, unzip_dir: str | None = None, name: str = "controller") -> None:
        self.md = read_model_description(str(fmu_path))
        self.unzip_dir = unzip_dir or extract(str(fmu_path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.types = {v.name: v.type for v in self.md.modelVariables}
        self.outputs_real = [v.name for v in self.md.modelVariables if v.causality == "output" and v.type == "Real"]
        # Enumerations (limb states) are Integers on the FMI API
        self.outputs_int = [v.name for v in self.md.modelVariables
                            if v.causality == "output" and v.type in ("Integer", "Enumeration")]
        self.messages: list[str] = []
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzip_dir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self._logger = fmi2CallbackLoggerTYPE(self._log)
        callbacks = fmi2CallbackFunctions()
        callbacks.logger = self._logger
        callbacks.allocateMemory = ctypes.CFUNCTYPE(ctypes.c_void_p, ctypes.c_size_t, ctypes.c_size_t)(0)
        callbacks.freeMemory = ctypes.CFUNCTYPE(None, ctypes.c_void_p)(0)
        self.fmu.instantiate(callbacks=callbacks)
        self.in_vrs = [self.vr[n] for n in INPUTS]
        self.out_vrs = [self.vr[n] for n in self.outputs_real]
        self.int_vrs = [self.vr[n] for n in self.outputs_int]
        self.n = 0

    def _log(self, env, instance, status, category, message) -> None:  # noqa: ANN001
        self.messages.append(f"{category.decode()}: {message.decode()}")

    def start(self, first_inputs: np.ndarray, parameters: dict[str, float] | None = None) -> None:
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.set(parameters or {})
        self.fmu.setReal(self.in_vrs, list(map(float, first_inputs)))
        self.fmu.exitInitializationMode()
        self.n = 0

    def set(self, values: dict[str, float | int | bool]) -> None:
        for name, value in values.items():
            kind = self.types[name]
            if kind == "Real":
                self.fmu.setReal([self.vr[name]], [float(value)])
            elif kind in ("Integer", "Enumeration"):
                self.fmu.setInteger([self.vr[name]], [int(value)])
            else:
                self.fmu.setBoolean([self.vr[name]], [bool(value)])

    def step(self, inputs: np.ndarray) -> np.ndarray:
        """Set inputs at t_n, step to t_{n+1}, return all Real outputs then the Integer ones."""
        self.fmu.setReal(self.in_vrs, list(map(float, inputs)))
        self.fmu.doStep(currentCommunicationPoint=self.n * H, communicationStepSize=H)
        self.n += 1
        return self.outputs()

    def outputs(self) -> np.ndarray:
        return np.array(self.fmu.getReal(self.out_vrs) + [float(x) for x in self.fmu.getInteger(self.int_vrs)])

    def run(self, inputs: np.ndarray) -> np.ndarray:
        return np.array([self.step(row) for row in inputs])

    def column(self, name: str) -> int:
        names = self.outputs_real + self.outputs_int
        return names.index(name)

    def close(self) -> None:
        self.fmu.terminate()
        self.fmu.freeInstance()
