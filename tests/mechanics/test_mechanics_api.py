"""The Mechanics API: sensors, time, pushes, determinism, errors, fall detection, validation."""

import math
import re

import numpy as np
import pytest

from reflexwalk.mechanics import (
    BodyParameters,
    ContactParameters,
    InitialState,
    LigamentParameters,
    Mechanics,
    MechanicsConfig,
    MechanicsError,
    Push,
    Sensors,
    TerrainConfig,
)


def test_sensor_record_shapes_and_time() -> None:
    mech = Mechanics()
    s0 = mech.sensors()
    assert s0.grf[0, 1] > 0.0 and s0.grf[1, 1] == 0.0  # GH2010 start: left stance, right swing
    for _ in range(7):
        mech.step(np.zeros(6))
    assert mech.time == 7 * 1e-3  # n * h, not a sum of h
    s = mech.sensors()
    assert isinstance(s, Sensors) and s.time == mech.time
    assert s.joint_angle.shape == s.joint_velocity.shape == (6,)
    assert s.grf.shape == (2, 2) and s.contact_points.shape == (4, 2)
    assert s.com_position.shape == s.com_velocity.shape == (2,)
    assert all(isinstance(v, float) for v in (s.trunk_pitch, s.trunk_pitch_rate, s.kinetic_energy,
                                              s.potential_energy))
    assert mech.segment_poses().shape == (7, 3)


def test_push_changes_momentum_by_its_impulse() -> None:
    # in free flight only gravity (vertical) and the push (horizontal) act on the body
    cfg = MechanicsConfig(contact=ContactParameters(enabled=False),
                          pushes=[Push(force_n=100.0, start_s=0.010, duration_s=0.2),
                                  Push(force_n=-30.0, start_s=0.100, duration_s=0.05)])
    mech = Mechanics(cfg)
    mass = mech.total_mass
    p0 = mass * mech.sensors().com_velocity[0]
    for _ in range(300):
        mech.step(np.zeros(6))
    impulse = 100.0 * 0.2 - 30.0 * 0.05
    dp = mass * mech.sensors().com_velocity[0] - p0
    assert math.isclose(dp, impulse, rel_tol=0.01)  # issue 3: within 1 % (it is exact up to round-off)
    assert math.isclose(dp, impulse, rel_tol=1e-8)


def test_identical_runs_are_bitwise_identical() -> None:
    def run() -> np.ndarray:
        cfg = MechanicsConfig(terrain=TerrainConfig(kind="random", seed=1, flat_start_m=0.2),
                              pushes=[Push(50.0, 0.05, 0.05)])
        mech = Mechanics(cfg)
        rng = np.random.default_rng(0)
        states = []
        for _ in range(400):
            mech.step(rng.normal(0.0, 20.0, 6))
            q, qt = mech.coordinates()
            states.append(np.concatenate((q, qt, mech.sensors().grf.ravel())))
        return np.array(states)

    a, b = run(), run()
    assert a.tobytes() == b.tobytes()


def test_fall_is_detected_with_a_reason() -> None:
    mech = Mechanics()  # GH2010 start without muscles: the body collapses
    reason = None
    while reason is None and mech.time < 2.0:
        mech.step(np.zeros(6))
        reason = mech.fall_reason()
    assert reason is not None and ("hip height" in reason or "trunk pitch" in reason)
    assert mech.time < 1.0


def test_fall_limits_are_configurable() -> None:
    mech = Mechanics(MechanicsConfig(fall_hip_height_m=1.5))  # the hip starts at 0.99 m
    assert re.fullmatch(r"hip height (0\.99|1\.00) m below 1\.50 m", mech.fall_reason())
    mech = Mechanics(MechanicsConfig(fall_trunk_pitch_rad=math.radians(5.0)))  # starts at 6 deg
    assert mech.fall_reason() == "trunk pitch 6 deg beyond +-5 deg"
    assert Mechanics().fall_reason() is None


def test_solver_failure_raises_mechanics_error() -> None:
    mech = Mechanics()
    with pytest.raises(MechanicsError, match="t = 0.000 s"):
        mech.step(np.full(6, np.nan))


def test_bad_torque_shape_is_rejected() -> None:
    with pytest.raises(ValueError, match=r"shape \(5,\), expected \(6,\)"):
        Mechanics().step(np.zeros(5))


@pytest.mark.parametrize(("cfg", "message"), [
    (MechanicsConfig(body=BodyParameters(hat_mass=-1.0)), "BodyParameters.hat_mass = -1.0"),
    (MechanicsConfig(contact=ContactParameters(mu_slide=0.95)), "ContactParameters.mu_slide = 0.95"),
    (MechanicsConfig(ligaments=LigamentParameters(ankle_min=2.5)), "LigamentParameters.ankle_min"),
    (MechanicsConfig(terrain=TerrainConfig(kind="hilly")), "TerrainConfig.kind = 'hilly'"),
    (MechanicsConfig(terrain=TerrainConfig(kind="random", max_slope_percent=0.5)), "min_slope_percent"),
    (MechanicsConfig(pushes=[Push(100.0, 1.0005, 0.2)]), "Push.start_s = 1.0005"),
    (MechanicsConfig(pushes=[Push(100.0, 1.0, 0.0)]), "duration_s > 0"),
    (MechanicsConfig(initial=InitialState(joint_angles=(175.0, 175.0, 85.0, 140.0, 175.0, 90.0))),
     "did you pass degrees"),
    (MechanicsConfig(initial=InitialState(stance_foot="both")), "InitialState.stance_foot = 'both'"),
    (MechanicsConfig(fall_hip_height_m=-0.1), "MechanicsConfig.fall_hip_height_m = -0.1"),
    (MechanicsConfig(spectral_radius=1.5), "MechanicsConfig.spectral_radius = 1.5"),
    (MechanicsConfig(newton_max_iterations=5), "MechanicsConfig.newton_max_iterations = 5"),
])
def test_invalid_configuration_names_the_field(cfg: MechanicsConfig, message: str) -> None:
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)").replace("+", r"\+")):
        Mechanics(cfg)


def test_right_stance_start() -> None:
    gh = InitialState().joint_angles
    mirrored = InitialState(joint_angles=gh[3:] + gh[:3], stance_foot="right", penetration_m=0.002)
    pts = Mechanics(MechanicsConfig(initial=mirrored)).sensors().contact_points
    assert math.isclose(pts[2:, 1].min(), -0.002, abs_tol=1e-12)
    assert pts[:2, 1].min() > 0.05
    with pytest.raises(ValueError, match="left foot would start .* below the ground"):
        Mechanics(MechanicsConfig(initial=InitialState(stance_foot="right")))
