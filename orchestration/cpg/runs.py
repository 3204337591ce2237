"""Running a scenario with a 3FBL parameter set (thin layer over `reflexwalk.simulation.simulate`)."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from pathlib import Path

from ..params import ParamValue, load_params
from ..resources import scenarios_dir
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


def run(scenario: Scenario, overrides: Mapping[str, ParamValue] | None = None, *, record: bool = True,
        fmu_path: Path | None = None, progress: bool = False) -> RunResult:
    """`simulate`; `progress`: its bar of simulated seconds (for one long walk on a terminal)."""
    return simulate(scenario, overrides=dict(overrides or {}), record=record, fmu_path=fmu_path, progress=progress)
