"""Helpers of the mechanics tests: a standing posture and a joint PD that holds it."""

from __future__ import annotations

import math

import numpy as np

from reflexwalk.mechanics import InitialState, Mechanics

# joint PD gains that hold a standing body at a 1 ms torque hold; the ankle damping stays below the
# zero-order-hold limit 2 I_foot / h = 10 N m s/rad (stability limit of a damper held over one step)
KP = np.array([3000.0, 3000.0, 3000.0] * 2)
KD = np.array([150.0, 150.0, 8.0] * 2)
# the whole-body sway about the ankles is barely damped by KD; a plantarflexion torque proportional to
# the forward centre-of-mass speed damps it (N m per m/s, each ankle)
SWAY_DAMPING = np.array([0.0, 0.0, 1000.0] * 2)


def standing_angles(slope: float = 0.0, hip_deg: float = 177.5, knee_deg: float = 170.0) -> tuple[float, ...]:
    """Joint angles of an upright stance with both feet flat on a ground of slope dh/dx = ``slope``.

    hip 177.5 deg with knee 170 deg puts the centre of mass about 3 cm ahead of the ankles, between heel
    and ball, with the trunk upright.
    """
    a_thigh = math.radians(180.0 - hip_deg)
    a_shank = a_thigh + math.radians(knee_deg - 180.0)
    ankle = math.pi / 2 - (math.atan(slope) - a_shank)
    return (math.radians(hip_deg), math.radians(knee_deg), ankle) * 2


def standing_initial(slope: float = 0.0, penetration_m: float = 0.004, hip_x_m: float = 0.0) -> InitialState:
    return InitialState(joint_angles=standing_angles(slope), trunk_pitch=0.0, forward_speed_mps=0.0,
                        penetration_m=penetration_m, hip_x_m=hip_x_m)


def hold(mech: Mechanics, target: np.ndarray, steps: int, record=None) -> None:
    """Step with PD holding torques towards ``target`` joint angles; call record(mech, sensors) per step."""
    for _ in range(steps):
        s = mech.sensors()
        if record is not None:
            record(mech, s)
        mech.step(KP * (target - s.joint_angle) - KD * s.joint_velocity + SWAY_DAMPING * s.com_velocity[0])
