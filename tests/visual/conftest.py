"""Short runs of every scenario in scenarios/, shared by the visual tests (one run each per test session)."""

from __future__ import annotations

from pathlib import Path

import pytest

from reflexwalk.cli import main as cli_main

REPO = Path(__file__).resolve().parents[2]
SCENARIOS = sorted((REPO / "scenarios").glob("*.toml"))
SHORT_S = "1.5"  # long enough for a stride of the camera and a ground contact on each foot
ARTIFACTS = REPO / "build" / "test-artifacts"


@pytest.fixture(scope="session")
def short_runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """scenario stem -> folder of a 1.5 s run of it."""
    out = tmp_path_factory.mktemp("visual_runs")
    runs = {}
    for scenario in SCENARIOS:
        run_dir = out / scenario.stem
        assert cli_main(["run", str(scenario), "--out", str(run_dir), "--duration", SHORT_S]) == 0
        runs[scenario.stem] = run_dir
    return runs
