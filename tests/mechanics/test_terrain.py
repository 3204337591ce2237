"""Terrain profiles and the contact following them."""

import math

import numpy as np
import pytest
from mechanics_helpers import hold, standing_angles

from reflexwalk.mechanics import InitialState, Mechanics, MechanicsConfig, Terrain, TerrainConfig


def test_flat_slope_and_step_profiles() -> None:
    x = np.linspace(-5.0, 5.0, 101)
    np.testing.assert_array_equal(Terrain(TerrainConfig()).height(x), 0.0)
    slope = Terrain(TerrainConfig(kind="slope", slope_percent=-4.0))
    np.testing.assert_allclose(slope.height(x), -0.04 * x, atol=1e-12)
    np.testing.assert_allclose(slope.slope(x), -0.04, atol=1e-15)
    step = Terrain(TerrainConfig(kind="step", step_x_m=1.0, step_height_m=-0.05, step_ramp_m=0.01))
    assert step.height(0.99) == 0.0 and step.height(1.01) == -0.05
    assert math.isclose(float(step.height(1.0)), -0.025)
    assert math.isclose(float(step.slope(1.0)), -5.0)  # the face: 5 cm over 1 cm


def test_random_terrain_is_reproducible_and_bounded() -> None:
    cfg = TerrainConfig(kind="random", seed=7, max_slope_percent=5.0, flat_start_m=3.0, random_length_m=60.0)
    a, b = Terrain(cfg), Terrain(cfg)
    np.testing.assert_array_equal(a.x_breaks, b.x_breaks)
    np.testing.assert_array_equal(a.h_breaks, b.h_breaks)
    other = Terrain(TerrainConfig(kind="random", seed=8, random_length_m=60.0))
    assert not np.array_equal(a.h_breaks[:5], other.h_breaks[:5])
    x = np.linspace(-2.0, 70.0, 20001)
    assert np.abs(a.slope(x)).max() <= 0.05 + 1e-12  # the paper's maximum of 5 %
    assert np.abs(a.segment_slopes).max() <= 0.05 + 1e-12
    assert np.all(a.height(x[x < 3.0]) == 0.0)  # flat start zone
    assert np.ptp(a.height(x)) > 0.02  # and real bumps and dips after it
    assert np.any(a.segment_slopes > 0.0) and np.any(a.segment_slopes < 0.0)
    assert np.all(a.height(x[x > 60.0]) == 0.0)  # back to flat after the random stretch


@pytest.mark.parametrize("terrain", [
    TerrainConfig(kind="slope", slope_percent=3.0),
    TerrainConfig(kind="random", seed=3, flat_start_m=0.0, random_length_m=40.0),
    TerrainConfig(kind="step", step_x_m=-0.5, step_height_m=0.08),
])
def test_contact_height_follows_the_profile(terrain: TerrainConfig) -> None:
    # stand on the terrain at a place where it is not at height 0 and check that every foot point
    # rests a few millimetres into the local ground
    profile = Terrain(terrain)
    x = {"slope": 3.0, "step": 1.0}.get(terrain.kind)
    if x is None:  # random: the middle of the first plateau at least 1 cm off the ground
        i = next(i for i, k in enumerate(profile.segment_slopes)
                 if k == 0.0 and abs(profile.h_breaks[i]) > 0.01 and profile.x_breaks[i] > 0.0)
        x = 0.5 * (profile.x_breaks[i] + profile.x_breaks[i + 1])
    s = float(profile.slope(x))
    ini = InitialState(joint_angles=standing_angles(s), trunk_pitch=0.0, forward_speed_mps=0.0,
                       penetration_m=0.004, hip_x_m=x)
    mech = Mechanics(MechanicsConfig(terrain=terrain, initial=ini))
    assert abs(float(profile.height(x))) > 0.01
    hold(mech, np.array(standing_angles(s)), 1000)
    pts = mech.sensors().contact_points
    depth = profile.height(pts[:, 0]) - pts[:, 1]
    assert np.all((depth > 0.0005) & (depth < 0.01)), depth
    assert abs(mech.sensors().grf[:, 1].sum() - 784.8) < 0.01 * 784.8  # carries the weight (1 %, 1 s)
