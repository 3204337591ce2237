"""Session fixtures: the controller FMU and the body FMU of walk_flat, each built once."""

from __future__ import annotations

from pathlib import Path

import pytest

from reflexwalk.resources import default_fmu_path
from reflexwalk.scenario import Scenario, load_scenario

ROOT = Path(__file__).resolve().parents[2]

pytest.importorskip("pythonfmu", reason="the body FMU is built with pythonfmu (pip install 'reflexwalk[ssp]')")


@pytest.fixture(scope="session")
def controller_fmu() -> Path:
    return default_fmu_path()


@pytest.fixture(scope="session")
def walk_flat() -> Scenario:
    return load_scenario(ROOT / "scenarios" / "walk_flat.toml")


@pytest.fixture(scope="session")
def body_fmu(tmp_path_factory: pytest.TempPathFactory, walk_flat: Scenario) -> Path:
    from reflexwalk.export.body_fmu import build_body_fmu

    return build_body_fmu(walk_flat, tmp_path_factory.mktemp("body") / "body.fmu")
