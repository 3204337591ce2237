"""Physical parameter tables of the Geyer & Herr 2010 body, ground contact and ligaments.

Every constant of the mechanics lives here, with its source. Tags refer to
docs/model.md section 0: [G06-M] is H. Geyer's model parameter file
(NMS_Model_MechInit.m, 2006), [LIBNMM] the authors' C++ library, [SEED] Dzeladini et al. 2014.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

GRAVITY = 9.81
"""Gravitational acceleration in m/s^2, along -y ([G06-M]; conventions.md)."""


@dataclass(frozen=True)
class BodyParameters:
    """Segment lengths, masses, inertias and centre-of-mass (COM) positions ([G06-M], model.md 1.1).

    HAT, thigh and shank are lines from their distal joint upwards; the foot is a line from
    heel to ball with the ankle, COM, heel and ball on it (no ankle height, model.md 1.1).
    Inertias are about the segment COM (planar, kg m^2).
    """

    hat_mass: float = 53.5
    hat_inertia: float = 3.0
    hat_length: float = 0.80
    hat_com_above_hip: float = 0.35
    thigh_mass: float = 8.5
    thigh_inertia: float = 0.15
    thigh_length: float = 0.50
    thigh_com_below_hip: float = 0.20
    shank_mass: float = 3.5
    shank_inertia: float = 0.05
    shank_length: float = 0.50
    shank_com_below_knee: float = 0.20
    foot_mass: float = 1.25
    foot_inertia: float = 0.005
    foot_length: float = 0.20
    foot_ankle_from_heel: float = 0.04
    foot_com_from_heel: float = 0.06

    @property
    def total_mass(self) -> float:
        """Whole-body mass in kg (80 kg for the defaults)."""
        return self.hat_mass + 2.0 * (self.thigh_mass + self.shank_mass + self.foot_mass)

    def validate(self) -> None:
        """Raise ValueError naming the first field that is not a positive length, mass or inertia."""
        for name, value in vars(self).items():
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"BodyParameters.{name} = {value!r}: must be a finite number > 0")
        for name, inner, outer in (
            ("hat_com_above_hip", self.hat_com_above_hip, self.hat_length),
            ("thigh_com_below_hip", self.thigh_com_below_hip, self.thigh_length),
            ("shank_com_below_knee", self.shank_com_below_knee, self.shank_length),
            ("foot_ankle_from_heel", self.foot_ankle_from_heel, self.foot_length),
            ("foot_com_from_heel", self.foot_com_from_heel, self.foot_length),
        ):
            if inner >= outer:
                raise ValueError(f"BodyParameters.{name} = {inner!r}: must be shorter than the segment ({outer!r})")


@dataclass(frozen=True)
class ContactParameters:
    """Geyer & Herr ground contact per contact point (heel and ball of each foot), docs/model.md 2.

    Stiffnesses default to the 80 kg body: k_y = m g / 0.01 m, k_x = m g / 0.1 m ([G06-M]).
    """

    normal_stiffness: float = 80.0 * GRAVITY / 0.01  # k_y, N/m
    normal_relaxation_speed: float = 0.03  # v_y,max, m/s
    tangential_stiffness: float = 80.0 * GRAVITY / 0.1  # k_x, N/m
    tangential_relaxation_speed: float = 0.03  # v_x,max, m/s
    mu_slide: float = 0.8
    mu_stick: float = 0.9
    stick_speed: float = 0.01  # v_limit: sliding -> stiction below this tangential speed, m/s
    slide_regularization_speed: float = 1e-3  # sliding friction is linear in v below this speed (not in [G06-M])
    enabled: bool = True  # False: no ground at all (free-flight tests)

    def validate(self) -> None:
        """Raise ValueError naming the first out-of-range field."""
        for name, value in vars(self).items():
            if name == "enabled":
                continue
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"ContactParameters.{name} = {value!r}: must be a finite number > 0")
        if self.mu_slide > self.mu_stick:
            raise ValueError(
                f"ContactParameters.mu_slide = {self.mu_slide!r}: must not exceed mu_stick = {self.mu_stick!r}"
            )


@dataclass(frozen=True)
class LigamentParameters:
    """Soft joint limits ("ligaments") in Geyer angles, docs/model.md 1.3 ([G06-M], [SEED] eq. 5).

    A limit of None means no stop on that side.
    """

    stiffness: float = 0.3 * 180.0 / math.pi  # 0.3 N m/deg = 17.19 N m/rad
    relaxation_speed: float = math.radians(1.0)  # omega_max = 1 deg/s, rad/s
    ankle_min: float | None = math.radians(70.0)
    ankle_max: float | None = math.radians(130.0)
    knee_min: float | None = None
    knee_max: float | None = math.radians(175.0)
    hip_min: float | None = None
    hip_max: float | None = math.radians(230.0)
    enabled: bool = True

    def limits(self, joint: str) -> tuple[float | None, float | None]:
        """(lower, upper) Geyer-angle limits of 'hip', 'knee' or 'ankle' in rad."""
        return getattr(self, f"{joint}_min"), getattr(self, f"{joint}_max")

    def validate(self) -> None:
        """Raise ValueError naming the first out-of-range field."""
        for name in ("stiffness", "relaxation_speed"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"LigamentParameters.{name} = {value!r}: must be a finite number > 0")
        for joint in ("hip", "knee", "ankle"):
            lower, upper = self.limits(joint)
            for side, value in (("min", lower), ("max", upper)):
                if value is not None and not (math.isfinite(value) and 0.0 <= value <= 2.0 * math.pi):
                    raise ValueError(
                        f"LigamentParameters.{joint}_{side} = {value!r}: must be None or an angle in [0, 2 pi] rad"
                    )
            if lower is not None and upper is not None and lower >= upper:
                raise ValueError(
                    f"LigamentParameters.{joint}_min = {lower!r} must be below {joint}_max = {upper!r}"
                )
