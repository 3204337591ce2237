"""The FBL model walks: a short walk, determinism to the byte, a fall that keeps its trace."""

import dataclasses
import json
from pathlib import Path

import pytest

from reflexwalk.cli import main as cli_main
from reflexwalk.scenario import load_scenario
from reflexwalk.simulation import simulate

REPO = Path(__file__).resolve().parents[2]
FLAT = REPO / "scenarios" / "walk_flat.toml"
REFLEX_GAINS = ["reflex.G_SOL", "reflex.G_SOL_TA", "reflex.G_GAS", "reflex.G_VAS", "reflex.G_HAM", "reflex.G_GLU",
                "reflex.G_TA", "reflex.G_HF", "reflex.G_HAM_HF", "reflex.k_bw", "reflex.k_p", "reflex.k_d",
                "reflex.delta_S", "reflex.k_lean", "reflex.k_phi"]


@pytest.fixture(scope="module")
def three_second_runs(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """The same 3 s walk run twice through the CLI, into two folders."""
    out = tmp_path_factory.mktemp("walk")
    dirs = (out / "a", out / "b")
    for d in dirs:
        assert cli_main(["run", str(FLAT), "--out", str(d), "--duration", "3"]) == 0
    return dirs


def test_three_second_walk_does_not_fall(three_second_runs: tuple[Path, Path]) -> None:
    summary = json.loads((three_second_runs[0] / "summary.json").read_text())
    assert summary["fell"] is False and summary["stop_reason"] is None
    assert summary["duration_s"] == pytest.approx(3.0)
    # Plausible human walking speed over the second half (the gait starts at 1.3 m/s and settles later).
    assert 0.8 < summary["steady_speed_m_s"] < 1.8
    for name in ("trace.csv", "trace.json", "summary.json", "report.png"):
        assert (three_second_runs[0] / name).stat().st_size > 0
    # The adult norm is the default reference (issue 13).
    assert summary["human_norm"]["norm"] == "bovi2011" and "adults" in summary["human_norm"]["label"]
    assert set(summary["human_norm"]["knee"]) == {"r", "rmse_deg", "rom_ratio", "mean_offset_deg", "in_band"}


def test_report_can_use_the_childrens_norm(three_second_runs: tuple[Path, Path], tmp_path: Path) -> None:
    import shutil

    run = tmp_path / "run"
    shutil.copytree(three_second_runs[0], run)
    assert cli_main(["report", str(run), "--norm", "schwartz2008"]) == 0
    summary = json.loads((run / "summary.json").read_text())
    assert summary["human_norm"]["norm"] == "schwartz2008" and "children" in summary["human_norm"]["label"]
    assert summary["human_norm"]["grf_norm"] is None


def test_identical_runs_give_identical_trace_bytes(three_second_runs: tuple[Path, Path]) -> None:
    a, b = ((d / "trace.csv").read_bytes() for d in three_second_runs)
    assert len(a) > 100_000
    assert a == b


def test_zero_reflex_gains_fall_and_keep_the_trace() -> None:
    scenario = dataclasses.replace(load_scenario(FLAT), duration_s=4.0)
    result = simulate(scenario, overrides={name: 0.0 for name in REFLEX_GAINS})
    assert result.fell
    assert result.summary["fall_time_s"] < 4.0
    assert "fell at t = " in result.stop_reason and result.summary["fall_reason"]
    # The trace runs up to the fall, sampled every 1 ms.
    assert result.trace.time[-1] == pytest.approx(result.summary["fall_time_s"])
    assert len(result.trace.time) == round(result.summary["fall_time_s"] / 1e-3) + 1
