"""What a compiled exchange step needs from the mechanics, and what it gives back (Mechanics.run_compiled).

The per-step logic of the mechanics that runs between two solver steps (contact and ligament switching, the fall
check, the sensors, the force vector) has a compiled twin in the master (orchestration/native/exchange.c). The
mechanics owns exudyn: it hands its coordinates to that step, and applies what the step decided (the forces of
the next step, contact lines, anchors and modes, connector switches) to its exudyn objects. ``StepTables`` is
every constant the compiled step needs, read from the built model, so that no number is written twice.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

# result bits of CompiledExchange.step (the same values as in exchange.h)
REFRESH_JACOBIAN = 1
DISCRETE_CHANGED = 2
TICK = 4  # every 100 steps (0.1 s simulated)
STOP = 8


@dataclass(frozen=True)
class StepTables:
    """The constants of the per-step logic of one Mechanics (see the Mechanics methods each one mirrors)."""

    gravity_force: list[float]  # 21 generalized forces without torques and pushes
    com_weights: list[float]  # per body m_b / m (sensor_sums)
    potential_weights: list[float]  # per body m_b g
    kinetic_weights: list[float]  # 21: m/2, m/2, I/2 per body (kinetic_energy)
    joint_coordinates: list[tuple[int, int, float, float]]  # per joint (proximal, distal angle index, c, sign)
    angle_torques: list[tuple[int, float, int, float]]  # per body (i, sign_i, j, sign_j) of its torque sum
    foot_bases: list[int]  # 3 * body index of the left and right foot
    point_local_x: list[float]  # heel and ball local x, left then right
    hip_local: tuple[float, float]
    fall_hip_height_m: float
    fall_trunk_pitch_rad: float
    pushes: list[tuple[int, int, float]]  # (first step, one past the last step, force N)
    min_iterations: int
    jacobian_cost_iterations: int
    ligaments: list[tuple[int, int, float, float, float, float, int]]  # (i_prox, i_dist, c, sign, low, up, joint)
    ligament_margin: tuple[float, float]  # (margin rad, look-ahead s)
    contact_clearance: tuple[float, float]  # (clearance m, look-ahead s)


class CompiledExchange(Protocol):
    """The compiled step as Mechanics.run_compiled drives it (numpy arrays are views into its memory)."""

    q: np.ndarray  # (21,) written by the mechanics before every step() call
    qt: np.ndarray  # (21,)
    force: np.ndarray  # (21,) the generalized forces of the next body step, written by step()
    # the discrete state step() decided, which the mechanics hands to exudyn (Mechanics._apply_compiled)
    segment: np.ndarray  # (4,) ground-line segment of each contact point
    anchor_x: np.ndarray  # (4,) stiction anchor, world x and y, and its coordinate along the line
    anchor_y: np.ndarray
    anchor_t: np.ndarray
    mode: np.ndarray  # (4,) SLIDE 1, STICK 0
    contact_active: np.ndarray  # (4,) connector switched on
    ligament_active: np.ndarray  # (ligaments,)
    forces: np.ndarray  # (4, 2) ground on each contact point (N), for sensors() after the run
    points: np.ndarray  # (4, 2) contact point positions
    refresh_jacobian: int
    jacobians: int
    extra_iterations: int

    def step(self, finish: int, jacobians: int, newton_steps: int, final: int) -> int:
        """One exchange step; returns the bits above."""
        ...

    def tick(self) -> bool:
        """Called before the first step and then every 100 steps (TICK); True stops the run (Ctrl-C)."""
        ...
