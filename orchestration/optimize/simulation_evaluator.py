"""The real evaluator: one walking simulation of the scenario on the candidate's terrain.

`reflexwalk.simulation` is imported inside the function, so the optimization framework (and its tests with
the synthetic evaluator) works without the walking model.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

from .evaluation import EvaluationRequest


def evaluate(request: EvaluationRequest) -> Mapping[str, Any]:
    """Simulate `request.scenario` with terrain seed and duration replaced and the candidate as overrides."""
    from reflexwalk.scenario import load_scenario
    from reflexwalk.simulation import simulate

    if request.scenario is None:
        raise ValueError("the simulation evaluator needs a scenario (CONFIG key 'scenario')")
    scenario = dataclasses.replace(load_scenario(request.scenario), seed=request.terrain_seed,
                                   duration_s=request.duration_s)
    return simulate(scenario, overrides=dict(request.overrides), record=False).summary
