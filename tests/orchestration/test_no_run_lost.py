"""Issue 12, one regression test per measured defect: no run is ever lost or faked.

Each case failed on the code before the fix (a lost previous run, a mixed folder, exit 0 or 1 with a
traceback, a PASSED verdict on a truncated trace, a hang); the comment on each says how.
"""

from __future__ import annotations

import signal
import threading
from pathlib import Path

import numpy as np
import pytest
from test_run_folder import snapshot, strays

import reflexwalk.runs.output as output
from reflexwalk.cli import main
from reflexwalk.errors import ScenarioError
from reflexwalk.mechanics import Terrain, TerrainConfig
from reflexwalk.runs.trace_io import write_trace
from reflexwalk.scenario import load_scenario
from reflexwalk.simulation import RunInterrupted, simulate

REPO = Path(__file__).resolve().parents[2]
PARAMS = REPO / "params" / "gh2010.toml"
WALK = REPO / "scenarios" / "walk_flat.toml"


@pytest.fixture
def previous(tmp_path: Path) -> Path:
    """A run folder holding an earlier run (its four files, with recognisable bytes)."""
    out = tmp_path / "DIR"
    out.mkdir()
    for name in output.RUN_FILES:
        (out / name).write_bytes(f"previous {name}".encode())
    return out


@pytest.fixture
def fast_report(monkeypatch: pytest.MonkeyPatch) -> None:
    """report.png drawing takes ~10 s on the loaded 2-core machine; these tests are about which files a
    folder holds, so a stub writes the PNG (the real report is drawn by the kill tests and test_walk)."""
    monkeypatch.setattr(output, "write_report", lambda path, *a, **k: Path(path).write_bytes(b"\x89PNG stub"))


def _scenario(tmp_path: Path, body: str, name: str = "s.toml", duration: float = 0.01) -> Path:
    path = tmp_path / name
    path.write_text(f'duration_s = {duration}\nparams = "{PARAMS}"\n{body}\n', encoding="utf-8")
    return path


def _refused(capsys: pytest.CaptureFixture, argv: list[str], fragment: str) -> str:
    """The command exits 2 with one line naming the problem, and no traceback."""
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and fragment in lines[0], err
    return lines[0]


# -- 1. Ctrl-C destroyed the previous run and exited 0 ------------------------------------------------------

def _interrupt_after(seconds: float) -> threading.Timer:
    timer = threading.Timer(seconds, signal.raise_signal, (signal.SIGINT,))
    timer.start()
    return timer


@pytest.fixture
def sigint_raises() -> object:
    """Ctrl-C as in a terminal (pytest may have been started with SIGINT ignored, as a background job)."""
    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, old)


def test_ctrl_c_exits_130_and_leaves_the_previous_run(previous: Path, capsys: pytest.CaptureFixture,
                                                       sigint_raises: None) -> None:
    # before: simulate() swallowed the KeyboardInterrupt, the partial run replaced DIR and the exit was 0
    before = snapshot(previous)
    timer = _interrupt_after(3.0)
    try:
        status = main(["run", str(WALK), "--out", str(previous), "--duration", "60"])
    finally:
        timer.cancel()
    assert status == 130
    last = capsys.readouterr().err.strip().splitlines()[-1]
    assert "interrupted by SIGINT" in last and "left as it was" in last
    assert snapshot(previous) == before and strays(previous.parent) == []


def test_keep_partial_writes_the_partial_run_marked_incomplete(previous: Path, fast_report: None,
                                                               sigint_raises: None) -> None:
    import json

    timer = _interrupt_after(3.0)
    try:
        status = main(["run", str(WALK), "--out", str(previous), "--duration", "60", "--keep-partial"])
    finally:
        timer.cancel()
    assert status == 130
    summary = json.loads((previous / "summary.json").read_text())
    assert summary["complete"] is False and summary["ended"] == "interrupted"
    assert "interrupted by SIGINT" in summary["stop_reason"]
    assert json.loads((previous / "trace.json").read_text())["complete"] is False
    assert b"previous" not in (previous / "trace.csv").read_bytes()


def test_simulate_raises_on_interrupt_instead_of_returning_a_result(monkeypatch: pytest.MonkeyPatch,
                                                                     tmp_path: Path) -> None:
    from reflexwalk.runs import interrupt

    monkeypatch.setattr(interrupt, "requested", "SIGINT")  # as the CLI's handler sets it during stepping
    with pytest.raises(RunInterrupted) as stop:
        simulate(load_scenario(_scenario(tmp_path, "", duration=0.05)))
    assert stop.value.result.interrupted and stop.value.result.stop_reason.startswith("interrupted by SIGINT")


# -- 2. a run folder was not replaced as a whole --------------------------------------------------------------

@pytest.mark.parametrize(
    ("body", "extra", "fragment"),
    [
        ("", ["--set", "delay.neural_step=0.0007"], "the controller FMU refused the parameters"),
        ("[record]\ninterval_s = 1.0", [], "gives 1 trace row"),
        ("", ["--duration", "1e-320"], "--duration 1e-320"),
        ("[initial]\njoint_velocities = [1e300, 0, 0, 0, 0, 0]", [], "joint_velocities"),
        ("[record]\nchannels = []", [], "channels = []"),  # before: a KeyError after trace.csv was replaced
    ],
    ids=["neural-step", "one-row-interval", "tiny-duration", "huge-velocity", "no-channels"],
)
def test_runs_with_at_most_one_row_are_refused_and_leave_dir(tmp_path: Path, previous: Path,
                                                             capsys: pytest.CaptureFixture, body: str,
                                                             extra: list[str], fragment: str) -> None:
    # before: exit 0, summary.json and trace.json rewritten beside the previous trace.csv and report.png
    before = snapshot(previous)
    scenario = _scenario(tmp_path, body, duration=0.05)
    _refused(capsys, ["run", str(scenario), "--out", str(previous), *extra], fragment)
    assert snapshot(previous) == before


def test_a_new_run_leaves_nothing_of_the_previous_one(tmp_path: Path, previous: Path, fast_report: None,
                                                      capsys: pytest.CaptureFixture) -> None:
    # a run recorded without the channels report.png needs has no report.png: the old one must not stay
    scenario = _scenario(tmp_path, '[record]\nchannels = ["*.hip.angle"]')
    assert main(["run", str(scenario), "--out", str(previous)]) == 0
    files = snapshot(previous)
    assert sorted(files) == ["summary.json", "trace.csv", "trace.json"]
    assert not any(b"previous" in data for data in files.values())
    assert strays(previous.parent) == []


# -- 3. compare passed truncated traces ------------------------------------------------------------------------

def _trace(path: Path, rows: int) -> Path:
    time = np.arange(rows) * 0.001
    write_trace(path, time, ["a", "b"], np.column_stack([np.sin(time), np.cos(time)]))
    return path


@pytest.mark.parametrize("rows", [1, 100, 500], ids=["one-row", "10-percent", "50-percent"])
def test_compare_refuses_truncated_traces(tmp_path: Path, capsys: pytest.CaptureFixture, rows: int) -> None:
    # before: "2 of 2 signals valid, PASSED", exit 0, for every truncation, and for a truncated BASE too
    full, short = _trace(tmp_path / "full.csv", 1000), _trace(tmp_path / "short.csv", rows)
    _refused(capsys, ["compare", str(full), str(short)], "not comparable")
    _refused(capsys, ["compare", str(short), str(full)], "not comparable")
    assert main(["compare", str(full), str(short), "--overlap"]) in (0, 1)  # asked for explicitly
    assert "common time range" in capsys.readouterr().out


def test_compare_accepts_ranges_within_one_sample(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert main(["compare", str(_trace(tmp_path / "a.csv", 1000)), str(_trace(tmp_path / "b.csv", 999))]) == 0
    assert "PASSED" in capsys.readouterr().out


def test_compare_refuses_a_run_that_says_it_is_incomplete(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    run = tmp_path / "run"
    run.mkdir()
    _trace(run / "trace.csv", 1000)
    (run / "summary.json").write_text('{"complete": false, "stop_reason": "interrupted by SIGINT at t = 1 s"}')
    base = _trace(tmp_path / "base.csv", 1000)
    _refused(capsys, ["compare", str(base), str(run)], "incomplete run")
    assert main(["compare", str(base), str(run), "--overlap"]) == 0


@pytest.mark.parametrize(
    ("content", "fragment"),
    [(b"", "empty"), (b"\x89PNG\r\n\x1a\n\x00\x00\xff\xfe", "not UTF-8"),
     (b'"time","a"\n0.0,1\n0.001,', "is not a number"), (b'"time","a"\n0.0,1\x00\n', "NUL")],
    ids=["empty", "binary", "truncated-line", "nul-bytes"],
)
def test_compare_on_unusable_files_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture, content: bytes,
                                           fragment: str) -> None:
    # before: the binary file gave a UnicodeDecodeError traceback and exit 1 ("differences")
    bad = tmp_path / "bad.csv"
    bad.write_bytes(content)
    _refused(capsys, ["compare", str(_trace(tmp_path / "ok.csv", 10)), str(bad)], fragment)


def test_compare_report_replaces_its_folder_whole(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    a, b = _trace(tmp_path / "a.csv", 200), _trace(tmp_path / "b.csv", 200)
    report = tmp_path / "rep"
    report.mkdir()
    (report / "tube_old_signal.png").write_bytes(b"stale")
    assert main(["compare", str(a), str(b), "--report", str(report)]) == 0
    assert sorted(p.name for p in report.iterdir()) == ["index.html", "interactive.html", "tube_a.png", "tube_b.png"]
    (report / "mine.txt").write_text("user file")
    _refused(capsys, ["compare", str(a), str(b), "--report", str(report)], "'mine.txt'")


# -- 4. the random terrain hung with unbounded memory -----------------------------------------------------------

def test_tiny_random_terrain_lengths_are_refused_not_looped_on() -> None:
    def too_long(signum: int, frame: object) -> None:
        raise TimeoutError("Terrain construction did not finish: the 1e-300 loop")

    old = signal.signal(signal.SIGALRM, too_long)
    signal.alarm(30)
    try:
        cfg = TerrainConfig(kind="random", ramp_length_m=(1e-300, 1e-300), plateau_length_m=(1e-300, 1e-300),
                            gap_length_m=(1e-300, 1e-300))
        with pytest.raises(ValueError, match="ramp_length_m"):
            Terrain(cfg)
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


# -- 5. problems found late or as tracebacks -----------------------------------------------------------------------

RANDOM = '[terrain]\nkind = "random"\n'


@pytest.mark.parametrize(
    ("body", "fragment"),
    [
        ("[[push]]\nforce_n = nan\nstart_s = 0.0\nduration_s = 0.01", "Push.force_n = nan"),
        ("[[push]]\nforce_n = 50.0\nstart_s = -0.1\nduration_s = 0.01", "start_s >= 0"),
        ("[[push]]\nforce_n = 50.0\nstart_s = 0.0005\nduration_s = 0.01", "Push.start_s"),
        ('[terrain]\nkind = "slope"\nslope_percent = 99\n[initial]\ntrunk_pitch = 1.5', "below the ground"),
        (RANDOM + "ramp_length_m = [0.5, inf]", "ramp_length_m"),
        (RANDOM + "gap_length_m = [1e-300, 1e-300]", "gap_length_m"),
    ],
    ids=["push-nan", "push-negative-start", "push-half-ms", "foot-below-ground", "inf-length", "tiny-length"],
)
def test_bad_scenario_fields_are_one_line_before_any_step(tmp_path: Path, previous: Path,
                                                          capsys: pytest.CaptureFixture, body: str,
                                                          fragment: str) -> None:
    # before: tracebacks (ValueError from the mechanics, OverflowError from the terrain) or a hang
    before = snapshot(previous)
    _refused(capsys, ["run", str(_scenario(tmp_path, body)), "--out", str(previous)], fragment)
    assert snapshot(previous) == before


def test_files_that_are_not_utf8_and_nul_paths(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    latin = tmp_path / "latin1.toml"
    latin.write_bytes('description = "Gel\xe4nde"\nduration_s = 0.01\n'.encode("latin-1") +
                      f'params = "{PARAMS}"\n'.encode())
    _refused(capsys, ["run", str(latin), "--out", str(tmp_path / "o")], "not UTF-8")
    params = tmp_path / "p.toml"
    params.write_bytes(b"[reflex]\nG_SOL = 1.2 # \xff\n")
    ok = _scenario(tmp_path, "")
    _refused(capsys, ["run", str(ok), "--out", str(tmp_path / "o"), "--params", str(params)], "not UTF-8")
    _refused(capsys, ["run", "a\0b.toml", "--out", str(tmp_path / "o")], "NUL")
    _refused(capsys, ["run", str(ok), "--out", str(tmp_path / "o"), "--params", "p\0.toml"], "NUL")
    _refused(capsys, ["run", str(ok), "--out", "o\0x"], "NUL")
    assert not (tmp_path / "o").exists()


def test_out_problems_are_found_before_the_simulation(tmp_path: Path, capsys: pytest.CaptureFixture,
                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    # before: found only after the whole simulation (or, for "", written into the current folder)
    monkeypatch.chdir(tmp_path)
    import reflexwalk.simulation

    def never(*args: object, **kwargs: object) -> None:
        raise AssertionError("the simulation must not start")

    monkeypatch.setattr(reflexwalk.simulation, "simulate", never)
    ok = _scenario(tmp_path, "")
    (tmp_path / "afile").write_text("x")
    _refused(capsys, ["run", str(ok), "--out", "afile"], "exists and is not a folder")
    _refused(capsys, ["run", str(ok), "--out", "afile/run"], "is a file, so no folder can be made under it")
    _refused(capsys, ["run", str(ok), "--out", "/proc/reflexwalk_run"], "cannot write in /proc")
    _refused(capsys, ["run", str(ok), "--out", ""], "expected a folder name")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile", "s.toml"]


def test_report_on_a_damaged_trace_is_one_line(previous: Path, capsys: pytest.CaptureFixture) -> None:
    (previous / "trace.csv").write_bytes(b'"time","a"\n0.0,1\n0.001,\xff\n')
    _refused(capsys, ["report", str(previous)], "not UTF-8")
    (previous / "trace.csv").write_text('"time","a"\n0.0,1\n0.001,oops\n')
    _refused(capsys, ["report", str(previous)], "'oops' is not a number")


def test_scenario_errors_name_file_and_field(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match=r"s\.toml \[record\]: interval_s = 0\.05 with duration_s = 0\.01"):
        load_scenario(_scenario(tmp_path, "[record]\ninterval_s = 0.05"))
