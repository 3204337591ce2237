"""Short 3FBL walks (default suite): a Table 3 model walks with its CPGs acting, the passive check,
and the supraspinal schedule of a scenario driving omega and mu."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from reflexwalk.cpg.fdb_min.fdb_min_objective import feedback_share
from reflexwalk.cpg.fdb_min.fdb_min_search import MIN_SPEED_M_S
from reflexwalk.cpg.passive import correlations
from reflexwalk.cpg.runs import run, scenario_with
from reflexwalk.errors import ScenarioError
from reflexwalk.gait.symmetry import gait_symmetry
from reflexwalk.params import load_params
from reflexwalk.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]


def test_hipb_walks_with_its_cpgs_acting() -> None:
    result = run(scenario_with(params_file=ROOT / "params" / "3fbl_hipB.toml", duration_s=9.0))
    assert not result.fell, result.stop_reason
    trace = result.trace
    after = trace.time > 6.0  # the CPGs engage at the first take-off after 5 s
    predictor = trace["left.cpg.HAM_from_HAM_force"][after]
    assert np.ptp(predictor) > 0.05  # the oscillator runs with the learnt shape (peak ~0.19)
    assert result.summary["steady_speed_m_s"] > 1.0


def test_passive_cpgs_predict_their_feedbacks() -> None:
    result = run(scenario_with(params_file=ROOT / "params" / "3fbl_passive.toml", duration_s=20.0))
    assert not result.fell, result.stop_reason
    check = correlations(result.trace, t_from=5.0)
    assert check.passed, check.worst_muscle_pathway  # paper 3.2.1: r >= 0.98 for every muscle pathway


def _scenario(tmp_path: Path, schedule: str) -> Path:
    path = tmp_path / "s.toml"
    path.write_text(f'duration_s = 1.0\nparams = "{ROOT / "params" / "3fbl_hipB.toml"}"\n'
                    '[initial]\njoint_angles = [3.0543, 3.0543, 1.4835, 2.4435, 3.0543, 1.5708]\n'
                    'trunk_pitch = 0.1047\nforward_speed_mps = 1.3\n' + schedule)
    return path


def test_supraspinal_schedule_drives_the_fmu_inputs(tmp_path: Path) -> None:
    scenario = load_scenario(_scenario(tmp_path, "[[supraspinal]]\ntime_s = 0.2\nfrequency = 0.8\namplitude = 1.0\n"
                                                 "[[supraspinal]]\ntime_s = 0.6\nfrequency = 1.6\namplitude = 3.0\n"))
    trace = run(scenario).trace
    omega, mu = trace["supraspinal.frequency_in_use"], trace["supraspinal.amplitude_in_use"]
    t = trace.time
    # held before the first point, linear in between, held after the last. The output row at t shows the
    # input set at t - 1 ms (outputs come from the step that started at t - h, conventions.md)
    np.testing.assert_allclose(omega[t < 0.2], 0.8)
    np.testing.assert_allclose(omega[np.isclose(t, 0.401)], 1.2, rtol=1e-9)
    np.testing.assert_allclose(mu[t > 0.601], 3.0)


def test_bad_schedules_are_refused(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match="later"):
        load_scenario(_scenario(tmp_path, "[[supraspinal]]\ntime_s = 1.0\nfrequency = 1.0\namplitude = 1.0\n"
                                          "[[supraspinal]]\ntime_s = 0.5\nfrequency = 1.0\namplitude = 1.0\n"))
    with pytest.raises((ScenarioError, ValueError), match="amplitude"):
        load_scenario(_scenario(tmp_path, "[[supraspinal]]\ntime_s = 0.0\nfrequency = 1.0\namplitude = 0.0\n"))


@pytest.mark.slow
@pytest.mark.parametrize("model", ["ankle", "biArt", "hipA", "hipB", "fdb_min", "fdb_min_paper_kinds",
                                   "fdb_min_robust", "fdb_min_limping", "fdb_min_sol_first", "fdb_min_table3",
                                   "hipB_SOLcst", "speed", "speed_direct"])
def test_every_table3_model_walks_60_s_at_nominal_omega_and_mu(model: str) -> None:
    """Issue 7 target (about 12 s of CPU per model). fdb_min walks slower than the FBL (docs/cpg.md): it is held
    to the walking speed of its own search (fdb_min_search.MIN_SPEED_M_S)."""
    result = run(scenario_with(params_file=ROOT / "params" / f"3fbl_{model}.toml", duration_s=60.0), record=False)
    assert not result.fell, result.stop_reason
    assert result.summary["steady_speed_m_s"] > (MIN_SPEED_M_S if model.startswith("fdb_min") else 0.9)


def test_fdb_min_keeps_at_most_45_percent_of_the_feedbacks() -> None:
    """Issue 17's share target for params/3fbl_fdb_min.toml, computed from the file (paper 2.6, N = 15)."""
    share = feedback_share(load_params(ROOT / "params" / "3fbl_fdb_min.toml"))
    assert share["all"] <= 0.45
    assert share["all"] == pytest.approx(0.397, abs=5e-4)  # the file header's figure


@pytest.mark.slow
def test_fdb_min_keeps_the_fbl_gait() -> None:
    """Issue 17 targets for params/3fbl_fdb_min.toml (docs/cpg.md "fdb_min that keeps the gait"): 60 s walk,
    left/right cycle correlation >= 0.95 per joint, speed >= 90 % of the FBL's."""
    fdb = run(scenario_with(params_file=ROOT / "params" / "3fbl_fdb_min.toml", duration_s=60.0))
    fbl = run(scenario_with(params_file=ROOT / "params" / "gh2010.toml", duration_s=60.0), record=False)
    assert not fdb.fell and not fbl.fell, (fdb.stop_reason, fbl.stop_reason)
    symmetry = gait_symmetry(fdb.trace)  # as in its summary.json
    assert min(symmetry["left_right_correlation"].values()) >= 0.95
    assert fdb.summary["steady_speed_m_s"] >= 0.9 * fbl.summary["steady_speed_m_s"]


def test_an_engage_ramp_lets_a_far_command_take_over_from_the_fbl_gait() -> None:
    """cpg.engage_ramp (docs/cpg.md): started directly at omega 1.4 Hz, mu 2.1, params/3fbl_speed.toml falls
    2 s after its CPGs engage (5 s) when they take their whole share at once, and walks when the share is phased
    in over 3 s (about 4 s of CPU)."""
    command = {"supraspinal.frequency_start": 1.4, "supraspinal.amplitude_start": 2.1}
    scenario = scenario_with(params_file=ROOT / "params" / "3fbl_speed.toml", duration_s=12.0)
    at_once = run(scenario, {**command, "cpg.engage_ramp": 0.0}, record=False)
    ramped = run(scenario, {**command, "cpg.engage_ramp": 3.0}, record=False)
    assert at_once.fell and 5.0 < at_once.summary["fall_time_s"] < 8.0, at_once.stop_reason
    assert not ramped.fell, ramped.stop_reason
