"""Issue 13: the optimizer's human stage (fitness stage 5) and the measures it reads, on synthetic data."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from optimize_helpers import write_config

from reflexwalk.gait.human_measures import GRF_LIMIT_BW, band_deviation, human_measures
from reflexwalk.optimize.config import FitnessConfig, load_config
from reflexwalk.optimize.fitness import Fitness, human_cost, stage_fitness
from reflexwalk.runs.trace_io import Trace

HUMAN = FitnessConfig(humanlike=True, cot_limit_j_per_kg_m=3.0)


def measures(grf: float = 0.0, band: float = 0.0, stance: float = 62.0, trunk: float = 0.0) -> dict:
    return {"grf_excess_bw": grf, "band_deviation_deg": {"hip": band, "knee": band, "ankle": band},
            "stance_pct": stance, "trunk_pitch_sd_deg": trunk}


def summary(cot: float = 2.8, human: dict | None = None) -> dict:
    return {"distance_m": 26.0, "fell": False, "steady_speed_m_s": 1.3, "knee_overextension_rad_s": 0.0,
            "cot_j_per_kg_m": cot, "human": human if human is not None else measures()}


def test_the_human_stage_is_off_by_default_and_follows_the_energy_stage() -> None:
    assert stage_fitness(summary(), FitnessConfig()) == Fitness(4, -2.8)  # the paper's four stages
    assert stage_fitness(summary(cot=3.2), HUMAN) == Fitness(4, -3.2)  # too expensive: stays in stage 4
    assert stage_fitness(summary(cot=3.0), HUMAN) == Fitness(5, -0.0)  # inclusive limit, a perfect gait
    # any stage-5 gait beats any stage-4 gait, however human-like
    assert stage_fitness(summary(cot=2.9, human=measures(grf=5.0)), HUMAN).key() > Fitness(4, -0.1).key()


def test_each_penalty_with_its_weight() -> None:
    c = HUMAN
    assert human_cost(measures(grf=0.1), c) == pytest.approx(c.grf_weight * 0.1)
    assert human_cost(measures(band=2.0), c) == pytest.approx(c.band_weight * 6.0)  # summed over 3 joints
    assert human_cost(measures(stance=58.0), c) == pytest.approx(c.stance_weight * 2.0)
    assert human_cost(measures(stance=66.5), c) == pytest.approx(c.stance_weight * 2.5)
    assert human_cost(measures(stance=61.0), c) == 0.0
    assert human_cost(measures(trunk=1.5), c) == pytest.approx(c.trunk_weight * 1.5)
    # missing or broken measures are the worst value of the stage, never a crash
    assert human_cost({}, c) == math.inf
    assert human_cost(None, c) == math.inf
    assert human_cost(measures(grf=math.nan), c) == math.inf


def test_the_optional_energy_term_trades_cot_above_its_target() -> None:
    c = dataclasses.replace(HUMAN, cot_limit_j_per_kg_m=4.2, cot_weight=2.0, cot_target_j_per_kg_m=3.0)
    assert stage_fitness(summary(cot=3.5), c) == Fitness(5, pytest.approx(-1.0))  # 2.0 x (3.5 - 3.0)
    assert stage_fitness(summary(cot=2.9, human=measures(grf=0.3)), c) == Fitness(5, pytest.approx(-0.3))
    assert stage_fitness(summary(cot=4.3), c) == Fitness(4, -4.3)  # the gate still holds
    assert human_cost(measures(), c) == math.inf  # the term is on, so a missing CoT is the worst value
    assert human_cost(measures(), HUMAN) == 0.0  # off by default


def test_the_optional_shape_term_counts_r_below_its_minimum() -> None:
    c = dataclasses.replace(HUMAN, shape_weight=2.0, shape_r_min=0.95)
    r = measures() | {"r": {"hip": 0.97, "knee": 0.90, "ankle": 0.80}}
    assert human_cost(r, c) == pytest.approx(2.0 * (0.05 + 0.15))  # hip above the minimum counts nothing
    assert human_cost(r, HUMAN) == 0.0  # off by default
    assert human_cost(measures(), c) == math.inf  # on, and the measures lack r: the worst value
    assert human_cost(measures() | {"r": {"hip": 1.0, "knee": math.nan, "ankle": 1.0}}, c) == math.inf


def test_old_configs_keep_their_digest_and_the_human_settings_count_when_on(tmp_path: Path) -> None:
    base = load_config(write_config(tmp_path))
    tweaked = dataclasses.replace(base, fitness=dataclasses.replace(base.fitness, grf_weight=99.0))
    assert tweaked.digest() == base.digest()  # human stage off: its weights do not decide anything
    on = dataclasses.replace(base, fitness=dataclasses.replace(base.fitness, humanlike=True))
    on_tweaked = dataclasses.replace(on, fitness=dataclasses.replace(on.fitness, grf_weight=99.0))
    assert len({base.digest(), on.digest(), on_tweaked.digest()}) == 3
    # the energy term (added later) leaves the digest of human-stage runs without it unchanged
    target_only = dataclasses.replace(on, fitness=dataclasses.replace(on.fitness, cot_target_j_per_kg_m=2.5))
    weighted = dataclasses.replace(on, fitness=dataclasses.replace(on.fitness, cot_weight=1.0))
    assert target_only.digest() == on.digest() and weighted.digest() != on.digest()
    # so does the shape term (added later still)
    r_only = dataclasses.replace(on, fitness=dataclasses.replace(on.fitness, shape_r_min=0.9))
    shaped = dataclasses.replace(on, fitness=dataclasses.replace(on.fitness, shape_weight=1.0))
    assert r_only.digest() == on.digest() and shaped.digest() != on.digest()


def test_band_deviation_is_the_mean_distance_outside() -> None:
    lower, upper = np.zeros(101), np.full(101, 10.0)
    assert band_deviation(np.full(101, 5.0), lower, upper) == 0.0
    curve = np.full(101, 5.0)
    curve[:50] = 14.0  # 4 deg above on 50 of 101 points
    assert band_deviation(curve, lower, upper) == pytest.approx(4.0 * 50 / 101)


def _trace(spike_bw: float) -> Trace:
    """12 s of half-sine stances (1.2 BW) with a 5 ms spike at every touchdown, joints fixed, trunk swaying."""
    dt, stride, duty, bw = 0.001, 1.1, 0.62, 784.8
    t = np.arange(0.0, 12.0 + dt / 2, dt)
    cols = {}
    for side, shift in (("left", 0.0), ("right", stride / 2)):
        f = np.zeros_like(t)
        for td in 0.2 + shift + stride * np.arange(0, 12):
            inside = (t >= td) & (t <= td + duty * stride)
            f[inside] = 1.2 * bw * np.sin(np.pi * (t[inside] - td) / (duty * stride))
            f[(t >= td + 0.03) & (t < td + 0.035)] = spike_bw * bw
        cols[f"{side}.ground_force"] = f
    for joint in ("hip", "knee", "ankle"):
        cols[f"left.{joint}.angle"] = np.full_like(t, 3.0)
    cols["trunk.pitch"] = 0.1 + np.radians(2.0) * np.sin(2 * np.pi * t / stride)
    return Trace(time=t, names=list(cols), values=np.column_stack(list(cols.values())), source="synthetic")


def test_human_measures_of_a_synthetic_walk() -> None:
    m = human_measures(_trace(spike_bw=3.0))
    assert m["peak_grf_bw"] == pytest.approx(3.0)
    assert m["grf_excess_bw"] == pytest.approx(3.0 - GRF_LIMIT_BW)  # every stance peaks at the 3 BW spike
    assert human_measures(_trace(spike_bw=1.0))["grf_excess_bw"] == 0.0  # 1.2 BW stance: nothing above 1.5
    assert m["stance_pct"] == pytest.approx(62.0, abs=1.0)
    assert m["trunk_pitch_sd_deg"] == pytest.approx(2.0 / math.sqrt(2), rel=0.02)  # SD of a sine = A / sqrt 2
    assert m["band_deviation_deg"]["knee"] > 0  # knee fixed at 8 deg flexion leaves the adult band


def test_the_human_settings_are_read_and_checked_from_the_config(tmp_path: Path) -> None:
    from reflexwalk.optimize.config import OptimizeConfigError

    config = load_config(write_config(tmp_path, extra="[fitness]\nhumanlike = true\ncot_limit_j_per_kg_m = 2.9"))
    assert config.fitness.humanlike and config.fitness.cot_limit_j_per_kg_m == 2.9
    with pytest.raises(OptimizeConfigError, match="grf_weight"):
        load_config(write_config(tmp_path, name="bad.toml", extra="[fitness]\ngrf_weight = -1.0"))
    with pytest.raises(OptimizeConfigError, match="shape_r_min"):
        load_config(write_config(tmp_path, name="bad2.toml", extra="[fitness]\nshape_r_min = 1.5"))
