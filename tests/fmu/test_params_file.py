"""params/gh2010.toml names only FMU parameters, within their declared ranges, and equals the defaults."""

from __future__ import annotations

import tomllib
from pathlib import Path

from fmpy import read_model_description

ROOT = Path(__file__).resolve().parents[2]


def _flatten(table: dict, prefix: str = "") -> dict[str, object]:
    out: dict[str, object] = {}
    for key, value in table.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(_flatten(value, name + "."))
        else:
            out[name] = value
    return out


def test_gh2010_parameter_file_matches_the_fmu(fmu_path: Path) -> None:
    values = _flatten(tomllib.loads((ROOT / "params" / "gh2010.toml").read_text()))
    variables = {v.name: v for v in read_model_description(str(fmu_path)).modelVariables}
    assert len(values) == 18 + 2 + 14  # the 25 open parameters (7 basal split per phase) + k_phi, phi_k_off
    for name, value in values.items():
        assert name in variables, f"{name} is not an FMU variable"
        v = variables[name]
        assert v.causality == "parameter", name
        assert v.type == "Real" and isinstance(value, float), name
        assert float(v.min) <= value <= float(v.max), f"{name} = {value} outside [{v.min}, {v.max}]"
        assert float(v.start) == value, f"{name}: file {value} != FMU default {v.start}"


def test_every_parameter_file_sets_its_values_through_the_orchestration(fmu_path: Path) -> None:
    """Enumeration parameters (cpg.*.type, choice.moment_arm.*) are Integers on the FMI API: the orchestration
    sets them with fmi2SetInteger, and the FMU reads back what each parameter file says."""
    import numpy as np

    from reflexwalk.controller import ControllerFmu
    from reflexwalk.fmu_interface import read_interface
    from reflexwalk.params import check_params, load_params
    from reflexwalk.runs import channels as ch

    interface = read_interface(fmu_path)
    enumerations = {v.name for v in read_model_description(str(fmu_path)).modelVariables if v.type == "Enumeration"}
    assert {"cpg.SOL_from_SOL_force.type", "choice.moment_arm.VAS.knee", "left.limb_state"} <= enumerations
    checked_enumerations = 0
    for path in sorted((ROOT / "params").glob("*.toml")):
        values = check_params(load_params(path), interface, str(path))
        fmu = ControllerFmu(fmu_path, ch.FMU_INPUTS, ch.TORQUES)
        try:
            fmu.set_parameters(values)
            names = [n for n, v in values.items() if interface.variables[n].type == "Integer"]
            if names:
                got = fmu.watch_integers(names)
                fmu.initialize({}, np.array([3.0, 3.0, 1.5] * 2 + [0.0] * 6 + [0.1, 0.0, 700.0, 0.0]))
                fmu.read_integers()
                assert got.tolist() == [values[n] for n in names], path.name
                checked_enumerations += sum(n in enumerations for n in names)
        finally:
            fmu.close()
    assert checked_enumerations > 0
