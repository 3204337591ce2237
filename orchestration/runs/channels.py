"""Names of the signals exchanged with the FMU and recorded in traces, defined once (docs/conventions.md)."""

from __future__ import annotations

SIDES = ("left", "right")
JOINTS = ("hip", "knee", "ankle")
MUSCLES = ("GLU", "HF", "HAM", "VAS", "GAS", "SOL", "TA")
SEGMENTS = ("HAT", "left_thigh", "left_shank", "left_foot", "right_thigh", "right_shank", "right_foot")
CONTACT_POINTS = ("left.heel", "left.ball", "right.heel", "right.ball")

JOINT_ANGLES = [f"{s}.{j}.angle" for s in SIDES for j in JOINTS]
JOINT_VELOCITIES = [f"{s}.{j}.angular_velocity" for s in SIDES for j in JOINTS]
GROUND_FORCES = [f"{s}.ground_force" for s in SIDES]

# FMU inputs in the order the master fills them: angles, velocities, trunk, vertical ground forces.
FMU_INPUTS = [*JOINT_ANGLES, *JOINT_VELOCITIES, "trunk.pitch", "trunk.pitch_rate", *GROUND_FORCES]
I_ANGLES = slice(0, 6)
I_VELOCITIES = slice(6, 12)
I_PITCH, I_PITCH_RATE, I_GRF_LEFT, I_GRF_RIGHT = 12, 13, 14, 15
# Supraspinal CPG inputs (3FBL, docs/cpg.md): appended to FMU_INPUTS only when a scenario schedules them.
SUPRASPINAL_INPUTS = ["supraspinal.frequency", "supraspinal.amplitude"]
I_SUPRASPINAL = slice(16, 18)

TORQUES = [f"{s}.{j}.torque" for s in SIDES for j in JOINTS]
LIMB_STATES = [f"{s}.limb_state" for s in SIDES]
METABOLIC_ENERGY = "metabolic.energy"

# Channels that the mechanics adds to a trace (beside the FMU inputs, which are its sensors).
MECHANICS_CHANNELS = [
    "body.com.x", "body.com.y", "body.com.vx", "body.com.vy",
    "left.ground_force_x", "right.ground_force_x",
    *[f"{p}.{a}" for p in CONTACT_POINTS for a in ("x", "y")],
    "body.energy.kinetic", "body.energy.potential",
    *[f"pose.{seg}.{a}" for seg in SEGMENTS for a in ("x", "y", "angle")],
]
