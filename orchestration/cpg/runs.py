"""Running a scenario with a 3FBL parameter set (thin layer over `reflexwalk.simulation.simulate`)."""

from __future__ import annotations

import dataclasses
from collections.abc import Collection, Mapping
from pathlib import Path

from ..params import ParamValue, check_params, load_params, load_speed_map
from ..resources import default_fmu_path, scenarios_dir
from ..scenario import Scenario, load_scenario
from ..simulation import RunResult, simulate

WALK_SCENARIO = scenarios_dir() / "walk_flat.toml"


def scenario_with(path: Path = WALK_SCENARIO, *, params_file: Path | None = None,
                  duration_s: float | None = None) -> Scenario:
    """`path` with another parameter file and/or duration (as `reflexwalk run --params --duration` does)."""
    scenario = load_scenario(Path(path))
    changes: dict[str, object] = {}
    if params_file is not None:
        changes["params"] = load_params(Path(params_file))
        changes["params_file"] = Path(params_file).resolve()
    if duration_s is not None:
        changes["duration_s"] = float(duration_s)
    return dataclasses.replace(scenario, **changes) if changes else scenario


def check_model_file(path: Path, *, source: str | None = None, open_names: Collection[str] = (),
                     fmu_path: Path | None = None) -> dict[str, ParamValue]:
    """A parameter file read on behalf of a study (a model's params/3fbl_*.toml, a --params or --base file, an
    optimization's start), checked before any walk (issue 28): TOML, every value against the controller FMU's
    declaration, and its [speed_map] table if it has one. A mistake is a ParamsError naming the file (`source`,
    default the path), not the study, its CONFIG or the scenario. `open_names`: values a study sets itself (an
    optimization's design variables), not checked here. Returns the file's values."""
    from ..fmu_interface import read_interface

    values = load_params(Path(path))
    fixed = {name: value for name, value in values.items() if name not in open_names}
    check_params(fixed, read_interface(fmu_path or default_fmu_path()), source or str(path))
    load_speed_map(Path(path))
    return values


def run(scenario: Scenario, overrides: Mapping[str, ParamValue] | None = None, *, record: bool = True,
        fmu_path: Path | None = None, progress: bool = False) -> RunResult:
    """`simulate`; `progress`: its bar of simulated seconds (for one long walk on a terminal)."""
    return simulate(scenario, overrides=dict(overrides or {}), record=record, fmu_path=fmu_path, progress=progress)
