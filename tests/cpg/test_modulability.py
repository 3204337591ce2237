"""The modulability objective (reflexwalk.optimize.modulability) and its hook into the staged fitness."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from reflexwalk.optimize.config import FitnessConfig, OptimizeConfigError, load_config
from reflexwalk.optimize.fitness import score, stage_fitness
from reflexwalk.optimize.modulability import (
    STAGE_NAMES,
    PathSettings,
    modulability_fitness,
    plateau_speeds,
    split_design,
)

ROOT = Path(__file__).resolve().parents[2]
SETTINGS = PathSettings(((0.3, 1.0), (0.9, 1.6), (1.5, 2.2)), settle_s=8.0, ramp_s=1.0, hold_s=6.0, measure_s=3.0)


def _walk(speeds: list[float], dt: float = 0.01) -> tuple[np.ndarray, np.ndarray]:
    """CoM position of a walk at 1.0 m/s until settle_s, then each command's speed from its ramp start."""
    t = np.arange(0.0, SETTINGS.duration_s + dt / 2, dt)
    v = np.full_like(t, 1.0)
    for (start, _, end, _), speed in zip(SETTINGS.segments(), speeds, strict=True):
        v[(t >= start) & (t < end)] = speed
    return t, np.concatenate(([0.0], np.cumsum(v[:-1] * dt)))


def test_the_schedule_holds_each_command_after_its_ramp():
    points = SETTINGS.schedule((0.95, 1.0))
    assert points[:3] == [(0.0, 0.95, 1.0), (8.0, 0.95, 1.0), (9.0, 0.3, 1.0)]
    assert points[-1] == (SETTINGS.duration_s, 1.5, 2.2) and SETTINGS.duration_s == 8.0 + 3 * 7.0
    assert SETTINGS.segments()[1] == (15.0, 19.0, 22.0, 22.0)


def test_plateau_speeds_measure_each_hold():
    t, x = _walk([0.6, 1.1, 1.6])
    speeds, spreads, walked = plateau_speeds(t, x, SETTINGS.segments(), None)
    assert speeds == pytest.approx([0.6, 1.1, 1.6], abs=1e-3)
    assert max(spreads) < 1e-3 and walked == 3.0


def test_a_fall_counts_the_commands_walked_before_it():
    t, x = _walk([0.6, 1.1, 1.6])
    speeds, _, walked = plateau_speeds(t, x, SETTINGS.segments(), fall_time_s=18.5)  # in the 2nd (15..22 s)
    assert len(speeds) == 1 and walked == pytest.approx(1.0 + 3.5 / 7.0)
    assert modulability_fitness(speeds, [0.0], walked, 3, SETTINGS) == (1, pytest.approx(1.5))
    # two commands held before the fall: ranked by the span they reached, but stage 2 is not passed
    speeds, _, walked = plateau_speeds(t, x, SETTINGS.segments(), fall_time_s=25.0)
    assert modulability_fitness(speeds, [0.0] * 2, walked, 3, SETTINGS) == (2, pytest.approx(0.5, abs=1e-3))


def test_a_fall_in_the_tail_leaves_the_last_command_unwalked():
    tailed = dataclasses.replace(SETTINGS, tail_s=10.0)
    assert tailed.duration_s == SETTINGS.duration_s + 10.0
    assert tailed.schedule((0.95, 1.0))[-1] == (tailed.duration_s, 1.5, 2.2)  # the last command is held on
    t, x = _walk([0.6, 1.1, 1.6])
    segments = tailed.segments()
    assert [s[:3] for s in segments] == [s[:3] for s in SETTINGS.segments()]  # the measuring windows do not move
    assert segments[-1][3] == segments[-1][2] + 10.0
    # falls 0.04 s after the hold: without a tail all three commands count, with it the last does not
    fall = segments[-1][2] + 0.04
    assert plateau_speeds(t, x, SETTINGS.segments(), fall)[2] == 3.0
    speeds, _, walked = plateau_speeds(t, x, segments, fall)
    assert len(speeds) == 2 and walked == pytest.approx(2.0 + 7.04 / 17.0)
    assert plateau_speeds(t, x, segments, None)[2] == 3.0
    with pytest.raises(ValueError, match="tail_s"):
        dataclasses.replace(SETTINGS, tail_s=-1.0)


def test_the_stages_reward_span_then_even_steps_then_steadiness():
    target = PathSettings(SETTINGS.commands, target_span_m_s=1.0, smooth_limit=0.5)
    # the whole path walked and a span of 1.2 m/s, but only two of three commands: still stage 2
    assert modulability_fitness([0.4, 1.6], [0.0] * 2, 2.5, 3, target) == (2, pytest.approx(1.2))
    assert modulability_fitness([0.8, 1.0, 1.2], [0.0] * 3, 3, 3, target) == (2, pytest.approx(0.4))
    # a drop counts twice: 0.8 -> 1.3 -> 1.1 spans 0.3 - 2 x 0.2
    assert modulability_fitness([0.8, 1.3, 1.1], [0.0] * 3, 3, 3, target) == (2, pytest.approx(-0.1))
    # span 1.0 reached, steps 0.1 and 0.9: coefficient of variation 0.8 > 0.5
    assert modulability_fitness([0.6, 0.7, 1.6], [0.0] * 3, 3, 3, target) == (3, pytest.approx(-0.8))
    assert modulability_fitness([0.6, 1.1, 1.6], [0.02, 0.05, 0.03], 3, 3, target) == (4, pytest.approx(-0.05))


def test_the_kind_design_variable_becomes_the_fmu_type():
    out = split_design({"cpg.SOL_from_SOL_force.cst": 0.7, "cpg.HAM_from_HAM_force.cst": 0.2,
                        "cpg.SOL_from_SOL_force.alpha": 0.4, "reflex.G_SOL": 1.2})
    assert out == {"cpg.SOL_from_SOL_force.type": 2, "cpg.HAM_from_HAM_force.type": 1,
                   "cpg.SOL_from_SOL_force.alpha": 0.4, "reflex.G_SOL": 1.2}
    # the base file's type (here after the design variable, as in a parameter file: "cst" < "type") is replaced
    out = split_design({"cpg.GAS_from_GAS_force.cst": 0.9, "cpg.GAS_from_GAS_force.type": 0})
    assert out == {"cpg.GAS_from_GAS_force.type": 2}


def test_the_evaluators_objective_is_the_fitness_with_its_stage_names():
    config = FitnessConfig(objective="evaluator")
    f = stage_fitness({"objective_stage": 2, "objective_value": 0.45}, config)
    assert (f.stage, f.value, f.stage_name) == (2, 0.45, "span")
    assert STAGE_NAMES[f.stage] == "span"
    later = stage_fitness({"objective_stage": 3, "objective_value": -5.0}, config)
    assert score(later, config) > score(f, config)  # a higher stage always wins
    assert stage_fitness({"objective_stage": 2, "objective_value": math.nan}, config).value == -math.inf
    with pytest.raises(ValueError, match="objective_stage"):
        stage_fitness({"objective_stage": 7, "objective_value": 0.0}, config)
    # the walk objective is unchanged
    walk = stage_fitness({"distance_m": 3.0, "fell": True}, FitnessConfig())
    assert (walk.stage, walk.stage_name) == (1, "distance")


def test_the_shipped_study_config_loads(tmp_path: Path):
    config = load_config(ROOT / "studies" / "cpg_speed" / "modulability.toml")
    assert config.fitness.objective == "evaluator"
    assert config.evaluator.function == "reflexwalk.optimize.modulability:evaluate"
    PathSettings(tuple(tuple(c) for c in config.evaluator.options["commands"]))  # the path is valid
    bad = tmp_path / "bad.toml"
    bad.write_text('[fitness]\nobjective = "speed"\n[parameters]\n"reflex.G_SOL" = [0.5, 2.0]\n')
    with pytest.raises(OptimizeConfigError, match="objective"):
        load_config(bad)


def test_the_open_loop_phase_is_the_fmus():
    """The same identity the C unit test checks (docs/cpg.md): theta(1/omega) = p + (1 - p)(1 - 1/e)."""
    from reflexwalk.cpg.speed.push_off import phase

    for omega in (0.5, 0.95, 2.0):
        assert float(phase(np.array(1.0 / omega), omega)) == pytest.approx(0.9 + 0.1 * (1 - math.exp(-1)))
        assert float(phase(np.array(0.45 / omega), omega)) == pytest.approx(0.45)


def test_a_stretched_pattern_misses_its_push_off():
    from scipy.interpolate import CubicSpline

    from reflexwalk.cpg.speed.push_off import stance_drive

    theta = np.r_[np.arange(80) / 80, 1.0]
    bump = np.exp(-((theta - 0.45) / 0.08) ** 2)  # a push-off burst at 45 % of the cycle
    bump[-1] = bump[0]
    g = CubicSpline(theta, bump, bc_type="periodic")
    nominal = stance_drive(g, 0.95, 0.95, 0.625)
    assert nominal["stance"] == pytest.approx(1.0) and nominal["peak_s"] == pytest.approx(0.45 / 0.95, abs=2e-3)
    assert stance_drive(g, 0.43, 0.95, 0.625)["push_off"] < 0.2  # at 0.43 Hz the burst comes after take-off
    assert stance_drive(g, 2.0, 0.95, 0.625)["peak_s"] < 0.25  # at 2 Hz it comes early


def test_direct_starts_must_all_walk_before_the_span_counts():
    direct = dataclasses.replace(SETTINGS, direct_commands=((0.3, 1.0), (1.5, 2.2)), direct_s=20.0)
    speeds, spreads = [0.6, 1.1, 1.7], [0.01, 0.01, 0.01]
    assert modulability_fitness(speeds, spreads, 3.0, 3, direct, direct_walked=2.0)[0] == 4  # as without them
    assert modulability_fitness(speeds, spreads, 3.0, 3, direct, direct_walked=1.5) == (1, 4.5)
    # a path that falls halfway is worse than a whole path with a direct start that falls (nothing walked direct)
    assert modulability_fitness(speeds[:2], spreads[:2], 2.5, 3, direct) == (1, 2.5)
    assert modulability_fitness(speeds[:2], spreads[:2], 2.5, 3, direct) < \
        modulability_fitness(speeds, spreads, 3.0, 3, direct, direct_walked=0.0)
    with pytest.raises(ValueError, match="direct_s"):
        dataclasses.replace(direct, direct_s=0.0)
    with pytest.raises(ValueError, match="command"):
        dataclasses.replace(direct, direct_commands=((0.0, 1.0),))


def test_the_sweep_back_and_the_jump_follow_the_way_up():
    sweep = dataclasses.replace(SETTINGS, head_s=4.0, tail_s=2.0, return_path=True, jump_s=2.0, jump_hold_s=5.0)
    # up (the first held 4 s longer, the last 2 s), down to the first, then the jump to the last
    assert [(o, m) for o, m, *_ in sweep.walk_commands()] == [(0.3, 1.0), (0.9, 1.6), (1.5, 2.2), (0.9, 1.6),
                                                              (0.3, 1.0), (1.5, 2.2)]
    assert sweep.way_up_index() == [0, 1, 2, 1, 0, 2]
    assert sweep.duration_s == 8.0 + 3 * 7.0 + 4.0 + 2.0 + 2 * 7.0 + 2.0 + 5.0
    segments = sweep.segments()
    assert segments[1][0] == 8.0 + 7.0 + 4.0
    assert segments[-1][1:] == (sweep.duration_s - 3.0, sweep.duration_s, sweep.duration_s)
    points = sweep.schedule((0.95, 1.0))
    assert points[-2] == (segments[-1][0] + 2.0, 1.5, 2.2) and points[-1] == (sweep.duration_s, 1.5, 2.2)
    target = dataclasses.replace(sweep, target_span_m_s=1.0)
    # the speeds of the way down within 0.05 m/s of the way up's: the span is the way up's (even steps: stage 4)
    up = [0.6, 1.1, 1.6]
    assert modulability_fitness(up + [1.14, 0.58, 1.6], [0.0] * 6, 6.0, 6, target)[0] == 4
    # 0.1 m/s too fast on the way down at 0.6 m/s: 2 x 0.05 off the span of 1.0, so stage 2
    assert modulability_fitness(up + [1.1, 0.7, 1.6], [0.0] * 6, 6.0, 6, target) == (2, pytest.approx(0.9))
    # a fall in the jump: stage 1 is not passed, whatever the span of the way up
    assert modulability_fitness(up + [1.1, 0.6], [0.0] * 5, 5.5, 6, target) == (1, 5.5)
    assert modulability_fitness(up, [0.0] * 3, 3.2, 6, target) == (1, 3.2)
    t = np.arange(0.0, sweep.duration_s + 0.005, 0.01)
    speeds, _, walked = plateau_speeds(t, t * 1.0, segments, fall_time_s=segments[4][0] + 1.0)
    assert len(speeds) == 4 and walked == pytest.approx(4.0 + 1.0 / 7.0)
    with pytest.raises(ValueError, match="jump_hold_s"):
        dataclasses.replace(sweep, jump_hold_s=1.0)
