"""Geyer & Herr ground contact: standing, drop, stiction and sliding."""

import math

import numpy as np
from mechanics_helpers import hold, standing_angles, standing_initial

from reflexwalk.mechanics import (
    ContactParameters,
    InitialState,
    LigamentParameters,
    Mechanics,
    MechanicsConfig,
    Push,
    TerrainConfig,
)
from reflexwalk.mechanics.contact import SLIDE, STICK


def test_standing_carries_the_weight_without_drift(mg: float) -> None:
    mech = Mechanics(MechanicsConfig(initial=standing_initial()))
    target = np.array(standing_angles())
    fy, hip, modes = [], [], []

    def record(m, s):
        fy.append(s.grf[:, 1].sum())
        hip.append(m.hip_position())
        modes.append(list(m.contact.mode))

    hold(mech, target, 5000, record)
    fy, hip = np.array(fy[1000:]), np.array(hip[1000:])
    assert all(mode == [STICK] * 4 for mode in modes[1000:])  # the feet never slip after the first second
    # quasi-static after 1 s: the mean vertical ground force is the weight (issue 3: within 0.5 %)
    assert abs(fy.mean() - mg) < 0.005 * mg
    depth = -mech.sensors().contact_points[:, 1]
    assert np.all((depth > 0.0005) & (depth < 0.01))  # "a few millimetres" (m g / k_y = 10 mm on one point)
    # no drift from 1 to 5 s: the hip moves less than 0.2 mm. What moves is the slow settling of the PD
    # stand-in's sway (the anchored feet do not move): 0.08-0.10 mm at one GA step per ms, depending on
    # when Newton halves a step (newton_max_iterations), and 0.17 mm with 16 steps per ms and relTol 1e-10
    assert np.ptp(hip, axis=0).max() < 2e-4
    assert mech.contact.mode == [STICK] * 4
    assert mech.sensors().kinetic_energy < 1e-4


def test_free_flight_conserves_energy() -> None:
    # no contact, no ligaments, no torques, joints swinging: only gravity and joint constraints act
    cfg = MechanicsConfig(contact=ContactParameters(enabled=False), ligaments=LigamentParameters(enabled=False),
                          initial=InitialState(joint_velocities=(1.0, -2.0, 3.0, -1.0, 2.0, -3.0),
                                               trunk_pitch_rate=0.5, penetration_m=-0.5))
    mech = Mechanics(cfg)
    e0 = mech.sensors().kinetic_energy + mech.sensors().potential_energy
    energies = []
    for _ in range(500):
        mech.step(np.zeros(6))
        s = mech.sensors()
        energies.append(s.kinetic_energy + s.potential_energy)
    # generalized-alpha (rho 0.8) damps only frequencies near 1/h; the 0.5 s swing keeps its energy to
    # 1e-5 of the kinetic energy involved (about 80 J)
    assert np.abs(np.array(energies) - e0).max() < 1e-3


def test_drop_dissipates_energy() -> None:
    def energy_after_drop(contact: bool) -> tuple[float, float]:
        cfg = MechanicsConfig(contact=ContactParameters(enabled=contact),
                              ligaments=LigamentParameters(enabled=False),
                              initial=standing_initial(penetration_m=-0.03))
        mech = Mechanics(cfg)
        s = mech.sensors()
        e0 = s.kinetic_energy + s.potential_energy
        for _ in range(150):  # 3 cm free fall takes 78 ms; the landing is over by 150 ms
            mech.step(np.zeros(6))
        s = mech.sensors()
        return e0, s.kinetic_energy + s.potential_energy

    e0, e_free = energy_after_drop(contact=False)
    assert abs(e_free - e0) < 1e-3
    e0, e_contact = energy_after_drop(contact=True)
    assert e_contact < e0 - 10.0  # landing at 0.77 m/s brings 24 J of kinetic energy; most is dissipated


def test_stiction_holds_a_standing_body_on_a_gentle_slope(mg: float) -> None:
    slope = 0.10  # 10 %: tan(5.7 deg) = 0.1 is far below mu_stick = 0.9
    cfg = MechanicsConfig(terrain=TerrainConfig(kind="slope", slope_percent=100.0 * slope),
                          initial=standing_initial(slope=slope))
    mech = Mechanics(cfg)
    target = np.array(standing_angles(slope))
    hold(mech, target, 500)
    anchors = list(mech.contact.anchor)
    p0 = mech.sensors().contact_points.copy()
    modes = []
    hold(mech, target, 1500, lambda m, s: modes.append(list(m.contact.mode)))
    p1 = mech.sensors().contact_points
    assert all(mode == [STICK] * 4 for mode in modes)
    assert mech.contact.anchor == anchors  # never re-anchored, i.e. never slipped
    # the points only move within the stiction spring as the load settles (k_x = 7848 N/m: 0.1 mm per 0.8 N)
    assert np.abs(p1 - p0).max() < 1e-4
    grf = mech.sensors().grf.sum(axis=0)
    tangent = np.array((1.0, slope)) / math.hypot(1.0, slope)
    # the ground holds the body against the downhill weight component m g sin(alpha) (within 1 %)
    assert math.isclose(grf @ tangent, mg * slope / math.hypot(1.0, slope), rel_tol=0.01)


def test_sliding_starts_when_tangential_force_reaches_mu_stick() -> None:
    # a standing body pushed forward at 800 N (> mu_stick m g = 706 N) for 0.3 s: the heels lift and
    # the balls, anchored in stiction, break loose once their tangential load reaches mu_stick F_n
    cfg = MechanicsConfig(initial=standing_initial(), pushes=[Push(force_n=800.0, start_s=0.5, duration_s=0.3)])
    mech = Mechanics(cfg)
    target = np.array(standing_angles())
    mu = cfg.contact.mu_stick
    ratios_at_switch = []
    last = list(mech.contact.mode)

    def record(m, _sensors):
        forces = m.contact_forces()
        for i, mode in enumerate(m.contact.mode):
            fx, fy = forces[i]
            if mode == STICK and fy > 1.0:
                assert abs(fx) <= mu * fy * (1 + 1e-9)  # stiction never exceeds its limit
            if mode == SLIDE and last[i] == STICK and fy > 1.0:
                ratios_at_switch.append(abs(fx) / fy)
            last[i] = mode

    hold(mech, target, 500, record)
    x0 = mech.sensors().contact_points[:, 0].copy()
    hold(mech, target, 400, record)
    assert len(ratios_at_switch) >= 2, "the balls did not break loose"
    # the switch happens in the step in which the (limited) stiction force has reached mu_stick F_n
    np.testing.assert_allclose(ratios_at_switch, mu, rtol=1e-6)
    assert (mech.sensors().contact_points[:, 0] - x0).max() > 0.005  # and then the feet slide forward
