"""20 s of walk_flat and of walk_slopes: the container FMU in fmpy gives the native master's walk bit for bit;
the SSP in libcosim, stepped in parallel, walks walk_flat nearly the same gait and falls on walk_slopes (slow:
about 3 min)."""

from __future__ import annotations

import dataclasses
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from export_tools import container_run, libcosim_run

from reflexwalk.compare.gait import analyse_walk
from reflexwalk.scenario import load_scenario
from reflexwalk.simulation import simulate

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "benchmarks"))
from gait_equivalence import JOINT_CHANNELS, cycle_mean  # noqa: E402

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module", params=["walk_flat", "walk_slopes"])
def scenario_and_reference(request: pytest.FixtureRequest):  # noqa: ANN201
    scenario = load_scenario(ROOT / "scenarios" / f"{request.param}.toml")
    scenario = dataclasses.replace(scenario, duration_s=20.0)
    return scenario, simulate(scenario).trace


def test_the_container_walks_the_native_masters_walk_bit_for_bit(scenario_and_reference, tmp_path: Path,
                                                                   controller_fmu: Path) -> None:
    from reflexwalk.export.container import build_container_fmu

    scenario, reference = scenario_and_reference
    trace, _ = container_run(build_container_fmu(scenario, tmp_path / "walker.fmu", controller_fmu), 20.0)
    for name in ("body.com.x", "left.hip.torque", "right.ankle.torque", "metabolic.energy"):
        assert np.array_equal(trace[name], reference[name]), name


LIBCOSIM_LIMITS = {"speed": 0.02, "stride_length": 0.02, "cot": 0.02}
LIBCOSIM_ANGLE_RMSE_DEG = 1.5
"""libcosim's fixed-step algorithm steps both FMUs in parallel: the torques reach the body 1 ms later than in the
native master, a loop delay of 2 ms instead of 1 ms on top of the neural delays. Measured on walk_flat, 20 s:
speed +1.3 %, stride length +1.6 %, cost of transport -1.2 %, cycle-mean joint angles within 1.0 deg RMSE;
that is outside benchmarks/gait_equivalence.py's 1 % and 0.5 deg, so these are the looser bounds it meets."""


def _libcosim_trace(scenario, tmp_path: Path, controller_fmu: Path):  # noqa: ANN001, ANN202
    from reflexwalk.export.ssp import build_ssp

    trace, _ = libcosim_run(build_ssp(scenario, tmp_path / "walker.ssp", controller_fmu), 20.0)
    return trace


def test_libcosim_walks_walk_flat_nearly_the_same_gait(tmp_path: Path, controller_fmu: Path) -> None:
    scenario = dataclasses.replace(load_scenario(ROOT / "scenarios" / "walk_flat.toml"), duration_s=20.0)
    reference = simulate(scenario).trace
    trace = _libcosim_trace(scenario, tmp_path, controller_fmu)
    assert trace.time[-1] == pytest.approx(20.0) and trace["body.hip.height"].min() > 0.8
    base, new = analyse_walk(reference).metrics, analyse_walk(trace).metrics
    for key, limit in LIBCOSIM_LIMITS.items():
        assert abs(new[key] - base[key]) <= limit * abs(base[key]), (key, base[key], new[key])
    for channel in JOINT_CHANNELS:
        rmse = math.degrees(float(np.sqrt(np.mean((cycle_mean(trace, channel) - cycle_mean(reference, channel))
                                                  ** 2))))
        assert rmse <= LIBCOSIM_ANGLE_RMSE_DEG, (channel, rmse)


@pytest.mark.xfail(strict=True, reason="the 2 ms loop delay of libcosim's parallel stepping: on walk_slopes the "
                   "walker falls at t = 14.3 s (measured); the container FMU, stepped in the master's order, walks it")
def test_libcosim_walks_walk_slopes_upright(tmp_path: Path, controller_fmu: Path) -> None:
    scenario = dataclasses.replace(load_scenario(ROOT / "scenarios" / "walk_slopes.toml"), duration_s=20.0)
    assert _libcosim_trace(scenario, tmp_path, controller_fmu)["body.hip.height"].min() > 0.6
