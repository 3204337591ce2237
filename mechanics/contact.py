"""Geyer & Herr ground contact at heel and ball, evaluated inside the exudyn solver.

One ObjectConnectorCartesianSpringDamper per contact point (ground marker at the world origin,
marker 1 on the foot) with a *symbolic* spring-force user function, so that exudyn evaluates the
stiff law at every Newton iteration of its implicit step (a force held for 1 ms diverges,
docs/mechanics.md). The discrete parts -- the stick/slip mode, the stiction anchor, and the
local ground line -- are symbolic variables set once per 1 ms step by ``GroundContact.update``.

Law per point (docs/model.md 2, structure from [AS] contact.py), in the frame of the local ground
line (unit tangent t, unit normal n pointing out of the ground), p the point, v its velocity:
    penetration d = e - n.p            (e = n.g for any point g of the line)
    F_n = max(k_n d (1 - (n.v)/v_n,max), 0) if d > 0 else 0                       (GH2010 vertical law)
    stick: D = t.(p - anchor), F_t = -k_t D max(1 + sign(D) (t.v)/v_t,max, 0), clamped to +-mu_stick F_n
    slide: F_t = -mu_slide F_n clip((t.v)/v_reg, -1, 1)
    force of the ground on the foot: F = F_t t + F_n n
On flat ground (t = x, n = y) this is the GH2010 law. Choices where the sources are silent: the
stiction damping bracket is clamped at >= 0 like the vertical one (newer [AS]); sliding uses a sign
function regularised below v_reg = 1 mm/s so that Newton sees a continuous force.
Mode switches (checked after every 1 ms step): slide -> stick when |t.v| < v_limit (anchor = p);
stick -> slide when |F_t| reaches mu_stick F_n; any mode -> slide when the point leaves the ground.

The law is written once (``contact_force``) and evaluated twice: by exudyn, as the symbolic user function, at
every Newton iteration; and in Python on floats after each step, for the ground reaction forces that the
mechanics reports and the stick/slip switch needs. Both evaluations perform the same floating-point operations in
the same order on the same inputs (the marker velocity as exudyn computes it, see body.py), so the Python value
equals the connector's force output to the bit (tested; only the sign of an exactly zero force may differ, see
contact_force), at less cost than a ``GetObjectOutput`` call.

Speed: the connector of a point well above its ground line is switched off (``activeConnector``), so that
exudyn neither evaluates it nor differentiates it numerically for the Newton Jacobian (about 5 us per
Jacobian and 0.8 us per residual each). Its force is exactly zero there, so the trajectory is bitwise the
same; ``update`` switches it on again while the point is still ACTIVATION_CLEARANCE_M plus
ACTIVATION_LOOKAHEAD_S times its current approach speed above the line.
"""

from __future__ import annotations

from typing import Any

import exudyn as exu
import numpy as np
from exudyn.utilities import CreateSymbolicUserFunction, MarkerBodyPosition, ObjectConnectorCartesianSpringDamper

from .errors import MechanicsError
from .parameters import ContactParameters
from .terrain import Terrain

esym = exu.symbolic
Value = Any
"""A float, or an exudyn.symbolic expression while the user function is being recorded."""
SLIDE, STICK = 1.0, 0.0
_ZERO = (0.0, 0.0)
ACTIVATION_CLEARANCE_M = 0.005
"""A contact connector is on while its point is less than this above the ground line (plus the look-ahead)."""
ACTIVATION_LOOKAHEAD_S = 0.005
"""... plus the distance the point approaches the line in this time at its current normal speed (5 steps;
within one 1 ms step a swing foot's speed changes by far less than it covers)."""


class FloatOps:
    """The exudyn.symbolic functions that contact_force uses, for Python floats, with exudyn's semantics:
    Symbolic max/min are std::max/std::min, which return the first argument on a tie, as the builtins do; sign is
    EXUstd::SignReal, (0 < x) - (x < 0); IfThenElse picks by the truth of its condition."""

    Real = float
    max = staticmethod(max)
    min = staticmethod(min)

    @staticmethod
    def IfThenElse(condition: bool, if_true: float, if_false: float) -> float:  # noqa: N802 - exudyn's name
        return if_true if condition else if_false

    @staticmethod
    def sign(x: float) -> float:
        return float((0.0 < x) - (x < 0.0))


def contact_force(ops: Any, p: ContactParameters, pen: Value, v_n: Value, v_t: Value, p_t: Value, anchor: Value,
                  mode: Value) -> tuple[Value, Value]:
    """Tangential and normal force (F_t, F_n) of the ground on a point in the frame of its ground line (module
    docstring), from the penetration, the normal and tangential speed, the tangential position, the stiction
    anchor (tangential) and the mode (SLIDE 1, STICK 0). ``ops`` is exudyn.symbolic (the arguments are then
    symbolic expressions and so is the result) or FloatOps (Python floats)."""
    zero, one = ops.Real(0.0), ops.Real(1.0)
    f_n = ops.IfThenElse(pen > 0.0, ops.max(p.normal_stiffness * pen * (1.0 - v_n / p.normal_relaxation_speed),
                                            zero), zero)
    dist = p_t - anchor
    bracket = ops.max(1.0 + ops.sign(dist) * v_t / p.tangential_relaxation_speed, zero)
    limit = p.mu_stick * f_n
    f_stick = ops.min(ops.max(-p.tangential_stiffness * dist * bracket, -limit), limit)
    f_slide = -p.mu_slide * f_n * ops.min(ops.max(v_t / p.slide_regularization_speed, -one), one)
    if ops is esym:
        # in the solver only the branch of the current mode is evaluated (exudyn evaluates the expression tree
        # node by node, each use of f_n anew: a third fewer operations per evaluation)
        return esym.IfThenElse(mode, f_slide, f_stick), f_n
    # the reported force: the blend the law was first written with; it equals the branch above except that an
    # exactly zero force may differ in its sign (0 * x), which keeps the reported numbers and traces as they were
    return mode * f_slide + (1.0 - mode) * f_stick, f_n


class GroundContact:
    """The 4 contact connectors and their stick/slip state."""

    def __init__(self, mbs: exu.MainSystem, ground_marker: int, foot_bodies: list[int],
                 local_points: np.ndarray, params: ContactParameters, terrain: Terrain, tag: str) -> None:
        self.params = params
        self.terrain = terrain
        self.mbs = mbs
        self.objects: list[int] = []
        self.active: list[bool] = []  # activeConnector of each object, as last set
        self._vars: list[tuple] = []  # per point: (c, s, e, anchor, mode) symbolic variables
        self._user_functions = []  # must stay referenced as long as the model lives
        n = len(foot_bodies)
        self.segment = [-1] * n
        self.mode = [SLIDE] * n
        self.anchor = [(0.0, 0.0)] * n  # world point of the stiction anchor
        self._anchor_t = [0.0] * n  # its tangential coordinate along the point's line (the law's "anchor")
        self.lines = [(1.0, 0.0, 0.0)] * n
        self._flat = terrain.is_single_line and terrain.line(0) == (1.0, 0.0, 0.0)
        for i, (body, local) in enumerate(zip(foot_bodies, local_points, strict=True)):
            marker = mbs.AddMarker(MarkerBodyPosition(bodyNumber=body, localPosition=[local[0], local[1], 0.0]))
            obj = mbs.AddObject(ObjectConnectorCartesianSpringDamper(
                markerNumbers=[ground_marker, marker], stiffness=[0.0] * 3, damping=[0.0] * 3,
                offset=[0.0] * 3))
            variables = tuple(esym.Real(f"{tag}_contact{i}_{name}", value)
                              for name, value in (("c", 1.0), ("s", 0.0), ("e", 0.0), ("anchor", 0.0),
                                                  ("mode", SLIDE)))
            uf = CreateSymbolicUserFunction(mbs, self._law(variables), "springForceUserFunction", obj)
            mbs.SetObjectParameter(obj, "springForceUserFunction", uf)
            self.objects.append(obj)
            self.active.append(True)
            self._vars.append(variables)
            self._user_functions.append(uf)

    def _law(self, variables: tuple):
        """The symbolic spring-force user function of one point (equations in the module docstring)."""
        p = self.params
        c, s, e, anchor, mode = variables
        flat = self._flat

        def law(mbs, t, itemNumber, u, v, k, d, offset):  # noqa: ARG001 - exudyn signature
            # u = marker1 - marker0 - offset = p (ground marker at the origin, offset 0; exudyn 1.13)
            if flat:  # t = x, n = y, e = 0: the same law with fewer operations
                pen, v_n, v_t, p_t = -u[1], v[1], v[0], u[0]
            else:
                pen = e - (-s * u[0] + c * u[1])
                v_n = -s * v[0] + c * v[1]
                v_t = c * v[0] + s * v[1]
                p_t = c * u[0] + s * u[1]
            f_t, f_n = contact_force(esym, p, pen, v_n, v_t, p_t, anchor, mode)
            # exudyn applies minus the returned force to marker 1 (the foot)
            if flat:
                return [-f_t, -f_n, esym.Real(0.0)]
            return [-(c * f_t - s * f_n), -(s * f_t + c * f_n), esym.Real(0.0)]

        return law

    def set_line(self, i: int, segment: int) -> None:
        """Use the ground line of terrain segment ``segment`` for point i (re-expresses the anchor)."""
        c, s, e = self.terrain.line(segment)
        self.segment[i] = segment
        self.lines[i] = (c, s, e)
        vc, vs, ve, va, _vm = self._vars[i]
        vc.SetValue(c)
        vs.SetValue(s)
        ve.SetValue(e)
        ax, ay = self.anchor[i]
        self._anchor_t[i] = c * ax + s * ay
        va.SetValue(self._anchor_t[i])

    def update(self, mbs: exu.MainSystem, positions: list, velocities: list,
               marker_velocities: list) -> tuple[list, bool]:
        """Compute the contact forces and do the per-step mode switches and terrain-line updates.

        positions, velocities: per point (x, y) at the end of a step; marker_velocities: the same velocities as
        exudyn's marker computes them (they differ in the last bit; the law needs exudyn's). Returns the force of
        the ground on each point as [(Fx, Fy), ...] (contact_force on floats, for points below their ground line;
        the same bits as the connector's force output) and whether any discrete state changed (the solver's
        Jacobian is then refreshed). Switching a connector on or off is no such change (its force and Jacobian
        are zero either way).
        """
        p = self.params
        single, flat = self.terrain.is_single_line, self._flat
        modes, lines, active = self.mode, self.lines, self.active
        clearance, lookahead = ACTIVATION_CLEARANCE_M, ACTIVATION_LOOKAHEAD_S
        forces = []
        changed = False
        for i in range(len(positions)):
            px, py = positions[i]
            if not single:
                segment = self.terrain.segment_index(px)
                if segment != self.segment[i]:
                    self.set_line(i, segment)
                    changed = True
            c, s, e = lines[i]
            height = c * py - s * px - e  # above the ground line along its normal (= -penetration)
            vx, vy = velocities[i]
            near = height < clearance + lookahead * max(s * vx - c * vy, 0.0)
            if near != active[i]:
                if height < 0.0:
                    raise MechanicsError(f"contact point {i} is {-height * 1e3:.2f} mm in the ground while its "
                                         "connector was off: activation margin too small")
                mbs.SetObjectParameter(self.objects[i], "activeConnector", near)
                active[i] = near
            if height >= 0.0:  # off the ground: no force; reset to sliding
                forces.append(_ZERO)
                if modes[i] != SLIDE:
                    self._set_mode(i, SLIDE)
                    changed = True
                continue
            # the connector's force, evaluated as in its user function (_law), with the current line, anchor, mode
            ux, uy = marker_velocities[i]
            if flat:
                fx, fy = contact_force(FloatOps, p, -py, uy, ux, px, self._anchor_t[i], modes[i])
            else:
                f_t, f_n = contact_force(FloatOps, p, e - (-s * px + c * py), -s * ux + c * uy, c * ux + s * uy,
                                         c * px + s * py, self._anchor_t[i], modes[i])
                fx, fy = c * f_t - s * f_n, s * f_t + c * f_n
            forces.append((fx, fy))
            if modes[i] == SLIDE:
                if abs(c * vx + s * vy) < p.stick_speed:
                    self.anchor[i] = (px, py)
                    self._anchor_t[i] = c * px + s * py
                    self._vars[i][3].SetValue(self._anchor_t[i])
                    self._set_mode(i, STICK)
                    changed = True
            elif abs(c * fx + s * fy) >= p.mu_stick * (c * fy - s * fx) * (1.0 - 1e-9):
                self._set_mode(i, SLIDE)
                changed = True
        return forces, changed

    def adopt(self, i: int, segment: int, anchor: tuple[float, float], anchor_t: float, mode: float,
              active: bool) -> None:
        """Take point i's discrete state as a compiled exchange step decided it (Mechanics.run_compiled), handing
        to exudyn only what differs from the state last set."""
        if segment != self.segment[i]:
            self.anchor[i] = anchor
            self.set_line(i, segment)  # sets the line and re-expresses the anchor, as update() does
        if anchor != self.anchor[i] or anchor_t != self._anchor_t[i]:
            self.anchor[i] = anchor
            self._anchor_t[i] = anchor_t
            self._vars[i][3].SetValue(anchor_t)
        if mode != self.mode[i]:
            self._set_mode(i, mode)
        if active != self.active[i]:
            self.mbs.SetObjectParameter(self.objects[i], "activeConnector", active)
            self.active[i] = active

    def _set_mode(self, i: int, mode: float) -> None:
        self.mode[i] = mode
        self._vars[i][4].SetValue(mode)
