"""Runs the C unit tests of the controller core (controller_c/tests/test_units.c)."""

from __future__ import annotations

import subprocess
from pathlib import Path

from reflexwalk.fmu_build import build_fmu, cmake_build_dir

ROOT = Path(__file__).resolve().parents[2]

EXPECTED_CHECKS = (
    "f_l(l_opt) = 1 (peak)",
    "f_v(0) = 1",
    "f_v(-v_max) = 0 (no force)",
    "eccentric f_v rises monotonically towards N",
    "F_SE(eps_ref) = F_max",
    "quasi-static passive stretch matches F_max x^2",
    "delay line returns a step exactly 20 steps later",
    "state machine ST -> STend -> SW -> ST on scripted loads",
    "metabolic power never negative",
)


def test_c_unit_tests_pass() -> None:
    build_fmu(ROOT / "build")  # builds rw_unit_tests along with the FMU binary
    exe = cmake_build_dir(ROOT / "build") / "rw_unit_tests"
    result = subprocess.run([str(exe)], capture_output=True, text=True, timeout=120)
    lines = result.stdout.splitlines()
    assert result.returncode == 0, result.stdout
    assert lines[-1] == "0 failure(s)"
    for check in EXPECTED_CHECKS:
        assert any(line.startswith("PASS " + check) for line in lines), check
