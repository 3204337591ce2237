"""Soft joint limits ("ligaments"), evaluated inside the exudyn solver.

Law (docs/model.md 1.3, the sign-consistent form of [LIBNMM] Joint::ComputeTorqueSoftLimit and
[AS] joint.py; [SEED] eq. 5): with the violation D = phi - phi_max (upper limit) or phi_min - phi
(lower limit), positive past the limit, and its rate D', the torque in the Geyer-angle sense is
    tau = -/+ k D max(1 + D'/omega_max, 0)   if D > 0, else 0
(minus for an upper, plus for a lower limit: always back towards the allowed range). The max(., 0)
is the "vanishes when leaving the limit faster than omega_max" condition.

One ObjectConnectorCoordinateSpringDamper per limited joint acts between the rotation coordinates
of its two bodies with a symbolic spring-force user function. In exudyn 1.13 that function receives
u = q_distal - q_proximal and its rate (no reference values, no offset), and the connector applies
+f to the proximal and -f to the distal coordinate.

Speed: a connector whose joint is far inside its limits is switched off (``activeConnector``), so that
exudyn neither evaluates it nor differentiates it numerically for the Newton Jacobian (about 1.8 us per
Jacobian and 0.2 us per residual each). Its torque is exactly zero there, so the trajectory is bitwise the
same; ``Ligaments.update`` switches it on again while the joint is still ACTIVATION_MARGIN_RAD plus
ACTIVATION_LOOKAHEAD_S times its current rate away from the limit.
"""

from __future__ import annotations

import math

import exudyn as exu
from exudyn.utilities import CreateSymbolicUserFunction, MarkerNodeCoordinate, ObjectConnectorCoordinateSpringDamper

from .errors import MechanicsError
from .kinematics import JOINTS
from .parameters import LigamentParameters

esym = exu.symbolic

ACTIVATION_MARGIN_RAD = 0.02
"""A ligament connector is on while its joint is closer to a limit than this (plus the look-ahead)."""
ACTIVATION_LOOKAHEAD_S = 0.005
"""... plus the angle the joint covers in this time at its current rate (5 steps; one step moves it
|phi'| h, and the rate changes by less than 1 rad/s within a step even at impacts)."""


class Ligaments:
    """The ligament connectors of the 6 joints (only joints with at least one limit get one)."""

    def __init__(self, mbs: exu.MainSystem, nodes: list[int], params: LigamentParameters) -> None:
        self.mbs = mbs
        self.objects: list[int] = []
        self.joint_of_object: list[int] = []
        self.active: list[bool] = []  # activeConnector of each object, as last set
        # per object: (proximal, distal coordinate index, constant, sign, lower, upper); no limit is -inf / +inf
        self._watch: list[tuple] = []
        self._user_functions = []  # must stay referenced as long as the model lives
        for j, (prox, dist, constant, sign, kind) in enumerate(JOINTS):
            lower, upper = params.limits(kind)
            if lower is None and upper is None:
                continue
            m0 = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=nodes[prox], coordinate=2))
            m1 = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=nodes[dist], coordinate=2))
            obj = mbs.AddObject(ObjectConnectorCoordinateSpringDamper(markerNumbers=[m0, m1]))
            law = _limit_law(params.stiffness, params.relaxation_speed, constant, sign, lower, upper)
            uf = CreateSymbolicUserFunction(mbs, law, "springForceUserFunction", obj)
            mbs.SetObjectParameter(obj, "springForceUserFunction", uf)
            self.objects.append(obj)
            self.joint_of_object.append(j)
            self.active.append(True)
            self._watch.append((3 * prox + 2, 3 * dist + 2, constant, sign,
                                -math.inf if lower is None else lower, math.inf if upper is None else upper))
            self._user_functions.append(uf)

    def update(self, q: list[float], q_t: list[float]) -> None:
        """Switch each connector on near its limits and off far inside them (module docstring), from the
        node coordinates q and velocities q_t (lists of 21) at the end of a step.

        Raises MechanicsError if a joint is past a limit while its connector was off (the margins were too
        small: the step just taken lacked the ligament torque)."""
        active = self.active
        margin0, lookahead = ACTIVATION_MARGIN_RAD, ACTIVATION_LOOKAHEAD_S
        for k, (i_prox, i_dist, constant, sign, lower, upper) in enumerate(self._watch):
            phi = constant + sign * (q[i_dist] - q[i_prox])
            margin = margin0 + lookahead * abs(q_t[i_dist] - q_t[i_prox])
            if not active[k] and (phi > upper or phi < lower):  # a missing limit is -inf / +inf here
                raise MechanicsError(f"ligament of joint {self.joint_of_object[k]} past its limit (angle "
                                     f"{phi:.4f} rad) while its connector was off: activation margin too small")
            near = phi > upper - margin or phi < lower + margin
            if near != active[k]:
                self.mbs.SetObjectParameter(self.objects[k], "activeConnector", near)
                active[k] = near


    def adopt(self, k: int, active: bool) -> None:
        """Switch connector k as a compiled exchange step decided (Mechanics.run_compiled)."""
        if active != self.active[k]:
            self.mbs.SetObjectParameter(self.objects[k], "activeConnector", active)
            self.active[k] = active

    def watch_list(self) -> list[tuple[int, int, float, float, float, float, int]]:
        """Per connector: (proximal, distal angle coordinate, constant, sign, lower, upper limit, joint)."""
        return [(*w, j) for w, j in zip(self._watch, self.joint_of_object, strict=True)]

def _limit_law(k: float, omega: float, constant: float, sign: float, lower: float | None, upper: float | None):
    """Symbolic user function of one joint: phi = constant + sign * u (kinematics.JOINTS)."""

    def law(mbs, t, itemNumber, u, v, stiffness, damping, offset):  # noqa: ARG001 - exudyn signature
        zero = esym.Real(0.0)
        phi = constant + sign * u
        phi_t = sign * v
        tau = zero
        if upper is not None:
            viol = phi - upper
            tau = tau + esym.IfThenElse(viol > 0.0, -k * viol * esym.max(1.0 + phi_t / omega, zero), zero)
        if lower is not None:
            viol = lower - phi
            tau = tau + esym.IfThenElse(viol > 0.0, k * viol * esym.max(1.0 - phi_t / omega, zero), zero)
        # generalized force on the distal coordinate is -f (module docstring), and must be sign * tau
        return -sign * tau

    return law
