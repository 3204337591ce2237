"""Joint torque signs (docs/conventions.md) and ligaments (soft joint limits), in free flight."""

import math

import numpy as np
import pytest

from reflexwalk.mechanics import ContactParameters, InitialState, LigamentParameters, Mechanics, MechanicsConfig

# a posture away from every ligament limit: hip 160, knee 150, ankle 100 deg
MID = tuple(math.radians(a) for a in (160.0, 150.0, 100.0, 160.0, 150.0, 100.0))


def flight(joint_angles=MID, ligaments: bool = True) -> Mechanics:
    cfg = MechanicsConfig(contact=ContactParameters(enabled=False), ligaments=LigamentParameters(enabled=ligaments),
                          initial=InitialState(joint_angles=joint_angles, forward_speed_mps=0.0))
    return Mechanics(cfg)


@pytest.mark.parametrize("joint", range(6))
def test_positive_torque_increases_the_geyer_angle(joint: int) -> None:
    rates = []
    for sign in (1.0, -1.0):
        mech = flight()
        tau = np.zeros(6)
        tau[joint] = 2.0 * sign
        for _ in range(20):
            mech.step(tau)
        rates.append(mech.sensors().joint_velocity[joint])
    assert rates[0] > 0.05 and rates[1] < -0.05  # driven clearly the way of the torque's sign
    assert math.isclose(rates[0], -rates[1], rel_tol=0.05)  # small motion from rest: nearly linear


def test_no_ligament_torque_inside_the_limits() -> None:
    free, limited = flight(ligaments=False), flight(ligaments=True)
    for _ in range(50):
        free.step(np.zeros(6))
        limited.step(np.zeros(6))
    np.testing.assert_array_equal(free.coordinates()[0], limited.coordinates()[0])


def test_knee_ligament_engages_past_its_limit_and_pushes_back() -> None:
    past = (MID[0], math.radians(180.0), MID[2]) * 2  # 5 deg beyond the 175 deg knee stop
    free, limited = flight(past, ligaments=False), flight(past, ligaments=True)
    for _ in range(100):
        free.step(np.zeros(6))
        limited.step(np.zeros(6))
    assert abs(free.sensors().joint_angle[1] - math.pi) < 1e-9  # without the ligament nothing moves the knee
    s = limited.sensors()
    # flexed back towards 175 deg, at most at the relaxation speed omega_max = 1 deg/s of the law
    assert math.pi - math.radians(0.1) < s.joint_angle[1] < math.pi - math.radians(0.05)
    assert -math.radians(1.0) <= s.joint_velocity[1] < 0.0


@pytest.mark.parametrize(("joint", "start_deg", "torque"), [
    (2, 60.0, 0.0),  # ankle below its 70 deg lower stop: pushed to larger angles
    (2, 140.0, 0.0),  # ankle above its 130 deg upper stop: pushed to smaller angles
    (0, 235.0, 0.0),  # hip beyond 230 deg extension
])
def test_ligaments_restore_towards_the_allowed_range(joint: int, start_deg: float, torque: float) -> None:
    angles = list(MID)
    angles[joint] = math.radians(start_deg)
    mech = flight(tuple(angles))
    for _ in range(100):
        mech.step(np.full(6, torque))
    moved = mech.sensors().joint_angle[joint] - math.radians(start_deg)
    lower, upper = (70.0, 130.0) if joint == 2 else (None, 230.0)
    direction = 1.0 if lower is not None and start_deg < lower else -1.0
    assert direction * moved > math.radians(0.05)  # 0.1 s at up to omega_max = 1 deg/s


def test_ligament_torque_follows_the_law_of_model_md_1_3() -> None:
    # knee 5 deg past its stop, pushed further by 3 N m: compare the connector torque with
    # tau = -k D max(1 + D'/omega_max, 0) (model.md 1.3) evaluated from the sensors
    import exudyn as exu

    mech = flight((MID[0], math.radians(180.0), MID[2]) * 2)
    params = LigamentParameters()
    knee_connector = mech.ligaments.objects[mech.ligaments.joint_of_object.index(1)]
    for torque in (3.0, 0.0, -3.0):
        for _ in range(30):
            mech.step(np.array([0.0, torque, 0.0, 0.0, 0.0, 0.0]))
        s = mech.sensors()
        viol, rate = s.joint_angle[1] - params.knee_max, s.joint_velocity[1]
        expected = -params.stiffness * viol * max(1.0 + rate / params.relaxation_speed, 0.0) if viol > 0 else 0.0
        # the connector reports f = -sign * tau with sign = +1 for the knee (ligaments.py)
        tau = -mech.mbs.GetObjectOutput(knee_connector, exu.OutputVariableType.Force)
        assert math.isclose(tau, expected, rel_tol=1e-9, abs_tol=1e-12)
        assert expected < 0.0 or torque < 0.0  # restoring while past the stop and not pulled back fast
