"""Session fixture: the controller FMU, built once (build_fmu skips unchanged rebuilds)."""

from __future__ import annotations

from pathlib import Path

import pytest

from reflexwalk.fmu_build import build_fmu

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def fmu_path() -> Path:
    return build_fmu(ROOT / "build")
