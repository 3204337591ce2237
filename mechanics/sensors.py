"""The sensor record the mechanics hands to the master after every step."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(slots=True)
class Sensors:
    """Body state at one instant, SI units, conventions of docs/conventions.md.

    joint_angle, joint_velocity: (6,) Geyer angles [left hip, knee, ankle, right hip, knee, ankle] (rad, rad/s)
    trunk_pitch, trunk_pitch_rate: forward lean positive (rad, rad/s)
    grf: (2, 2) [[left Fx, left Fy], [right Fx, right Fy]], force of the ground on each foot (heel + ball), N
    contact_points: (4, 2) positions of left heel, left ball, right heel, right ball (m)
    com_position, com_velocity: (2,) whole-body centre of mass (m, m/s)
    kinetic_energy, potential_energy: J (potential energy m g y_COM, zero at y = 0)
    """

    time: float
    joint_angle: np.ndarray
    joint_velocity: np.ndarray
    trunk_pitch: float
    trunk_pitch_rate: float
    grf: np.ndarray
    contact_points: np.ndarray
    com_position: np.ndarray
    com_velocity: np.ndarray
    kinetic_energy: float
    potential_energy: float
