"""The Mechanics object: builds the exudyn model of the 7-segment body and steps it by 1 ms.

Formulation (exudyn_notes section 1): 7 ObjectRigidBody2D (node coordinates x, y and the segment
angle, absolute: reference coordinates are zero) + 6 ObjectJointRevolute2D, i.e. 21 ODE2 + 12
algebraic equations, integrated by implicit generalized-alpha with one step per 1 ms and modified
Newton. Gravity, the 6 held joint torques and the pushes enter through a single ObjectGenericODE2
(no mass) whose forceVector is written once per step. Contact (contact.py) and ligaments
(ligaments.py) are connectors with symbolic user functions, evaluated inside the solver.
"""

from __future__ import annotations

import itertools
import math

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

from .config import STEP_S, MechanicsConfig
from .contact import GroundContact
from .errors import MechanicsError
from .kinematics import (
    CONTACT_BODIES,
    HAT,
    JOINT_MATRIX,
    JOINT_OFFSET,
    JOINTS,
    L_FOOT,
    R_FOOT,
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


def _simulation_settings(cfg: MechanicsConfig) -> exu.SimulationSettings:
    """Headless, single-threaded, no files; GA with one step per 1 ms (exudyn_notes section 4)."""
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
        k_y * sum(max(depth_i, 0)) (facts section 2), carries the body weight; the other point of the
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
        self._force_object = mbs.AddObject(ObjectGenericODE2(nodeNumbers=self._nodes,
                                                             forceVector=self._gravity_force.tolist()))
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
        # SolveSteps requests a new Jacobian on every call (exudyn_notes pitfall 5); this replacement of the
        # solver's InitializeStep keeps the previous one unless it is known to be stale (see step()).
        self._refresh_jacobian = True
        self._extra_iterations = 0  # Newton iterations beyond _MIN_ITERATIONS since the last Jacobian
        self._jacobians = 0  # exudyn's Jacobian count after the last step
        self._conv = self._solver.conv  # a reference into the solver
        if cfg.reuse_jacobian:
            self._solver.SetUserFunctionInitializeStep(mbs, self._initialize_step)
        self._contact_frames = [(3 * b, float(p[0])) for b, p in zip(CONTACT_BODIES, layout.contact_local,
                                                                        strict=True)]
        self._hip_local = (float(layout.distal[HAT][0]), float(layout.distal[HAT][1]))
        self._build_sensor_maps()

    def _initialize_step(self, solver: exu.MainSolverImplicitSecondOrder, mbs: exu.MainSystem,
                         settings: exu.SimulationSettings) -> bool:
        """Replaces CSolverBase::InitializeStep (no pre-step function, no output): advance the time and
        keep modified Newton's Jacobian from the previous step unless a refresh is due."""
        solver.UpdateCurrentTime(mbs, settings)
        mbs.systemData.SetTime(solver.it.currentTime)
        if not self._refresh_jacobian:
            self._conv.jacobianUpdateRequested = False
        return True

    def _build_sensor_maps(self) -> None:
        """Linear maps from q (21) and q_t (21) to the sensor quantities that are linear in them."""
        masses = self.layout.masses
        m = self.total_mass
        pos = np.zeros((10, 21))  # rows: 6 joint angles, trunk pitch, com x, com y, potential energy
        pos[0:6, 2::3] = JOINT_MATRIX
        pos[6, 2] = -1.0
        pos[7, 0::3] = masses / m
        pos[8, 1::3] = masses / m
        pos[9, 1::3] = masses * GRAVITY
        self._position_map = pos
        self._position_offset = np.concatenate((JOINT_OFFSET, np.zeros(4)))
        self._velocity_map = pos[:9].copy()  # same rows for rates (no constant part)
        self._kinetic_weights = 0.5 * np.stack((masses, masses, self.layout.inertias), axis=1).reshape(21)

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
        tau = np.asarray(torques, dtype=float)
        if tau.shape != (6,):
            raise ValueError(f"Mechanics.step(torques): shape {tau.shape}, expected (6,)")
        force = self._gravity_force + self._torque_map @ tau
        n = self._step_index
        for start, stop, push in self._push_schedule:
            if start <= n < stop:
                force[0] += push
        self.mbs.SetObjectParameter(self._force_object, "forceVector", force)
        solver = self._solver
        it = solver.it  # a copy; its counters are those after the previous step
        # a Jacobian refresh is due after a discrete contact change (_read_state) or once the extra
        # iterations paid for the old Jacobian would have bought a new one
        if it.newtonJacobiCount != self._jacobians:
            self._jacobians = it.newtonJacobiCount
            self._extra_iterations = 0
        self._extra_iterations += max(it.newtonSteps - _MIN_ITERATIONS, 0)
        if self._extra_iterations >= _JACOBIAN_COST_ITERATIONS:
            self._refresh_jacobian = True
        it.currentTime = n * STEP_S  # exact times, never accumulated
        it.endTime = (n + 1) * STEP_S
        solver.it = it
        try:
            ok = solver.SolveSteps(self.mbs, self._settings)
        except Exception as exc:  # exudyn raises on user-function or system errors
            raise MechanicsError(f"exudyn step at t = {self.time:.3f} s failed: {exc}") from exc
        if not ok:
            raise MechanicsError(f"exudyn step at t = {self.time:.3f} s failed: {solver.GetErrorString()}")
        self._step_index = n + 1
        self._refresh_jacobian = False
        self._read_state()

    def _read_state(self) -> None:
        """Read q, q_t and contact forces once; update the contact's discrete state and the fall check."""
        sd = self.mbs.systemData
        self._q = q = sd.GetODE2Coordinates()
        self._qt = qt = sd.GetODE2Coordinates_t()
        ql, qtl = q.tolist(), qt.tolist()
        positions, velocities = [], []
        cos, sin = math.cos, math.sin
        for b, lx in self._contact_frames:
            a, w = ql[b + 2], qtl[b + 2]
            c, s = lx * cos(a), lx * sin(a)
            positions.append((ql[b] + c, ql[b + 1] + s))
            velocities.append((qtl[b] - s * w, qtl[b + 1] + c * w))
        self._contact_points = positions
        if self.contact is not None:
            self._forces, changed = self.contact.update(self.mbs, positions, velocities)
            self._refresh_jacobian = self._refresh_jacobian or changed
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
        hx, hy = x + dx * math.cos(a) - dy * math.sin(a), y + dx * math.sin(a) + dy * math.cos(a)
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
        q, qt = self._q, self._qt
        lin = self._position_map @ q + self._position_offset
        rate = self._velocity_map @ qt
        f = self._forces
        return Sensors(
            time=self.time,
            joint_angle=lin[0:6],
            joint_velocity=rate[0:6],
            trunk_pitch=float(lin[6]),
            trunk_pitch_rate=float(rate[6]),
            grf=np.array(((f[0][0] + f[1][0], f[0][1] + f[1][1]), (f[2][0] + f[3][0], f[2][1] + f[3][1]))),
            contact_points=np.array(self._contact_points),
            com_position=lin[7:9],
            com_velocity=rate[7:9],
            kinetic_energy=float(self._kinetic_weights @ (qt * qt)),
            potential_energy=float(lin[9]),
        )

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

    def solver_counts(self) -> tuple[int, int]:
        """Newton iterations and Newton Jacobians (each with its LU factorization) since construction:
        machine-independent cost figures (docs/mechanics.md, timing)."""
        it = self._solver.it
        return int(it.newtonStepsCount), int(it.newtonJacobiCount)

    def fall_reason(self) -> str | None:
        """None while upright, else why the run counts as fallen (limits in MechanicsConfig), checked
        after every step: hip height above the ground below it, trunk pitch, finite state."""
        return self._fall
