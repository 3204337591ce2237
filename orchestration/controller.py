"""The controller FMU as the master drives it: instantiate, parametrise, initialise, step, free.

The hot path (`step`) makes exactly one `fmi2SetReal`, one `fmi2DoStep` and one `fmi2GetReal` call through
preallocated ctypes arrays (an fmpy call costs per call, not per value: benchmarks/bench_fmu.py), and checks
the status codes itself, because fmpy's checked wrappers raise on `fmi2Discard` too.
"""

from __future__ import annotations

import atexit
import ctypes
import os
import shutil
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from fmpy import extract
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2Boolean,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2Integer,
    fmi2Real,
    fmi2ValueReference,
)
from fmpy.fmi2 import calloc as _calloc
from fmpy.fmi2 import free as _free

from .fmu_interface import FmuInterface, read_interface

FMI2_OK, FMI2_WARNING, FMI2_DISCARD, FMI2_ERROR, FMI2_FATAL = range(5)
_STATUS = ["ok", "warning", "discard", "error", "fatal", "pending"]


def _address(function: ctypes._CFuncPtr) -> int:
    return ctypes.cast(function, ctypes.c_void_p).value


def _bare(function: ctypes._CFuncPtr) -> ctypes._CFuncPtr:
    """The C function behind a ctypes function, callable without argument conversion (int status)."""
    bare = ctypes.CFUNCTYPE(ctypes.c_int)(_address(function))
    bare.argtypes = None
    return bare


_UNPACKED: dict[tuple, Path] = {}
"""Per process, each FMU file (path, size, modification time) unpacked once: an optimization worker runs
thousands of walks on one FMU, and unpacking it and loading its binary cost about 0.1 s each time."""
_IDLE_SLAVES: dict[tuple, list[FMU2Slave]] = {}
"""Loaded binaries whose instance was freed, by FMU file: fmi2Instantiate again on one of them gives a fresh
instance (the controller keeps all of its state in the instance, docs/controller.md)."""
_OWNER_PID = os.getpid()


def _unpacked(fmu_path: Path) -> tuple[tuple, Path]:
    """The key and the folder of this process's unpacked copy of an FMU (binaries and model description)."""
    status = fmu_path.stat()
    key = (str(fmu_path.resolve()), status.st_size, status.st_mtime_ns)
    folder = _UNPACKED.get(key)
    if folder is None:
        folder = Path(tempfile.mkdtemp(prefix="reflexwalk-fmu-"))
        extract(str(fmu_path), str(folder), include=lambda name: not name.startswith(("sources/", "documentation/")))
        if not _UNPACKED:
            atexit.register(_remove_unpacked)
        _UNPACKED[key] = folder
    return key, folder


def _remove_unpacked() -> None:
    if os.getpid() != _OWNER_PID:  # a forked child must not remove its parent's folders
        return
    for folder in _UNPACKED.values():
        shutil.rmtree(folder, ignore_errors=True)


class ControllerError(RuntimeError):
    """The FMU refused a call; the message holds the FMU's own log lines."""


class ControllerFmu:
    """One instance of the controller FMU, driven at a fixed communication step."""

    def __init__(
        self,
        fmu_path: Path,
        input_names: Sequence[str],
        output_names: Sequence[str],
        instance_name: str = "controller",
    ) -> None:
        self.interface: FmuInterface = read_interface(Path(fmu_path))
        self.messages: list[str] = []
        self._key, self._unzip_dir = _unpacked(Path(fmu_path))
        iface = self.interface
        idle = _IDLE_SLAVES.get(self._key)
        if idle:  # the binary of an earlier instance in this process, still loaded
            self._fmu = idle.pop()
            self._fmu.instanceName = instance_name
        else:
            self._fmu = FMU2Slave(
                guid=iface.guid,
                unzipDirectory=str(self._unzip_dir),
                modelIdentifier=iface.model_identifier,
                instanceName=instance_name,
            )
        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = fmi2CallbackLoggerTYPE(self._log)
        self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(_calloc)
        self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(_free)
        # No fmpy.logging.addLoggerProxy here: it keeps ONE process-wide pointer to the wrapped logger, so a
        # second user (or this object's garbage collection) leaves fmpy's default callbacks calling a dead
        # function. The controller FMU formats its messages itself (printf-escaped, '%' doubled).
        self._fmu.instantiate(callbacks=self._callbacks)
        self._component = self._fmu.component
        self._free_needed = True

        self.input_names = list(input_names)
        self.output_names = list(output_names)
        self._vr_in = self._value_refs(self.input_names, "input", "Real")
        self._vr_out = self._value_refs(self.output_names, None, "Real")
        self._u = (fmi2Real * len(self._vr_in))()
        self._y = (fmi2Real * len(self._vr_out))()
        self.inputs = np.ctypeslib.as_array(self._u)  # write inputs here, then call step()
        self.outputs = np.ctypeslib.as_array(self._y)  # read outputs here after step()
        f = self._fmu._functions
        self._set_real = f["fmi2SetReal"]
        self._get_real = f["fmi2GetReal"]
        self._do_step = f["fmi2DoStep"]
        self._get_integer = f["fmi2GetInteger"]
        self._n_in = len(self._vr_in)
        self._n_out = len(self._vr_out)
        # The hot path calls the same three functions through prototypes without argtypes, with every argument
        # already a ctypes object: fmpy's prototypes convert each array argument to its pointer type on every
        # call, which cost about as much as the call itself (measured 2.7 vs 1.0 us per fmi2SetReal).
        self._c_component = ctypes.c_void_p(ctypes.cast(self._component, ctypes.c_void_p).value)
        self._c_n_in = ctypes.c_size_t(self._n_in)
        self._c_n_out = ctypes.c_size_t(self._n_out)
        self._raw_set_real = _bare(self._set_real)
        self._raw_get_real = _bare(self._get_real)
        self._raw_do_step = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_double, ctypes.c_double,
                                             ctypes.c_int)(_address(self._do_step))

    # -- setup ---------------------------------------------------------------------------------------

    def _log(self, component, instance_name, status, category, message) -> None:  # noqa: ANN001
        text = message.decode("utf-8", "replace") if isinstance(message, bytes) else str(message)
        text = text.replace("%%", "%")
        cat = category.decode("utf-8", "replace") if isinstance(category, bytes) else str(category)
        self.messages.append(f"[{_STATUS[status] if 0 <= status < 6 else status}] {cat}: {text}")

    def _value_refs(self, names: Sequence[str], causality: str | None, kind: str) -> ctypes.Array:
        refs = []
        for name in names:
            var = self.interface.variables.get(name)
            if var is None:
                raise ControllerError(f"the controller FMU has no variable {name!r}")
            if causality is not None and var.causality != causality:
                raise ControllerError(f"FMU variable {name!r} is {var.causality}, expected {causality}")
            if var.type != kind:
                raise ControllerError(f"FMU variable {name!r} is {var.type}, expected {kind}")
            refs.append(var.value_reference)
        return (fmi2ValueReference * len(refs))(*refs)

    def _check(self, status: int, call: str) -> None:
        if status > FMI2_WARNING:
            tail = "; ".join(self.messages[-3:]) or "no log message"
            raise ControllerError(f"{call} returned {_STATUS[status] if status < 6 else status}: {tail}")

    def set_parameters(self, values: Mapping[str, float | int | bool]) -> None:
        """Set parameters (before initialisation); types follow the FMU's declaration."""
        params = self.interface.parameters
        f = self._fmu._functions
        for name, value in values.items():
            var = params[name]
            vr = (fmi2ValueReference * 1)(var.value_reference)
            if var.type == "Real":
                status = f["fmi2SetReal"](self._component, vr, 1, (fmi2Real * 1)(float(value)))
            elif var.type == "Integer":
                status = f["fmi2SetInteger"](self._component, vr, 1, (fmi2Integer * 1)(int(value)))
            else:
                status = f["fmi2SetBoolean"](self._component, vr, 1, (fmi2Boolean * 1)(bool(value)))
            self._check(status, f"fmi2Set{var.type}({name} = {value!r})")

    def initialize(self, parameters: Mapping[str, float | int | bool], first_inputs: np.ndarray,
                   stop_time: float | None = None) -> None:
        """Setup experiment, set parameters and the first inputs, and leave initialisation mode.

        The FMU computes its initial muscle equilibrium from the inputs set here.
        """
        f = self._fmu._functions
        stop_defined = stop_time is not None
        self._check(
            f["fmi2SetupExperiment"](self._component, 0, 0.0, 0.0, int(stop_defined), stop_time or 0.0),
            "fmi2SetupExperiment",
        )
        self._check(f["fmi2EnterInitializationMode"](self._component), "fmi2EnterInitializationMode")
        self.set_parameters(parameters)
        self.inputs[:] = first_inputs
        self._check(self._set_real(self._component, self._vr_in, self._n_in, self._u), "fmi2SetReal(inputs)")
        self._check(f["fmi2ExitInitializationMode"](self._component), "fmi2ExitInitializationMode")
        self._check(self._get_real(self._component, self._vr_out, self._n_out, self._y), "fmi2GetReal")

    # -- hot path ------------------------------------------------------------------------------------

    def step(self, t: float, h: float) -> int:
        """Send `inputs`, advance from t to t + h, fill `outputs`. Returns the fmi2DoStep status (0/1 ok,
        2 discard); raises ControllerError on error or fatal."""
        c = self._c_component
        status = self._raw_set_real(c, self._vr_in, self._c_n_in, self._u)
        if status > FMI2_WARNING:
            self._check(status, f"fmi2SetReal(inputs) at t = {t:.3f} s")
        status = self._raw_do_step(c, t, h, 1)
        if status == FMI2_DISCARD:
            return status
        if status > FMI2_WARNING:
            self._check(status, f"fmi2DoStep at t = {t:.3f} s")
        status = self._raw_get_real(c, self._vr_out, self._c_n_out, self._y)
        if status > FMI2_WARNING:
            self._check(status, f"fmi2GetReal at t = {t:.3f} s")
        return FMI2_OK

    def watch_integers(self, names: Sequence[str]) -> np.ndarray:
        """Choose Integer outputs for `read_integers`; returns the array that it fills."""
        self._vr_int = self._value_refs(names, None, "Integer")
        self._ints = (fmi2Integer * len(self._vr_int))()
        return np.ctypeslib.as_array(self._ints)

    def read_integers(self) -> None:
        """Refresh the array returned by `watch_integers` (one fmi2GetInteger call)."""
        status = self._get_integer(self._component, self._vr_int, len(self._vr_int), self._ints)
        if status > FMI2_WARNING:
            self._check(status, "fmi2GetInteger")

    def native_handles(self) -> dict:
        """What a compiled master needs to drive this instance through the FMU's own exported functions: the
        component, the addresses of fmi2SetReal / fmi2GetReal / fmi2GetInteger / fmi2DoStep in the loaded
        binary, and the value-reference and value arrays of `inputs`, `outputs` and `watch_integers`."""
        ints = getattr(self, "_vr_int", None)
        return {
            "component": self._c_component.value,
            "set_real": _address(self._set_real), "get_real": _address(self._get_real),
            "get_integer": _address(self._get_integer), "do_step": _address(self._do_step),
            "vr_in": ctypes.addressof(self._vr_in), "vr_out": ctypes.addressof(self._vr_out),
            "vr_int": ctypes.addressof(ints) if ints is not None else None,
            "n_in": self._n_in, "n_out": self._n_out, "n_int": len(ints) if ints is not None else 0,
            "u": ctypes.addressof(self._u), "y": ctypes.addressof(self._y),
            "limb": ctypes.addressof(self._ints) if ints is not None else None,
        }

    def raise_for(self, status: int, call: str) -> None:
        """Raise the ControllerError of a failed call, with the FMU's last log lines (as `step` does)."""
        self._check(status, call)

    # -- teardown ------------------------------------------------------------------------------------

    def close(self) -> None:
        """Terminate and free the instance (safe to call twice). The loaded binary is kept for the next instance
        of the same FMU file in this process (_unpacked)."""
        if self._free_needed:
            self._free_needed = False
            f = self._fmu._functions
            try:
                f["fmi2Terminate"](self._component)
            finally:
                f["fmi2FreeInstance"](self._component)
                _IDLE_SLAVES.setdefault(self._key, []).append(self._fmu)

    def __enter__(self) -> ControllerFmu:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
