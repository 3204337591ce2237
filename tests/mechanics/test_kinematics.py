"""Geyer joint angle definitions, initial placement and initial velocities."""

import math

import numpy as np

from reflexwalk.mechanics import InitialState, Mechanics, MechanicsConfig, TerrainConfig, stick_figure
from reflexwalk.mechanics.kinematics import (
    JOINT_MATRIX,
    JOINT_OFFSET,
    JOINTS,
    BodyLayout,
    pose_from_angles,
    rotate,
    segment_angles_from_joints,
)
from reflexwalk.mechanics.parameters import BodyParameters

LAYOUT = BodyLayout.from_parameters(BodyParameters())


def test_joint_angles_round_trip_the_geyer_definitions() -> None:
    joints = np.radians([175.0, 175.0, 85.0, 140.0, 175.0, 90.0])
    a = segment_angles_from_joints(joints, math.radians(6.0))
    assert a[0] == -math.radians(6.0)  # trunk pitch = -a_HAT
    np.testing.assert_allclose(JOINT_OFFSET + JOINT_MATRIX @ a, joints, atol=1e-15)
    # hip = pi - (a_thigh - a_HAT), knee = pi + (a_shank - a_thigh), ankle = pi/2 - (a_foot - a_shank)
    assert math.isclose(joints[0], math.pi - (a[1] - a[0]))
    assert math.isclose(joints[1], math.pi + (a[2] - a[1]))
    assert math.isclose(joints[2], math.pi / 2 - (a[3] - a[2]))


def test_upright_straight_posture_is_a_vertical_line_with_flat_feet() -> None:
    joints = np.array([math.pi, math.pi, math.pi / 2] * 2)
    poses = pose_from_angles(LAYOUT, segment_angles_from_joints(joints, 0.0), np.zeros(2))
    ends = stick_figure(LAYOUT, poses)
    np.testing.assert_allclose(ends[0], [[0.0, 0.8], [0.0, 0.0]], atol=1e-15)  # HAT above the hip
    np.testing.assert_allclose(ends[3], [[-0.04, -1.0], [0.16, -1.0]], atol=1e-15)  # heel -> ball at y = -1


def test_initial_pose_satisfies_joints_and_penetration() -> None:
    ini = InitialState(penetration_m=0.003)
    mech = Mechanics(MechanicsConfig(initial=ini))
    poses = mech.segment_poses()
    for j, (prox, dist, *_rest) in enumerate(JOINTS):
        on_prox, on_dist = LAYOUT.joint_points(j)
        p0 = poses[prox, :2] + rotate(poses[prox, 2], on_prox)
        p1 = poses[dist, :2] + rotate(poses[dist, 2], on_dist)
        np.testing.assert_allclose(p0, p1, atol=1e-14)
    s = mech.sensors()
    np.testing.assert_allclose(s.joint_angle, ini.joint_angles, atol=1e-14)
    assert math.isclose(s.trunk_pitch, ini.trunk_pitch, abs_tol=1e-15)
    left = s.contact_points[:2]
    assert math.isclose(left[:, 1].min(), -0.003, abs_tol=1e-12)  # lowest stance point 3 mm deep
    assert s.contact_points[2:, 1].min() > 0.05  # GH2010 swing foot is in the air
    np.testing.assert_allclose(s.com_velocity, [1.3, 0.0], atol=1e-14)


def test_initial_placement_follows_the_terrain() -> None:
    terrain = TerrainConfig(kind="slope", slope_percent=10.0)
    mech = Mechanics(MechanicsConfig(terrain=terrain, initial=InitialState(hip_x_m=2.0, penetration_m=0.002)))
    pts = mech.sensors().contact_points[:2]
    clearance = pts[:, 1] - mech.terrain.height(pts[:, 0])
    assert math.isclose(clearance.min(), -0.002, abs_tol=1e-12)


def test_initial_joint_rates_are_consistent_with_the_joints() -> None:
    rates = (0.5, -1.0, 2.0, -0.3, 0.7, -1.5)
    mech = Mechanics(MechanicsConfig(initial=InitialState(joint_velocities=rates, trunk_pitch_rate=0.2)))
    s = mech.sensors()
    np.testing.assert_allclose(s.joint_velocity, rates, atol=1e-13)
    assert math.isclose(s.trunk_pitch_rate, 0.2, abs_tol=1e-13)


def test_default_start_carries_the_weight_at_the_static_penetration() -> None:
    # the default InitialState places the stance foot so that its contact springs at rest carry m g
    s = Mechanics().sensors()
    assert math.isclose(s.grf[0, 1], 80.0 * 9.81, rel_tol=1e-9)
    assert s.grf[1, 1] == 0.0
    depth = -s.contact_points[:2, 1]
    assert np.all(depth > 0.0) and math.isclose(depth.sum(), 0.01, rel_tol=1e-9)  # m g / k_y = 10 mm in all
