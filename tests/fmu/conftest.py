"""Session fixtures: the controller FMU, built once (build_fmu skips unchanged rebuilds), and where state
fields lie in a serialized FMU state (for crafted-state tests)."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

from reflexwalk.fmu_build import build_fmu
from reflexwalk.fmu_build.build import SOURCE_DIR

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def fmu_path() -> Path:
    return build_fmu(ROOT / "build")


@pytest.fixture(scope="session")
def layout(tmp_path_factory: pytest.TempPathFactory, fmu_path: Path) -> dict[str, int]:
    """Offsets of state fields in RwModel and sizeof(RwModel) (controller_c/tests/state_layout.c, compiled
    here); the model is the last member of an FMI 2 or FMI 3 state, so its fields lie at
    len(state) - sizeof_model + offset."""
    cc = shutil.which("gcc") or shutil.which("cc")
    if cc is None:
        pytest.skip("no C compiler on PATH")
    exe = tmp_path_factory.mktemp("layout") / "state_layout"
    generated = ROOT / "build" / "fmu" / "generated"
    subprocess.run([cc, "-std=c99", f"-I{SOURCE_DIR}", f"-I{generated}",
                    str(ROOT / "controller_c" / "tests" / "state_layout.c"), "-o", str(exe)], check=True)
    out = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout
    return {name: int(value) for name, value in (line.split() for line in out.splitlines())}
