"""Issue 28 item 5: what common importers can read (docs/controller.md "Importers")."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from fmu_driver import Controller, scripted_inputs


def test_limb_state_has_a_plain_integer_twin(fmu_path: Path) -> None:
    """libcosim drops Enumeration variables: left/right.limb_state_integer carry the same value as Integers."""
    c = Controller(fmu_path)
    twins = {f"{leg}.limb_state_integer": f"{leg}.limb_state" for leg in ("left", "right")}
    for twin, enum in twins.items():
        v = next(v for v in c.md.modelVariables if v.name == twin)
        assert (v.type, v.causality, v.declaredType) == ("Integer", "output", None)
        assert next(w for w in c.md.modelVariables if w.name == enum).type == "Enumeration"
    u = scripted_inputs(1500)
    c.start(u[0])
    seen = set()
    for row in u:
        c.step(row)
        enum_values = c.fmu.getInteger([c.vr[e] for e in twins.values()])
        twin_values = c.fmu.getInteger([c.vr[t] for t in twins])
        assert twin_values == enum_values
        seen.update(enum_values)
    assert seen == {0, 1, 2}
    c.close()


def test_twins_do_not_move_the_standard_value_references(fmu_path: Path) -> None:
    c = Controller(fmu_path)
    integers = [v for v in c.md.modelVariables if v.type in ("Integer", "Enumeration")]
    assert [v.name for v in integers[-2:]] == ["left.limb_state_integer", "right.limb_state_integer"]
    assert np.all(np.diff([v.valueReference for v in integers]) == 1)
    c.fmu.freeInstance()
