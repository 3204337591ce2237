"""Human-norm scores (reflexwalk.gait.norm_score, norms): synthetic curves with known answers, the vendored
adult bands, and a synthetic walk whose joints follow the adult mean exactly."""

from __future__ import annotations

import math

import numpy as np
import pytest

from reflexwalk.gait.cycles import human_norm_scores, joint_angle_correlation
from reflexwalk.gait.norm_score import grf_score_of_curve, joint_score, norm_stance_pct
from reflexwalk.gait.norms import NormBand, UnknownNorm, norm_band
from reflexwalk.runs.trace_io import Trace

PCT = np.linspace(0.0, 100.0, 101)
BODY_WEIGHT_N = 784.8


def _band(mean: np.ndarray, half_width: float = 5.0) -> NormBand:
    return NormBand(PCT, mean - half_width, mean + half_width, mean)


def test_a_scaled_and_shifted_curve_gives_its_scale_and_shift() -> None:
    norm = 20.0 * np.sin(2 * np.pi * PCT / 100.0)  # zero mean over the cycle (101 points: nearly)
    model = 1.5 * norm + 7.0
    s = joint_score(model, _band(norm))
    assert s.r == pytest.approx(1.0, abs=1e-12)  # correlation ignores scale and offset
    assert s.rom_ratio == pytest.approx(1.5, rel=1e-12)
    assert s.mean_offset_deg == pytest.approx(7.0 + 0.5 * np.mean(norm), abs=1e-12)
    assert s.rmse_deg == pytest.approx(math.sqrt(np.mean((0.5 * norm + 7.0) ** 2)), rel=1e-12)
    assert s.in_band < 0.5  # a 7 deg shift leaves a +-5 deg band for most of the cycle


def test_in_band_fraction_counts_points() -> None:
    norm = np.zeros(101)
    model = np.where(PCT < 30, 10.0, 0.0)  # 30 points (0..29 %) outside a +-5 band, 71 inside
    assert joint_score(model, _band(norm)).in_band == pytest.approx(71 / 101)
    assert joint_score(norm, _band(norm)).in_band == 1.0
    assert math.isnan(joint_score(np.full(101, np.nan), _band(norm)).r)


def test_grf_humps_trough_and_stance_of_a_two_hump_curve() -> None:
    curve = np.zeros(101)
    stance = PCT <= 60
    # two Gaussian humps at 15 % (1.1 BW) and 45 % (1.2 BW) on a 0.7 BW plateau
    curve[stance] = 0.7 + 0.4 * np.exp(-((PCT[stance] - 15) / 5) ** 2) + 0.5 * np.exp(-((PCT[stance] - 45) / 5) ** 2)
    s = grf_score_of_curve(curve, 60.0, impact_bw=2.5)
    assert (s.first_peak_pct, s.second_peak_pct) == (15.0, 45.0)
    assert s.first_peak_bw == pytest.approx(1.1, abs=2e-3)
    assert s.second_peak_bw == pytest.approx(1.2, abs=2e-3)
    assert s.trough_bw == pytest.approx(0.7, abs=0.01)
    assert s.impact_bw == 2.5 and s.stance_pct == 60.0
    assert norm_stance_pct(curve) == 61.0  # first unloaded point after the stance


def test_vendored_adult_bands_match_the_source_sanity_values() -> None:
    knee = norm_band("knee")
    assert (float(knee.mean.max()), int(knee.mean.argmax())) == (63.4, 72)  # SCONE band, knee peak at 72 %
    ankle = norm_band("ankle")
    assert ankle.mean[0] == pytest.approx(-22.3 + 20.0)  # stored value + the file's norm_offset = 20
    grf = norm_band("grf")
    s = grf_score_of_curve(grf.mean, norm_stance_pct(grf.mean))
    assert (s.first_peak_bw, s.second_peak_bw) == (1.05, 1.14)
    assert 60.0 <= s.stance_pct <= 65.0  # adults: about 62 % stance
    assert np.all(knee.lower <= knee.mean) and np.all(knee.mean <= knee.upper)


def test_children_norm_is_selectable_and_has_no_ground_force() -> None:
    assert norm_band("knee", "schwartz2008").mean.max() == pytest.approx(59.1, abs=0.6)  # Free, at 72 %
    with pytest.raises(KeyError):
        norm_band("grf", "schwartz2008")
    with pytest.raises(UnknownNorm, match="bovi2011"):
        norm_band("knee", "adults")


def _walk_following(norm: str, stride_s: float = 1.1, duty: float = 0.62, peak_n: float = 1.3 * BODY_WEIGHT_N,
                    duration: float = 12.0) -> Trace:
    """Left and right joints follow the norm's mean cycle exactly (converted to Geyer angles), half-sine
    ground forces with touchdowns at the cycle starts."""
    dt = 0.001
    t = np.arange(0.0, duration + dt / 2, dt)
    first = 0.2
    columns, names = [], []
    for side, shift in (("left", 0.0), ("right", stride_s / 2)):
        phase = 100.0 * (((t - first - shift) % stride_s) / stride_s)
        td = first + shift + stride_s * np.arange(0, duration / stride_s + 1)
        force = np.zeros_like(t)
        for start in td:
            inside = (t >= start) & (t <= start + duty * stride_s)
            force[inside] = peak_n * np.sin(math.pi * (t[inside] - start) / (duty * stride_s))
        names.append(f"{side}.ground_force")
        columns.append(force)
        for joint in ("hip", "knee", "ankle"):
            clinical = np.interp(phase, PCT, norm_band(joint, norm).mean)
            geyer = np.radians(180.0 - clinical) if joint != "ankle" else np.radians(90.0 - clinical)
            names.append(f"{side}.{joint}.angle")
            columns.append(geyer)
    return Trace(time=t, names=names, values=np.column_stack(columns), source="synthetic")


@pytest.mark.parametrize("norm", ["bovi2011", "schwartz2008"])
def test_a_walk_that_follows_the_norm_scores_perfectly(norm: str) -> None:
    trace = _walk_following(norm)
    scores = human_norm_scores(trace, norm)
    assert scores["n_cycles"] >= 5
    for joint in ("hip", "knee", "ankle"):
        s = scores[joint]
        # Tolerances: the cycle is cut at the detected touchdown, which lags the true one by the time the
        # half sine needs to reach the 20 N threshold (~4 ms, 0.4 % of the cycle), so the curve is shifted
        # by that much; resampling onto 101 points adds a little more.
        assert s["r"] > 0.998
        assert abs(s["mean_offset_deg"]) < 0.3
        assert s["rom_ratio"] == pytest.approx(1.0, abs=0.02)
        assert s["in_band"] > 0.95
    assert scores["grf"]["stance_pct"] == pytest.approx(62.0, abs=1.0)
    assert scores["grf"]["impact_bw"] == pytest.approx(1.3, rel=1e-3)
    assert scores["grf"]["first_peak_bw"] == pytest.approx(1.3, rel=0.01)  # one half sine: both 'humps' its top
    assert joint_angle_correlation(trace, norm)["knee"] == pytest.approx(scores["knee"]["r"])
    assert (scores["grf_norm"] is None) == (norm == "schwartz2008")
