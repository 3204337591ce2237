"""Runs the C unit tests of the CPG core (controller_c/tests/test_cpg.c) and checks the knot count."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

from reflexwalk.fmu_build import build_fmu, cmake_build_dir
from reflexwalk.fmu_build.variables import CPG_KNOTS, CPG_PATHWAYS

ROOT = Path(__file__).resolve().parents[2]

EXPECTED_CHECKS = (
    "spline passes through its knots",
    "spline reproduces a smooth periodic shape",
    "spline is periodic (C1 at theta = 0 and 1)",
    "slow-down keeps theta <= 1 over 5 periods without event",
    "theta(1/omega) follows the paper's c(t)",
    "oscillator converges to its shape at rate gamma",
    "take-off resets the take-off oscillator only",
    "touchdown resets its oscillator",
)


def test_cpg_c_unit_tests_pass() -> None:
    build_fmu(ROOT / "build")  # builds rw_cpg_tests along with the FMU binary
    exe = cmake_build_dir(ROOT / "build") / "rw_cpg_tests"
    result = subprocess.run([str(exe)], capture_output=True, text=True, timeout=60)
    lines = result.stdout.splitlines()
    assert result.returncode == 0, result.stdout
    assert lines[-1] == "0 failure(s)"
    for check in EXPECTED_CHECKS:
        assert any(line.startswith("PASS " + check) for line in lines), check


def test_variable_table_matches_the_c_enums() -> None:
    header = (ROOT / "controller_c" / "src" / "cpg.h").read_text()
    assert int(re.search(r"#define RW_CPG_KNOTS (\d+)", header).group(1)) == CPG_KNOTS
    enum = re.search(r"RW_CPG_SOL_SOL_FORCE = 0,(.*?)RW_N_CPG", header, re.S).group(0)
    assert re.findall(r"RW_CPG_[A-Z_]+", enum) == [c for c, _ in CPG_PATHWAYS]
