"""Runs the C unit test executables: the controller core (controller_c/tests/test_units.c) and the CPG core
(controller_c/tests/test_cpg.c)."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

from reflexwalk.fmu_build import build_fmu, cmake_build_dir

ROOT = Path(__file__).resolve().parents[2]

CORE_CHECKS = (
    "f_l(l_opt) = 1 (peak)",
    "f_v(0) = 1",
    "f_v(-v_max) = 0 (no force)",
    "eccentric f_v rises monotonically towards N",
    "F_SE(eps_ref) = F_max",
    "quasi-static passive stretch matches F_max x^2",
    "delay line returns a step exactly 20 steps later",
    "state machine ST -> STend -> SW -> ST on scripted loads",
    "loading drive on in stance for loading_time after touchdown only",
    "metabolic power never negative",
)


CPG_CHECKS = (
    "spline passes through its knots",
    "spline reproduces a smooth periodic shape",
    "spline is periodic (C1 at theta = 0 and 1)",
    "slow-down keeps theta <= 1 over 5 periods without event",
    "theta(1/omega) follows the paper's c(t)",
    "oscillator converges to its shape at rate gamma",
    "take-off resets the take-off oscillator only",
    "touchdown resets its oscillator",
)


@pytest.mark.parametrize(("executable", "checks"), [("rw_unit_tests", CORE_CHECKS), ("rw_cpg_tests", CPG_CHECKS)])
def test_c_unit_tests_pass(executable: str, checks: tuple[str, ...]) -> None:
    build_fmu(ROOT / "build")  # builds the unit-test executables along with the FMU binary
    exe = cmake_build_dir(ROOT / "build") / executable
    result = subprocess.run([str(exe)], capture_output=True, text=True, timeout=120)
    lines = result.stdout.splitlines()
    assert result.returncode == 0, result.stdout
    assert lines[-1] == "0 failure(s)"
    for check in checks:
        assert any(line.startswith("PASS " + check) for line in lines), check
