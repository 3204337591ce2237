"""Staged lexicographic fitness of the paper (Dzeladini et al. 2014, section 2.3; model.md 5).

An evaluation is the tuple (stage, value). A higher stage is always fitter; within a stage the stage's value
decides (larger is fitter). The stages, with the constraint that moves a gait on to the next one:

| stage | value (maximised)                      | passed when                                      |
|-------|----------------------------------------|--------------------------------------------------|
| 0     | -inf (the evaluation failed)           | never                                            |
| 1     | distance walked d [m]                  | d >= d_lim (and, by default, the walker did not fall) |
| 2     | -abs(v_target - v_steady) [m/s]        | abs(v_target - v_steady) < speed tolerance       |
| 3     | -knee overextension integral [rad s]   | knee overextension <= knee limit                 |
| 4     | -cost of transport E/(m d) [J/(kg m)]  | (last stage) or, with `humanlike`, CoT <= cot_limit |
| 5     | -human_cost (humanlike only; optionally + CoT above a target) | (last stage)                     |

Stage 4 is the paper's "metabolic energy per distance"; dividing by the fixed body mass does not change the
order. Stage 5 (issue 13, off by default) is this project's addition: once a gait is cheap enough it is made
more human-like, by the weighted penalties of `human_cost` on the evaluator's "human" measures
(`reflexwalk.gait.human_measures`): vertical force above 1.5 BW, joint angles outside the adult bands, stance
outside 60-64 % and trunk sway.
A candidate walks on several terrains and its *worst* evaluation counts. All functions are pure.
"""

from __future__ import annotations

import dataclasses
import importlib
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from .config import FitnessConfig

STAGE_NAMES = ("failed", "distance", "speed", "knee", "energy", "human")
#: `[fitness] objective = "evaluator"`: the evaluator ranks its own walks (e.g. `modulability.py`) and returns
#: these two summary keys; its stage names come with it.
OBJECTIVE_STAGE_KEY, OBJECTIVE_VALUE_KEY = "objective_stage", "objective_value"


def _stages_module(config: FitnessConfig) -> Any:
    """The module that names and scales an evaluator objective's stages (modulability.py unless the CONFIG's
    evaluator function lives elsewhere)."""
    return importlib.import_module(config.stages_module or "reflexwalk.optimize.modulability")


def stage_names(config: FitnessConfig) -> tuple[str, ...]:
    if config.objective == "walk":
        return STAGE_NAMES
    return tuple(_stages_module(config).STAGE_NAMES)


@dataclass(frozen=True)
class Fitness:
    """(stage, value) of one evaluation; compare with `key()` (tuples order lexicographically)."""

    stage: int
    value: float
    names: tuple[str, ...] = dataclasses.field(default=STAGE_NAMES, compare=False)

    def key(self) -> tuple[int, float]:
        return (self.stage, self.value)

    @property
    def stage_name(self) -> str:
        return self.names[self.stage]

    @classmethod
    def of_record(cls, record: Mapping[str, Any], names: tuple[str, ...]) -> Fitness:
        """The fitness of a history.jsonl record (`value` null = -inf, a failed evaluation)."""
        value = record["value"]
        return cls(record["stage"], -math.inf if value is None else value, names)


FAILED = Fitness(0, -math.inf)


def _finite_or(value: Any, fallback: float) -> float:
    number = float(value)
    return number if math.isfinite(number) else fallback


def stage_fitness(summary: Mapping[str, Any], config: FitnessConfig) -> Fitness:
    """(stage, value) of one simulation summary; raises KeyError/TypeError/ValueError on a malformed summary.

    Non-finite measurements count as the worst value of their stage (e.g. no steady speed -> -inf in stage 2).
    With `objective = "evaluator"` the summary's own (objective_stage, objective_value) is the fitness.
    """
    if config.objective != "walk":
        stage, names = int(summary[OBJECTIVE_STAGE_KEY]), stage_names(config)
        if not 1 <= stage < len(names):
            raise ValueError(f"objective_stage = {stage}; expected 1..{len(names) - 1}")
        return Fitness(stage, _finite_or(summary[OBJECTIVE_VALUE_KEY], -math.inf), names)
    distance = _finite_or(summary["distance_m"], -math.inf)
    upright = not bool(summary["fell"])
    if not (distance >= config.d_lim_m and (upright or not config.require_no_fall)):
        return Fitness(1, distance)
    speed_error = abs(config.target_speed_m_s - _finite_or(summary["steady_speed_m_s"], math.inf))
    if not speed_error < config.speed_tolerance_m_s:
        return Fitness(2, -speed_error)
    knee = _finite_or(summary["knee_overextension_rad_s"], math.inf)
    if not knee <= config.knee_limit_rad_s:
        return Fitness(3, -knee)
    cot = _finite_or(summary["cot_j_per_kg_m"], math.inf)
    if not config.humanlike or not cot <= config.cot_limit_j_per_kg_m:
        return Fitness(4, -cot)
    return Fitness(5, -human_cost(summary.get("human"), config, cot))


def human_cost(measures: Any, config: FitnessConfig, cot: float = math.nan) -> float:
    """Weighted sum of the human-likeness penalties (>= 0, zero for a gait inside every band and limit); inf
    when a measure is missing or not finite. Units and weights: FitnessConfig (docs/optimize.md). The energy
    term (CoT above cot_target) counts only when cot_weight > 0, the shape term (r below shape_r_min) only when
    shape_weight > 0."""
    energy = config.cot_weight * max(cot - config.cot_target_j_per_kg_m, 0.0) if config.cot_weight > 0 else 0.0
    try:
        shape = (config.shape_weight * sum(max(config.shape_r_min - float(measures["r"][j]), 0.0)
                                           for j in ("hip", "knee", "ankle"))
                 if config.shape_weight > 0 else 0.0)
        deviation = measures["band_deviation_deg"]
        stance = float(measures["stance_pct"])
        terms = [config.grf_weight * float(measures["grf_excess_bw"]),
                 config.band_weight * sum(float(deviation[j]) for j in ("hip", "knee", "ankle")),
                 config.stance_weight * max(config.stance_min_pct - stance, stance - config.stance_max_pct, 0.0),
                 config.trunk_weight * float(measures["trunk_pitch_sd_deg"]),
                 energy, shape]
    except (KeyError, TypeError, ValueError):
        return math.inf
    total = float(sum(terms))
    return total if math.isfinite(total) else math.inf


def worst(fitnesses: Iterable[Fitness]) -> Fitness:
    """The least fit of several evaluations (the worst terrain counts); FAILED if any failed."""
    return min(fitnesses, key=Fitness.key)


def best_index(fitnesses: list[Fitness]) -> int:
    """Index of the fittest; on a tie the earliest wins (deterministic)."""
    best = 0
    for i, fitness in enumerate(fitnesses):
        if fitness.key() > fitnesses[best].key():
            best = i
    return best


def stage_scale(stage: int, config: FitnessConfig) -> float:
    """A typical magnitude of the stage's value, so the squashing in `to_loss` keeps resolution."""
    if config.objective != "walk":
        return getattr(_stages_module(config), "STAGE_SCALES", {}).get(stage, 1.0)
    scales = {1: config.d_lim_m, 2: config.speed_tolerance_m_s, 3: config.knee_limit_rad_s or 1.0, 4: 1.0, 5: 1.0}
    return scales.get(stage, 1.0)


def score(fitness: Fitness, config: FitnessConfig) -> float:
    """A single number with the lexicographic order: stage + a strictly increasing map of value into [0, 1).

    Plotted as the convergence curve; its integer part is the stage. Order-preserving up to float resolution.
    """
    if fitness.stage == 0:
        return 0.0
    squashed = 0.5 + math.atan(fitness.value / stage_scale(fitness.stage, config)) / math.pi
    return fitness.stage + min(squashed, math.nextafter(1.0, 0.0))


def to_loss(fitness: Fitness, config: FitnessConfig) -> float:
    """What the optimizer minimises: -score. Both PSO and CMA-ES only compare losses, so the staging is exact
    (up to float resolution) whatever the squashing."""
    return -score(fitness, config)
