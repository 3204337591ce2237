"""The long commands on a user's first try (issue 29 a-c): they never write into committed files unless asked
(`--update-committed`), Ctrl-C and SIGTERM stop them with one line that keeps the finished work and says how to
continue (`--resume`), and off a terminal they print a progress line now and then."""

from __future__ import annotations

import io
import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import pytest

import reflexwalk.robustness as robustness
from reflexwalk.cli import build_parser, main
from reflexwalk.cpg import studies
from reflexwalk.cpg.fdb_min import fdb_min_search
from reflexwalk.runs import committed, progress
from reflexwalk.runs.progress import Progress

ROOT = Path(__file__).resolve().parents[2]


def _tracked_state() -> str:
    """git's view of the committed study results and parameter sets (empty when untouched)."""
    done = subprocess.run(["git", "status", "--porcelain", "--", "studies", "params"], cwd=ROOT,
                          capture_output=True, text=True, check=True)
    return done.stdout


def _fake_row(case: robustness.Case) -> dict[str, Any]:
    return {"study": case.study, "value": case.value, "fell": False, "fall_time_s": float("nan"),
            "fall_reason": None, "steady_speed_m_s": 1.2, "stride_length_m": 1.4}


# -- a. tracked files untouched by default --------------------------------------------------------------------

def test_tracked_files_are_found_and_runs_is_not_tracked() -> None:
    assert "studies/robustness/robustness.csv" in committed.tracked_files(ROOT / "studies" / "robustness")
    assert committed.tracked_files(ROOT / "params" / "3fbl_hipB_SOLcst.toml") == ["params/3fbl_hipB_SOLcst.toml"]
    assert committed.tracked_files(ROOT / "runs" / "robustness") == []


@pytest.mark.parametrize("argv", [
    ["robustness", "--out", str(ROOT / "studies" / "robustness")],
    ["cpg", "models", "--out", str(ROOT / "params")],
    ["cpg", "speedmap", "hipB_SOLcst", "--out", str(ROOT / "params" / "3fbl_hipB_SOLcst.toml")],
    ["cpg", "grid", "hipB", "--out", str(ROOT / "studies" / "cpg_grid_hipB")],
    ["cpg", "fdbmin", "--trials", str(ROOT / "studies" / "cpg_fdb_min")],
    ["cpg", "fdbmin", "--kinds", "osc_first", "--out", str(ROOT / "params" / "3fbl_fdb_min.toml")],
    ["cpg", "transition", "--out", str(ROOT / "studies" / "cpg_transition")],
])
def test_writing_over_committed_results_needs_update_committed(argv: list[str], tmp_path: Path,
                                                               monkeypatch: pytest.MonkeyPatch,
                                                               capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(tmp_path)
    before = _tracked_state()
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "holds committed results" in err and "--update-committed" in err and err.count("\n") == 1
    assert _tracked_state() == before


def test_the_sweep_writer_refuses_a_tracked_scenario(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from reflexwalk.cpg.speed import sweep

    before = _tracked_state() + subprocess.run(["git", "status", "--porcelain", "scenarios"], cwd=ROOT,
                                               capture_output=True, text=True).stdout
    params = str(ROOT / "params" / "3fbl_speed.toml")
    assert sweep.main([params, "--out", str(ROOT / "scenarios" / "speed_sweep.toml")]) == 2
    assert "--update-committed" in capsys.readouterr().err
    assert sweep.main([params, "--out", str(tmp_path / "sweep.toml")]) == 0
    assert before == _tracked_state() + subprocess.run(["git", "status", "--porcelain", "scenarios"], cwd=ROOT,
                                                       capture_output=True, text=True).stdout


def test_robustness_writes_runs_robustness_by_default(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(robustness, "run_cases", lambda cases, *a: ((c, _fake_row(c)) for c in cases))
    before = _tracked_state()
    assert main(["robustness", "--duration", "1"]) == 0
    assert sorted(os.listdir(tmp_path / "runs" / "robustness")) == ["robustness.csv", "robustness.md"]
    assert _tracked_state() == before


def test_speedmap_writes_a_copy_under_runs_by_default(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    before = _tracked_state()
    assert main(["cpg", "speedmap", "hipB_SOLcst"]) == 0
    written = tmp_path / "runs" / "cpg_speedmap" / "3fbl_hipB_SOLcst.toml"
    assert "[speed_map]" in written.read_text()
    assert _tracked_state() == before


def test_models_and_studies_default_to_runs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    from reflexwalk.cpg import model_files

    seen: dict[str, Path] = {}
    fake = SimpleNamespace(patterns=SimpleNamespace(frequency_hz=0.95, n_cycles=20))
    monkeypatch.setattr(model_files, "reference_patterns", lambda duration_s: fake)
    monkeypatch.setattr(model_files, "write_model_files", lambda out, ref, command: seen.setdefault("out", out) and [])
    assert main(["cpg", "models"]) == 0
    assert seen["out"] == Path("runs/cpg_models")
    assert studies.study_out(build_parser().parse_args(["cpg", "grid", "hipB"]), "grid") == "runs/cpg_grid_hipB"
    maintainer = build_parser().parse_args(["cpg", "grid", "hipB", "--update-committed"])
    assert studies.study_out(maintainer, "grid") == str(ROOT / "studies" / "cpg_grid_hipB")


# -- b. Ctrl-C / SIGTERM: one line, finished work kept, --resume -------------------------------------------

def test_a_stopped_robustness_keeps_its_runs_and_resumes(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                         capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(tmp_path)
    asked: list[list[robustness.Case]] = []

    def stopped_after_three(cases: list[robustness.Case], *args: object) -> Iterator[tuple[robustness.Case, dict]]:
        asked.append(list(cases))
        for case in cases[:3]:
            yield case, _fake_row(case)
        raise KeyboardInterrupt("SIGINT")

    monkeypatch.setattr(robustness, "run_cases", stopped_after_three)
    assert main(["robustness", "--duration", "1", "--out", "runs/r"]) == 130
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "after 3/21 runs" in err and "continue with: reflexwalk robustness --duration 1 --out runs/r --resume" in err
    assert os.listdir("runs/r") == ["robustness.partial.json"]
    assert len(json.loads(Path("runs/r/robustness.partial.json").read_text())["rows"]) == 3

    monkeypatch.setattr(robustness, "run_cases", lambda cases, *a: (asked.append(list(cases)) or
                                                                    ((c, _fake_row(c)) for c in cases)))
    assert main(["robustness", "--duration", "1", "--out", "runs/r", "--resume"]) == 0
    assert len(asked[1]) == 18 and not set(c.key for c in asked[1]) & set(c.key for c in asked[0][:3])
    assert sorted(os.listdir("runs/r")) == ["robustness.csv", "robustness.md"]  # the partial file went with it
    assert len(Path("runs/r/robustness.csv").read_text().splitlines()) == 22
    assert main(["robustness", "--duration", "2", "--out", "runs/r", "--resume"]) == 2  # nothing left to resume


def test_a_stopped_grid_keeps_its_cells(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                        capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(tmp_path)

    def two_then_stop(cells: list[studies.Cell], params: Path, duration: float, **kw: Any) -> list[dict]:
        for c in cells[:2]:
            key = studies.reproduce_command(params, duration, c.overrides)
            kw["finished"][key] = {**c.label, "fell": False, "steady_speed_m_s": 1.3, "reproduce": key}
        raise KeyboardInterrupt

    monkeypatch.setattr(studies, "run_cells", two_then_stop)
    assert main(["cpg", "grid", "hipB", "--n", "2", "--duration", "1"]) == 130
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "after 2/4 cells" in err and "--resume" in err
    assert os.listdir("runs/cpg_grid_hipB") == ["grid.partial.json"]
    monkeypatch.setattr(studies, "run_cells", lambda cells, params, duration, **kw: (
        [kw["finished"][studies.reproduce_command(params, duration, c.overrides)] for c in cells[:2]]
        + [{**c.label, "fell": True, "steady_speed_m_s": None} for c in cells[2:]]))
    monkeypatch.setattr(studies, "grid_heat_maps", lambda rows, png, title: png.write_bytes(b"png"))
    assert main(["cpg", "grid", "hipB", "--n", "2", "--duration", "1", "--resume"]) == 0
    assert "grid.partial.json" not in os.listdir("runs/cpg_grid_hipB")


def test_a_stopped_fdbmin_keeps_its_trials_for_reuse(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(tmp_path)

    def stopped(*args: object, walked: dict, **kwargs: object) -> None:
        walked["reflexwalk run x"] = {"fell": False, "error": "", "reproduce": "reflexwalk run x"}
        raise KeyboardInterrupt

    monkeypatch.setattr(fdb_min_search, "search", stopped)
    before = _tracked_state()
    assert main(["cpg", "fdbmin", "--duration", "5"]) == 130
    err = capsys.readouterr().err
    kept = Path("runs/cpg_fdb_min/trials.partial.csv")
    assert err.count("\n") == 1 and f"--reuse {kept}" in err
    assert list(fdb_min_search.read_trials(kept)) == ["reflexwalk run x"]
    assert _tracked_state() == before  # before: studies/cpg_fdb_min/provenance.json was rewritten at once


def test_ctrl_c_stops_robustness_with_one_line(tmp_path: Path) -> None:
    """The real thing: SIGINT to the whole process group, as a terminal sends it, workers included (about 8 s)."""
    proc = subprocess.Popen([sys.executable, "-m", "reflexwalk.cli", "robustness", "--duration", "20", "--workers",
                             "2", "--out", str(tmp_path / "r")], cwd=tmp_path, start_new_session=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(6)
    os.killpg(proc.pid, signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert "reflexwalk robustness: stopped by SIGINT after " in err
    assert "; continue with: reflexwalk robustness" in err or "; start again with: reflexwalk robustness" in err


@pytest.mark.slow  # a Dask cluster and 16 walks: about 25 s
def test_ctrl_c_stops_a_cpg_grid_without_worker_tracebacks(tmp_path: Path) -> None:
    """The Dask workers start with SIGINT blocked, so the terminal's Ctrl-C reaches only the main process (before,
    every worker printed its KeyboardInterrupt traceback)."""
    proc = subprocess.Popen([sys.executable, "-m", "reflexwalk.cli", "cpg", "grid", "hipB", "--n", "4", "--duration",
                             "10", "--workers", "2", "--out", str(tmp_path / "g")], cwd=tmp_path,
                            start_new_session=True, preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(14)
    os.killpg(proc.pid, signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert err.startswith("reflexwalk cpg grid: stopped by SIGINT after ")


# -- c. progress off a terminal -----------------------------------------------------------------------------

class Clock:
    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def test_progress_off_a_terminal_prints_a_line_per_interval_with_the_time_left() -> None:
    stream, clock = io.StringIO(), Clock()
    with Progress(10, "reflexwalk robustness", done=2, interval_s=20, stream=stream, clock=clock) as bar:
        for _ in range(8):
            clock.now += 6.0
            bar.update()
    lines = stream.getvalue().splitlines()
    assert lines == ["reflexwalk robustness: 6/10 runs, 24 s elapsed, about 24 s left",  # rate of this start only
                     "reflexwalk robustness: 10/10 runs, 48 s elapsed"]
    assert progress.duration_text(3725) == "1 h 02 min" and progress.duration_text(65) == "1 min 05 s"


def test_robustness_off_a_terminal_shows_progress(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(progress, "INTERVAL_S", 0.0)
    monkeypatch.setattr(robustness, "run_cases", lambda cases, *a: ((c, _fake_row(c)) for c in cases))
    assert main(["robustness", "--duration", "1"]) == 0
    err = capsys.readouterr().err.splitlines()
    assert err[0].startswith("reflexwalk robustness: 1/21 runs,") and "left" in err[0]
    assert err[-1].startswith("reflexwalk robustness: 21/21 runs,")


def test_one_long_walk_off_a_terminal_prints_a_heartbeat() -> None:
    stream = io.StringIO()
    with progress.heartbeat("reflexwalk run: walk_flat", interval_s=0.05, stream=stream):
        time.sleep(0.4)
    lines = stream.getvalue().splitlines()
    assert len(lines) >= 2 and all(line.startswith("reflexwalk run: walk_flat: ") for line in lines)
    assert lines[0].endswith(" s elapsed")


def test_run_off_a_terminal_prints_no_carriage_return_bar(tmp_path: Path) -> None:
    """Before, a walk of more than 5 s wrote tqdm's carriage-return bar into a log (about 4 s of CPU)."""
    done = subprocess.run([sys.executable, "-m", "reflexwalk.cli", "run", "walk_flat", "--duration", "8", "--out",
                           str(tmp_path / "w")], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "\r" not in done.stderr and "s/s" not in done.stderr
