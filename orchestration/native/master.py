"""The compiled exchange step as the master uses it: fills struct rw_exchange from a Mechanics, a ControllerFmu,
the trace recorder and the analysis signals, and exposes the views Mechanics.run_compiled works with.

simulation.py drives it; the Python reference path there does the same work in Python (docs/performance.md,
"The native step").
"""

from __future__ import annotations

import ctypes
import functools
from collections.abc import Callable, Sequence

import numpy as np

from reflexwalk.mechanics import STEP_S, Mechanics

from .library import MAX_LIGAMENTS, MAX_PUSHES, NativeUnavailable, load_library

STOP_FALL, STOP_DISCARD, STOP_NONFINITE, STOP_FMU_ERROR, STOP_MECHANICS = 1, 2, 3, 4, 5
CALLS = {1: "fmi2SetReal(inputs) at t = {t:.3f} s", 2: "fmi2DoStep at t = {t:.3f} s",
         3: "fmi2GetReal at t = {t:.3f} s", 4: "fmi2GetInteger"}
N_MECHANICS_CHANNELS = 37


def _as_double_pointer(array: np.ndarray) -> ctypes.POINTER(ctypes.c_double):
    return array.ctypes.data_as(ctypes.POINTER(ctypes.c_double))


class NativeExchange:
    """One run's compiled exchange step (mechanics.compiled.CompiledExchange)."""

    def __init__(self, mech: Mechanics, fmu_handles: dict, *, i_energy: int, schedule: np.ndarray | None,
                 signals: Sequence[np.ndarray], record: bool, every: int, column_source: Sequence[int],
                 trace_time: np.ndarray | None, trace_values: np.ndarray | None,
                 tick: Callable[[], bool]) -> None:
        lib = load_library()
        self._lib = lib
        self._ptr = lib.rw_exchange_new()
        if not self._ptr:
            raise MemoryError("rw_exchange_new")
        x = self._struct = self._ptr.contents
        self._keep: list = []  # arrays whose memory the struct points into
        self._fill_body(mech)
        self._fill_fmu(fmu_handles, i_energy, schedule)
        self._fill_recording(signals, record, every, column_source, trace_time, trace_values,
                             fmu_handles["n_in"] + fmu_handles["n_out"] + fmu_handles["n_int"])
        self.tick = tick
        raw = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_int, ctypes.c_long, ctypes.c_long,
                               ctypes.c_int)(ctypes.cast(lib.rw_exchange_step, ctypes.c_void_p).value)
        self._raw = raw
        self.step = functools.partial(raw, ctypes.cast(self._ptr, ctypes.c_void_p))
        # views into the struct (mechanics.compiled.CompiledExchange and Mechanics._apply_compiled)
        view = np.ctypeslib.as_array
        self.q, self.qt, self.force = view(x.q), view(x.qt), view(x.force)
        self.segment, self.mode = view(x.segment), view(x.mode)
        self.anchor_x, self.anchor_y, self.anchor_t = view(x.anchor_x), view(x.anchor_y), view(x.anchor_t)
        self.contact_active = view(x.contact_active)
        self.ligament_active = view(x.lig_active)[: x.n_ligaments]
        self.forces, self.points = view(x.forces), view(x.points)

    # ------------------------------------------------------------------ set-up
    def _fill_body(self, mech: Mechanics) -> None:
        x, tables, state = self._struct, mech.step_tables(), mech.discrete_state()
        q, qt = mech.coordinates()
        x.q[:] = q.tolist()
        x.qt[:] = qt.tolist()
        x.gravity[:] = tables.gravity_force
        x.com_w[:] = tables.com_weights
        x.pot_w[:] = tables.potential_weights
        x.kin_w[:] = tables.kinetic_weights
        for j, (i_prox, i_dist, c, s) in enumerate(tables.joint_coordinates):
            x.joint_prox[j], x.joint_dist[j], x.joint_c[j], x.joint_s[j] = i_prox, i_dist, c, s
        for b, (i, si, j, sj) in enumerate(tables.angle_torques):
            x.angle_i[b], x.angle_si[b], x.angle_j[b], x.angle_sj[b] = i, si, j, sj
        x.foot_base[:] = tables.foot_bases
        x.point_lx[:] = tables.point_local_x
        x.hip_dx, x.hip_dy = tables.hip_local
        x.fall_hip_height, x.fall_trunk_pitch = tables.fall_hip_height_m, tables.fall_trunk_pitch_rad
        # terrain
        terrain = mech.terrain
        lines = np.array([terrain.line(i) for i in range(len(terrain.segment_slopes))], dtype=float)
        breaks = [np.ascontiguousarray(a, dtype=float) for a in (terrain.x_breaks, terrain.h_breaks,
                                                                terrain.segment_slopes, lines.ravel())]
        if not self._lib.rw_exchange_set_terrain(self._ptr, len(breaks[0]), *map(_as_double_pointer, breaks)):
            raise MemoryError("rw_exchange_set_terrain")
        x.single_line = int(terrain.is_single_line)
        x.flat = int(terrain.is_single_line and terrain.line(0) == (1.0, 0.0, 0.0))
        # contact
        p = mech.config.contact
        x.contact_enabled = int(mech.contact is not None)
        x.k_n, x.v_n_max = p.normal_stiffness, p.normal_relaxation_speed
        x.k_t, x.v_t_max = p.tangential_stiffness, p.tangential_relaxation_speed
        x.mu_slide, x.mu_stick, x.stick_speed, x.v_reg = p.mu_slide, p.mu_stick, p.stick_speed, \
            p.slide_regularization_speed
        x.clearance, x.lookahead = tables.contact_clearance
        for i in range(4):
            x.segment[i] = state["segment"][i]
            x.mode[i] = state["mode"][i]
            x.anchor_x[i], x.anchor_y[i] = state["anchor"][i]
            x.anchor_t[i] = state["anchor_t"][i]
            x.line_c[i], x.line_s[i], x.line_e[i] = state["lines"][i]
            x.contact_active[i] = int(state["contact_active"][i])
            x.forces[i][0], x.forces[i][1] = state["forces"][i]
            x.points[i][0], x.points[i][1] = state["points"][i]
        # ligaments
        if len(tables.ligaments) > MAX_LIGAMENTS:
            raise NativeUnavailable(f"{len(tables.ligaments)} ligaments: the compiled step holds {MAX_LIGAMENTS}")
        x.n_ligaments = len(tables.ligaments)
        for k, (i_prox, i_dist, c, s, low, up, joint) in enumerate(tables.ligaments):
            x.lig_prox[k], x.lig_dist[k], x.lig_c[k], x.lig_s[k] = i_prox, i_dist, c, s
            x.lig_lower[k], x.lig_upper[k], x.lig_joint[k] = low, up, joint
            x.lig_active[k] = int(state["ligament_active"][k])
        x.lig_margin, x.lig_lookahead = tables.ligament_margin
        # pushes
        if len(tables.pushes) > MAX_PUSHES:
            raise NativeUnavailable(f"{len(tables.pushes)} pushes: the compiled step holds {MAX_PUSHES}")
        x.n_pushes = len(tables.pushes)
        for k, (start, stop, force) in enumerate(tables.pushes):
            x.push_start[k], x.push_stop[k], x.push_force[k] = start, stop, force
        # Jacobian reuse and time
        x.refresh_jacobian = int(state["refresh_jacobian"])
        x.jacobians, x.extra_iterations = state["jacobians"], state["extra_iterations"]
        x.min_iterations, x.jacobian_cost_iterations = tables.min_iterations, tables.jacobian_cost_iterations
        x.step_index = mech.step_index
        x.h = STEP_S

    def _fill_fmu(self, handles: dict, i_energy: int, schedule: np.ndarray | None) -> None:
        x = self._struct
        for name in ("component", "set_real", "get_real", "get_integer", "do_step", "vr_in", "vr_out", "vr_int"):
            setattr(x, name, handles[name])
        x.n_in, x.n_out, x.n_int = handles["n_in"], handles["n_out"], handles["n_int"]
        x.u = ctypes.cast(handles["u"], ctypes.POINTER(ctypes.c_double))
        x.y = ctypes.cast(handles["y"], ctypes.POINTER(ctypes.c_double))
        if handles["limb"] is not None:
            x.limb = ctypes.cast(handles["limb"], ctypes.POINTER(ctypes.c_int))
        x.i_energy = i_energy
        if schedule is not None:
            schedule = np.ascontiguousarray(schedule, dtype=float)
            self._keep.append(schedule)
            x.schedule = _as_double_pointer(schedule)
            x.n_schedule = schedule.shape[0]

    def _fill_recording(self, signals: Sequence[np.ndarray], record: bool, every: int,
                        column_source: Sequence[int], trace_time: np.ndarray | None,
                        trace_values: np.ndarray | None, n_fmu_values: int) -> None:
        x = self._struct
        for k, array in enumerate(signals):
            if array.dtype != np.float64 or not array.flags.c_contiguous:
                raise ValueError("analysis signals must be contiguous float64 arrays")
            x.signals[k] = _as_double_pointer(array)
        self._keep.extend(signals)
        x.signal_capacity = min(len(a) for a in signals)
        x.record = int(record)
        if record:
            columns = np.ascontiguousarray(column_source, dtype=np.intc)
            source = np.zeros(n_fmu_values + N_MECHANICS_CHANNELS)
            if trace_values is None or trace_time is None or not trace_values.flags.c_contiguous:
                raise ValueError("recording needs contiguous trace arrays")
            self._keep += [columns, source, trace_time, trace_values]
            x.every, x.n_columns = every, len(columns)
            x.column_source = columns.ctypes.data_as(ctypes.POINTER(ctypes.c_int))
            x.source = _as_double_pointer(source)
            x.trace_time = _as_double_pointer(trace_time)
            x.trace_values = _as_double_pointer(trace_values)
            x.trace_capacity = trace_values.shape[0]

    # ------------------------------------------------------------------ outcome
    @property
    def refresh_jacobian(self) -> int:
        return self._struct.refresh_jacobian

    @property
    def jacobians(self) -> int:
        return self._struct.jacobians

    @property
    def extra_iterations(self) -> int:
        return self._struct.extra_iterations

    @property
    def rows(self) -> int:
        """Trace rows written so far."""
        return self._struct.rows

    @property
    def stop(self) -> int:
        return self._struct.stop

    @property
    def step_index(self) -> int:
        return self._struct.step_index

    @property
    def message(self) -> str:
        return self._struct.message.decode("utf-8", "replace")

    @property
    def fall_reason(self) -> str:
        return self._struct.fall_reason.decode("utf-8", "replace")

    def failed_call(self) -> tuple[str, int]:
        """The FMI call that failed (RW_STOP_FMU_ERROR) as the Python path names it, and its status."""
        x = self._struct
        return CALLS[x.fmu_call].format(t=x.step_index * x.h), x.fmu_status

    def close(self) -> None:
        if self._ptr:
            self._lib.rw_exchange_free(self._ptr)
            self._ptr = None

    def __del__(self) -> None:
        self.close()
