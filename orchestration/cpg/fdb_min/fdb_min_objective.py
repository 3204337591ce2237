"""fdb_min as an optimization (issue 17): the least feedback whose gait is still the FBL's, with `reflexwalk optimize`.

The greedy procedure (`fdb_min_search.py`, the paper's section 2.6) replaces one pathway at a time and keeps the
first CPG share that walks; with the gait criterion (`gait_criterion.py`) it stops at 85.3 % of all feedbacks,
because early choices (GAS cst 0.1 slows the gait to 91 % of the FBL's speed) use up the margin the later
pathways would need. Here all shares are chosen together, and optionally the reflex gains with them (the
co-optimization of the feedback and feedforward parts the paper's discussion proposes):

- **Decision variables** (the CONFIG's `[parameters]`): `cpg.<pathway>.alpha` of the CPG-capable pathways, with
  their kinds (`cpg.<pathway>.type`) fixed by the start file, or chosen by `cpg.<pathway>.cst` design variables
  as in `reflexwalk.optimize.modulability`; any reflex gain (`reflex.G_*`).
- **One evaluation** walks the CONFIG's scenario (flat ground) for its `duration_s`, recording the criterion's
  channels, and compares the steady window with the FBL reference walk: `reference_params` walked with no CPG
  acting for the same duration, once per worker process (walks are deterministic, so every worker gets the same).
- **Staged fitness** (`objective = "evaluator"`, lexicographic, maximised):

| stage | value (maximised) | passed when |
|---|---|---|
| 1 walks | fraction of the trial walked (x speed / `min_speed_m_s` if it creeps) | no fall, speed >= `min_speed_m_s` |
| 2 gait | -(sum of the criterion's shortfalls in units of their margins, `gait_shortfall`) | the criterion accepts |
| 3 feedback | -(feedback activity of all 15 feedbacks, sum(alpha) / 15, paper 2.6) | (last stage) |

The margins: 0.05 of r for symmetry, 0.1 of r for the FBL's shape, 10 % of the FBL's speed for speed.
So a design that keeps the gait beats any that does not, and among those the one with less feedback wins.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ...resources import project_dir
from ..models import N_FEEDBACKS
from ..pathways import PATHWAYS
from .gait_criterion import MEASURES, GaitCriterion, gait_measures

STAGE_NAMES = ("failed", "walks", "gait", "feedback")
STAGE_SCALES = {1: 1.0, 2: 1.0, 3: 0.2}  # typical sizes of the stage values (the optimizer's loss squashing only)
#: Margins of the criterion's thresholds: a shortfall of one margin costs 1 in stage 2.
SYMMETRY_MARGIN, SHAPE_MARGIN, SPEED_MARGIN = 0.05, 0.1, 0.10
MISSING_SHORTFALL = 10.0  # a measure that could not be computed (no cycle): as bad as 10 margins


def feedback_share(parameters: Mapping[str, Any]) -> dict[str, float]:
    """Feedback activity of FMU parameters (paper 2.6): a pathway counts with its alpha when its CPG acts
    (type osc or cst), else with 1; the 4 pathways without a CPG always count 1. Keys "muscle" (the 9
    muscle-sensor pathways) and "all" (all 15 feedbacks). The same quantity as `models.feedback_activity`, which
    takes CPG settings; not computed through it because its sums run in another order, and the objective values
    of the committed study histories are these sums to the bit (fdb_min_result checks that a walk repeats them)."""
    alphas = {}
    for p in PATHWAYS:
        acting = int(parameters.get(f"cpg.{p.name}.type", 0)) != 0
        alphas[p.name] = float(parameters.get(f"cpg.{p.name}.alpha", 1.0)) if acting else 1.0
    muscle = [alphas[p.name] for p in PATHWAYS if p.muscle_sensor]
    return {"muscle": sum(muscle) / len(muscle),
            "all": (sum(alphas.values()) + N_FEEDBACKS - len(alphas)) / N_FEEDBACKS}


def gait_shortfall(row: Mapping[str, Any], criterion: GaitCriterion) -> float:
    """Sum of how far a trial misses each of the criterion's thresholds, in units of its margin (0 = accepted)."""
    def short(value: Any, threshold: float, margin: float) -> float:
        number = float(value) if value is not None else math.nan
        return max(threshold - number, 0.0) / margin if math.isfinite(number) else MISSING_SHORTFALL

    total = 0.0
    for name in MEASURES:
        symmetric = name.startswith("lr_r_")
        total += short(row.get(name), criterion.symmetric_r if symmetric else criterion.fbl_r,
                       SYMMETRY_MARGIN if symmetric else SHAPE_MARGIN)
    speed = row.get("steady_speed_m_s")
    relative = abs(float(speed) / criterion.reference_speed_m_s - 1.0) if speed is not None else math.nan
    total += short(-relative, -criterion.speed_rel, SPEED_MARGIN)
    return total


def fdb_min_fitness(row: Mapping[str, Any], duration_s: float, criterion: GaitCriterion, share: float,
                    min_speed_m_s: float) -> tuple[int, float]:
    """(stage, value) of one trial, as in the module's table."""
    speed = row.get("steady_speed_m_s")
    speed = float(speed) if speed is not None and math.isfinite(float(speed)) else 0.0
    if row.get("fell"):
        fall = row.get("fall_time_s")
        return 1, max(0.0, min(1.0, float(fall) / duration_s)) if fall is not None else 0.0
    if speed < min_speed_m_s:
        return 1, speed / min_speed_m_s
    shortfall = gait_shortfall(row, criterion)
    if shortfall > 0.0 or not criterion.accepts(row):
        return 2, -shortfall
    return 3, -share


@functools.lru_cache(maxsize=4)
def _criterion(reference_params: Path, duration_s: float, fmu_path: Path | None) -> GaitCriterion:
    """The FBL reference of one worker process (deterministic walk, so every process gets the same)."""
    from .fdb_min_search import reference_criterion

    return reference_criterion(reference_params, duration_s, fmu_path)


def evaluate(request: Any, *, reference_params: str = "params/3fbl_passive.toml",
             min_speed_m_s: float = 0.5) -> dict[str, Any]:
    """Walk the request's design; its summary with the objective's stage and value and the criterion's measures."""
    from reflexwalk.optimize.modulability import split_design
    from reflexwalk.scenario import RecordConfig, load_scenario
    from reflexwalk.simulation import simulate

    from ..studies import KEEP
    from .gait_criterion import CHANNELS, RECORD_INTERVAL_S

    if request.scenario is None:
        raise ValueError("the fdb_min evaluator needs a scenario (CONFIG key 'scenario'): the flat walk")
    reference = Path(reference_params)
    reference = reference if reference.is_absolute() else project_dir() / reference
    criterion = _criterion(reference.resolve(), float(request.duration_s), request.fmu_path)
    overrides = split_design(request.overrides)
    scenario = dataclasses.replace(load_scenario(Path(request.scenario)), duration_s=float(request.duration_s),
                                   record=RecordConfig(interval_s=RECORD_INTERVAL_S, channels=CHANNELS))
    result = simulate(scenario, overrides=overrides, fmu_path=request.fmu_path, record=True)
    summary = dict(result.summary)
    row = {k: summary.get(k) for k in KEEP}
    if result.trace is not None and len(result.trace.time) > 1 and not summary.get("fell"):
        row.update(gait_measures(result.trace, criterion.reference_cycles))
    share = feedback_share(overrides)
    stage, value = fdb_min_fitness(row, float(request.duration_s), criterion, share["all"], min_speed_m_s)
    summary.update({"objective_stage": stage, "objective_value": value, "objective_measures": {
        **{name: row.get(name) for name in MEASURES}, "feedback_all": share["all"],
        "feedback_muscle": share["muscle"], "gait_failures": "; ".join(criterion.failures(row)),
        "reference_speed_m_s": criterion.reference_speed_m_s}})
    return summary
