"""Left/right gait symmetry (reflexwalk.gait.symmetry) on synthetic walks: a limp must show as such."""

from __future__ import annotations

import math

import numpy as np
import pytest

from reflexwalk.gait.symmetry import JOINTS, SYMMETRIC_CORRELATION, gait_symmetry, steps, symmetry_index
from reflexwalk.runs.trace_io import Trace

PERIOD_S = 1.1
SPEED_M_S = 1.3


def _leg(t: np.ndarray, offset_s: float, stance: float, distort: float) -> dict[str, np.ndarray]:
    """One leg: ground force 800 N in stance (the first `stance` of each cycle from its touchdown at offset_s),
    joint angles as smooth periodic curves of the leg's own phase; `distort` bends their shape."""
    phase = ((t - offset_s) / PERIOD_S) % 1.0
    force = np.where(phase < stance, 800.0, 0.0)
    two_pi = 2 * math.pi
    warped = phase + distort * np.sin(two_pi * phase) / two_pi  # a monotone re-timing of the cycle
    return {
        "ground_force": force,
        "hip.angle": 2.8 + 0.35 * np.cos(two_pi * warped),
        "knee.angle": 2.9 - 0.5 * np.maximum(0.0, np.sin(two_pi * (warped - 0.5))) ** 2 + distort * 0.3 * phase,
        "ankle.angle": 1.5 + 0.2 * np.sin(two_pi * warped) + 0.1 * np.sin(2 * two_pi * warped + 3 * distort),
    }


def synthetic_walk(*, right_offset: float = 0.5, left_stance: float = 0.6, right_stance: float = 0.6,
                   left_distort: float = 0.0, duration_s: float = 20.0) -> Trace:
    t = np.arange(0.0, duration_s, 0.001)
    legs = {"left": _leg(t, 0.05, left_stance, left_distort),
            "right": _leg(t, 0.05 + right_offset * PERIOD_S, right_stance, 0.0)}
    names, columns = ["body.com.x"], [SPEED_M_S * t + 0.01 * np.sin(2 * math.pi * 2 * t / PERIOD_S)]
    for side, leg in legs.items():
        for key, values in leg.items():
            names.append(f"{side}.{key}")
            columns.append(values)
    return Trace(t, names, np.column_stack(columns))


def test_symmetry_index_is_robinsons():
    assert symmetry_index(1.0, 1.0) == 0.0
    assert symmetry_index(0.6, 0.4) == pytest.approx(40.0)  # 200 * 0.2 / 1.0
    assert math.isnan(symmetry_index(math.nan, 1.0))
    assert math.isnan(symmetry_index(0.0, 0.0))


def test_a_symmetric_walk_is_symmetric():
    sym = gait_symmetry(synthetic_walk())
    for joint in JOINTS:
        assert sym["left_right_correlation"][joint] > 0.999
    # half-cycle offset: both steps last PERIOD/2 and the CoM advances SPEED * PERIOD/2 in each
    assert sym["step_time_si_pct"] < 0.5
    assert sym["step_length_si_pct"] < 0.5
    assert sym["step_time_s"]["left"] == pytest.approx(PERIOD_S / 2, abs=2e-3)
    assert sym["step_length_m"]["left"] == pytest.approx(SPEED_M_S * PERIOD_S / 2, rel=0.02)
    assert sym["stance_fraction"]["left"] == pytest.approx(0.6, abs=0.01)
    assert sym["symmetric"] is True


def test_a_limping_walk_is_detected():
    """Issue 17's limp: one leg's stance lasts 80 % of its cycle, the steps are unequal, its curves differ."""
    sym = gait_symmetry(synthetic_walk(right_offset=0.35, left_stance=0.8, left_distort=0.9))
    assert sym["symmetric"] is False
    assert min(sym["left_right_correlation"].values()) < SYMMETRIC_CORRELATION
    # right step = right TD - previous left TD = 0.35 T, left step = 0.65 T: SI = 200 * 0.3 / 1 = 60 %
    assert sym["step_time_si_pct"] == pytest.approx(60.0, abs=1.0)
    # the synthetic CoM wobbles by +-0.01 m at twice the stride frequency; at unequal step boundaries that moves
    # each step length by up to 0.02 m of 0.72 m per stride, i.e. the SI by up to 200 * 0.04 / 1.43 = 5.6 %
    assert sym["step_length_si_pct"] == pytest.approx(60.0, abs=6.0)
    assert sym["stance_fraction"]["left"] == pytest.approx(0.8, abs=0.01)
    assert sym["stance_fraction"]["right"] == pytest.approx(0.6, abs=0.01)


def test_unequal_steps_alone_are_seen_by_the_step_indices():
    sym = gait_symmetry(synthetic_walk(right_offset=0.45))
    assert sym["step_time_si_pct"] == pytest.approx(20.0, abs=1.0)
    assert min(sym["left_right_correlation"].values()) > 0.999  # same shapes


def test_steps_skip_two_touchdowns_of_one_foot_in_a_row():
    out = steps(np.array([0.0, 10.0]), np.array([0.0, 10.0]), {"left": [1.0, 2.0, 3.0], "right": [1.5]}, 0.0)
    assert out["left"]["n_steps"] == 1  # only 1.5 -> 2.0; 1.5 -> 3.0 has a left touchdown inside
    assert out["left"]["step_time_s"] == pytest.approx(0.5)
    assert out["right"]["n_steps"] == 1


def test_a_trace_without_the_channels_gives_an_empty_entry():
    t = np.arange(0.0, 2.0, 0.01)
    assert gait_symmetry(Trace(t, ["body.com.x"], t[:, None])) == {}


def test_the_summary_line_says_n_a_for_a_walk_without_cycles_and_flags_a_limp():
    from reflexwalk.gait.symmetry import describe

    fallen = {"left_right_correlation": {"hip": None, "knee": math.nan, "ankle": math.nan},
              "step_time_si_pct": None, "step_length_si_pct": math.nan, "symmetric": False}
    assert describe(fallen).startswith("n/a") and "ASYMMETRIC" not in describe(fallen)
    limping = {"left_right_correlation": {"hip": 0.99, "knee": 0.90, "ankle": 0.97},
               "step_time_si_pct": 7.3, "step_length_si_pct": None, "symmetric": False}
    assert describe(limping) == ("r hip 0.99, knee 0.90, ankle 0.97; step time SI 7.3 %, step length SI nan % "
                                 "(ASYMMETRIC)")
