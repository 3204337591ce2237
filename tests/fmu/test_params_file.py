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
