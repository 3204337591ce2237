"""Physiological checks: stance reflexes drive SOL, GAS, VAS, swing reflexes drive HF, and every
onset comes exactly after the declared delay (GH2010 one-way delays 2.5 / 5 / 10 ms).

Row n of a run is the output after fmi2DoStep(t_n, 1 ms) with the inputs of row n; the stimulation
reported there is the one applied over the last 0.5 ms internal step of that communication step.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from fmu_driver import COL, DEG, Controller

TOUCHDOWN, TAKEOFF, N = 50, 350, 500


def stance_sequence(n: int = N) -> np.ndarray:
    """Left leg: swing until row 50, loaded stance with a loading response (ankle 85 -> 75 deg, knee
    175 -> 160 deg over 200 ms) until row 350, then take-off into a trailing-leg posture; right leg
    in swing posture throughout; trunk leaning 0.1 rad, 0.15 rad after take-off."""
    t = np.arange(n)
    u = np.zeros((n, len(COL)))
    r = np.clip((t - TOUCHDOWN) / 200, 0, 1)
    loading = (t >= TOUCHDOWN) & (t < TOUCHDOWN + 200)
    u[:, COL["left.hip.angle"]] = 175 * DEG
    u[:, COL["left.knee.angle"]] = (175 - 15 * r) * DEG
    u[:, COL["left.ankle.angle"]] = (85 - 10 * r) * DEG
    u[:, COL["left.knee.angular_velocity"]] = np.where(loading, -15 * DEG / 0.2, 0.0)
    u[:, COL["left.ankle.angular_velocity"]] = np.where(loading, -10 * DEG / 0.2, 0.0)
    u[:, COL["left.ground_force"]] = np.where((t >= TOUCHDOWN) & (t < TAKEOFF), 784.8, 0.0)
    u[:, COL["right.hip.angle"]] = 140 * DEG
    u[:, COL["right.knee.angle"]] = 175 * DEG
    u[:, COL["right.ankle.angle"]] = 90 * DEG
    u[:, COL["trunk.pitch"]] = np.where(t >= TAKEOFF, 0.15, 0.1)
    after = t >= TAKEOFF
    u[after, COL["left.hip.angle"]] = 200 * DEG
    u[after, COL["left.knee.angle"]] = 140 * DEG
    u[after, COL["left.ankle.angle"]] = 100 * DEG
    return u


def _run(fmu_path: Path, u: np.ndarray) -> tuple[Controller, np.ndarray]:
    c = Controller(fmu_path)
    c.start(u[0])
    return c, c.run(u)


def _first_row_above(x: np.ndarray, level: float, start: int) -> int:
    return start + int(np.argmax(x[start:] > level))


def test_stance_and_swing_reflexes_with_declared_onsets(fmu_path: Path) -> None:
    c, y = _run(fmu_path, stance_sequence())
    stim = {m: y[:, c.column(f"left.{m}.stimulation")] for m in ("SOL", "GAS", "VAS", "HF")}
    swing_basal = 0.01
    # onset after touchdown = motoneuron -> muscle delay (the gate switches at the motoneuron):
    # VAS 5 ms (medium), SOL and GAS 10 ms (long); nothing before
    assert _first_row_above(stim["VAS"], swing_basal + 1e-9, 30) == TOUCHDOWN + 5
    assert _first_row_above(stim["SOL"], swing_basal + 1e-9, 30) == TOUCHDOWN + 10
    assert _first_row_above(stim["GAS"], swing_basal + 1e-9, 30) == TOUCHDOWN + 10
    stance = slice(150, TAKEOFF)
    assert stim["SOL"][stance].mean() > 10 * swing_basal  # SOL force feedback builds up in stance
    assert stim["GAS"][stance].mean() > 3 * swing_basal
    assert stim["VAS"][stance].mean() > 0.09 + 0.05  # above its stance basal: force feedback
    # swing: HF rises 2.5 ms (short delay, rounded up to the 0.5 ms neural step) after take-off
    hf_stance = stim["HF"][TAKEOFF - 1]
    assert _first_row_above(stim["HF"], hf_stance + 1e-9, TAKEOFF - 20) == TAKEOFF + 2
    assert stim["HF"][TAKEOFF + 50:].mean() > 2 * hf_stance
    for m, d in (("VAS", 5), ("SOL", 10), ("GAS", 10)):  # stance reflexes off after their delay
        assert np.all(stim[m][TAKEOFF + d:] == swing_basal), m
    c.close()


def _first_difference(fmu_path: Path, base: np.ndarray, name: str, delta: float, at: int) -> dict[str, int]:
    c0, y0 = _run(fmu_path, base)
    pert = base.copy()
    pert[at:, COL[name]] += delta
    c1, y1 = _run(fmu_path, pert)
    first = {}
    for m in ("GLU", "HF", "HAM", "VAS", "GAS", "SOL", "TA"):
        col = c0.column(f"left.{m}.stimulation")
        diff = np.nonzero(y0[:, col] != y1[:, col])[0]
        first[m] = int(diff[0]) - at if diff.size else -1
    c0.close()
    c1.close()
    return first


def test_sensor_to_muscle_loop_delays_are_exact(fmu_path: Path) -> None:
    base = stance_sequence(TAKEOFF)  # left leg in stance from row 50 on
    at = 150
    # ankle angle changes SOL/GAS/TA tendon forces at once: total loop 2 x 10 ms
    ankle = _first_difference(fmu_path, base, "left.ankle.angle", 3 * DEG, at)
    assert (ankle["SOL"], ankle["GAS"], ankle["TA"]) == (20, 20, 20)
    # knee angle: VAS force feedback, total loop 2 x 5 ms
    knee = _first_difference(fmu_path, base, "left.knee.angle", 2 * DEG, at)
    assert knee["VAS"] == 10
    # trunk pitch: load-scaled balance on the hip muscles, total loop 2 x 2.5 ms
    trunk = _first_difference(fmu_path, base, "trunk.pitch", 0.05, at)
    assert (trunk["HAM"], trunk["GLU"], trunk["HF"]) == (5, 5, 5)


def test_loading_response_drive_adds_to_ta_for_its_time_after_touchdown(fmu_path: Path) -> None:
    """basal.loading.TA (not GH2010, issue 13): the stance TA stimulation gains exactly the loading drive from the
    touchdown on, delayed like the basal drive (TA: long, 10 ms), and loses it again basal.loading_time later.
    Exact over the 20 ms until the changed TA length comes back through its reflex (10 ms sensor + 10 ms motor)."""
    u = stance_sequence()
    runs = {}
    unzip = None
    for name, params in (("off", {}), ("0.1 s", {"basal.loading.TA": 0.2, "basal.loading_time": 0.1}),
                         ("0.2 s", {"basal.loading.TA": 0.2, "basal.loading_time": 0.2})):
        c = Controller(fmu_path, unzip_dir=unzip, name=name)
        unzip = c.unzip_dir
        c.start(u[0], params)
        runs[name] = c.run(u)
        ta = c.column("left.TA.stimulation")
        c.close()
    onset, end = TOUCHDOWN + 10, TOUCHDOWN + 10 + 100
    assert np.array_equal(runs["0.1 s"][:onset], runs["off"][:onset])  # nothing before the delayed onset
    rise = runs["0.1 s"][onset:onset + 20, ta] - runs["off"][onset:onset + 20, ta]
    assert np.allclose(rise, 0.2, rtol=0, atol=1e-15)  # 0.2 to rounding of the sum
    assert np.array_equal(runs["0.2 s"][:end], runs["0.1 s"][:end])  # the same until the shorter one ends
    # the drive ends: the longer run minus 0.2, clamped at the stimulation floor 0.01 (paper 2.1C: [0.01, 1])
    ended = np.clip(runs["0.2 s"][end:end + 20, ta] - 0.2, 0.01, 1.0)
    assert np.allclose(runs["0.1 s"][end:end + 20, ta], ended, rtol=0, atol=1e-15)
    assert np.any(runs["0.1 s"][onset + 20:, ta] != runs["off"][onset + 20:, ta] + 0.2)  # then TA's reflex answers
