"""The FMI 3.0 Co-Simulation twin (build/NeuromuscularController_fmi3.fmu) against the FMI 2 FMU, via fmpy.

Same C model and variable table behind another glue, so the outputs must be the same bits; states,
reset and refusals of bad input must behave the same way.
"""

from __future__ import annotations

import re
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave, fmi3LogMessageCallback
from fmpy.validation import validate_fmu
from fmu_driver import INPUTS, Controller, scripted_inputs
from test_state_ranges import _craft

from reflexwalk.fmu_build.build import fmi2_headers_dir
from reflexwalk.fmu_build.fmi3 import build_fmu3
from reflexwalk.fmu_build.variables import CPG_KNOTS, MODEL_IDENTIFIER

ROOT = Path(__file__).resolve().parents[2]
H = 0.001
N_STEPS = 400
SHAPE = "cpg.SOL_from_SOL_force.shape"


@pytest.fixture(scope="module")
def fmu3_path() -> Path:
    return build_fmu3(ROOT / "build")


class Controller3:
    """fmpy FMU3Slave with the FMI 2 driver's interface (same inputs, all Float64 then Int32 outputs)."""

    def __init__(self, fmu_path: Path, name: str = "controller3") -> None:
        self.md = read_model_description(str(fmu_path))
        self.unzip_dir = extract(str(fmu_path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.vars = {v.name: v for v in self.md.modelVariables}
        outputs = [v for v in self.md.modelVariables if v.causality == "output"]
        self.outputs_real = [v.name for v in outputs if v.type == "Float64"]
        # Int32 and Enumeration (limb states; Int64 on the FMI 3 API), in table order as in the FMI 2 driver
        self.outputs_int = [v.name for v in outputs if v.type in ("Int32", "Enumeration")]
        self.messages: list[str] = []
        self.fmu = FMU3Slave(guid=self.md.guid, unzipDirectory=self.unzip_dir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self._logger = fmi3LogMessageCallback(self._log)
        self.fmu.instantiate(logMessage=self._logger)
        self.in_vrs = [self.vr[n] for n in INPUTS]
        self.out_vrs = [self.vr[n] for n in self.outputs_real]
        self.n = 0

    def _integer(self, name: str) -> int:
        getter = self.fmu.getInt64 if self.vars[name].type == "Enumeration" else self.fmu.getInt32
        return int(getter([self.vr[name]])[0])

    def _log(self, env, status, category, message) -> None:  # noqa: ANN001
        self.messages.append(f"{category.decode()}: {message.decode()}")

    def start(self, first_inputs: np.ndarray, parameters: dict[str, object] | None = None) -> None:
        self.fmu.enterInitializationMode(startTime=0.0)
        for name, value in (parameters or {}).items():
            if self.vars[name].type == "Float64":
                values = [float(x) for x in np.atleast_1d(value)]
                self.fmu.setFloat64([self.vr[name]], values)
            elif self.vars[name].type == "Enumeration":
                self.fmu.setInt64([self.vr[name]], [int(value)])
            else:
                self.fmu.setInt32([self.vr[name]], [int(value)])
        self.fmu.setFloat64(self.in_vrs, list(map(float, first_inputs)))
        self.fmu.exitInitializationMode()
        self.n = 0

    def step(self, inputs: np.ndarray) -> np.ndarray:
        self.fmu.setFloat64(self.in_vrs, list(map(float, inputs)))
        self.fmu.doStep(currentCommunicationPoint=self.n * H, communicationStepSize=H)
        self.n += 1
        return self.outputs()

    def outputs(self) -> np.ndarray:
        return np.array(self.fmu.getFloat64(self.out_vrs) + [float(self._integer(n)) for n in self.outputs_int])

    def run(self, inputs: np.ndarray) -> np.ndarray:
        return np.array([self.step(row) for row in inputs])

    def close(self) -> None:
        self.fmu.terminate()
        self.fmu.freeInstance()


def _cpg_parameters(fmi3: bool) -> dict[str, object]:
    """An osc CPG on SOL <- SOL force with a non-trivial shape: exercises the shape array of FMI 3."""
    shape = 0.5 + 0.4 * np.sin(2 * np.pi * np.arange(CPG_KNOTS) / CPG_KNOTS)
    params: dict[str, object] = {"cpg.SOL_from_SOL_force.type": 1, "cpg.SOL_from_SOL_force.alpha": 0.5}
    if fmi3:
        params[SHAPE] = shape
    else:
        params.update({f"{SHAPE}.k{k:02d}": float(x) for k, x in enumerate(shape)})
    return params


def test_fmpy_validate_finds_no_problem(fmu3_path: Path) -> None:
    assert validate_fmu(str(fmu3_path)) == []


def test_model_description_has_the_fmi2_variables_with_cpg_shapes_as_arrays(fmu_path: Path, fmu3_path: Path) -> None:
    md2, md3 = read_model_description(str(fmu_path)), read_model_description(str(fmu3_path))
    assert md3.fmiVersion == "3.0" and md3.guid == md2.guid
    names3 = {v.name: v for v in md3.modelVariables}
    shapes = [v for v in md3.modelVariables if v.name.endswith(".shape")]
    assert len(shapes) == 11
    for v in shapes:
        assert [int(d.start) for d in v.dimensions] == [CPG_KNOTS]
    for v in md2.modelVariables:
        base = re.sub(r"\.k\d+$", "", v.name) if ".shape.k" in v.name else v.name
        w = names3[base]
        assert (w.causality, w.variability) == (v.causality, v.variability), v.name
        assert w.type == {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "Enumeration": "Enumeration"}[
            v.type], v.name
        if v.type == "Enumeration":
            assert w.declaredType.name == v.declaredType.name
    assert md3.defaultExperiment.stopTime == md2.defaultExperiment.stopTime
    assert (md3.version, md3.author, md3.license) == (md2.version, md2.author, md2.license)
    assert len({v.valueReference for v in md3.modelVariables}) == len(md3.modelVariables)


def test_binary_exports_exactly_the_fmi3_functions(fmu3_path: Path) -> None:
    header = (fmi2_headers_dir() / "fmi3Functions.h").read_text()
    expected = set(re.findall(r"FMI3_Export\s+fmi3\w+TYPE\s+(fmi3\w+)\s*;", header))
    so = Path(extract(str(fmu3_path))) / "binaries" / "x86_64-linux" / f"{MODEL_IDENTIFIER}.so"
    out = subprocess.run(["nm", "-D", "--defined-only", str(so)], capture_output=True, text=True, check=True).stdout
    assert {line.split()[-1] for line in out.splitlines() if line.strip()} == expected
    names = zipfile.ZipFile(fmu3_path).namelist()
    assert "sources/fmi3_glue.c" in names and "sources/buildDescription.xml" in names
    assert "sources/fmi2_glue.c" not in names


@pytest.mark.parametrize("with_cpg", [False, True], ids=["fbl", "cpg_shape_array"])
def test_same_outputs_as_the_fmi2_fmu_bitwise(fmu_path: Path, fmu3_path: Path, with_cpg: bool) -> None:
    u = scripted_inputs(N_STEPS)
    c2, c3 = Controller(fmu_path), Controller3(fmu3_path)
    assert c2.outputs_real == c3.outputs_real and c2.outputs_int == c3.outputs_int
    c2.start(u[0], _cpg_parameters(False) if with_cpg else None)
    c3.start(u[0], _cpg_parameters(True) if with_cpg else None)
    np.testing.assert_array_equal(c3.outputs(), c2.outputs())  # initialisation outputs
    np.testing.assert_array_equal(c3.run(u), c2.run(u))
    if with_cpg:
        got = c3.fmu.getFloat64([c3.vr[SHAPE]], nValues=CPG_KNOTS)
        assert got == [float(x) for x in _cpg_parameters(True)[SHAPE]]
    c2.close()
    c3.close()


def test_state_get_set_serialize_resume_bitwise(fmu3_path: Path) -> None:
    u = scripted_inputs(300)
    c = Controller3(fmu3_path)
    c.start(u[0])
    c.run(u[:150])
    state = c.fmu.getFMUState()
    blob = c.fmu.serializeFMUState(state)
    first = c.run(u[150:])
    c.fmu.setFMUState(state)
    c.n = 150
    np.testing.assert_array_equal(c.run(u[150:]), first)
    restored = c.fmu.deserializeFMUState(blob)
    c.fmu.setFMUState(restored)
    c.n = 150
    np.testing.assert_array_equal(c.run(u[150:]), first)
    c.fmu.freeFMUState(state)
    c.fmu.freeFMUState(restored)
    c.close()


def test_corrupted_or_fmi2_states_are_refused_and_the_instance_steps_on(fmu_path: Path, fmu3_path: Path) -> None:
    u = scripted_inputs(200)
    c2, c3 = Controller(fmu_path), Controller3(fmu3_path)
    c2.start(u[0])
    c3.start(u[0])
    c2.run(u[:50])
    c3.run(u[:50])
    blob2 = c2.fmu.serializeFMUstate(c2.fmu.getFMUstate())
    blob3 = bytearray(c3.fmu.serializeFMUState(c3.fmu.getFMUState()))
    reference = c3.outputs()
    rng = np.random.default_rng(11)
    bad = [bytes(blob2), bytes(blob3[:-8]), bytes(blob3) + b"\0"]
    for _ in range(20):
        flipped = bytearray(blob3)
        i = int(rng.integers(len(flipped)))
        flipped[i] ^= 1 << int(rng.integers(8))
        bad.append(bytes(flipped))
    for b in bad:
        with pytest.raises(FMICallException):
            c3.fmu.deserializeFMUState(b)
        assert "fmi3DeserializeFMUState" in c3.messages[-1]
    np.testing.assert_array_equal(c3.outputs(), reference)  # unchanged
    np.testing.assert_array_equal(c3.run(u[50:]), c2.run(u[50:]))
    c2.close()
    c3.close()


def test_reset_returns_to_a_fresh_instance(fmu3_path: Path) -> None:
    u = scripted_inputs(200)
    fresh = Controller3(fmu3_path)
    fresh.start(u[0])
    expected = fresh.run(u)
    c = Controller3(fmu3_path)
    c.start(u[0], _cpg_parameters(True))
    c.run(u[:77])
    c.fmu.reset()
    c.start(u[0])
    np.testing.assert_array_equal(c.run(u), expected)
    fresh.close()
    c.close()


def test_bad_input_is_refused_with_a_message_and_changes_nothing(fmu_path: Path, fmu3_path: Path) -> None:
    u = scripted_inputs(20)
    c2, c3 = Controller(fmu_path), Controller3(fmu3_path)
    c2.start(u[0])
    c3.start(u[0])
    c2.run(u[:10])
    c3.run(u[:10])
    before = c3.outputs()
    vr_hip = c3.vr["left.hip.angle"]
    cases = [
        (lambda: c3.fmu.setFloat64([vr_hip], [float("nan")]), "left.hip.angle"),
        (lambda: c3.fmu.setFloat64([c3.vr["left.hip.torque"]], [1.0]), "an output"),
        (lambda: c3.fmu.setFloat64([c3.vr[SHAPE]], [0.0] * (CPG_KNOTS - 1)), "nValues"),
        (lambda: c3.fmu.setFloat64([c3.vr["cpg.gamma"]], [50.0]), "fixed parameter"),
        (lambda: c3.fmu.setInt32([vr_hip], [1]), "not Int32"),
        (lambda: c3.fmu.setInt64([c3.vr["cpg.SOL_from_SOL_force.type"]], [7]), "cpg.SOL_from_SOL_force.type"),
        (lambda: c3.fmu.getFloat64([99999]), "unknown value reference"),
        (lambda: c3.fmu.doStep(currentCommunicationPoint=0.5, communicationStepSize=H), "fmi3DoStep"),
        (lambda: c3.fmu.doStep(currentCommunicationPoint=10 * H, communicationStepSize=-H), "fmi3DoStep"),
        (lambda: c3.fmu.enterInitializationMode(), "illegal call sequence"),
    ]
    for call, text in cases:
        with pytest.raises(FMICallException):
            call()
        assert text in c3.messages[-1], (text, c3.messages[-1])
    np.testing.assert_array_equal(c3.outputs(), before)
    # the same refusals in the FMI 2 FMU: non-finite input and a wrong communication point
    with pytest.raises(FMICallException):
        c2.fmu.setReal([c2.vr["left.hip.angle"]], [float("nan")])
    with pytest.raises(FMICallException):
        c2.fmu.doStep(currentCommunicationPoint=0.5, communicationStepSize=H)
    np.testing.assert_array_equal(c3.run(u[10:]), c2.run(u[10:]))
    c2.close()
    c3.close()


def test_any_positive_step_as_in_fmi2(fmu_path: Path, fmu3_path: Path) -> None:
    """A tiny last step and 0.3 ms steps work in FMI 3 as in FMI 2 (the shared model's step semantics)."""
    u = scripted_inputs(1)[0]
    c2, c3 = Controller(fmu_path), Controller3(fmu3_path)
    c2.start(u)
    c3.start(u)
    t = 0.0
    for h in [0.0003] * 20 + [2.19e-13] + [0.001] * 5:
        c2.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        _, _, early, last = c3.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        t += h
        assert not early and last == pytest.approx(t, abs=1e-12)
        np.testing.assert_array_equal(c3.outputs(), c2.outputs())
    c2.close()
    c3.close()


def _fmi3_walking(fmu3_path: Path, parameters: dict[str, object] | None = None) -> tuple[Controller3, bytes]:
    c3 = Controller3(fmu3_path)
    u = scripted_inputs(300)
    c3.start(u[0], parameters)
    c3.run(u)
    state = c3.fmu.getFMUState()
    data = bytes(c3.fmu.serializeFMUState(state))
    c3.fmu.freeFMUState(state)
    return c3, data


@pytest.mark.parametrize(("field", "value"), [("st.muscle.l_ce", -1e300), ("st.muscle.activation", 2.0),
                                              ("out.torque", float("nan"))])
def test_fmi3_crafted_state_out_of_its_physical_range_is_refused(fmu3_path: Path, layout: dict[str, int],
                                                                  field: str, value: float) -> None:
    """Issue 28 item 1 in the FMI 3 glue: a valid checksum does not make a state acceptable."""
    c3, good = _fmi3_walking(fmu3_path)
    c3.messages.clear()
    with pytest.raises(FMICallException):
        c3.fmu.deserializeFMUState(_craft(good, layout, field, value))
    assert any("fmi3DeserializeFMUState" in m for m in c3.messages), c3.messages
    c3.fmu.terminate()
    c3.fmu.freeInstance()


def test_fmi3_step_never_returns_ok_with_a_non_finite_output(fmu3_path: Path, layout: dict[str, int]) -> None:
    c3, good = _fmi3_walking(fmu3_path, {"reflex.k_lean": 10.0})
    c3.fmu.setFMUState(c3.fmu.deserializeFMUState(_craft(good, layout, "st.theta_to", 1e308)))
    c3.messages.clear()
    with pytest.raises(FMICallException):
        c3.step(scripted_inputs(400)[300])
    assert any("fmi3DoStep" in m and "left.interneuron.HF_from_trunk_lean" in m for m in c3.messages), c3.messages
    c3.fmu.reset()
    c3.fmu.freeInstance()


def test_fmi3_divergent_activation_integration_is_refused(fmu3_path: Path) -> None:
    c3 = Controller3(fmu3_path)
    with pytest.raises(FMICallException):
        c3.start(scripted_inputs(1)[0], {"muscle.tau_activation": 1e-4, "muscle.substeps": 2})
    assert any("fmi3ExitInitializationMode" in m and "muscle.tau_activation" in m for m in c3.messages)
    c3.fmu.freeInstance()


@pytest.mark.slow  # builds the scalar twin: about 20-35 s, over the default suite's budget (issue 29 item 5)
def test_scalar_variant_for_importers_without_arrays(fmu_path: Path) -> None:
    """Issue 28 item 5: OMSimulator reads FMI 3 arrays element by element; the scalar variant has none and
    gives bitwise the FMI 2 outputs, CPG shape knots set one by one."""
    scalar = build_fmu3(ROOT / "build", arrays=False)
    assert scalar.name == "NeuromuscularController_fmi3_scalar.fmu"
    assert validate_fmu(str(scalar)) == []
    md2, md3 = read_model_description(str(fmu_path)), read_model_description(str(scalar))
    assert [v.name for v in md3.modelVariables] == ["time"] + [v.name for v in md2.modelVariables]
    assert all(not v.dimensions for v in md3.modelVariables)
    u = scripted_inputs(N_STEPS)
    c2, c3 = Controller(fmu_path), Controller3(scalar)
    c2.start(u[0], _cpg_parameters(False))
    c3.start(u[0], _cpg_parameters(False))
    np.testing.assert_array_equal(c3.run(u), c2.run(u))
    c2.close()
    c3.close()
