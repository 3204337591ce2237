"""The Mechanics object: builds the exudyn model of the 7-segment body and steps it by 1 ms.

Formulation (docs/mechanics.md): 7 ObjectRigidBody2D (node coordinates x, y and the segment
angle, absolute: reference coordinates are zero) + 6 ObjectJointRevolute2D, i.e. 21 ODE2 + 12
algebraic equations, integrated by implicit generalized-alpha with one step per 1 ms and modified
Newton. Gravity, the 6 held joint torques and the pushes enter through a single ObjectGenericODE2
(no mass) whose forceVector is written once per step. Contact (contact.py) and ligaments
(ligaments.py) are connectors with symbolic user functions, evaluated inside the solver.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from typing import Any

import exudyn as exu
import numpy as np
from exudyn.utilities import (
    MarkerBodyPosition,
    NodeRigidBody2D,
    ObjectGenericODE2,
    ObjectGround,
    ObjectJointRevolute2D,
    ObjectRigidBody2D,
)

from . import compiled
from . import contact as contact_module
from . import ligaments as ligaments_module
from .config import STEP_S, MechanicsConfig
from .contact import GroundContact
from .errors import MechanicsError
from .kinematics import (
    CONTACT_BODIES,
    HAT,
    JOINT_MATRIX,
    JOINTS,
    L_FOOT,
    L_SHANK,
    L_THIGH,
    R_FOOT,
    R_SHANK,
    R_THIGH,
    BodyLayout,
    pose_from_angles,
    rotate,
    segment_angles_from_joints,
    segment_rates_from_joints,
    velocities_from_rates,
)
from .ligaments import Ligaments
from .parameters import GRAVITY
from .sensors import Sensors
from .terrain import Terrain

_instance_counter = itertools.count()
_NO_FORCES = [(0.0, 0.0)] * 4
_JACOBIAN_COST_ITERATIONS = 5
"""Refresh modified Newton's Jacobian once the steps since the last Jacobian have needed this many
Newton iterations more than 2 in total (2: the least a step takes with a good Jacobian, as every Newton
starts from zero Lagrange multipliers). A Jacobian with its factorization costs about 45-50 us, a
residual with its back substitution about 8-9 us, so this is the break-even (docs/mechanics.md, timing)."""
_MIN_ITERATIONS = 2
_FORCE_GROUP_BODIES = ((HAT,), (L_THIGH, L_SHANK, L_FOOT), (R_THIGH, R_SHANK, R_FOOT))
"""The bodies of each mass-less force object (one forceVector write per group and step, see _build)."""


class _StopRun(Exception):
    """Raised in the solver callback of Mechanics.run when the controller returns None."""


def _simulation_settings(cfg: MechanicsConfig) -> exu.SimulationSettings:
    """Headless, single-threaded, no files; GA with one step per 1 ms (docs/mechanics.md)."""
    ss = exu.SimulationSettings()
    ti = ss.timeIntegration
    ti.numberOfSteps = 1
    ti.startTime = 0.0
    ti.endTime = STEP_S
    ti.solverType = exu.DynamicSolverType.GeneralizedAlpha
    ti.newton.useModifiedNewton = True
    ti.newton.relativeTolerance = cfg.newton_relative_tolerance
    ti.newton.maxIterations = cfg.newton_max_iterations
    ti.generalizedAlpha.spectralRadius = cfg.spectral_radius
    ti.verboseMode = 0
    ss.solution.file.write = False
    ss.solution.file.writeInitialValues = False
    ss.solution.sensors.writePeriod = 1e10
    ss.show.computationTime = False
    ss.show.statistics = False
    ss.linearSolver.solverType = exu.LinearSolverType.EigenDense
    ss.parallel.numberOfThreads = 1
    return ss


class Mechanics:
    """The planar GH2010 body on exudyn, advanced in fixed 1 ms steps with held joint torques."""

    def __init__(self, cfg: MechanicsConfig | None = None) -> None:
        cfg = cfg if cfg is not None else MechanicsConfig()
        if not isinstance(cfg, MechanicsConfig):
            raise ValueError(f"Mechanics(cfg={cfg!r}): expected a MechanicsConfig")
        cfg.validate()
        self.config = cfg
        self.layout = BodyLayout.from_parameters(cfg.body)
        self.terrain = Terrain(cfg.terrain)
        self.total_mass = float(self.layout.masses.sum())
        self._push_schedule = [(*p.step_range(), float(p.force_n)) for p in cfg.pushes]
        self._step_index = 0
        self._linear_values: tuple[int, list[float], list[float]] | None = None  # see controller_values()
        self._build()
        self._read_state()

    # ------------------------------------------------------------------ model
    def initial_poses(self) -> np.ndarray:
        """(7, 3) poses of the initial state (placement rule in InitialState)."""
        ini = self.config.initial
        angles = segment_angles_from_joints(np.array(ini.joint_angles), ini.trunk_pitch)
        poses = pose_from_angles(self.layout, angles, np.array((ini.hip_x_m, 0.0)))
        foot = L_FOOT if ini.stance_foot == "left" else R_FOOT
        points = [poses[foot, :2] + rotate(poses[foot, 2], lp) for lp in (self.layout.heel, self.layout.ball)]
        heights = sorted(float(p[1] - self.terrain.height(p[0])) for p in points)
        penetration = ini.penetration_m
        if penetration is None:
            penetration = self.static_penetration(heights[1] - heights[0])
        poses[:, 1] -= heights[0] + penetration
        other = R_FOOT if foot == L_FOOT else L_FOOT
        points = [poses[other, :2] + rotate(poses[other, 2], lp) for lp in (self.layout.heel, self.layout.ball)]
        depth = max(float(self.terrain.height(p[0]) - p[1]) for p in points)
        if self.config.contact.enabled and depth > max(penetration, 0.0) + 0.01:
            name = "right" if other == R_FOOT else "left"
            raise ValueError(f"InitialState: with stance_foot = {ini.stance_foot!r} the {name} foot would start "
                             f"{depth * 100:.1f} cm below the ground; change stance_foot or the joint angles")
        return poses

    def static_penetration(self, second_point_above: float) -> float:
        """Depth of the lowest stance-foot point at which the vertical contact law at rest,
        k_y * sum(max(depth_i, 0)) (docs/model.md 2), carries the body weight; the other point of the
        foot is ``second_point_above`` m higher."""
        weight_depth = self.total_mass * GRAVITY / self.config.contact.normal_stiffness  # on one point
        if weight_depth <= second_point_above:
            return weight_depth
        return 0.5 * (weight_depth + second_point_above)  # both points carry: d + (d - above) = W / k

    def _build(self) -> None:
        cfg, layout = self.config, self.layout
        self._system_container = exu.SystemContainer()
        mbs = self._system_container.AddSystem()
        self.mbs = mbs
        poses = self.initial_poses()
        ini = cfg.initial
        rates = segment_rates_from_joints(np.array(ini.joint_velocities), ini.trunk_pitch_rate)
        velocities = velocities_from_rates(layout, poses, rates, np.array((ini.forward_speed_mps, 0.0)))
        self._nodes, self._bodies = [], []
        for b in range(7):
            node = mbs.AddNode(NodeRigidBody2D(referenceCoordinates=[0.0, 0.0, 0.0],
                                               initialCoordinates=poses[b].tolist(),
                                               initialVelocities=velocities[b].tolist()))
            body = mbs.AddObject(ObjectRigidBody2D(nodeNumber=node, mass=float(layout.masses[b]),
                                                   inertia=float(layout.inertias[b])))
            self._nodes.append(node)
            self._bodies.append(body)
        for j in range(6):
            on_prox, on_dist = layout.joint_points(j)
            prox, dist = JOINTS[j][0], JOINTS[j][1]
            m0 = mbs.AddMarker(MarkerBodyPosition(bodyNumber=self._bodies[prox],
                                                  localPosition=[on_prox[0], on_prox[1], 0.0]))
            m1 = mbs.AddMarker(MarkerBodyPosition(bodyNumber=self._bodies[dist],
                                                  localPosition=[on_dist[0], on_dist[1], 0.0]))
            mbs.AddObject(ObjectJointRevolute2D(markerNumbers=[m0, m1]))
        # gravity + joint torques + pushes: one generalized force vector on all 21 coordinates
        self._gravity_force = np.zeros(21)
        self._gravity_force[1::3] = -layout.masses * GRAVITY
        self._torque_map = np.zeros((21, 6))  # generalized force = torque_map @ tau (conventions.md)
        self._torque_map[2::3, :] = JOINT_MATRIX.T
        # One mass-less ObjectGenericODE2 per group of bodies carries these forces (HAT, left leg, right leg).
        # exudyn differentiates such an object numerically for every Newton Jacobian, over all its coordinates,
        # although its force is constant within a step: one object over all 21 coordinates cost 43 evaluations
        # of a 21-coordinate force, these three 7 + 19 + 19 evaluations of 3- and 9-coordinate ones. Every
        # coordinate still gets its force from exactly one such object, ahead of all connectors in exudyn's
        # object order, so the residual and the Jacobian are the same to the bit.
        self._force = self._gravity_force.copy()  # the generalized forces of the coming step (_begin_step)
        self._force_groups = []  # (object, view of its coordinates in self._force: written every step)
        for bodies in _FORCE_GROUP_BODIES:
            coordinates = slice(3 * bodies[0], 3 * bodies[-1] + 3)
            obj = mbs.AddObject(ObjectGenericODE2(nodeNumbers=[self._nodes[b] for b in bodies],
                                                  forceVector=self._gravity_force[coordinates].tolist()))
            self._force_groups.append((obj, self._force[coordinates]))
        tag = f"m{next(_instance_counter)}"
        ground = mbs.AddObject(ObjectGround())
        ground_marker = mbs.AddMarker(MarkerBodyPosition(bodyNumber=ground, localPosition=[0.0, 0.0, 0.0]))
        self.contact = None
        if cfg.contact.enabled:
            self.contact = GroundContact(mbs, ground_marker, [self._bodies[b] for b in CONTACT_BODIES],
                                         layout.contact_local, cfg.contact, self.terrain, tag)
        self.ligaments = Ligaments(mbs, self._nodes, cfg.ligaments) if cfg.ligaments.enabled else None
        mbs.Assemble()
        if self.contact is not None:
            for i, p in enumerate(self._contact_positions(poses)):
                self.contact.set_line(i, self.terrain.segment_index(p[0]))
        self._settings = _simulation_settings(cfg)
        self._solver = exu.MainSolverImplicitSecondOrder()
        if not self._solver.InitializeSolver(mbs, self._settings):
            raise MechanicsError(f"exudyn solver initialisation failed: {self._solver.GetErrorString()}")
        # SolveSteps requests a new Jacobian on every call (docs/mechanics.md, Speed); this replacement of the
        # solver's InitializeStep keeps the previous one unless it is known to be stale (see step()).
        self._refresh_jacobian = True
        self._extra_iterations = 0  # Newton iterations beyond _MIN_ITERATIONS since the last Jacobian
        self._jacobians = 0  # exudyn's Jacobian count after the last step
        # References into the solver and the system (pybind returns the C++ members themselves, not copies:
        # writing a field of self._it writes the solver's iteration data). Reading a field costs about 0.1 us,
        # writing one about 0.7 us, so the per-step code below writes only what it must.
        self._it = self._solver.it
        self._conv = self._solver.conv
        self._system_data = mbs.systemData
        self._max_step = self._it.maxStepSize  # the step SolveSteps starts every call with (1 ms)
        self._controller: Callable[[], np.ndarray | list[float] | None] | None = None  # of the current run()
        self._interval_end = 0.0  # run(): end time of the 1 ms step in progress
        self._callback_error: BaseException | None = None  # run(): what the solver callback raised
        self._exchange: compiled.CompiledExchange | None = None  # of the current run_compiled()
        self._complete_step: Callable[[], None] = self._controller_exchange  # run()'s or run_compiled()'s exchange
        self._compiled_force_views: tuple | None = None  # (exchange, [(object, view of exchange.force)])
        if cfg.reuse_jacobian:
            self._solver.SetUserFunctionInitializeStep(mbs, self._initialize_step)
        # generalized force vector written every step: gravity, plus the joint torques on the 7 angle
        # coordinates (each a sum of at most two torques, conventions.md), plus the pushes on the HAT x
        self._angle_torques = []  # per body: (i, sign_i, j, sign_j), j = -1 for a body with a single torque
        for b in range(7):
            terms = [(j, float(JOINT_MATRIX[j, b])) for j in range(6) if JOINT_MATRIX[j, b] != 0.0]
            self._angle_torques.append((*terms[0], *(terms[1] if len(terms) > 1 else (-1, 0.0))))
        self._contact_feet = [(3 * foot, [float(layout.contact_local[i][0]) for i in points])
                              for foot, points in ((L_FOOT, (0, 1)), (R_FOOT, (2, 3)))]
        self._hip_local = (float(layout.distal[HAT][0]), float(layout.distal[HAT][1]))
        self._build_sensor_maps()

    def _initialize_step(self, solver: exu.MainSolverImplicitSecondOrder, mbs: exu.MainSystem,
                         settings: exu.SimulationSettings) -> bool:
        """Replaces CSolverBase::InitializeStep in step() (no pre-step function, no output): advance the time
        and keep modified Newton's Jacobian from the previous step unless a refresh is due."""
        solver.UpdateCurrentTime(mbs, settings)
        self._system_data.SetTime(self._it.currentTime)
        if not self._refresh_jacobian:
            self._conv.jacobianUpdateRequested = False  # SolveSteps requests one on every call
        return True

    def _build_sensor_maps(self) -> None:
        """The weights of the sensor quantities that are sums over the bodies (sensor_sums())."""
        masses = self.layout.masses.tolist()
        m = self.total_mass
        self._com_weights = [mb / m for mb in masses]
        self._potential_weights = [mb * GRAVITY for mb in masses]
        self._kinetic_weights = [0.5 * w for mb, inertia in zip(masses, self.layout.inertias.tolist(), strict=True)
                                 for w in (mb, mb, inertia)]
        # per joint: (proximal, distal angle coordinate, constant, sign) of phi = constant + sign * (a_d - a_p)
        self._joint_coordinates = [(3 * prox + 2, 3 * dist + 2, constant, sign)
                                   for prox, dist, constant, sign, _kind in JOINTS]

    def sensor_sums(self, ql: list[float], qtl: list[float]) -> tuple[list[float], list[float]]:
        """The sensor quantities linear in q and q_t, from the coordinates as lists: ([6 joint angles, trunk
        pitch, com x, com y, potential energy], [6 joint rates, trunk pitch rate, com vx, com vy]).

        Every sum is written out in a fixed order (bodies 0..6, left to right), so that the compiled exchange
        step (orchestration/native/exchange.c, rw_sensor_sums) computes the same bits; a BLAS product would
        choose its own order."""
        angles, rates = [], []
        for i_prox, i_dist, constant, sign in self._joint_coordinates:
            angles.append(constant + sign * (ql[i_dist] - ql[i_prox]))
            rates.append(sign * (qtl[i_dist] - qtl[i_prox]))
        angles.append(-ql[2])
        rates.append(-qtl[2])
        cx = cy = vx = vy = potential = 0.0
        for b, (w, g) in enumerate(zip(self._com_weights, self._potential_weights, strict=True)):
            cx += w * ql[3 * b]
            cy += w * ql[3 * b + 1]
            vx += w * qtl[3 * b]
            vy += w * qtl[3 * b + 1]
            potential += g * ql[3 * b + 1]
        angles += [cx, cy, potential]
        rates += [vx, vy]
        return angles, rates

    def kinetic_energy(self) -> float:
        """Kinetic energy of the 7 bodies (J), summed in coordinate order (as the compiled exchange step)."""
        energy = 0.0
        for w, v in zip(self._kinetic_weights, self._qt.tolist(), strict=True):
            energy += w * (v * v)
        return energy

    def _contact_positions(self, poses: np.ndarray) -> list[tuple[float, float]]:
        out = []
        for b, lx in zip(CONTACT_BODIES, self.layout.contact_local[:, 0], strict=True):
            x, y, a = poses[b]
            out.append((x + lx * math.cos(a), y + lx * math.sin(a)))
        return out

    # ------------------------------------------------------------------ stepping
    @property
    def time(self) -> float:
        """Simulated time in s: step count times 1 ms (never accumulated)."""
        return self._step_index * STEP_S

    @property
    def step_index(self) -> int:
        """Number of 1 ms steps taken."""
        return self._step_index

    def step(self, torques: np.ndarray) -> None:
        """Advance exactly 1 ms with the 6 joint torques (N m, conventions.md order and sign) held."""
        self._begin_step(torques)
        n = self._step_index
        it = self._it
        # exact times, never accumulated; the start time only needs writing when the last step's end time
        # (exudyn's start + step) is not already n h in floating point
        start = n * STEP_S
        if it.currentTime != start:
            it.currentTime = start
        it.endTime = (n + 1) * STEP_S
        try:
            ok = self._solver.SolveSteps(self.mbs, self._settings)
        except Exception as exc:  # exudyn raises on user-function or system errors
            raise MechanicsError(f"exudyn step at t = {self.time:.3f} s failed: {exc}") from exc
        if not ok:
            raise MechanicsError(f"exudyn step at t = {self.time:.3f} s failed: {self._solver.GetErrorString()}")
        self._finish_step()

    def run(self, controller: Callable[[], np.ndarray | list[float] | None], max_steps: int) -> int:
        """Advance up to ``max_steps`` steps of 1 ms inside one exudyn solver call; returns the steps taken.

        ``controller()`` is called before every step, with the body at ``time`` (read ``sensors()``,
        ``fall_reason()``, ``time`` as after ``step``), and returns the 6 joint torques for that step (an array, or
        a list of 6 floats) or None to stop; it must not step this Mechanics itself. After the last step it is not
        called again. The trajectory is bitwise the same as ``step`` with the same torques (tested), but the
        per-step cost is lower: the
        exchange happens inside the solver's step callback, so there is no solver call per step, and the time
        and Jacobian bookkeeping that SolveSteps would reset on every call is only written when it changes.

        Exceptions of the controller propagate unchanged; the Mechanics is then at the time of that call and
        can be stepped on. A failed solver step raises MechanicsError as in ``step``.
        """
        start_index = self._step_index
        if not self.config.reuse_jacobian:
            # exudyn's own InitializeStep is in place (and cannot be put back once replaced): plain steps
            while self._step_index - start_index < max_steps:
                torques = controller()
                if torques is None:
                    break
                self.step(torques)
            return self._step_index - start_index
        if max_steps <= 0:
            return 0
        torques = controller()
        if torques is None:
            return 0
        self._begin_step(torques)
        n = self._step_index
        it = self._it
        it.currentTime = n * STEP_S
        it.endTime = (start_index + max_steps) * STEP_S  # SolveSteps returns after the last step
        self._interval_end = (n + 1) * STEP_S
        self._controller = controller
        self._callback_error = None
        self._complete_step = self._controller_exchange
        self._solver.SetUserFunctionInitializeStep(self.mbs, self._run_initialize_step)
        try:
            ok = self._solver.SolveSteps(self.mbs, self._settings)
        except BaseException as exc:
            if exc is not self._callback_error:  # an exudyn error (a raise in the callback keeps its type)
                raise MechanicsError(f"exudyn step at t = {self.time:.3f} s failed: {exc}") from exc
            if isinstance(exc, _StopRun):
                return self._step_index - start_index
            raise
        finally:
            self._controller = None
            self._solver.SetUserFunctionInitializeStep(self.mbs, self._initialize_step)
        if not ok:
            raise MechanicsError(f"exudyn step at t = {self.time:.3f} s failed: {self._solver.GetErrorString()}")
        self._finish_step()
        return self._step_index - start_index

    def _run_initialize_step(self, solver: exu.MainSolverImplicitSecondOrder, mbs: exu.MainSystem,
                             settings: exu.SimulationSettings) -> bool:
        """The InitializeStep of run(): called by exudyn before every solver step (including the retries and
        sub-steps of a halved step). At the end of a 1 ms step it does what step() does between two SolveSteps
        calls (finish the step, ask the controller, set the forces: _controller_exchange in run(), the compiled
        step in run_compiled()) and restarts the time and Jacobian
        bookkeeping exactly as a new SolveSteps call would; then it advances the time as
        CSolverImplicitSecondOrderTimeInt::UpdateCurrentTime does with adaptive steps (the step is clipped to end
        at the end of the 1 ms), here against the end of the 1 ms step instead of the solver's end time, which
        must stay at the end of the run for SolveSteps to go on."""
        try:
            it, conv = self._it, self._conv
            t = it.currentTime
            if t >= self._interval_end - 1e-10:  # SolveSteps' end-of-loop test: this 1 ms step is complete
                self._complete_step()  # the exchange; raises _StopRun to end the run
                n = self._step_index
                t = n * STEP_S
                end = self._interval_end = (n + 1) * STEP_S
                dt = self._max_step  # SolveSteps starts every call with the full step
                # SolveSteps requests a Jacobian on every call and _initialize_step withdraws the request unless a
                # refresh is due; after a converged Newton the request is already off
                if self._refresh_jacobian:
                    conv.jacobianUpdateRequested = True
                elif conv.jacobianUpdateRequested:
                    conv.jacobianUpdateRequested = False
            else:  # the next sub-step of a halved step, or a retry (exudyn has reset the time to its start)
                end = self._interval_end
                dt = it.currentStepSize
                if not self._refresh_jacobian and conv.jacobianUpdateRequested:
                    conv.jacobianUpdateRequested = False
            if t + dt > end:
                dt = end - t
            if dt != it.currentStepSize:
                it.currentStepSize = dt
            t += dt
            it.currentTime = t
            self._system_data.SetTime(t)
        except BaseException as exc:
            self._callback_error = exc
            raise
        return True

    def _controller_exchange(self) -> None:
        """The end of a 1 ms step in run(): what step() does between two SolveSteps calls."""
        self._finish_step()
        torques = self._controller()
        if torques is None:
            raise _StopRun
        self._begin_step(torques)

    # ------------------------------------------------------------------ compiled exchange step
    def step_tables(self) -> compiled.StepTables:
        """The constants of this body's per-step logic, for a compiled twin of it (mechanics/compiled.py)."""
        cfg = self.config
        return compiled.StepTables(
            gravity_force=self._gravity_force.tolist(),
            com_weights=list(self._com_weights),
            potential_weights=list(self._potential_weights),
            kinetic_weights=list(self._kinetic_weights),
            joint_coordinates=list(self._joint_coordinates),
            angle_torques=list(self._angle_torques),
            foot_bases=[b for b, _ in self._contact_feet],
            point_local_x=[lx for _, points in self._contact_feet for lx in points],
            hip_local=self._hip_local,
            fall_hip_height_m=cfg.fall_hip_height_m,
            fall_trunk_pitch_rad=cfg.fall_trunk_pitch_rad,
            pushes=list(self._push_schedule),
            min_iterations=_MIN_ITERATIONS,
            jacobian_cost_iterations=_JACOBIAN_COST_ITERATIONS,
            ligaments=self.ligaments.watch_list() if self.ligaments is not None else [],
            ligament_margin=(ligaments_module.ACTIVATION_MARGIN_RAD, ligaments_module.ACTIVATION_LOOKAHEAD_S),
            contact_clearance=(contact_module.ACTIVATION_CLEARANCE_M, contact_module.ACTIVATION_LOOKAHEAD_S),
        )

    def discrete_state(self) -> dict:
        """The discrete state the per-step logic carries from step to step (for a compiled twin to start from)."""
        c = self.contact
        return {
            "refresh_jacobian": self._refresh_jacobian, "jacobians": self._jacobians,
            "extra_iterations": self._extra_iterations, "forces": [tuple(f) for f in self._forces],
            "points": list(self._contact_points),
            "segment": list(c.segment) if c else [-1] * 4, "mode": list(c.mode) if c else [1.0] * 4,
            "anchor": list(c.anchor) if c else [(0.0, 0.0)] * 4, "anchor_t": list(c._anchor_t) if c else [0.0] * 4,
            "lines": list(c.lines) if c else [(1.0, 0.0, 0.0)] * 4, "contact_active": list(c.active) if c else [0] * 4,
            "ligament_active": list(self.ligaments.active) if self.ligaments else [],
        }

    def run_compiled(self, exchange: compiled.CompiledExchange, max_steps: int) -> int:
        """``run`` with the exchange step in compiled code: before every 1 ms step exudyn calls back, the body's
        coordinates go to ``exchange.step``, which does what ``_finish_step``, the controller and ``_begin_step``
        do in ``run`` (the same bits, tested), and what it decided (forces, contact and connector state) goes
        to exudyn. Returns the steps taken; after it the Mechanics is at the last state, as after ``run``.

        A stop (``STOP``: a fall, an FMU outcome, a margin error) ends the run like a controller returning None;
        the exchange says why. Needs ``reuse_jacobian`` (the default)."""
        if not self.config.reuse_jacobian:
            raise MechanicsError("run_compiled needs MechanicsConfig.reuse_jacobian = True")
        start_index = self._step_index
        if max_steps <= 0:
            return 0
        it = self._it
        if exchange.tick():
            self._adopt_compiled(exchange)
            return 0
        bits = exchange.step(0, it.newtonJacobiCount, it.newtonSteps, 0)
        if bits & compiled.STOP:
            self._adopt_compiled(exchange)
            return 0
        self._write_compiled_forces(exchange)
        self._refresh_jacobian = bool(bits & compiled.REFRESH_JACOBIAN)
        n = self._step_index
        it.currentTime = n * STEP_S
        it.endTime = (start_index + max_steps) * STEP_S
        self._interval_end = (n + 1) * STEP_S
        self._exchange = exchange
        self._callback_error = None
        self._complete_step = self._compiled_exchange
        self._solver.SetUserFunctionInitializeStep(self.mbs, self._run_initialize_step)
        stopped = False
        try:
            ok = self._solver.SolveSteps(self.mbs, self._settings)
        except BaseException as exc:
            if exc is not self._callback_error:
                raise MechanicsError(f"exudyn step at t = {self.time:.3f} s failed: {exc}") from exc
            if not isinstance(exc, _StopRun):
                raise
            stopped = True
        finally:
            self._exchange = None
            self._solver.SetUserFunctionInitializeStep(self.mbs, self._initialize_step)
        if not stopped:
            if not ok:
                raise MechanicsError(f"exudyn step at t = {self.time:.3f} s failed: {self._solver.GetErrorString()}")
            sd = self._system_data
            exchange.q[:] = sd.GetODE2Coordinates()
            exchange.qt[:] = sd.GetODE2Coordinates_t()
            self._step_index += 1
            bits = exchange.step(1, it.newtonJacobiCount, it.newtonSteps, 1)  # the last state, observed
            if bits & compiled.DISCRETE_CHANGED:
                self._apply_compiled(exchange)
        self._adopt_compiled(exchange)
        return self._step_index - start_index

    def _compiled_exchange(self) -> None:
        """The end of a 1 ms step in run_compiled(): the coordinates to the compiled step, its decisions to exudyn."""
        exchange, it, sd = self._exchange, self._it, self._system_data
        exchange.q[:] = sd.GetODE2Coordinates()
        exchange.qt[:] = sd.GetODE2Coordinates_t()
        self._step_index += 1
        bits = exchange.step(1, it.newtonJacobiCount, it.newtonSteps, 0)
        if bits & compiled.DISCRETE_CHANGED:
            self._apply_compiled(exchange)
        if bits & compiled.STOP or (bits & compiled.TICK and exchange.tick()):
            raise _StopRun
        self._write_compiled_forces(exchange)
        self._refresh_jacobian = bool(bits & compiled.REFRESH_JACOBIAN)

    def _write_compiled_forces(self, exchange: compiled.CompiledExchange) -> None:
        views = self._compiled_force_views
        if views is None or views[0] is not exchange:
            force = exchange.force
            views = self._compiled_force_views = (exchange, [
                (obj, force[3 * bodies[0]:3 * bodies[-1] + 3])
                for (obj, _), bodies in zip(self._force_groups, _FORCE_GROUP_BODIES, strict=True)])
        set_parameter = self.mbs.SetObjectParameter
        for obj, view in views[1]:
            set_parameter(obj, "forceVector", view)

    def _apply_compiled(self, exchange: Any) -> None:
        """Hand the contact and connector state the compiled step decided to exudyn."""
        if self.contact is not None:
            for i in range(4):
                self.contact.adopt(i, int(exchange.segment[i]), (float(exchange.anchor_x[i]),
                                   float(exchange.anchor_y[i])), float(exchange.anchor_t[i]),
                                   float(exchange.mode[i]), bool(exchange.contact_active[i]))
        if self.ligaments is not None:
            for k in range(len(self.ligaments.active)):
                self.ligaments.adopt(k, bool(exchange.ligament_active[k]))

    def _adopt_compiled(self, exchange: Any) -> None:
        """After run_compiled: the Python state as the compiled step left it (sensors(), fall_reason(), ...)."""
        sd = self._system_data
        self._q = sd.GetODE2Coordinates()
        self._qt = sd.GetODE2Coordinates_t()
        self._forces = [tuple(f) for f in exchange.forces.tolist()]
        self._contact_points = [tuple(p) for p in exchange.points.tolist()]
        self._apply_compiled(exchange)
        self._refresh_jacobian = bool(exchange.refresh_jacobian)
        self._jacobians = int(exchange.jacobians)
        self._extra_iterations = int(exchange.extra_iterations)
        self._fall = self._check_fall(self._q.tolist(), self._qt.tolist())

    def _begin_step(self, torques: np.ndarray | list[float]) -> None:
        """Write the generalized forces of the coming step and decide whether it starts with a new Jacobian."""
        if type(torques) is list and len(torques) == 6:
            t = torques  # the master's form (ndarray.tolist() of the FMU outputs): no round trip through numpy
        else:
            tau = np.asarray(torques, dtype=float)
            if tau.shape != (6,):
                raise ValueError(f"Mechanics.step(torques): shape {tau.shape}, expected (6,)")
            t = tau.tolist()
        # gravity + S^T tau + pushes, with the same floating-point operations as the matrix form
        # gravity + torque_map @ tau: every angle coordinate gets 0 + (+-tau_i [+- tau_j]), exactly
        force = self._force
        force[2::3] = [0.0 + (si * t[i] + sj * t[j]) if j >= 0 else 0.0 + si * t[i]
                       for i, si, j, sj in self._angle_torques]
        n = self._step_index
        push_x = 0.0
        for start, stop, push in self._push_schedule:
            if start <= n < stop:
                push_x += push
        force[0] = push_x
        set_parameter = self.mbs.SetObjectParameter
        for obj, view in self._force_groups:
            set_parameter(obj, "forceVector", view)
        # a Jacobian refresh is due after a discrete contact change (_read_state) or once the extra
        # iterations paid for the old Jacobian would have bought a new one
        it = self._it
        jacobians = it.newtonJacobiCount
        if jacobians != self._jacobians:
            self._jacobians = jacobians
            self._extra_iterations = 0
        self._extra_iterations += max(it.newtonSteps - _MIN_ITERATIONS, 0)
        if self._extra_iterations >= _JACOBIAN_COST_ITERATIONS:
            self._refresh_jacobian = True

    def _finish_step(self) -> None:
        self._step_index += 1
        self._refresh_jacobian = False
        self._read_state()

    def _read_state(self) -> None:
        """Read q, q_t and contact forces once; update the contact's discrete state and the fall check."""
        sd = self._system_data
        self._q = q = sd.GetODE2Coordinates()
        self._qt = qt = sd.GetODE2Coordinates_t()
        ql, qtl = q.tolist(), qt.tolist()
        positions, velocities, marker_velocities = [], [], []
        cos, sin = math.cos, math.sin
        for b, heel_and_ball in self._contact_feet:
            x, y, a = ql[b], ql[b + 1], ql[b + 2]
            vx, vy, w = qtl[b], qtl[b + 1], qtl[b + 2]
            ca, sa = cos(a), sin(a)
            for lx in heel_and_ball:
                c, s = lx * ca, lx * sa
                positions.append((x + c, y + s))  # = exudyn's marker position, bit for bit
                velocities.append((vx - s * w, vy + c * w))
                # exudyn's marker velocity, v + A (omega x l): the same value up to the rounding of the products,
                # which the contact law must reproduce exactly; the switching decisions keep the form above
                wl = w * lx
                marker_velocities.append((vx - sa * wl, vy + ca * wl))
        self._contact_points = positions
        if self.contact is not None:
            self._forces, changed = self.contact.update(self.mbs, positions, velocities, marker_velocities)
            if changed:
                self._refresh_jacobian = True
        else:
            self._forces = _NO_FORCES
        if self.ligaments is not None:
            self.ligaments.update(ql, qtl)
        self._fall = self._check_fall(ql, qtl)

    def _check_fall(self, ql: list[float], qtl: list[float]) -> str | None:
        """The cheap fall criteria of MechanicsConfig on the state just read."""
        cfg = self.config
        if not math.isfinite(sum(ql) + sum(qtl)):
            return "non-finite body state"
        x, y, a = ql[0], ql[1], ql[2]
        dx, dy = self._hip_local
        ca, sa = math.cos(a), math.sin(a)
        hx, hy = x + dx * ca - dy * sa, y + dx * sa + dy * ca
        height = hy - self.terrain.height_at(hx)
        if height < cfg.fall_hip_height_m:
            return f"hip height {height:.2f} m below {cfg.fall_hip_height_m:.2f} m"
        if abs(a) > cfg.fall_trunk_pitch_rad:
            return (f"trunk pitch {math.degrees(-a):.0f} deg beyond "
                    f"+-{math.degrees(cfg.fall_trunk_pitch_rad):.0f} deg")
        return None

    # ------------------------------------------------------------------ outputs
    def sensors(self) -> Sensors:
        """The body state at ``time`` (conventions.md)."""
        lin, rate = self.sensor_sums(self._q.tolist(), self._qt.tolist())
        (hx, hy), (bx, by), (rhx, rhy), (rbx, rby) = self._forces
        # positional arguments, in the field order of Sensors (keywords cost 0.5 us more per call)
        return Sensors(
            self._step_index * STEP_S,  # time
            np.array(lin[0:6]),  # joint_angle
            np.array(rate[0:6]),  # joint_velocity
            lin[6],  # trunk_pitch
            rate[6],  # trunk_pitch_rate
            np.array((hx + bx, hy + by, rhx + rbx, rhy + rby)).reshape(2, 2),  # grf
            np.array(self._contact_points),  # contact_points
            np.array(lin[7:9]),  # com_position
            np.array(rate[7:9]),  # com_velocity
            self.kinetic_energy(),  # kinetic_energy
            lin[9],  # potential_energy
        )

    def controller_values(self) -> list[float]:
        """The sensor values a controller reads at every step, as a list of 17 floats: the 6 joint angles, the 6
        joint velocities, trunk pitch, trunk pitch rate, the vertical ground force on the left and on the right
        foot, and the centre-of-mass x: the same numbers as the fields of ``sensors()``, bit for bit, at about a
        quarter of its cost (no Sensors record with its seven arrays is built)."""
        angles, rate = self.sensor_sums(self._q.tolist(), self._qt.tolist())
        self._linear_values = (self._step_index, angles, rate)  # for channel_values() at the same step
        (_, hy), (_, by), (_, rhy), (_, rby) = self._forces
        return angles[0:6] + rate[0:6] + [angles[6], rate[6], hy + by, rhy + rby, angles[7]]

    def channel_values(self) -> list[float]:
        """The values of the trace channels the mechanics adds (``runs.channels.MECHANICS_CHANNELS``, in order)
        as a list of 37 floats: the same numbers as the fields of ``sensors()`` and ``segment_poses()``, bit for
        bit, without building them (the master records this every recorded step). Cheapest right after
        ``controller_values()`` at the same step, whose sums it reuses."""
        cached = self._linear_values
        if cached is None or cached[0] != self._step_index:
            self.controller_values()
            cached = self._linear_values
        _, lin, rate = cached
        (hx, _), (bx, _), (rhx, _), (rbx, _) = self._forces
        (p0x, p0y), (p1x, p1y), (p2x, p2y), (p3x, p3y) = self._contact_points
        return [lin[7], lin[8], rate[7], rate[8], hx + bx, rhx + rbx, p0x, p0y, p1x, p1y, p2x, p2y, p3x, p3y,
                self.kinetic_energy(), lin[9], *self._q.tolist()]

    def contact_forces(self) -> np.ndarray:
        """(4, 2) force of the ground on left heel, left ball, right heel, right ball (N)."""
        return np.array(self._forces)

    def segment_poses(self) -> np.ndarray:
        """(7, 3) COM x, y and segment angle of each body (body order of conventions.md)."""
        return self._q.reshape(7, 3).copy()

    def coordinates(self) -> tuple[np.ndarray, np.ndarray]:
        """Copies of the 21 ODE2 coordinates and velocities (for determinism checks and tests)."""
        return self._q.copy(), self._qt.copy()

    def hip_position(self) -> tuple[float, float]:
        """World position of the hip joint (lower end of the HAT)."""
        x, y, a = self._q[0:3].tolist()
        d = self.layout.distal[HAT]
        return x + d[0] * math.cos(a) - d[1] * math.sin(a), y + d[0] * math.sin(a) + d[1] * math.cos(a)

    def engine(self) -> dict[str, str | float]:
        """Which exudyn build ran and with which Newton tolerance: what decides the trace's last bits (the build
        is chosen when exudyn is first imported: exudynCPP, or exudynCPPfast with EXUDYN_MODULE=fast)."""
        return {"exudyn": exu.__version__, "module": str(getattr(exu, "_compiledModuleName", "exudynCPP")),
                "newton_relative_tolerance": self.config.newton_relative_tolerance}

    def solver_counts(self) -> tuple[int, int]:
        """Newton iterations and Newton Jacobians (each with its LU factorization) since construction:
        machine-independent cost figures (docs/mechanics.md, timing)."""
        it = self._solver.it
        return int(it.newtonStepsCount), int(it.newtonJacobiCount)

    def fall_reason(self) -> str | None:
        """None while upright, else why the run counts as fallen (limits in MechanicsConfig), checked
        after every step: hip height above the ground below it, trunk pitch, finite state."""
        return self._fall
