"""The staged lexicographic fitness (paper section 2.3) on synthetic evaluations."""

from __future__ import annotations

import math

import pytest

from reflexwalk.optimize.config import FitnessConfig
from reflexwalk.optimize.fitness import (
    FAILED,
    Fitness,
    best_index,
    score,
    stage_fitness,
    to_loss,
    worst,
)

CFG = FitnessConfig(d_lim_m=10.0, require_no_fall=True, target_speed_m_s=1.3, speed_tolerance_m_s=0.07,
                    knee_limit_rad_s=0.1)


def summary(distance: float = 26.0, fell: bool = False, speed: float = 1.3, knee: float = 0.0,
            cot: float = 3.0) -> dict:
    return {"distance_m": distance, "fell": fell, "steady_speed_m_s": speed, "knee_overextension_rad_s": knee,
            "cot_j_per_kg_m": cot}


def test_each_stage_and_its_value() -> None:
    assert stage_fitness(summary(distance=4.0, fell=True), CFG) == Fitness(1, 4.0)
    assert stage_fitness(summary(speed=1.0), CFG) == Fitness(2, pytest.approx(-0.3))
    assert stage_fitness(summary(speed=1.35, knee=0.4), CFG) == Fitness(3, -0.4)
    assert stage_fitness(summary(speed=1.25, knee=0.05, cot=2.7), CFG) == Fitness(4, -2.7)


def test_stage_switches_exactly_at_the_constraints() -> None:
    # Stage 1 -> 2 at d_lim (inclusive), and only for a walker that did not fall.
    assert stage_fitness(summary(distance=9.999, speed=0.5), CFG).stage == 1
    assert stage_fitness(summary(distance=10.0, speed=0.5), CFG).stage == 2
    assert stage_fitness(summary(distance=30.0, fell=True), CFG) == Fitness(1, 30.0)
    lenient = FitnessConfig(require_no_fall=False)
    assert stage_fitness(summary(distance=30.0, fell=True, speed=0.5), lenient).stage == 2
    # Stage 2 -> 3: speed error strictly below the tolerance (0.0625 and 0.125 are exact in binary).
    tol = FitnessConfig(speed_tolerance_m_s=0.0625, target_speed_m_s=1.0)
    assert stage_fitness(summary(speed=1.0625, knee=1.0), tol).stage == 2
    assert stage_fitness(summary(speed=1.0 + 0.0625 / 2, knee=1.0), tol).stage == 3
    # Stage 3 -> 4: knee overextension at or below the limit.
    assert stage_fitness(summary(knee=0.1), CFG).stage == 4
    assert stage_fitness(summary(knee=0.1000001), CFG).stage == 3


def test_higher_stage_always_fitter_whatever_the_values() -> None:
    far_walker = Fitness(1, 1e6)  # walked 1000 km but fell: still stage 1
    slow = Fitness(2, -50.0)
    assert slow.key() > far_walker.key()
    assert to_loss(slow, CFG) < to_loss(far_walker, CFG)
    assert to_loss(Fitness(4, -1e6), CFG) < to_loss(Fitness(3, -1e-9), CFG)


def test_failed_evaluation_is_worst_of_all() -> None:
    everything = [Fitness(1, -5.0), Fitness(1, 0.0), Fitness(2, -1e3), Fitness(4, -100.0)]
    assert all(FAILED.key() < f.key() for f in everything)
    assert all(to_loss(FAILED, CFG) > to_loss(f, CFG) for f in everything)
    assert worst([Fitness(4, -2.0), FAILED, Fitness(3, -0.2)]) == FAILED


def test_worst_terrain_counts() -> None:
    terrains = [Fitness(4, -2.5), Fitness(3, -0.3), Fitness(3, -0.2), Fitness(4, -2.1)]
    assert worst(terrains) == Fitness(3, -0.3)


def test_ties_rank_equal_and_the_earliest_wins() -> None:
    a, b = Fitness(2, -0.1), Fitness(2, -0.1)
    assert to_loss(a, CFG) == to_loss(b, CFG)
    assert best_index([Fitness(1, 3.0), a, b]) == 1
    assert worst([a, b]) == a


def test_loss_order_equals_lexicographic_order() -> None:
    fitnesses = [Fitness(s, v) for s in (1, 2, 3, 4) for v in (-1e4, -30.0, -1.0, -0.07, -1e-6, 0.0, 5.0, 40.0)]
    fitnesses.append(FAILED)
    by_key = sorted(fitnesses, key=Fitness.key)
    by_loss = sorted(fitnesses, key=lambda f: -to_loss(f, CFG))
    assert by_key == by_loss
    assert all(s <= score(Fitness(s, v), CFG) < s + 1 for s in (1, 2, 3, 4) for v in (-1e9, 0.0, 1e9))


def test_non_finite_measurement_is_worst_of_its_stage() -> None:
    no_steady_speed = stage_fitness(summary(speed=math.nan), CFG)
    assert no_steady_speed == Fitness(2, -math.inf)
    assert no_steady_speed.key() < stage_fitness(summary(speed=30.0), CFG).key()
    assert stage_fitness(summary(distance=math.nan), CFG) == Fitness(1, -math.inf)


def test_malformed_summary_raises() -> None:
    with pytest.raises(KeyError):
        stage_fitness({"distance_m": 20.0}, CFG)
