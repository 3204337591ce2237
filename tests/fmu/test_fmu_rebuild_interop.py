"""A source-only copy rebuilt with fmpy, and libcosim, give bitwise the same outputs as fmpy."""

from __future__ import annotations

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from cosim_master import run_libcosim
from fmu_driver import INPUTS, Controller, scripted_inputs

N_STEPS = 300


def _source_only_copy(fmu_path: Path, target: Path) -> Path:
    with zipfile.ZipFile(fmu_path) as src, zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            if not item.filename.startswith("binaries/"):
                dst.writestr(item, src.read(item.filename))
    return target


def test_fmpy_compile_rebuild_is_bitwise_identical(fmu_path: Path, tmp_path: Path) -> None:
    source_fmu = _source_only_copy(fmu_path, tmp_path / "NeuromuscularController.fmu")
    env = dict(os.environ, PATH=str(Path(sys.executable).parent) + os.pathsep + os.environ.get("PATH", ""))
    result = subprocess.run([str(Path(sys.executable).parent / "fmpy"), "compile", str(source_fmu)],
                            capture_output=True, text=True, env=env)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "binaries/linux64/NeuromuscularController.so" in zipfile.ZipFile(source_fmu).namelist()
    u = scripted_inputs(N_STEPS)
    original, rebuilt = Controller(fmu_path, name="original"), Controller(source_fmu, name="rebuilt")
    original.start(u[0])
    rebuilt.start(u[0])
    np.testing.assert_array_equal(rebuilt.run(u), original.run(u))
    # the rebuilt binary (no -fvisibility=hidden in fmpy's CMake) still exports only fmi2* functions
    so = Path(rebuilt.unzip_dir) / "binaries" / "linux64" / "NeuromuscularController.so"
    out = subprocess.run(["nm", "-D", "--defined-only", str(so)], capture_output=True, text=True, check=True).stdout
    assert all(line.split()[-1].startswith("fmi2") for line in out.splitlines() if line.strip())
    original.close()
    rebuilt.close()


def test_libcosim_and_fmpy_give_bitwise_identical_outputs(fmu_path: Path) -> None:
    pytest.importorskip("libcosimpy")
    u = scripted_inputs(N_STEPS)
    ref = Controller(fmu_path)
    ref.start(u[0])
    expected = ref.run(u)
    got = run_libcosim(fmu_path, u, ref.outputs_real)
    np.testing.assert_array_equal(got, expected[:, : len(ref.outputs_real)])
    assert len(INPUTS) == u.shape[1]
    ref.close()
