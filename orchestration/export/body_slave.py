"""The body FMU's model: the exudyn 7-segment body of one scenario as a pythonfmu Co-Simulation slave.

This file is copied into the FMU (resources/ReflexwalkBody.py) beside a copy of the mechanics package
(resources/reflexwalk_body/) and the scenario's body configuration (resources/body_config.json), written at
export by reflexwalk.export.body_fmu. It needs Python (the importer's process), NumPy and exudyn; nothing of
reflexwalk itself.

One doStep(t_n, h) advances the body from t_n with the 6 input torques held: h / 1 ms steps of
Mechanics.step (h must be a whole number of milliseconds). The outputs are the state at the end of the step,
so a master that steps the controller first and the body second (docs/conventions.md) gets the native
master's walk bit for bit.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real
from pythonfmu.enums import Fmi2Status

try:  # inside the FMU: the bundled copy of the mechanics package
    from reflexwalk_body import (
        STEP_S,
        ContactParameters,
        InitialState,
        Mechanics,
        MechanicsConfig,
        MechanicsError,
        Push,
        TerrainConfig,
    )
except ImportError:  # pragma: no cover - at export time outside the staging folder
    from reflexwalk.mechanics import (
        STEP_S,
        ContactParameters,
        InitialState,
        Mechanics,
        MechanicsConfig,
        MechanicsError,
        Push,
        TerrainConfig,
    )

SIDES = ("left", "right")
JOINTS = ("hip", "knee", "ankle")
TORQUES = [f"{s}.{j}.torque" for s in SIDES for j in JOINTS]
SENSORS = ([f"{s}.{j}.angle" for s in SIDES for j in JOINTS]
           + [f"{s}.{j}.angular_velocity" for s in SIDES for j in JOINTS]
           + ["trunk.pitch", "trunk.pitch_rate", "left.ground_force", "right.ground_force"])
"""The controller FMU's body inputs, in its order: the first 16 of Mechanics.controller_values()."""
SEGMENTS = ("HAT", "left_thigh", "left_shank", "left_foot", "right_thigh", "right_shank", "right_foot")
CONTACT_POINTS = ("left.heel", "left.ball", "right.heel", "right.ball")
CHANNELS = [
    "body.com.x", "body.com.y", "body.com.vx", "body.com.vy",
    "left.ground_force_x", "right.ground_force_x",
    *[f"{p}.{a}" for p in CONTACT_POINTS for a in ("x", "y")],
    "body.energy.kinetic", "body.energy.potential",
    *[f"pose.{seg}.{a}" for seg in SEGMENTS for a in ("x", "y", "angle")],
]
"""Mechanics.channel_values(), in its order (the trace channels of reflexwalk.runs.channels)."""
HIP = ["body.hip.x", "body.hip.y", "body.hip.height"]

_UNIT_OF_PREFIX = {"angle": "rad", "angular_velocity": "rad/s", "pitch": "rad", "pitch_rate": "rad/s",
                   "ground_force": "N", "ground_force_x": "N", "torque": "N.m", "kinetic": "J", "potential": "J",
                   "vx": "m/s", "vy": "m/s"}


def unit_of(name: str) -> str:
    """The SI unit of an output or input name (rad, rad/s, N, N.m, J, m/s, m)."""
    last = name.rsplit(".", 1)[-1]
    return _UNIT_OF_PREFIX.get(last, "m")


def _tuples(value: Any) -> Any:
    """JSON lists back to the tuples the frozen configuration dataclasses hold."""
    return tuple(_tuples(v) for v in value) if isinstance(value, list) else value


def config_from_json(table: dict[str, Any], mechanics: Any = None) -> MechanicsConfig:
    """The MechanicsConfig written by body_fmu.body_config_table, of the classes of the module `mechanics` (by
    default the one this file imported: the FMU's copy)."""
    m = mechanics
    if m is None:
        m = type("Classes", (), dict(MechanicsConfig=MechanicsConfig, TerrainConfig=TerrainConfig, Push=Push,
                                     InitialState=InitialState, ContactParameters=ContactParameters))

    def build(cls: Any, fields: dict[str, Any]) -> Any:
        return cls(**{k: _tuples(v) for k, v in fields.items()})

    return m.MechanicsConfig(terrain=build(m.TerrainConfig, table["terrain"]),
                             pushes=[build(m.Push, p) for p in table["pushes"]],
                             initial=build(m.InitialState, table["initial"]),
                             contact=build(m.ContactParameters, table["contact"]))


class ReflexwalkBody(Fmi2Slave):
    author = "reflexwalk"
    description = ("Planar 7-segment Geyer & Herr 2010 body on exudyn (ground contact, ligaments, terrain, pushes "
                   "and initial state of one reflexwalk scenario); inputs: the controller FMU's joint torques; "
                   "outputs: its sensor inputs, trunk and COM position and speed, ground reaction forces. Needs "
                   "Python with numpy and exudyn in the importing process.")

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        resources = Path(self.resources) if self.resources else None
        self._config_table: dict[str, Any] | None = None  # read now; the body is built at initialization
        if resources is not None and (resources / "body_config.json").is_file():
            self._config_table = json.loads((resources / "body_config.json").read_text())
        self._mech: Mechanics | None = None
        self._torques = [0.0] * 6
        self._values = [0.0] * (len(SENSORS) + len(CHANNELS) + len(HIP))
        self.fallen = 0
        self._fall_logged = False
        for i, name in enumerate(TORQUES):
            self.register_variable(Real(name, causality=Fmi2Causality.input, variability=Fmi2Variability.continuous,
                                        start=0.0, getter=self._torque_getter(i), setter=self._torque_setter(i),
                                        description=f"{name} of the controller FMU (N m, positive extends)"),
                                   nested=False)
        for i, name in enumerate(SENSORS + CHANNELS + HIP):
            self.register_variable(Real(name, causality=Fmi2Causality.output, variability=Fmi2Variability.continuous,
                                        getter=self._value_getter(i)), nested=False)
        self.register_variable(Integer("body.fallen", causality=Fmi2Causality.output,
                                       variability=Fmi2Variability.discrete, getter=lambda: self.fallen,
                                       description="1 once the body has fallen (hip below 0.6 m or trunk beyond "
                                                   "60 deg), else 0"), nested=False)

    def _torque_getter(self, i: int) -> Any:
        return lambda: self._torques[i]

    def _torque_setter(self, i: int) -> Any:
        def setter(value: float) -> None:
            self._torques[i] = value
        return setter

    def _value_getter(self, i: int) -> Any:
        return lambda: self._values[i]

    def _refresh(self) -> None:
        """The outputs at the body's current time."""
        mech = self._mech
        assert mech is not None
        values = mech.controller_values()
        hx, hy = mech.hip_position()
        self._values = (values[:16] + mech.channel_values()
                        + [hx, hy, hy - float(mech.terrain.height_at(hx))])
        reason = mech.fall_reason()
        if reason is not None:
            self.fallen = 1
            if not self._fall_logged:
                self._fall_logged = True
                self.log(f"the body fell at t = {mech.time:.3f} s: {reason}", Fmi2Status.warning)

    def enter_initialization_mode(self) -> None:
        if self._config_table is None:
            raise RuntimeError("resources/body_config.json is missing: export the FMU with reflexwalk export")
        self._mech = Mechanics(config_from_json(self._config_table))
        self._refresh()

    def do_step(self, current_time: float, step_size: float) -> bool:
        mech = self._mech
        if mech is None:
            self.log("doStep before initialization", Fmi2Status.error)
            return False
        n = round(step_size / STEP_S)
        if n < 1 or abs(n * STEP_S - step_size) > 1e-9:
            self.log(f"doStep: step size {step_size!r} s is not a whole number of {STEP_S} s body steps",
                     Fmi2Status.error)
            return False
        if abs(current_time - mech.time) > 1e-9:
            self.log(f"doStep: current time {current_time!r} s is not the body's time {mech.time!r} s "
                     "(the body cannot go back or skip)", Fmi2Status.error)
            return False
        torques = list(self._torques)
        if not all(math.isfinite(t) for t in torques):
            self.log(f"doStep at t = {current_time:.3f} s: non-finite torques {torques}", Fmi2Status.error)
            return False
        try:
            for _ in range(n):
                mech.step(torques)
        except MechanicsError as exc:
            self.log(f"the body's solver failed: {exc}", Fmi2Status.error)
            return False
        self._refresh()
        return True
