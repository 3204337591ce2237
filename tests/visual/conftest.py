"""Short runs of every scenario in scenarios/, shared by the visual tests (one run each per test session)."""

from __future__ import annotations

from fnmatch import fnmatchcase
from pathlib import Path

import pytest

from reflexwalk.cli import main as cli_main
from reflexwalk.runs.channels import MECHANICS_CHANNELS
from reflexwalk.scenario import load_scenario

REPO = Path(__file__).resolve().parents[2]
POSE_CHANNELS = [n for n in MECHANICS_CHANNELS if n.startswith("pose.")]


def records_the_walker(scenario: Path) -> bool:
    """True if the scenario's [record] channels include every pose channel the walker is drawn from."""
    patterns = load_scenario(scenario).record.channels
    return all(any(fnmatchcase(n, p) for p in patterns) for n in POSE_CHANNELS)


ALL_SCENARIOS = sorted((REPO / "scenarios").glob("*.toml"))
SCENARIOS = [s for s in ALL_SCENARIOS if records_the_walker(s)]  # e.g. speed_sweep records only the CoM
SHORT_S = "1.5"  # long enough for a stride of the camera and a ground contact on each foot
ARTIFACTS = REPO / "build" / "test-artifacts"


@pytest.fixture(scope="session")
def short_runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """scenario stem -> folder of a 1.5 s run of it."""
    out = tmp_path_factory.mktemp("visual_runs")
    runs = {}
    for scenario in ALL_SCENARIOS:
        run_dir = out / scenario.stem
        assert cli_main(["run", str(scenario), "--out", str(run_dir), "--duration", SHORT_S]) == 0
        runs[scenario.stem] = run_dir
    return runs
