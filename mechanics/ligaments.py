"""Soft joint limits ("ligaments"), evaluated inside the exudyn solver.

Law (facts section 1.3, the sign-consistent form of [LIBNMM] Joint::ComputeTorqueSoftLimit and
[AS] joint.py; [SEED] eq. 5): with the violation D = phi - phi_max (upper limit) or phi_min - phi
(lower limit), positive past the limit, and its rate D', the torque in the Geyer-angle sense is
    tau = -/+ k D max(1 + D'/omega_max, 0)   if D > 0, else 0
(minus for an upper, plus for a lower limit: always back towards the allowed range). The max(., 0)
is the "vanishes when leaving the limit faster than omega_max" condition.

One ObjectConnectorCoordinateSpringDamper per limited joint acts between the rotation coordinates
of its two bodies with a symbolic spring-force user function. In exudyn 1.13 that function receives
u = q_distal - q_proximal and its rate (no reference values, no offset), and the connector applies
+f to the proximal and -f to the distal coordinate.
"""

from __future__ import annotations

import exudyn as exu
from exudyn.utilities import CreateSymbolicUserFunction, MarkerNodeCoordinate, ObjectConnectorCoordinateSpringDamper

from .kinematics import JOINTS
from .parameters import LigamentParameters

esym = exu.symbolic


class Ligaments:
    """The ligament connectors of the 6 joints (only joints with at least one limit get one)."""

    def __init__(self, mbs: exu.MainSystem, nodes: list[int], params: LigamentParameters) -> None:
        self.objects: list[int] = []
        self.joint_of_object: list[int] = []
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
            self._user_functions.append(uf)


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
