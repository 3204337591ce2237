"""Mechanics.run (one solver call, the exchange inside its step callback) against Mechanics.step, and the other
speed measures that must not change a bit: the contact forces computed in Python, controller_values(), the
generalized force vector."""

import exudyn as exu
import numpy as np
import pytest

from reflexwalk.mechanics import (
    ContactParameters,
    InitialState,
    LigamentParameters,
    Mechanics,
    MechanicsConfig,
    MechanicsError,
    Push,
    TerrainConfig,
)
from reflexwalk.mechanics import contact as contact_module

# random torques on random slopes with a push: many touchdowns, stick/slip switches, halved steps (the solver
# gives up after 10 Newton iterations and halves the step, several times per second here)
CONFIG = MechanicsConfig(terrain=TerrainConfig(kind="random", seed=1, flat_start_m=0.2),
                         pushes=[Push(50.0, 0.05, 0.05)])
STEPS = 400


def torques(steps: int = STEPS) -> np.ndarray:
    return np.random.default_rng(0).normal(0.0, 20.0, (steps, 6))


def snapshot(mech: Mechanics) -> np.ndarray:
    """Everything the mechanics reports at its current time, as one array (compared as bytes)."""
    q, qt = mech.coordinates()
    s = mech.sensors()
    parts = [q, qt, s.joint_angle, s.joint_velocity, s.grf.ravel(), s.contact_points.ravel(), s.com_position,
             s.com_velocity, [s.time, s.trunk_pitch, s.trunk_pitch_rate, s.kinetic_energy, s.potential_energy],
             mech.contact_forces().ravel(), mech.controller_values()]
    return np.concatenate([np.asarray(p, dtype=float) for p in parts])


def stepped(cfg: MechanicsConfig, tau: np.ndarray) -> tuple[np.ndarray, tuple[int, int]]:
    mech = Mechanics(cfg)
    states = [snapshot(mech)]
    for t in tau:
        mech.step(t)
        states.append(snapshot(mech))
    return np.array(states), mech.solver_counts()


def ran(cfg: MechanicsConfig, tau: np.ndarray) -> tuple[np.ndarray, tuple[int, int]]:
    mech = Mechanics(cfg)
    states = []
    steps = iter(tau)

    def controller() -> np.ndarray | None:
        states.append(snapshot(mech))
        return next(steps, None)

    assert mech.run(controller, len(tau)) == len(tau)
    states.append(snapshot(mech))
    return np.array(states), mech.solver_counts()


@pytest.mark.parametrize("reuse_jacobian", [True, False])
def test_run_is_bitwise_the_same_as_step(reuse_jacobian: bool) -> None:
    cfg = MechanicsConfig(terrain=CONFIG.terrain, pushes=CONFIG.pushes, reuse_jacobian=reuse_jacobian)
    a, counts_a = stepped(cfg, torques())
    b, counts_b = ran(cfg, torques())
    assert counts_a == counts_b
    assert counts_a[0] > 5 * STEPS  # the run does contain the hard steps (10 iterations, then halving)
    assert a.tobytes() == b.tobytes()


def test_run_stops_when_the_controller_returns_none_and_after_max_steps() -> None:
    mech = Mechanics()
    calls = []

    def stop_at_five() -> np.ndarray | None:
        calls.append(mech.step_index)
        return None if mech.step_index == 5 else np.zeros(6)

    assert mech.run(stop_at_five, 100) == 5
    assert calls == [0, 1, 2, 3, 4, 5] and mech.time == 5e-3
    calls.clear()

    def zeros() -> np.ndarray:
        calls.append(mech.step_index)
        return np.zeros(6)

    assert mech.run(zeros, 3) == 3
    assert calls == [5, 6, 7] and mech.step_index == 8  # not called again after the last step
    assert mech.run(zeros, 0) == 0 and calls == [5, 6, 7]


def test_controller_exceptions_propagate_and_stepping_goes_on_unchanged() -> None:
    tau = torques(200)
    reference, _ = stepped(CONFIG, tau)
    mech = Mechanics(CONFIG)

    class Boom(Exception):
        pass

    def controller() -> np.ndarray:
        if mech.step_index == 120:
            raise Boom("from the controller")
        return tau[mech.step_index]

    with pytest.raises(Boom, match="from the controller"):
        mech.run(controller, 200)
    assert mech.step_index == 120
    assert snapshot(mech).tobytes() == reference[120].tobytes()
    for t in tau[120:150]:  # step() after the interrupted run
        mech.step(t)
    mech.run(lambda: tau[mech.step_index] if mech.step_index < 200 else None, 100)
    assert mech.step_index == 200 and snapshot(mech).tobytes() == reference[200].tobytes()


def test_a_failing_solver_step_in_run_raises_mechanics_error() -> None:
    mech = Mechanics()
    with pytest.raises(MechanicsError, match="t = 0.002 s"):
        mech.run(lambda: np.zeros(6) if mech.step_index < 2 else np.full(6, np.nan), 10)
    with pytest.raises(ValueError, match=r"shape \(5,\)"):
        Mechanics().run(lambda: np.zeros(5), 10)


@pytest.mark.parametrize("terrain", [TerrainConfig(), TerrainConfig(kind="slope", slope_percent=5.0)],
                         ids=["flat", "slope"])
def test_python_contact_forces_equal_the_connector_outputs(terrain: TerrainConfig,
                                                          monkeypatch: pytest.MonkeyPatch) -> None:
    # exudyn's connector outputs are read in GroundContact.update before its mode switches change the law
    force = exu.OutputVariableType.Force
    pairs = []
    update = contact_module.GroundContact.update

    def checked_update(self, mbs, positions, velocities, marker_velocities):  # noqa: ANN001, ANN202
        lines = list(self.segment)
        outputs = [tuple((-mbs.GetObjectOutput(obj, force)).tolist()[:2]) for obj in self.objects]
        forces, changed = update(self, mbs, positions, velocities, marker_velocities)
        pairs.extend((f, o) for f, o, before, after in zip(forces, outputs, lines, self.segment, strict=True)
                     if f != (0.0, 0.0) and before == after)
        return forces, changed

    monkeypatch.setattr(contact_module.GroundContact, "update", checked_update)
    # GH2010 start with a joint PD: the stance foot slides and sticks, the swing foot lands (then a fall)
    initial = InitialState()
    mech = Mechanics(MechanicsConfig(terrain=terrain, initial=initial))
    target = np.array(initial.joint_angles)
    for _ in range(600):
        s = mech.sensors()
        mech.step(3000.0 * (target - s.joint_angle) - np.array([150.0, 150.0, 8.0] * 2) * s.joint_velocity)
        if mech.fall_reason():
            break
    assert len(pairs) > 500
    # bit for bit, except that the connector's zero force may be -0.0 where the reported one is 0.0
    # (contact.contact_force; it happens right after stiction onsets)
    for f, o in pairs:
        for a, b in zip(f, o, strict=True):
            assert np.float64(a).tobytes() == np.float64(b).tobytes() or a == b == 0.0


def test_controller_values_are_the_sensor_values() -> None:
    mech = Mechanics(CONFIG)
    for t in torques(100):
        mech.step(t)
        s = mech.sensors()
        expected = [*s.joint_angle, *s.joint_velocity, s.trunk_pitch, s.trunk_pitch_rate, s.grf[0, 1], s.grf[1, 1],
                    s.com_position[0]]
        assert np.array(mech.controller_values()).tobytes() == np.array(expected, dtype=float).tobytes()


def test_force_vector_is_the_matrix_form_bit_for_bit() -> None:
    # _begin_step builds gravity + torque_map @ tau (+ pushes) element by element; the same floating-point result
    free_flight = MechanicsConfig(contact=ContactParameters(enabled=False), ligaments=LigamentParameters(enabled=False),
                                  pushes=[Push(30.0, 0.0, 0.002), Push(-12.5, 0.001, 0.002)])
    mech = Mechanics(free_flight)
    rng = np.random.default_rng(3)
    for n in range(4):
        tau = rng.normal(0.0, 50.0, 6) * rng.choice([1e-3, 1.0, 1e3], 6) if n < 3 else np.zeros(6)
        mech.step(tau)
        expected = mech._gravity_force + mech._torque_map @ tau  # noqa: SLF001
        for start, stop, push in mech._push_schedule:  # noqa: SLF001
            if start <= n < stop:
                expected[0] += push
        assert mech._force.tobytes() == expected.tobytes()  # noqa: SLF001 - the forces of the step just taken
