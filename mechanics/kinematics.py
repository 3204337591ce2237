"""Planar kinematics of the 7-segment body: segment layout, Geyer joint angles, contact points.

Conventions (docs/conventions.md): x forward, y up; a segment angle ``a`` is counter-clockwise and 0
when HAT, thigh and shank point up from their distal joint and the foot points forward (heel to ball).
Each body's local frame has its origin at the segment COM; its local +y axis points from the distal
to the proximal joint (HAT, thigh, shank), the foot's local +x axis from heel to ball. So the node
rotation coordinate of each body *is* its segment angle.

Geyer joint angles (the only place they are defined):
    hip   = pi   - (a_thigh - a_HAT)
    knee  = pi   + (a_shank - a_thigh)
    ankle = pi/2 - (a_foot  - a_shank)
    trunk pitch = -a_HAT
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .parameters import BodyParameters

BODY_NAMES = ("hat", "left_thigh", "left_shank", "left_foot", "right_thigh", "right_shank", "right_foot")
HAT, L_THIGH, L_SHANK, L_FOOT, R_THIGH, R_SHANK, R_FOOT = range(7)
JOINT_NAMES = ("left.hip", "left.knee", "left.ankle", "right.hip", "right.knee", "right.ankle")
CONTACT_NAMES = ("left.heel", "left.ball", "right.heel", "right.ball")
CONTACT_BODIES = (L_FOOT, L_FOOT, R_FOOT, R_FOOT)

# joint -> (proximal body, distal body, constant, sign): phi = constant + sign * (a_distal - a_proximal)
_JOINT_KIND = ("hip", "knee", "ankle")
_JOINT_CONSTANT = {"hip": math.pi, "knee": math.pi, "ankle": math.pi / 2.0}
_JOINT_SIGN = {"hip": -1.0, "knee": 1.0, "ankle": -1.0}
JOINTS = tuple(
    (prox, dist, _JOINT_CONSTANT[kind], _JOINT_SIGN[kind], kind)
    for prox, dist, kind in (
        (HAT, L_THIGH, "hip"), (L_THIGH, L_SHANK, "knee"), (L_SHANK, L_FOOT, "ankle"),
        (HAT, R_THIGH, "hip"), (R_THIGH, R_SHANK, "knee"), (R_SHANK, R_FOOT, "ankle"),
    )
)

JOINT_OFFSET = np.array([j[2] for j in JOINTS])
"""Constant part c of phi = c + S a."""

JOINT_MATRIX = np.zeros((6, 7))
"""S in phi = c + S a (a: the 7 segment angles). A joint torque vector tau acts as S.T @ tau on the angles."""
for _j, (_prox, _dist, _c, _s, _kind) in enumerate(JOINTS):
    JOINT_MATRIX[_j, _dist] = _s
    JOINT_MATRIX[_j, _prox] = -_s


@dataclass(frozen=True)
class BodyLayout:
    """Local (COM-frame) positions of every joint, end and contact point, plus mass properties."""

    masses: np.ndarray  # (7,)
    inertias: np.ndarray  # (7,)
    proximal: np.ndarray  # (7, 2): local position of the proximal joint (HAT: its top end)
    distal: np.ndarray  # (7, 2): local position of the distal joint (HAT: hip; foot: ankle is "proximal")
    heel: np.ndarray  # (2,) local, on the foot
    ball: np.ndarray  # (2,) local, on the foot

    @staticmethod
    def from_parameters(p: BodyParameters) -> BodyLayout:
        """Build the layout of the GH2010 geometry (docs/model.md 1.1)."""
        hat = ((0.0, p.hat_length - p.hat_com_above_hip), (0.0, -p.hat_com_above_hip))
        thigh = ((0.0, p.thigh_com_below_hip), (0.0, p.thigh_com_below_hip - p.thigh_length))
        shank = ((0.0, p.shank_com_below_knee), (0.0, p.shank_com_below_knee - p.shank_length))
        # foot: "proximal" = ankle (joint to the shank), "distal" = ball (the free toe end)
        foot = ((p.foot_ankle_from_heel - p.foot_com_from_heel, 0.0), (p.foot_length - p.foot_com_from_heel, 0.0))
        segs = (hat, thigh, shank, foot, thigh, shank, foot)
        masses = (p.hat_mass, p.thigh_mass, p.shank_mass, p.foot_mass, p.thigh_mass, p.shank_mass, p.foot_mass)
        inertias = (p.hat_inertia, p.thigh_inertia, p.shank_inertia, p.foot_inertia,
                    p.thigh_inertia, p.shank_inertia, p.foot_inertia)
        return BodyLayout(
            masses=np.array(masses),
            inertias=np.array(inertias),
            proximal=np.array([s[0] for s in segs]),
            distal=np.array([s[1] for s in segs]),
            heel=np.array((-p.foot_com_from_heel, 0.0)),
            ball=np.array((p.foot_length - p.foot_com_from_heel, 0.0)),
        )

    def joint_points(self, joint: int) -> tuple[np.ndarray, np.ndarray]:
        """Local position of a joint on its proximal body and on its distal body."""
        prox, dist = JOINTS[joint][0], JOINTS[joint][1]
        return self.distal[prox], self.proximal[dist]

    @property
    def contact_local(self) -> np.ndarray:
        """(4, 2) local positions of left heel, left ball, right heel, right ball on their foot."""
        return np.array((self.heel, self.ball, self.heel, self.ball))


def rotate(angle: float, v: np.ndarray) -> np.ndarray:
    """Rotate the 2-vector v counter-clockwise by angle."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array((c * v[0] - s * v[1], s * v[0] + c * v[1]))


def segment_angles_from_joints(joint_angles: np.ndarray, trunk_pitch: float) -> np.ndarray:
    """Invert the Geyer definitions: the 7 segment angles from 6 joint angles and the trunk pitch."""
    a = np.zeros(7)
    a[HAT] = -trunk_pitch
    for j, (prox, dist, c, s, _kind) in enumerate(JOINTS):
        a[dist] = a[prox] + (joint_angles[j] - c) / s  # the chain is ordered proximal -> distal
    return a


def pose_from_angles(layout: BodyLayout, angles: np.ndarray, hip: np.ndarray) -> np.ndarray:
    """(7, 3) COM positions and angles of all bodies with the hip joint at the world point ``hip``."""
    poses = np.zeros((7, 3))
    poses[:, 2] = angles
    poses[HAT, :2] = hip - rotate(angles[HAT], layout.distal[HAT])
    for j, (prox, dist, _c, _s, _kind) in enumerate(JOINTS):
        on_prox, on_dist = layout.joint_points(j)
        joint_world = poses[prox, :2] + rotate(angles[prox], on_prox)
        poses[dist, :2] = joint_world - rotate(angles[dist], on_dist)
    return poses


def stick_figure(layout: BodyLayout, poses: np.ndarray) -> np.ndarray:
    """(7, 2, 2) world end points [proximal/top, distal] of each segment, for drawing."""
    out = np.zeros((7, 2, 2))
    for b in range(7):
        out[b, 0] = poses[b, :2] + rotate(poses[b, 2], layout.proximal[b])
        out[b, 1] = poses[b, :2] + rotate(poses[b, 2], layout.distal[b])
    for f in (L_FOOT, R_FOOT):  # draw feet heel -> ball
        out[f, 0] = poses[f, :2] + rotate(poses[f, 2], layout.heel)
        out[f, 1] = poses[f, :2] + rotate(poses[f, 2], layout.ball)
    return out


def segment_rates_from_joints(joint_velocities: np.ndarray, trunk_pitch_rate: float) -> np.ndarray:
    """The 7 segment angular velocities from the 6 Geyer joint rates and the trunk pitch rate."""
    w = np.zeros(7)
    w[HAT] = -trunk_pitch_rate
    for j, (prox, dist, _c, s, _kind) in enumerate(JOINTS):
        w[dist] = w[prox] + joint_velocities[j] / s
    return w


def velocities_from_rates(layout: BodyLayout, poses: np.ndarray, rates: np.ndarray,
                          hip_velocity: np.ndarray) -> np.ndarray:
    """(7, 3) COM velocities and angular velocities of a posture moving with segment ``rates``
    while the hip joint moves at ``hip_velocity``: rigid-body kinematics v_B = v_A + w x (B - A)."""

    def cross(w: float, r: np.ndarray) -> np.ndarray:
        return np.array((-w * r[1], w * r[0]))

    vel = np.zeros((7, 3))
    vel[:, 2] = rates
    vel[HAT, :2] = hip_velocity + cross(rates[HAT], -rotate(poses[HAT, 2], layout.distal[HAT]))
    for j, (prox, dist, _c, _s, _kind) in enumerate(JOINTS):
        on_prox, on_dist = layout.joint_points(j)
        joint_velocity = vel[prox, :2] + cross(rates[prox], rotate(poses[prox, 2], on_prox))
        vel[dist, :2] = joint_velocity + cross(rates[dist], -rotate(poses[dist, 2], on_dist))
    return vel
