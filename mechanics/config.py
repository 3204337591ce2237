"""Configuration of the mechanics: body, contact, ligaments, terrain, pushes, initial state, fall limits."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .parameters import BodyParameters, ContactParameters, LigamentParameters
from .terrain import TerrainConfig

STEP_S = 1e-3
"""The exchange step: every Mechanics.step advances exactly this (conventions.md)."""


def _whole_steps(name: str, value: float) -> int:
    """value in s as a whole number of 1 ms steps, or ValueError."""
    n = round(value / STEP_S)
    if not math.isfinite(value) or abs(n * STEP_S - value) > 1e-9:
        raise ValueError(f"{name} = {value!r}: must be a whole number of {STEP_S} s steps")
    return n


@dataclass(frozen=True)
class Push:
    """A horizontal force on the HAT, applied at its centre of mass (positive = forward).

    Active during the steps n with start_s <= n * 1 ms < start_s + duration_s, so its impulse is
    exactly force_n * duration_s. Both times must be whole milliseconds.
    """

    force_n: float
    start_s: float
    duration_s: float

    def step_range(self) -> tuple[int, int]:
        """First and one-past-last step index during which the push acts."""
        if not math.isfinite(self.force_n):
            raise ValueError(f"Push.force_n = {self.force_n!r}: must be finite")
        start = _whole_steps("Push.start_s", self.start_s)
        duration = _whole_steps("Push.duration_s", self.duration_s)
        if start < 0 or duration <= 0:
            raise ValueError(f"Push(start_s={self.start_s!r}, duration_s={self.duration_s!r}): "
                             "need start_s >= 0 and duration_s > 0")
        return start, start + duration


# GH2010 initial conditions ([G06-C], model.md 1.4), order [left hip, knee, ankle, right hip, knee, ankle]
_GH2010_JOINTS_DEG = (175.0, 175.0, 85.0, 140.0, 175.0, 90.0)


@dataclass(frozen=True)
class InitialState:
    """Initial posture and speed. Angles in rad, Geyer convention (docs/conventions.md).

    The hip moves forward at ``forward_speed_mps``; with the default zero joint velocities and trunk
    pitch rate every body moves at that speed (GH2010: 1.3 m/s). The body is placed with the hip at
    x = ``hip_x_m`` and so that the lowest contact point of the stance foot is ``penetration_m`` below
    the local ground (vertical distance; a negative value starts it above the ground). The default
    None means the static penetration: the depth at which the stance foot's contact springs carry
    exactly the body weight at rest (6.8 mm for the GH2010 posture, heel and ball both in contact),
    so the contact force starts at m g instead of jumping to it (docs/mechanics.md).
    """

    joint_angles: tuple[float, ...] = tuple(math.radians(a) for a in _GH2010_JOINTS_DEG)
    trunk_pitch: float = math.radians(6.0)
    forward_speed_mps: float = 1.3
    stance_foot: str = "left"
    penetration_m: float | None = None
    hip_x_m: float = 0.0
    joint_velocities: tuple[float, ...] = (0.0,) * 6
    trunk_pitch_rate: float = 0.0

    def validate(self) -> None:
        """Raise ValueError naming the first invalid field."""
        if len(self.joint_angles) != 6 or not all(math.isfinite(a) for a in self.joint_angles):
            raise ValueError(f"InitialState.joint_angles = {self.joint_angles!r}: need 6 finite angles in rad")
        if not all(0.0 < a < 2.0 * math.pi for a in self.joint_angles):
            raise ValueError(f"InitialState.joint_angles = {self.joint_angles!r}: Geyer angles must lie in "
                             "(0, 2 pi) rad (did you pass degrees?)")
        if not (math.isfinite(self.trunk_pitch) and abs(self.trunk_pitch) < math.pi / 2):
            raise ValueError(f"InitialState.trunk_pitch = {self.trunk_pitch!r}: must be within +-pi/2 rad")
        if not math.isfinite(self.forward_speed_mps) or abs(self.forward_speed_mps) > 10.0:
            raise ValueError(f"InitialState.forward_speed_mps = {self.forward_speed_mps!r}: must be within +-10")
        if self.stance_foot not in ("left", "right"):
            raise ValueError(f"InitialState.stance_foot = {self.stance_foot!r}: must be 'left' or 'right'")
        if self.penetration_m is not None and not (math.isfinite(self.penetration_m)
                                                    and -0.5 <= self.penetration_m <= 0.02):
            raise ValueError(f"InitialState.penetration_m = {self.penetration_m!r}: must be in [-0.5, 0.02] m "
                             "(negative = start above the ground)")
        if len(self.joint_velocities) != 6 or not all(math.isfinite(w) for w in self.joint_velocities):
            raise ValueError(f"InitialState.joint_velocities = {self.joint_velocities!r}: need 6 finite rates in rad/s")
        if not math.isfinite(self.trunk_pitch_rate):
            raise ValueError(f"InitialState.trunk_pitch_rate = {self.trunk_pitch_rate!r}: must be finite")
        if not math.isfinite(self.hip_x_m):
            raise ValueError(f"InitialState.hip_x_m = {self.hip_x_m!r}: must be finite")


@dataclass(frozen=True)
class MechanicsConfig:
    """Everything that defines a mechanics run.

    Fall limits: the run counts as fallen when the hip (lower end of the HAT) is less than
    ``fall_hip_height_m`` above the ground below it, or |trunk pitch| exceeds ``fall_trunk_pitch_rad``.
    0.6 m: the hip is at 1.0 m standing and 0.93-1.0 m in GH2010 walking (lowest with the stance knee
    at 152 deg); below 0.6 m the knee would have to be flexed below ~75 deg with a vertical thigh, a
    squat no reflex gait recovers from. 60 deg: walking trunk pitch stays within 5-11 deg.
    """

    body: BodyParameters = field(default_factory=BodyParameters)
    contact: ContactParameters = field(default_factory=ContactParameters)
    ligaments: LigamentParameters = field(default_factory=LigamentParameters)
    terrain: TerrainConfig = field(default_factory=TerrainConfig)
    pushes: tuple[Push, ...] | list[Push] = ()
    initial: InitialState = field(default_factory=InitialState)
    fall_hip_height_m: float = 0.6
    fall_trunk_pitch_rad: float = math.radians(60.0)
    spectral_radius: float = 0.8  # generalized-alpha rho_inf; 0.8 walks the GH2010 gains (docs/walking.md)
    # measured: no change in accuracy against 1e-8, 30 % faster; 1e-5 loosens free-flight energy from
    # 2e-4 J to 1.8e-3 J over 0.5 s (docs/mechanics.md, "Speed")
    newton_relative_tolerance: float = 1e-6
    # after this many Newton iterations exudyn halves the step (within the 1 ms) instead of iterating on:
    # Newton can cycle between two branches of the piecewise contact law at impacts, and 25 cycling
    # full-Newton iterations cost 25 Jacobians; 8 fails (minimum step size) under random 20 N m torques
    newton_max_iterations: int = 10
    reuse_jacobian: bool = True  # keep modified Newton's Jacobian across steps (docs/mechanics.md, timing)

    def validate(self) -> None:
        """Check every part; raise ValueError naming the field, its value and what is allowed."""
        for name, cls in (("body", BodyParameters), ("contact", ContactParameters),
                          ("ligaments", LigamentParameters), ("terrain", TerrainConfig),
                          ("initial", InitialState)):
            value = getattr(self, name)
            if not isinstance(value, cls):
                raise ValueError(f"MechanicsConfig.{name} = {value!r}: must be a {cls.__name__}")
            value.validate()
        for i, push in enumerate(self.pushes):
            if not isinstance(push, Push):
                raise ValueError(f"MechanicsConfig.pushes[{i}] = {push!r}: must be a Push")
            push.step_range()
        if not (math.isfinite(self.fall_hip_height_m) and 0.0 <= self.fall_hip_height_m < 2.0):
            raise ValueError(f"MechanicsConfig.fall_hip_height_m = {self.fall_hip_height_m!r}: must be in [0, 2) m")
        if not (math.isfinite(self.fall_trunk_pitch_rad) and 0.0 < self.fall_trunk_pitch_rad <= math.pi):
            raise ValueError(f"MechanicsConfig.fall_trunk_pitch_rad = {self.fall_trunk_pitch_rad!r}: "
                             "must be in (0, pi] rad")
        if not 0.0 <= self.spectral_radius <= 1.0:
            raise ValueError(f"MechanicsConfig.spectral_radius = {self.spectral_radius!r}: must be in [0, 1]")
        if not (isinstance(self.newton_max_iterations, int) and 10 <= self.newton_max_iterations <= 100):
            raise ValueError(f"MechanicsConfig.newton_max_iterations = {self.newton_max_iterations!r}: "
                             "must be an integer in [10, 100]")
        if not 0.0 < self.newton_relative_tolerance < 1e-2:
            raise ValueError(f"MechanicsConfig.newton_relative_tolerance = {self.newton_relative_tolerance!r}: "
                             "must be in (0, 1e-2)")
