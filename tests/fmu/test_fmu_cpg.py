"""FMU checks with the 3FBL CPGs switched on: state save/restore, serialisation, reset (bitwise),
passive CPGs leave the FBL untouched, phase reset at the FMU's own limb-state events, supraspinal inputs."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from fmu_driver import Controller, scripted_inputs

from reflexwalk.fmu_build.variables import CPG_KNOTS, CPG_PATHWAYS

N_STEPS = 1500  # 1.5 s of the scripted gait: two touchdowns and take-offs per leg
NAMES = [name for _, name in CPG_PATHWAYS]


def cpg_config(alpha: float, kind: int | None = None) -> dict[str, float | int]:
    """Every pathway with a CPG (osc and cst alternating unless `kind`), a smooth shape, the given alpha."""
    values: dict[str, float | int] = {"supraspinal.frequency_start": 1.0 / 0.6}
    for i, name in enumerate(NAMES):
        values[f"cpg.{name}.type"] = kind if kind is not None else 1 + i % 2
        values[f"cpg.{name}.alpha"] = alpha
        values[f"cpg.{name}.mean"] = 0.2
        for k in range(CPG_KNOTS):
            values[f"cpg.{name}.shape.k{k:02d}"] = 0.3 + 0.2 * math.sin(2 * math.pi * (k / CPG_KNOTS + 0.1 * i))
    return values


def test_state_restore_with_cpgs_is_bitwise(fmu_path: Path) -> None:
    u = scripted_inputs(N_STEPS)
    c = Controller(fmu_path)
    c.start(u[0], cpg_config(0.3))
    c.run(u[:700])
    state = c.fmu.getFMUstate()
    first = c.run(u[700:])
    c.fmu.setFMUstate(state)
    c.n = 700
    np.testing.assert_array_equal(c.run(u[700:]), first)
    # ... and through a serialized blob in a new instance with other parameters
    c.fmu.setFMUstate(state)
    c.n = 700
    blob = c.fmu.serializeFMUstate(state)
    fresh = Controller(fmu_path, unzip_dir=c.unzip_dir, name="fresh")
    fresh.start(u[3])
    fresh.fmu.setFMUstate(fresh.fmu.deSerializeFMUstate(blob))
    fresh.n = 700
    np.testing.assert_array_equal(fresh.run(u[700:]), first)
    c.fmu.freeFMUstate(state)
    c.close()
    fresh.close()


def test_reset_with_cpgs_is_bitwise(fmu_path: Path) -> None:
    u = scripted_inputs(N_STEPS)
    c = Controller(fmu_path)
    c.start(u[0], cpg_config(0.0))
    c.run(u[:900])
    c.fmu.reset()
    c.start(u[0], cpg_config(0.3))
    after_reset = c.run(u)
    fresh = Controller(fmu_path, unzip_dir=c.unzip_dir, name="fresh")
    fresh.start(u[0], cpg_config(0.3))
    np.testing.assert_array_equal(after_reset, fresh.run(u))
    c.close()
    fresh.close()


def test_passive_cpgs_leave_the_fbl_unchanged_and_active_ones_act(fmu_path: Path) -> None:
    u = scripted_inputs(N_STEPS)
    fbl = Controller(fmu_path, name="fbl")
    fbl.start(u[0])
    reference = fbl.run(u)
    torques = [fbl.column(f"{s}.{j}.torque") for s in ("left", "right") for j in ("hip", "knee", "ankle")]
    passive = Controller(fmu_path, unzip_dir=fbl.unzip_dir, name="passive")
    passive.start(u[0], cpg_config(1.0))
    got = passive.run(u)
    np.testing.assert_array_equal(got[:, torques], reference[:, torques])  # alpha = 1: pure feedback, bitwise
    predictor = got[:, passive.column("left.cpg.SOL_from_SOL_force")]
    assert np.ptp(predictor) > 0.1  # the oscillator runs although it does not act (shape amplitude 0.4)
    active = Controller(fmu_path, unzip_dir=fbl.unzip_dir, name="active")
    active.start(u[0], cpg_config(0.0))
    acted = active.run(u)
    assert np.max(np.abs(acted[:, torques] - reference[:, torques])) > 1.0  # N m: the CPGs drive the muscles
    for c in (fbl, passive, active):
        c.close()


def test_phases_reset_at_the_limb_state_events(fmu_path: Path) -> None:
    u = scripted_inputs(N_STEPS)
    c = Controller(fmu_path)
    c.start(u[0], cpg_config(0.5))
    out = c.run(u)
    state = out[:, c.column("left.limb_state")]
    td = out[:, c.column("left.cpg.phase.touchdown")]
    to = out[:, c.column("left.cpg.phase.takeoff")]
    touchdowns = np.flatnonzero((state[:-1] == 0) & (state[1:] != 0)) + 1
    takeoffs = np.flatnonzero((state[:-1] != 0) & (state[1:] == 0)) + 1
    assert len(touchdowns) >= 2 and len(takeoffs) >= 2
    omega = 1.0 / 0.6
    # the event is seen in the first of the two 0.5 ms neural steps of the exchange step; the phase is set
    # to 0 there and the output shows the phase of the second step's update: theta = omega * 0.5 ms
    np.testing.assert_allclose(td[touchdowns], omega * 0.0005, rtol=1e-9)
    np.testing.assert_allclose(to[takeoffs], omega * 0.0005, rtol=1e-9)
    assert np.all(td[touchdowns - 1] > 0.1)  # a real reset, from a phase well away from 0
    assert np.all(td <= 1.0) and np.all(to <= 1.0)


def test_supraspinal_inputs_drive_frequency_and_activity(fmu_path: Path) -> None:
    u = scripted_inputs(400)
    c = Controller(fmu_path)
    extra = [c.vr["supraspinal.frequency"], c.vr["supraspinal.amplitude"]]
    c.start(u[0], cpg_config(0.5, kind=1))
    td = c.column("left.cpg.phase.takeoff")
    before = [c.step(row)[td] for row in u[:100]]
    rate_start = (before[-1] - before[-11]) / 0.010
    c.fmu.setReal(extra, [0.5, 2.0])  # omega 0.5 Hz, mu 2 from now on
    after = [c.step(row) for row in u[100:200]]
    rate_driven = (after[-1][td] - after[-11][td]) / 0.010
    assert after[-1][c.column("supraspinal.frequency_in_use")] == 0.5
    assert after[-1][c.column("supraspinal.amplitude_in_use")] == 2.0
    # below the slow-down onset the phase grows at omega [Hz] (the phases here are < 0.9)
    assert before[-1] < 0.9 and after[-1][td] < 0.9
    np.testing.assert_allclose([rate_start, rate_driven], [1.0 / 0.6, 0.5], rtol=1e-9)
    c.close()


def test_the_fmu_shape_is_the_periodic_cubic_spline_of_its_knots(fmu_path: Path) -> None:
    """Away from phase resets, the oscillator output is g(theta): the FMU's spline must equal scipy's periodic
    cubic spline through the same knots (the one the extraction uses)."""
    from reflexwalk.cpg.extraction import periodic_spline

    u = scripted_inputs(N_STEPS)
    config = cpg_config(1.0, kind=1)
    c = Controller(fmu_path)
    c.start(u[0], config)
    out = c.run(u)
    name = NAMES[7]  # HAM_from_HAM_force, synchronised at take-off
    knots = np.array([config[f"cpg.{name}.shape.k{k:02d}"] for k in range(CPG_KNOTS)])
    theta = out[:, c.column("left.cpg.phase.takeoff")]
    x = out[:, c.column(f"left.cpg.{name}")]
    steps_since_reset = np.zeros(len(theta), dtype=int)
    for i in range(1, len(theta)):
        steps_since_reset[i] = 0 if theta[i] < theta[i - 1] else steps_since_reset[i - 1] + 1
    settled = (steps_since_reset > 300) & (np.arange(len(theta)) > 300)  # 0.3 s = 30 time constants of gamma
    assert settled.sum() > 100
    # 1e-9: the state decays to machine precision; what is left is the round-off of two spline codes
    np.testing.assert_allclose(x[settled], periodic_spline(knots)(theta[settled]), atol=1e-9)
    c.close()
