"""Kill tests (issue 12): SIGINT, SIGTERM or SIGKILL at a random time, or while the outputs are being written,
never leaves DIR holding anything but the previous run, byte for byte, or the complete new one.

The default suite runs one trial per signal (KILL_TRIALS); `pytest -m slow` runs SLOW_TRIALS_PER_CASE more per
signal and timing (random / while writing). Trial times come from a seeded generator, so a failure can be
repeated.
"""

from __future__ import annotations

import json
import random
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from test_run_folder import snapshot, strays

from reflexwalk.runs.folder import OutputFolder
from reflexwalk.runs.output import RUN_FILES, is_run_file

REPO = Path(__file__).resolve().parents[2]
WALK = REPO / "scenarios" / "walk_flat.toml"
PREVIOUS_S, NEW_S = "0.3", "0.5"  # durations of the previous and the new run, to tell them apart
SIGNALS = {"SIGINT": (signal.SIGINT, 130), "SIGTERM": (signal.SIGTERM, 143), "SIGKILL": (signal.SIGKILL, -9)}
KILL_TRIALS = [("SIGINT", "random", 1), ("SIGTERM", "writing", 2), ("SIGKILL", "writing", 3)]
SLOW_TRIALS_PER_CASE = 4


def _start(out: Path) -> subprocess.Popen:
    # SIGINT as in a terminal: a test runner started in the background passes it on ignored
    return subprocess.Popen([sys.executable, "-m", "reflexwalk.cli", "run", str(WALK), "--out", str(out),
                             "--duration", NEW_S], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))


@pytest.fixture(scope="module")
def previous_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, float]:
    """A real previous run (all four files) and how long a run of the new one takes, in s."""
    out = tmp_path_factory.mktemp("previous") / "DIR"
    started = time.monotonic()
    proc = _start(out)
    _, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, err
    elapsed = time.monotonic() - started
    # make it the "previous" run: same files, a different duration than the runs the trials start
    trace_json = json.loads((out / "trace.json").read_text())
    trace_json["scenario"]["duration_s"] = float(PREVIOUS_S)
    (out / "trace.json").write_text(json.dumps(trace_json))
    assert sorted(p.name for p in out.iterdir()) == sorted(RUN_FILES)
    return out, elapsed


def _wait_for_writing(parent: Path, proc: subprocess.Popen, timeout: float) -> bool:
    """Until the run's temporary folder appears (the outputs are being written); False if it ended first."""
    end = time.monotonic() + timeout
    while time.monotonic() < end and proc.poll() is None:
        if any(".DIR.partial-" in p.name for p in parent.iterdir()):
            return True
        time.sleep(0.02)
    return False


def kill_trial(previous: Path, run_time: float, work: Path, name: str, timing: str, seed: int) -> str:
    """One trial; returns "untouched" or "replaced" (asserting that DIR is exactly one of the two)."""
    sig, status = SIGNALS[name]
    rng = random.Random(seed)
    out = work / "DIR"
    shutil.copytree(previous, out)
    before = snapshot(out)
    proc = _start(out)
    if timing == "random":
        time.sleep(rng.uniform(1.0, 1.1 * run_time))  # after the interpreter started
    else:
        _wait_for_writing(work, proc, 2 * run_time + 60)
        time.sleep(rng.uniform(0.0, 1.5))
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=600)
    assert "Traceback" not in err, err
    # -signum: the signal came before main() installed its handler or after it put the old one back (the
    # interpreter starting or shutting down); the folder must be right in every case
    allowed = {status, -sig}
    files = snapshot(out)
    if files == before:
        assert proc.returncode in allowed, (proc.returncode, err)
        outcome = "untouched"
    else:  # the run was written before the signal: it must be the complete new run, nothing else
        assert proc.returncode in allowed | {0}, (proc.returncode, err)
        assert sorted(files) == sorted(RUN_FILES), f"{name} ({timing}) left a mixed folder: {sorted(files)}"
        assert json.loads(files["summary.json"])["complete"] is True
        assert json.loads(files["trace.json"])["scenario"]["duration_s"] == float(NEW_S)
        outcome = "replaced"
    if sig == signal.SIGKILL:  # no cleanup is possible; the next write to DIR removes what is left
        OutputFolder(out, owned=is_run_file).write(lambda tmp: None, keep_existing=True)
        assert snapshot(out) == files
    assert strays(work) == []
    return outcome


@pytest.mark.parametrize(("name", "timing", "seed"), KILL_TRIALS, ids=[f"{n}-{t}" for n, t, _ in KILL_TRIALS])
def test_a_killed_run_leaves_the_previous_run_intact(previous_run: tuple[Path, float], tmp_path: Path,
                                                     name: str, timing: str, seed: int) -> None:
    kill_trial(*previous_run, tmp_path, name, timing, seed)


@pytest.mark.slow
@pytest.mark.parametrize("name", list(SIGNALS))
@pytest.mark.parametrize("timing", ["random", "writing"])
def test_many_kill_trials(previous_run: tuple[Path, float], tmp_path: Path, name: str, timing: str) -> None:
    outcomes = []
    for trial in range(SLOW_TRIALS_PER_CASE):
        work = tmp_path / f"trial{trial}"
        work.mkdir()
        outcomes.append(kill_trial(*previous_run, work, name, timing, seed=100 * trial + len(name)))
    print(f"{name} {timing}: {outcomes}")
