"""The push check of the fdb_min search (`reflexwalk cpg fdbmin --push N`): does a design survive a trunk push?

A share is accepted only if its walk also survives one horizontal trunk push of `push_n` N (forward positive) with
the timing of the FBL's robustness study (`reflexwalk.robustness`: 0.2 s at 8 s, after the CPGs engaged at 5 s,
in a 20 s walk). The paper reports that its fdb_min recovers from 0.25 s pushes of 28 N where its FBL recovers from
40 N (section 3.3.1); without this check the osc-first search ends where no 25 N push is survived
(studies/cpg_fdb_min_osc/robustness_path.py).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

PUSH_WALK_S = 20.0  # the robustness study's run length


def evaluate(request: Any, params_file: str, push_n: float) -> dict[str, Any]:
    """Dask evaluator: the request's design walked with one push of `push_n`; fell and when."""
    from reflexwalk.mechanics import Push
    from reflexwalk.robustness import PUSH_DURATION_S, PUSH_START_S
    from reflexwalk.simulation import simulate

    from ..runs import scenario_with

    scenario = dataclasses.replace(
        scenario_with(Path(request.scenario), params_file=Path(params_file), duration_s=PUSH_WALK_S),
        pushes=(Push(force_n=float(push_n), start_s=PUSH_START_S, duration_s=PUSH_DURATION_S),))
    summary = simulate(scenario, overrides=request.overrides, fmu_path=request.fmu_path, record=False).summary
    return {"fell": summary["fell"], "fall_time_s": summary["fall_time_s"]}
