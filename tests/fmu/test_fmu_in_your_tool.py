"""Issue 29 item 2: the examples of docs/fmu_in_your_tool.md do what the page says.

- docs/examples/fmu_driver/replay.c (plain C99, dlopen) replays a walk's recorded FMU inputs and prints the
  torques the master got, bit for bit; so does replay_fmpy.py, byte for byte the same text;
- on the 10-digit trace.csv of `reflexwalk run` the replay is close but not exact (the page says how close);
- parameters given by their params/*.toml names reach the FMU;
- libcosim_standing.py runs the controller alone in libcosim and gives fmpy's outputs bitwise.
"""

from __future__ import annotations

import dataclasses
import shutil
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import fmpy
import numpy as np
import pytest

from reflexwalk.runs.trace_io import read_trace
from reflexwalk.scenario import load_scenario
from reflexwalk.simulation import simulate

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "docs" / "examples" / "fmu_driver"
TORQUES = [f"{side}.{joint}.torque" for side in ("left", "right") for joint in ("hip", "knee", "ankle")]
FMI_HEADERS = Path(fmpy.__file__).parent / "c-code"  # the FMI 2.0 standard headers, shipped with fmpy


def gh2010_assignments() -> list[str]:
    """params/gh2010.toml as NAME=VALUE arguments: its keys are the FMU parameter names."""
    def flatten(table: dict, prefix: str = "") -> list[str]:
        out: list[str] = []
        for key, value in table.items():
            out += flatten(value, f"{prefix}{key}.") if isinstance(value, dict) else [f"{prefix}{key}={value!r}"]
        return out
    return flatten(tomllib.loads((ROOT / "params" / "gh2010.toml").read_text()))


@pytest.fixture(scope="module")
def workdir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("fmu_in_your_tool")


@pytest.fixture(scope="module")
def replay_exe(workdir: Path) -> Path:
    """replay.c compiled with the system cc, warnings as errors."""
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        pytest.skip("no C compiler on PATH")
    exe = workdir / "replay"
    done = subprocess.run([cc, "-std=c99", "-O2", "-Wall", "-Wextra", "-Wpedantic", "-Werror", f"-I{FMI_HEADERS}",
                           str(EXAMPLES / "replay.c"), "-o", str(exe), "-ldl"], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    return exe


@pytest.fixture(scope="module")
def fmu_dir(workdir: Path, fmu_path: Path) -> Path:
    """The FMU unzipped, as the page tells a C user to do."""
    target = workdir / "nmc"
    with zipfile.ZipFile(fmu_path) as z:
        z.extractall(target)
    return target


def write_full_precision(trace_time: np.ndarray, names: list[str], values: np.ndarray, path: Path) -> None:
    rows = [",".join(f'"{n}"' for n in ["time", *names])]
    rows += [",".join(format(x, ".17g") for x in [t, *row]) for t, row in zip(trace_time, values, strict=True)]
    path.write_text("\n".join(rows) + "\n")


@pytest.fixture(scope="module")
def exact_trace(workdir: Path, fmu_path: Path) -> Path:
    """1.5 s of the reference walk, every channel written with %.17g: the master's inputs and torques exactly."""
    scenario = dataclasses.replace(load_scenario(ROOT / "scenarios" / "walk_flat.toml"), duration_s=1.5)
    result = simulate(scenario, fmu_path=fmu_path)
    assert result.stop_reason is None and result.trace is not None
    path = workdir / "exact_trace.csv"
    write_full_precision(result.trace.time, result.trace.names, result.trace.values, path)
    return path


@pytest.fixture(scope="module")
def cli_trace(workdir: Path) -> Path:
    """The trace.csv of `reflexwalk run scenarios/walk_flat.toml --duration 1` (values with 10 digits)."""
    out = workdir / "walk"
    done = subprocess.run([str(Path(sys.executable).parent / "reflexwalk"), "run", str(ROOT / "scenarios" /
                           "walk_flat.toml"), "--duration", "1", "--out", str(out)], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    return out / "trace.csv"


def run_c(exe: Path, fmu_dir: Path, trace: Path, *assignments: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([str(exe), str(fmu_dir), str(trace), *assignments], capture_output=True, text=True)


def run_fmpy(fmu_path: Path, trace: Path, *options: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, str(EXAMPLES / "replay_fmpy.py"), str(fmu_path), str(trace), *options],
        capture_output=True, text=True)


def torques_of(csv_text: str, path: Path) -> tuple[np.ndarray, np.ndarray]:
    """(time, torques) of a replay's output, checking its header."""
    path.write_text(csv_text)
    trace = read_trace(path)
    assert trace.names == TORQUES
    return trace.time, np.column_stack([trace[n] for n in TORQUES])


def test_c_driver_replays_the_masters_torques_bitwise(replay_exe: Path, fmu_dir: Path, exact_trace: Path,
                                                      workdir: Path) -> None:
    done = run_c(replay_exe, fmu_dir, exact_trace, *gh2010_assignments())
    assert done.returncode == 0, done.stderr
    assert "16 of the trace's" in done.stderr  # the 16 body inputs; walk_flat drives no supraspinal input
    time, torques = torques_of(done.stdout, workdir / "c_exact.csv")
    recorded = read_trace(exact_trace)
    assert len(time) == len(recorded.time) == 1501
    np.testing.assert_array_equal(time, recorded.time)
    np.testing.assert_array_equal(torques, np.column_stack([recorded[n] for n in TORQUES]))
    # without any NAME=VALUE the FMU keeps its defaults, which are params/gh2010.toml's values
    assert run_c(replay_exe, fmu_dir, exact_trace).stdout == done.stdout


def test_fmpy_replay_prints_the_c_drivers_text(replay_exe: Path, fmu_dir: Path, fmu_path: Path,
                                              exact_trace: Path) -> None:
    by_c = run_c(replay_exe, fmu_dir, exact_trace)
    by_fmpy = run_fmpy(fmu_path, exact_trace, "--params", str(ROOT / "params" / "gh2010.toml"))
    assert by_fmpy.returncode == 0, by_fmpy.stderr
    assert by_fmpy.stdout == by_c.stdout


def test_replay_of_the_cli_trace_is_close_not_exact(replay_exe: Path, fmu_dir: Path, fmu_path: Path,
                                                    cli_trace: Path, workdir: Path) -> None:
    """trace.csv keeps 10 significant digits, so the replayed inputs are the master's rounded (by < 5e-10 of
    each value): the torques agree to about 1e-9 of their range, except where a muscle amplifies the rounding
    for a few ms (docs/fmu_in_your_tool.md gives the measured numbers)."""
    done = run_c(replay_exe, fmu_dir, cli_trace)
    assert done.returncode == 0, done.stderr
    assert run_fmpy(fmu_path, cli_trace).stdout == done.stdout
    time, torques = torques_of(done.stdout, workdir / "c_cli.csv")
    recorded = read_trace(cli_trace)
    np.testing.assert_array_equal(time, recorded.time)
    expected = np.column_stack([recorded[n] for n in TORQUES])
    # the initial outputs depend on the first inputs only: equal at the trace's 10 digits
    assert [f"{x:.10g}" for x in torques[0]] == [f"{x:.10g}" for x in expected[0]]
    deviation = np.abs(torques - expected).max(axis=1) / np.abs(expected).max()
    assert np.median(deviation) < 1e-7, np.median(deviation)
    assert deviation.max() < 1e-2, deviation.max()


def test_parameters_by_their_params_file_names_reach_the_fmu(replay_exe: Path, fmu_dir: Path,
                                                              exact_trace: Path, workdir: Path) -> None:
    _, default = torques_of(run_c(replay_exe, fmu_dir, exact_trace).stdout, workdir / "c_default.csv")
    changed = run_c(replay_exe, fmu_dir, exact_trace, "reflex.G_SOL=1.5", "choice.trunk_balance_rectified=false")
    assert changed.returncode == 0, changed.stderr
    _, torques = torques_of(changed.stdout, workdir / "c_changed.csv")
    assert not np.array_equal(torques[:, 2], default[:, 2])  # the left ankle feels the soleus gain
    unknown = run_c(replay_exe, fmu_dir, exact_trace, "reflex.G_NONE=1")
    assert unknown.returncode == 1 and "no FMU parameter: reflex.G_NONE" in unknown.stderr
    refused = run_c(replay_exe, fmu_dir, exact_trace, "delay.neural_step=0.0007")  # not a divisor of the delays
    assert refused.returncode == 1 and "fmi2ExitInitializationMode" in refused.stderr


def test_libcosim_example_gives_fmpys_outputs(fmu_path: Path) -> None:
    pytest.importorskip("libcosimpy")
    sys.path.insert(0, str(EXAMPLES))
    try:
        import libcosim_standing
    finally:
        sys.path.remove(str(EXAMPLES))
    rows = libcosim_standing.run(fmu_path, steps=1000, every=100)
    assert rows[-1] == [1.0, 1.0]  # both limb states ST: both feet loaded

    md = fmpy.read_model_description(str(fmu_path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipdir = fmpy.extract(str(fmu_path))
    fmu = fmpy.fmi2.FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                              modelIdentifier=md.coSimulation.modelIdentifier, instanceName="reference")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal([vr[n] for n in libcosim_standing.STANDING], list(libcosim_standing.STANDING.values()))
    fmu.exitInitializationMode()
    expected = []
    for n in range(1000):
        fmu.doStep(currentCommunicationPoint=n * 1e-3, communicationStepSize=1e-3)
        if n % 100 == 99:
            expected.append(fmu.getReal([vr[t] for t in TORQUES]))
    fmu.terminate()
    fmu.freeInstance()
    shutil.rmtree(unzipdir, ignore_errors=True)
    np.testing.assert_array_equal(np.array([row[1:] for row in rows[:-1]]), np.array(expected))
    done = subprocess.run([sys.executable, str(EXAMPLES / "libcosim_standing.py"), str(fmu_path)],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines()[-1] == "limb states (0 SW, 1 ST, 2 STend): 1 1"
