"""Issue 28 item 1: crafted FMU states and non-finite outputs (docs/controller.md "FMU states").

A real state is serialized through fmpy, one field is corrupted (a CE length of -1e300 or NaN, an activation
of 2, a delay-line sample of NaN, a limb state of 7), the checksum is recomputed exactly as the FMU does
(validate.c rw_checksum), and the bytes are deserialized: the FMU must refuse them with fmi2Error and a log
line naming the field, and step on unchanged. A state whose values are legal but whose next step overflows
(theta_TO = 1e308 with k_lean = 10) is accepted, and fmi2DoStep then returns fmi2Error naming the output
instead of fmi2OK with inf. Parameters whose explicit Euler activation would diverge are refused.
"""

from __future__ import annotations

import ctypes
import math
import struct
from pathlib import Path

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmu_driver import Controller, scripted_inputs

HEADER_CHECKSUM = 56  # fmi2_glue.c RwSnapshot: magic, version, size, guid[40], checksum
HEADER_END = 64
MASK = (1 << 64) - 1


def fmu_checksum(data: bytes) -> int:
    """validate.c rw_checksum: FNV-1a over little-endian 8-byte words, then the tail bytes, then h ^ (h >> 29)."""
    h = 0xCBF29CE484222325
    prime = 0x100000001B3
    n_words = len(data) // 8
    for w in struct.unpack_from(f"<{n_words}Q", data):
        h = ((h ^ w) * prime) & MASK
    for b in data[n_words * 8:]:
        h = ((h ^ b) * prime) & MASK
    return h ^ (h >> 29)


def _walking(fmu_path: Path, steps: int = 300, parameters: dict[str, float] | None = None) -> Controller:
    c = Controller(fmu_path)
    u = scripted_inputs(steps + 50)
    c.start(u[0], parameters)
    c.run(u[:steps])
    return c


def _serialized(c: Controller) -> bytes:
    state = c.fmu.getFMUstate()
    data = bytes(c.fmu.serializeFMUstate(state))
    c.fmu.freeFMUstate(state)
    return data


def _craft(data: bytes, layout: dict[str, int], field: str, value: float | int, fmt: str = "<d") -> bytes:
    buf = bytearray(data)
    offset = len(data) - layout["sizeof_model"] + layout[field]
    struct.pack_into(fmt, buf, offset, value)
    struct.pack_into("<Q", buf, HEADER_CHECKSUM, fmu_checksum(bytes(buf[HEADER_END:])))
    return bytes(buf)


def test_checksum_matches_the_fmus(fmu_path: Path) -> None:
    c = _walking(fmu_path, 50)
    data = _serialized(c)
    assert struct.unpack_from("<Q", data, HEADER_CHECKSUM)[0] == fmu_checksum(data[HEADER_END:])
    c.close()


CRAFTED = [
    ("st.muscle.l_ce", -1e300, "<d", "muscle.l_ce"),
    ("st.muscle.l_ce", math.nan, "<d", "muscle.l_ce"),
    ("st.muscle.l_ce", 0.0, "<d", "muscle.l_ce"),
    ("st.muscle.l_ce", 1e300, "<d", "muscle.l_ce"),
    ("st.muscle.activation", 2.0, "<d", "muscle.activation"),
    ("st.muscle.activation", -1e300, "<d", "muscle.activation"),
    ("st.muscle.activation", math.nan, "<d", "muscle.activation"),
    ("st.delays.sensor.buffer", math.nan, "<d", "delays.sensor"),
    ("st.delays.sensor.buffer", -math.inf, "<d", "delays.sensor"),
    ("st.energy", math.nan, "<d", "energy"),
    ("out.torque", math.nan, "<d", "right.knee.torque"),
    ("out.torque", math.inf, "<d", "right.knee.torque"),
    ("st.limbs.state", 7, "<i", "limbs.state"),
    ("st.limbs.state", -1, "<i", "limbs.state"),
]


@pytest.mark.parametrize(("field", "value", "fmt", "named"), CRAFTED)
def test_crafted_state_is_refused(fmu_path: Path, layout: dict[str, int], field: str, value: float, fmt: str,
                                  named: str) -> None:
    c = _walking(fmu_path)
    good = _serialized(c)
    before = c.outputs()
    crafted = _craft(good, layout, field, value, fmt)
    assert crafted != good
    c.messages.clear()
    with pytest.raises(FMICallException):
        c.fmu.deSerializeFMUstate(crafted)
    assert any("fmi2DeSerializeFMUstate" in m and named in m for m in c.messages), c.messages
    # written straight into an FMUstate, fmi2SetFMUstate refuses it too
    state = c.fmu.deSerializeFMUstate(good)
    c.messages.clear()
    ctypes.memmove(state, crafted, len(crafted))  # an FMUstate is the serialized bytes in memory
    with pytest.raises(FMICallException):
        c.fmu.setFMUstate(state)
    assert any("fmi2SetFMUstate" in m and named in m for m in c.messages), c.messages
    c.fmu.freeFMUstate(state)
    # nothing changed: the instance steps on bitwise as before
    np.testing.assert_array_equal(c.outputs(), before)
    assert _serialized(c) == good
    c.close()


def test_legal_state_whose_step_overflows_fails_the_step(fmu_path: Path, layout: dict[str, int]) -> None:
    c = _walking(fmu_path, parameters={"reflex.k_lean": 10.0})
    crafted = _craft(_serialized(c), layout, "st.theta_to", 1e308)  # finite: a legal value of the field
    c.fmu.setFMUstate(c.fmu.deSerializeFMUstate(crafted))
    c.messages.clear()
    with pytest.raises(FMICallException):
        c.step(scripted_inputs(400)[300])
    assert any("fmi2DoStep" in m and "left.interneuron.HF_from_trunk_lean" in m and "not a finite" in m
               for m in c.messages), c.messages
    # the instance has failed: no further step; a good state or fmi2Reset brings it back
    c.messages.clear()
    with pytest.raises(FMICallException):
        c.fmu.doStep(currentCommunicationPoint=0.3, communicationStepSize=0.001)
    assert any("failed" in m for m in c.messages), c.messages
    assert c.fmu.getRealStatus(2) == pytest.approx(0.3)  # 2 = fmi2LastSuccessfulTime: the failed step's start
    c.fmu.reset()
    c.fmu.freeInstance()


def test_divergent_activation_integration_is_refused(fmu_path: Path) -> None:
    """tau_activation = 0.1 ms with 2 sub-steps per ms (0.25 ms each): A += 2.5 (u - A) diverges to NaN."""
    c = Controller(fmu_path)
    u = scripted_inputs(10)
    with pytest.raises(FMICallException):
        c.start(u[0], {"muscle.tau_activation": 1e-4, "muscle.substeps": 2})
    assert any("fmi2ExitInitializationMode" in m and "muscle.tau_activation" in m for m in c.messages), c.messages
    c.fmu.freeInstance()
