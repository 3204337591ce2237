"""Pattern extraction (eq. 13) on a synthetic periodic signal with known shape, and the Table 3 maps."""

from __future__ import annotations

import numpy as np
import pytest

from reflexwalk.cpg.extraction import (
    ExtractionError,
    event_indices,
    extract_patterns,
    pattern_parameters,
    periodic_spline,
)
from reflexwalk.cpg.models import TABLE3, cpg_parameters, feedback_activity
from reflexwalk.cpg.pathways import KNOTS, LEGS, PATHWAYS, shape_key


def shape(theta: np.ndarray, i: int) -> np.ndarray:
    return 0.4 + 0.3 * np.sin(2 * np.pi * theta + 0.3 * i) + 0.1 * np.cos(4 * np.pi * theta)


def synthetic_trace(periods: np.ndarray, dt: float = 0.001) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Cycles of varying length (touchdown at each cycle start, take-off at 60 %); every interneuron is its
    shape of the phase since its own synchronisation event; the right leg is half a cycle later."""
    starts = np.concatenate([[0.0], np.cumsum(periods)])
    time = np.arange(0.0, starts[-1], dt)
    channels: dict[str, np.ndarray] = {}
    for leg, shift in zip(LEGS, (0.0, 0.5), strict=True):
        cyc = np.searchsorted(starts, time, side="right") - 1
        phase = (time - starts[cyc]) / periods[np.minimum(cyc, len(periods) - 1)]
        phase = (phase + shift) % 1.0
        stance = phase < 0.6
        channels[f"{leg}.limb_state"] = np.where(stance, 1.0, 0.0)
        for i, p in enumerate(PATHWAYS):
            theta = phase if p.sync == "touchdown" else (phase - 0.6) % 1.0
            channels[f"{leg}.interneuron.{p.name}"] = shape(theta, i)
    return time, channels


def test_extraction_recovers_a_known_periodic_signal() -> None:
    rng = np.random.default_rng(3)
    periods = 1.0 + 0.05 * rng.standard_normal(30)  # cycle-to-cycle variation: time normalisation matters
    time, channels = synthetic_trace(periods)
    patterns = extract_patterns(time, channels, t_from=0.0)
    theta = np.linspace(0, 1, 400, endpoint=False)
    for i, p in enumerate(PATHWAYS):
        g = periodic_spline(patterns.pathways[p.name].knots)(theta)
        # 1 ms sampling of ~1 s cycles and linear resampling: ~1e-3 error budget on a 0.8 peak-to-peak shape
        assert np.max(np.abs(g - shape(theta, i))) < 5e-3, p.name
    # omega: 1 / mean cycle time, from touchdown to touchdown (complete cycles only)
    assert patterns.frequency_hz == pytest.approx(1.0 / np.mean(periods[1:-1]), rel=2e-2)


def test_cst_value_is_the_mean_over_the_active_phase() -> None:
    time, channels = synthetic_trace(np.full(12, 1.0))
    stance = channels["left.limb_state"] != 0
    name = "SOL_from_SOL_force"  # stance-gated
    channels[f"left.interneuron.{name}"] = np.where(stance, 0.7, 5.0)
    channels[f"right.interneuron.{name}"] = np.where(channels["right.limb_state"] != 0, 0.7, 5.0)
    patterns = extract_patterns(time, channels, t_from=0.0)
    assert patterns.pathways[name].mean == pytest.approx(0.7)


def test_events_and_parameter_names() -> None:
    state = np.array([0, 0, 1, 1, 2, 0, 0, 1])
    assert list(event_indices(state, "touchdown")) == [2, 7]
    assert list(event_indices(state, "takeoff")) == [5]
    time, channels = synthetic_trace(np.full(6, 1.0))
    values = pattern_parameters(extract_patterns(time, channels, t_from=0.0))
    assert shape_key("HAM_from_HAM_force", KNOTS - 1) in values and "supraspinal.frequency_start" in values
    with pytest.raises(ExtractionError, match="gait cycles"):
        extract_patterns(time, channels, t_from=5.5)


def test_table3_models() -> None:
    hip_a = cpg_parameters(TABLE3["hipA"])
    assert hip_a["cpg.HF_from_HAM_length.type"] == 1 and hip_a["cpg.HF_from_HAM_length.alpha"] == 0.5
    assert hip_a["cpg.SOL_from_SOL_force.type"] == 0 and hip_a["cpg.SOL_from_SOL_force.alpha"] == 1.0
    fdb = feedback_activity(TABLE3["fdb_min"])
    assert fdb["muscle"] == pytest.approx(3.3 / 9)  # paper 2.6: "35 % of the muscle feedbacks"
    assert feedback_activity({})["all"] == 1.0
