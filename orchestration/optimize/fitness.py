"""Staged lexicographic fitness of the paper (Dzeladini et al. 2014, section 2.3; model.md 5).

An evaluation is the tuple (stage, value). A higher stage is always fitter; within a stage the stage's value
decides (larger is fitter). The stages, with the constraint that moves a gait on to the next one:

| stage | value (maximised)                      | passed when                                      |
|-------|----------------------------------------|--------------------------------------------------|
| 0     | -inf (the evaluation failed)           | never                                            |
| 1     | distance walked d [m]                  | d >= d_lim (and, by default, the walker did not fall) |
| 2     | -abs(v_target - v_steady) [m/s]        | abs(v_target - v_steady) < speed tolerance       |
| 3     | -knee overextension integral [rad s]   | knee overextension <= knee limit                 |
| 4     | -cost of transport E/(m d) [J/(kg m)]  | (last stage)                                     |

Stage 4 is the paper's "metabolic energy per distance"; dividing by the fixed body mass does not change the
order. A candidate walks on several terrains and its *worst* evaluation counts. All functions are pure.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from .config import FitnessConfig

STAGE_NAMES = ("failed", "distance", "speed", "knee", "energy")
LAST_STAGE = len(STAGE_NAMES) - 1


@dataclass(frozen=True)
class Fitness:
    """(stage, value) of one evaluation; compare with `key()` (tuples order lexicographically)."""

    stage: int
    value: float

    def key(self) -> tuple[int, float]:
        return (self.stage, self.value)

    @property
    def stage_name(self) -> str:
        return STAGE_NAMES[self.stage]


FAILED = Fitness(0, -math.inf)


def _finite_or(value: Any, fallback: float) -> float:
    number = float(value)
    return number if math.isfinite(number) else fallback


def stage_fitness(summary: Mapping[str, Any], config: FitnessConfig) -> Fitness:
    """(stage, value) of one simulation summary; raises KeyError/TypeError/ValueError on a malformed summary.

    Non-finite measurements count as the worst value of their stage (e.g. no steady speed -> -inf in stage 2).
    """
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
    return Fitness(4, -_finite_or(summary["cot_j_per_kg_m"], math.inf))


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
    scales = {1: config.d_lim_m, 2: config.speed_tolerance_m_s, 3: config.knee_limit_rad_s or 1.0, 4: 1.0}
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
