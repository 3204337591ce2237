"""FMU quality checks through fmpy: validation, symbols, independence, state, reset, errors."""

from __future__ import annotations

import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu
from fmu_driver import Controller, H, scripted_inputs

N_STEPS = 400  # 0.4 s: covers stance, double support, swing of both legs


def _fmi2_names() -> set[str]:
    import fmpy

    header = (Path(fmpy.__file__).parent / "c-code" / "fmi2Functions.h").read_text()
    return {line.split()[-1].rstrip(";") for line in header.splitlines() if line.strip().startswith("FMI2_Export")}


def test_fmpy_validate_finds_no_problems(fmu_path: Path) -> None:
    assert validate_fmu(str(fmu_path)) == []


def test_archive_layout(fmu_path: Path) -> None:
    names = set(zipfile.ZipFile(fmu_path).namelist())
    assert {"modelDescription.xml", "binaries/linux64/NeuromuscularController.so", "documentation/index.html",
            "sources/fmi2_glue.c", "sources/rw_variables.h"} <= names
    assert not any(n.startswith("sources/fmi2Function") for n in names)  # standard headers come from the tool


def _exported(so: Path) -> set[str]:
    out = subprocess.run(["nm", "-D", "--defined-only", str(so)], capture_output=True, text=True, check=True).stdout
    return {line.split()[-1] for line in out.splitlines() if line.strip()}


def test_exports_exactly_the_fmi2_functions(fmu_path: Path, tmp_path: Path) -> None:
    zipfile.ZipFile(fmu_path).extractall(tmp_path)
    so = tmp_path / "binaries" / "linux64" / "NeuromuscularController.so"
    expected = _fmi2_names()
    assert len(expected) == 44
    assert _exported(so) == expected
    needed = subprocess.run(["readelf", "-d", str(so)], capture_output=True, text=True, check=True).stdout
    libs = {line.split("[")[1].rstrip("]") for line in needed.splitlines() if "(NEEDED)" in line}
    assert libs <= {"libm.so.6", "libc.so.6"}


def test_two_instances_are_independent(fmu_path: Path) -> None:
    u = scripted_inputs(N_STEPS)
    alone = Controller(fmu_path, name="alone")
    alone.start(u[0])
    reference = alone.run(u)
    a = Controller(fmu_path, unzip_dir=alone.unzip_dir, name="a")
    b = Controller(fmu_path, unzip_dir=alone.unzip_dir, name="b")
    a.start(u[0])
    b.start(u[0][::-1].copy() * 0 + u[N_STEPS // 2], {"reflex.G_SOL": 2.0, "muscle.substeps": 10})
    got = []
    for n in range(N_STEPS):
        got.append(a.step(u[n]))
        b.step(u[(n + N_STEPS // 2) % N_STEPS])  # different inputs and parameters in between
    np.testing.assert_array_equal(np.array(got), reference)  # bitwise
    for c in (alone, a, b):
        c.close()


def test_get_set_state_resumes_bitwise(fmu_path: Path) -> None:
    u = scripted_inputs(N_STEPS)
    c = Controller(fmu_path)
    c.start(u[0])
    c.run(u[:150])
    state = c.fmu.getFMUstate()
    first = c.run(u[150:])
    c.fmu.setFMUstate(state)
    c.n = 150
    again = c.run(u[150:])
    np.testing.assert_array_equal(again, first)
    c.fmu.freeFMUstate(state)
    c.close()


def test_serialize_deserialize_resumes_bitwise_in_a_new_instance(fmu_path: Path) -> None:
    u = scripted_inputs(N_STEPS)
    c = Controller(fmu_path)
    c.start(u[0])
    c.run(u[:200])
    blob = c.fmu.serializeFMUstate(c.fmu.getFMUstate())
    uninterrupted = c.run(u[200:])
    fresh = Controller(fmu_path, unzip_dir=c.unzip_dir, name="fresh")
    fresh.start(u[0] * 0 + u[10])
    fresh.fmu.setFMUstate(fresh.fmu.deSerializeFMUstate(blob))
    fresh.n = 200
    np.testing.assert_array_equal(fresh.run(u[200:]), uninterrupted)
    # a corrupted blob is refused, not loaded
    bad = bytearray(blob)
    bad[0] ^= 0xFF
    with pytest.raises(FMICallException):
        fresh.fmu.deSerializeFMUstate(bytes(bad))
    assert any("not a state of this FMU build" in m for m in fresh.messages)
    c.close()
    fresh.close()


def test_reset_returns_to_the_instantiated_state(fmu_path: Path) -> None:
    u = scripted_inputs(N_STEPS)
    c = Controller(fmu_path)
    c.start(u[0], {"reflex.G_VAS": 3.0})
    c.run(u[:100])
    c.fmu.reset()
    c.start(u[0])  # defaults again: G_VAS back to its start value
    after_reset = c.run(u)
    fresh = Controller(fmu_path, unzip_dir=c.unzip_dir, name="fresh")
    fresh.start(u[0])
    np.testing.assert_array_equal(after_reset, fresh.run(u))
    c.close()
    fresh.close()


def _refused(c: Controller, call, *needles: str) -> None:  # noqa: ANN001
    before = len(c.messages)
    with pytest.raises(FMICallException):
        call()
    new = " ".join(c.messages[before:])
    for needle in needles:
        assert needle in new, new


def test_illegal_calls_and_bad_values_are_refused(fmu_path: Path) -> None:
    u = scripted_inputs(10)
    c = Controller(fmu_path)
    _refused(c, lambda: c.fmu.doStep(0.0, H), "fmi2DoStep", "illegal call sequence")
    _refused(c, lambda: c.fmu.exitInitializationMode(), "fmi2ExitInitializationMode", "illegal call sequence")
    vr = c.vr["muscle.SOL.F_max"]
    _refused(c, lambda: c.fmu.setReal([vr], [-1.0]), "fmi2SetReal", "muscle.SOL.F_max", "-1")
    _refused(c, lambda: c.fmu.setReal([c.vr["left.SOL.force"]], [1.0]), "fmi2SetReal", "left.SOL.force")
    c.start(u[0])
    nan_vr = c.vr["left.knee.angle"]
    _refused(c, lambda: c.fmu.setReal([nan_vr], [float("nan")]), "fmi2SetReal", "left.knee.angle", "nan")
    _refused(c, lambda: c.fmu.setReal([c.vr["left.ankle.angular_velocity"]], [float("inf")]), "inf")
    _refused(c, lambda: c.fmu.doStep(0.005, H), "fmi2DoStep", "currentCommunicationPoint", "0.005")
    _refused(c, lambda: c.fmu.doStep(0.0, 1e14), "fmi2DoStep", "outside the supported time range")
    _refused(c, lambda: c.fmu.doStep(0.0, 2000.0), "fmi2DoStep", "neural steps", "split the step")
    _refused(c, lambda: c.fmu.doStep(0.0, -H), "fmi2DoStep", "positive")
    _refused(c, lambda: c.fmu.setReal([c.vr["muscle.SOL.l_opt"]], [0.05]), "fixed parameter", "muscle.SOL.l_opt")
    _refused(c, lambda: c.fmu.setDebugLogging(True, ["noSuchCategory"]), "noSuchCategory")
    # nothing was applied: the run continues exactly as an undisturbed one
    got = c.run(u)
    ref = Controller(fmu_path, unzip_dir=c.unzip_dir, name="ref")
    ref.start(u[0])
    np.testing.assert_array_equal(got, ref.run(u))
    # a tunable parameter may change between steps; a step of 2 internal steps (1 ms) is fine
    c.set({"reflex.G_SOL": 1.5})
    c.step(u[-1])
    c.close()
    ref.close()


def test_invalid_delay_is_refused_at_initialisation(fmu_path: Path) -> None:
    u = scripted_inputs(2)
    c = Controller(fmu_path)
    c.fmu.setupExperiment(startTime=0.0)
    c.fmu.enterInitializationMode()
    c.set({"delay.short": 0.0012})  # in range, but 2.4 neural steps of 0.5 ms
    c.fmu.setReal(c.in_vrs, list(map(float, u[0])))
    _refused(c, c.fmu.exitInitializationMode, "fmi2ExitInitializationMode", "delay.short", "0.0012", "whole number")
    c.set({"delay.short": 0.0025, "muscle.substeps": 15})  # 7.5 sub-steps per 0.5 ms
    _refused(c, c.fmu.exitInitializationMode, "muscle.substeps", "15")
    c.set({"muscle.substeps": 20})
    c.fmu.exitInitializationMode()
    c.close()


def test_wrong_guid_is_refused(fmu_path: Path) -> None:
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(str(fmu_path))
    slave = FMU2Slave(guid="{00000000-0000-0000-0000-000000000000}", unzipDirectory=extract(str(fmu_path)),
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="x")
    with pytest.raises(Exception, match="instantiate"):
        slave.instantiate()


def test_metabolic_energy_is_the_integral_of_power(fmu_path: Path) -> None:
    u = scripted_inputs(N_STEPS)
    c = Controller(fmu_path)
    c.start(u[0])
    y = c.run(u)
    power, energy = y[:, c.column("metabolic.power")], y[:, c.column("metabolic.energy")]
    assert np.all(power > 0.0)
    # power is the mean over each step, so energy increments equal power * h up to round-off
    np.testing.assert_allclose(np.diff(energy), power[1:] * H, rtol=1e-9)
    c.close()


def test_status_functions_follow_the_standard(fmu_path: Path) -> None:
    """FMI 2.0 "Retrieving Status Information from the Slave": fmi2Discard where the information is not
    available (synchronous steps: no pending or asynchronous status), fmi2Error for a kind that is none."""
    import ctypes

    u = scripted_inputs(3)
    c = Controller(fmu_path)
    dll, comp = c.fmu.dll, c.fmu.component
    fns = {}
    for name, ctype in (("fmi2GetStatus", ctypes.c_int), ("fmi2GetRealStatus", ctypes.c_double),
                        ("fmi2GetIntegerStatus", ctypes.c_int), ("fmi2GetBooleanStatus", ctypes.c_int),
                        ("fmi2GetStringStatus", ctypes.c_char_p)):
        f = getattr(dll, name)
        f.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.POINTER(ctype)]
        f.restype = ctypes.c_int
        fns[name] = (f, ctype)

    def call(name: str, kind: int):  # noqa: ANN202
        f, ctype = fns[name]
        value = ctype()
        return f(comp, kind, ctypes.byref(value)), value.value

    ok, discard, error = 0, 2, 3
    assert call("fmi2GetRealStatus", 2)[0] == error  # before initialisation: illegal call sequence
    c.start(u[0])
    c.step(u[1])
    c.step(u[2])
    assert call("fmi2GetStatus", 0) == (discard, 0)  # fmi2DoStepStatus: no asynchronous step
    assert call("fmi2GetStatus", 1)[0] == discard  # fmi2PendingStatus asked for the wrong type
    assert call("fmi2GetStringStatus", 1)[0] == discard  # fmi2PendingStatus: nothing pending
    assert call("fmi2GetRealStatus", 2) == (ok, 2 * H)  # fmi2LastSuccessfulTime
    assert call("fmi2GetRealStatus", 3)[0] == discard
    assert call("fmi2GetBooleanStatus", 3) == (ok, 0)  # fmi2Terminated: the FMU never asks to stop
    for kind in range(4):
        assert call("fmi2GetIntegerStatus", kind)[0] == discard  # FMI 2.0 defines no Integer status
    before = len(c.messages)
    assert call("fmi2GetStatus", 4)[0] == error
    assert "not an fmi2StatusKind" in " ".join(c.messages[before:])
    c.close()


def test_inputs_outside_their_declared_range_are_refused(fmu_path: Path) -> None:
    u = scripted_inputs(3)
    c = Controller(fmu_path)
    c.start(u[0])
    for name, value in (("left.hip.angle", 1e155), ("right.knee.angular_velocity", -5e3),
                        ("left.ground_force", 1e300), ("trunk.pitch", 100.0)):
        _refused(c, lambda name=name, value=value: c.fmu.setReal([c.vr[name]], [value]), "fmi2SetReal", name,
                 "outside its range")
    ref = Controller(fmu_path, unzip_dir=c.unzip_dir, name="ref")
    ref.start(u[0])
    np.testing.assert_array_equal(c.step(u[1]), ref.step(u[1]))  # nothing was applied
    c.close()
    ref.close()


def test_communication_point_a_step_off_is_refused_at_large_times(fmu_path: Path) -> None:
    u = scripted_inputs(3)
    c = Controller(fmu_path)
    c.fmu.setupExperiment(startTime=1e6)
    c.fmu.enterInitializationMode()
    c.fmu.setReal(c.in_vrs, list(map(float, u[0])))
    c.fmu.exitInitializationMode()
    c.fmu.doStep(1e6, H)
    _refused(c, lambda: c.fmu.doStep(1e6 + 2 * H, H), "fmi2DoStep", "currentCommunicationPoint")
    _refused(c, lambda: c.fmu.doStep(1e6 + H - 0.0005, H), "fmi2DoStep", "currentCommunicationPoint")
    c.fmu.doStep(1e6 + H, H)  # the right point is accepted
    c.close()
    late = Controller(fmu_path, unzip_dir=c.unzip_dir, name="late")
    late.fmu.setupExperiment(startTime=1e12)  # beyond 2^40 neural steps
    late.fmu.enterInitializationMode()
    _refused(late, late.fmu.exitInitializationMode, "startTime", "outside the supported time range")
    late.fmu.freeInstance()


def test_instantiate_without_a_logger_reports_on_stderr(fmu_path: Path, capfd: pytest.CaptureFixture) -> None:
    import ctypes

    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions

    md = read_model_description(str(fmu_path))
    slave = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(fmu_path)),
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="quiet")
    callbacks = fmi2CallbackFunctions()  # every pointer NULL, the logger too
    slave.instantiate(callbacks=callbacks)  # a usable instance, not NULL
    assert slave.component
    f = slave.dll.fmi2DoStep
    f.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
    assert f(slave.component, 0.0, H, 1) == 3  # illegal before initialisation: fmi2Error ...
    assert "fmi2DoStep: illegal call sequence" in capfd.readouterr().err  # ... reported on stderr
    slave.freeInstance()


def test_metadata_an_integrator_looks_for(fmu_path: Path) -> None:
    import math
    from importlib import metadata

    from fmpy import read_model_description

    md = read_model_description(str(fmu_path))
    assert " " not in md.modelName and md.coSimulation.modelIdentifier == "NeuromuscularController"
    assert md.version == metadata.version("reflexwalk")
    assert md.author and md.license and md.copyright and md.generationDateAndTime.endswith("Z")
    assert float(md.defaultExperiment.stopTime) == 20.0 and float(md.defaultExperiment.stepSize) == H
    rad = next(u for u in md.unitDefinitions if u.name == "rad")
    deg = next(d for d in rad.displayUnits if d.name == "deg")
    assert float(deg.factor) == pytest.approx(180 / math.pi, rel=1e-15)
    variables = {v.name: v for v in md.modelVariables}
    angles = [v for v in md.modelVariables if v.unit == "rad"]
    assert "left.knee.angle" in {v.name for v in angles} and all(v.displayUnit == "deg" for v in angles)
    types = {"cpg.HF_from_HF_length.type": ["none", "osc", "cst"], "choice.moment_arm.VAS.knee": ["cosine", "constant"],
             "right.limb_state": ["SW", "ST", "STend"]}
    for name, items in types.items():
        v = variables[name]
        assert v.type == "Enumeration", name
        assert [i.name for i in v.declaredType.items] == items
        assert [int(i.value) for i in v.declaredType.items] == list(range(len(items)))
    inputs = [v for v in md.modelVariables if v.causality == "input"]
    assert all(v.min is not None and v.max is not None for v in inputs)  # every input has a declared range
