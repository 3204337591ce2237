"""The real evaluator: one walking simulation of the scenario on the candidate's terrain.

`reflexwalk.simulation` is imported inside the functions, so the optimization framework (and its tests with
the synthetic evaluator) works without the walking model.

The controller FMU is frozen per run: `freeze_fmu` builds it if needed and copies it into the run folder once,
and every evaluation (also after `--resume`) uses that copy. Workers never rebuild the FMU concurrently, and
editing the controller during a run cannot mix two controllers in one optimization.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import shutil
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from .config import OpenParameter, OptimizeConfigError
from .evaluation import EvaluationRequest


def evaluate(request: EvaluationRequest, human_measures: bool = False, norm: str = "bovi2011") -> Mapping[str, Any]:
    """Simulate `request.scenario` with terrain seed and duration replaced and the candidate as overrides.

    `human_measures` (CONFIG `[evaluator] options = {human_measures = true}`) records the few channels that
    `reflexwalk.gait.human_measures` needs at 1 kHz and adds its measures to the summary under "human" (the
    fitness's human stage reads them); `norm` names the human norm of the joint-angle bands."""
    from reflexwalk.scenario import load_scenario
    from reflexwalk.simulation import simulate

    if request.scenario is None:
        raise ValueError("the simulation evaluator needs a scenario (CONFIG key 'scenario')")
    scenario = dataclasses.replace(load_scenario(request.scenario), seed=request.terrain_seed,
                                   duration_s=request.duration_s)
    if not human_measures:
        return simulate(scenario, overrides=dict(request.overrides), fmu_path=request.fmu_path,
                        record=False).summary
    from reflexwalk.gait import human_measures as hm

    scenario = dataclasses.replace(scenario, record=dataclasses.replace(scenario.record, interval_s=0.001,
                                                                        channels=list(hm.CHANNELS)))
    result = simulate(scenario, overrides=dict(request.overrides), fmu_path=request.fmu_path, record=True)
    summary = dict(result.summary)
    summary["human"] = hm.human_measures(result.trace, norm) if result.trace is not None else {}
    return summary


FROZEN_FMU = "controller.fmu"


def check_open_parameters(fmu_path: Path, parameters: Sequence[OpenParameter], source: Path) -> None:
    """Every open parameter must be a Real parameter of the FMU, its range inside the FMU's min/max (else
    candidates near the bounds would fail every evaluation)."""
    from reflexwalk.fmu_interface import read_interface

    declared = read_interface(fmu_path).parameters
    for parameter in parameters:
        var = declared.get(parameter.name)
        if var is None:
            close = [n for n in declared if n.split(".")[-1].lower() == parameter.name.split(".")[-1].lower()]
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise OptimizeConfigError(
                f"{source}: key 'parameters.{parameter.name}': not a parameter of the controller FMU{hint}")
        low = var.min if var.min is not None else -math.inf
        high = var.max if var.max is not None else math.inf
        if var.type != "Real" or parameter.lower < low or parameter.upper > high:
            raise OptimizeConfigError(
                f"{source}: key 'parameters.{parameter.name}' = [{parameter.lower:g}, {parameter.upper:g}]; "
                f"the FMU declares a {var.type} in [{low:g}, {high:g}]")


def freeze_fmu(out_dir: Path) -> tuple[Path, str]:
    """The run's copy of the controller FMU (made from the freshly built one if absent) and its SHA-256."""
    frozen = Path(out_dir) / FROZEN_FMU
    if not frozen.is_file():
        from reflexwalk.simulation import default_fmu_path

        built = default_fmu_path()
        tmp = frozen.with_name(f".{FROZEN_FMU}.tmp")
        shutil.copyfile(built, tmp)
        tmp.replace(frozen)
    return frozen, hashlib.sha256(frozen.read_bytes()).hexdigest()
