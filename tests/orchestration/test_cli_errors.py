"""A user mistake exits with status 2 and one line naming the problem, never a traceback."""

import subprocess
import sys
from pathlib import Path

import pytest


def _cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "reflexwalk.cli", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=120)


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["run", "nope.toml", "--out", "o"], "nope.toml: scenario file not found"),
        (["run", "bad.toml", "--out", "o"], "bad.toml: unknown key 'colour'"),
        (["run", "ok.toml", "--out", "o", "--set", "G_SOL"], "expected NAME=VALUE"),
        (["run", "ok.toml", "--out", "o", "--set", "reflex.G_SOL=high"], "is not a number or true/false"),
        # a bad --set value is blamed on --set, not on the parameter file it overrides
        (["run", "ok.toml", "--out", "o", "--set", "reflex.G_SOL=nan"], "parameter override (--set) of"),
        (["run", "ok.toml", "--out", "o", "--set", "reflex.G_SOL=99"], "ok.toml: reflex.G_SOL = 99.0; allowed range"),
        (["run", "ok.toml", "--out", "o", "--duration", "-3"], "--duration -3.0"),
        (["run", "ok.toml", "--out", "o", "--seed", "-1"], "--seed -1"),
        (["run", "ok.toml", "--out", "o", "--params", "missing.toml"], "missing.toml: parameter file not found"),
        (["report", "."], "no trace.csv here"),
    ],
)
def test_user_mistakes_exit_2_with_one_line(tmp_path: Path, args: list[str], fragment: str) -> None:
    (tmp_path / "p.toml").write_text("[reflex]\nG_SOL = 1.2\n")
    (tmp_path / "ok.toml").write_text('duration_s = 1.0\nparams = "p.toml"\n')
    (tmp_path / "bad.toml").write_text('duration_s = 1.0\nparams = "p.toml"\ncolour = "red"\n')
    proc = _cli(*args, cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and fragment in lines[0], proc.stderr
    assert not (tmp_path / "o").exists(), "nothing is written for a refused run"


def test_help_shows_examples(tmp_path: Path) -> None:
    proc = _cli("--help", cwd=tmp_path)
    assert proc.returncode == 0
    assert "reflexwalk run scenarios/push.toml" in proc.stdout


LONG = "x" * 300  # longer than any file system's name limit (255 bytes): ENAMETOOLONG


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        # issue 28 item 9: each was a traceback (OSError ENAMETOOLONG, NotADirectoryError)
        (["run", "ok.toml", "--out", LONG], "is 300 bytes long; a name may have at most 255"),
        (["run", "ok.toml", "--out", f"runs/{LONG}/r"], "is 300 bytes long; a name may have at most 255"),
        (["init", "afile"], "afile: exists and is not a folder; expected a new folder for init"),
        (["init", "afile/x"], "afile/x: afile is a file, so no folder can be made under it"),
        (["init", LONG], "is 300 bytes long; a name may have at most 255"),
        (["optimize", "opt.toml", "--out", LONG], "is 300 bytes long; a name may have at most 255"),
        (["optimize", "opt.toml", "--out", "afile/x"], "afile is a file, so no folder can be made under it"),
        (["optimize", "opt.toml", "--out", "afile"], "afile: exists and is not a folder"),
    ],
    ids=["run-long-out", "run-long-component", "init-on-a-file", "init-under-a-file", "init-long",
         "optimize-long-out", "optimize-under-a-file", "optimize-on-a-file"],
)
def test_bad_output_paths_exit_2_with_one_line(tmp_path: Path, args: list[str], fragment: str) -> None:
    (tmp_path / "p.toml").write_text("[reflex]\nG_SOL = 1.2\n")
    (tmp_path / "ok.toml").write_text('duration_s = 1.0\nparams = "p.toml"\n')
    (tmp_path / "afile").write_text("the user's")
    (tmp_path / "start.toml").write_text("[p]\na = 0.5\n")
    (tmp_path / "opt.toml").write_text(
        'algorithm = "pso"\npopulation = 2\ngenerations = 1\nstart = "start.toml"\nduration_s = 1.0\n'
        '[evaluator]\nfunction = "reflexwalk.optimize.synthetic:evaluate"\n[parameters]\n"p.a" = [0.0, 1.0]\n')
    before = sorted(p.name for p in tmp_path.iterdir())
    proc = _cli(*args, cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and fragment in lines[0], proc.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == before, "nothing is created for a refused command"
    assert (tmp_path / "afile").read_text() == "the user's"


@pytest.mark.parametrize(
    ("scenario", "params", "fragment"),
    [
        # issue 28 item 11: a bad value in the scenario's [overrides] was blamed on the parameter file
        ('[overrides]\n"reflex.G_SOL" = 99.0\n', "[reflex]\nG_SOL = 1.2\n",
         "s.toml [overrides]: reflex.G_SOL = 99.0; allowed range"),
        ('[overrides]\n"reflex.G_SOLL" = 1.0\n', "[reflex]\nG_SOL = 1.2\n",
         "s.toml [overrides]: 'reflex.G_SOLL' is not a parameter"),
        # a bad value in the parameter file names that file (and the scenario it was read for)
        ("", "[reflex]\nG_SOL = 99.0\n", "p.toml (via "),
    ],
    ids=["override-range", "override-name", "params-file-range"],
)
def test_a_bad_parameter_names_the_file_that_holds_it(tmp_path: Path, scenario: str, params: str,
                                                      fragment: str) -> None:
    (tmp_path / "p.toml").write_text(params)
    (tmp_path / "s.toml").write_text(f'duration_s = 0.01\nparams = "p.toml"\n{scenario}')
    proc = _cli("run", "s.toml", "--out", "o", cwd=tmp_path)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and fragment in lines[0], proc.stderr
    if scenario:
        assert "p.toml" not in lines[0], "the parameter file does not hold the bad value"
