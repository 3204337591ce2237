"""Every command the README shows runs and does what its comment says (issue 29 f).

The commands are read from the README's ```sh blocks, so a new example without an entry in HOW fails
`test_every_readme_command_is_known`. They run in README order in one scratch folder that sees the checkout's
scenarios/, params/ and studies/ (read only), with shorter walks where the command takes --duration (or --n).
Marked slow, and so not in `make test`: only the optimizations (`optimize`, `cpg fdbmin`: hours) and the
cross-compiled build (`build --platforms all`: minutes, tests/fmu/test_platforms.py). Not run here at all:
`make` (the suite itself), `pip install` and `python -m build` (tests/test_wheel.py builds and installs the
wheel; test_the_wheel_build_command_finds_build checks the README's command).
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"


def readme_commands() -> list[str]:
    """The commands of the README's sh blocks, comments removed, continuation lines joined."""
    commands: list[str] = []
    for block in re.findall(r"```sh\n(.*?)```", README.read_text(encoding="utf-8"), flags=re.S):
        pending = ""
        for line in block.splitlines():
            if not line.strip() or line.lstrip().startswith("#"):
                continue  # blank, or the continuation of the comment above
            pending += line
            if pending.rstrip().endswith("\\"):
                pending = pending.rstrip()[:-1] + " "
                continue
            commands.append(shlex.join(shlex.split(pending, comments=True)))
            pending = ""
    return commands


@dataclass(frozen=True)
class How:
    """How the test runs one README command: `extra` arguments appended (later ones win in argparse),
    `slow` (why it is not in the default suite) or `skip` (why it is not run here)."""
    extra: tuple[str, ...] = ()
    slow: str = ""
    skip: str = ""
    exits: tuple[int, ...] = (0,)
    walks: bool = True  # the output must not report a fall
    needs: tuple[str, ...] = field(default=())


SHORT = ("--duration", "3")
HOW: dict[str, How] = {
    "make walk": How(skip="the project's own setup; the fixture walks instead"),
    "make test": How(skip="the test suite itself"),
    "reflexwalk run scenarios/push.toml --out runs/push": How(("--duration", "10")),  # the first push, at 8 s
    "reflexwalk run scenarios/walk_slopes.toml --out runs/s --seed 3 --duration 30": How(SHORT),
    "reflexwalk run scenarios/walk_flat.toml --out runs/k --set reflex.G_VAS=1.2": How(SHORT),
    "reflexwalk report runs/push": How(needs=("runs/push",)),
    "reflexwalk compare runs/walk runs/k --json cmp.json": How(exits=(0, 1), needs=("runs/k",)),  # 1: differences
    "reflexwalk build": How(),
    "reflexwalk build --platforms all --fmi3": How(slow="cross-compiles five platforms with zig"),
    "reflexwalk robustness": How(("--duration", "2")),
    "reflexwalk optimize studies/optimize/quick_fbl.toml --out runs/opt": How(slow="an optimization"),
    "reflexwalk cpg models": How(("--duration", "12")),
    "reflexwalk cpg fdbmin --kinds osc_first": How(slow="an optimization (the fdb_min search)"),
    "reflexwalk cpg grid hipB": How(("--n", "2", "--duration", "2")),
    "reflexwalk cpg speedmap hipB_SOLcst": How(),
    "reflexwalk run scenarios/speed_transition.toml --out runs/st": How(("--duration", "12")),
    # the README's own duration: what the example is for is the up-and-down sweep before the final jump
    "reflexwalk cpg transition --scenario scenarios/speed_sweep_direct.toml --duration 85 --out runs/sw": How(),
    "python -m reflexwalk.cpg.speed.sweep params/3fbl_speed.toml --out runs/sweep.toml": How(walks=False),
    # 10 s: the abrupt engagement falls at 7 s (test_the_engage_ramp_example_needs_its_ramp)
    "reflexwalk run scenarios/walk_flat.toml --params params/3fbl_speed.toml --set supraspinal.frequency_start=1.4 "
    "--set supraspinal.amplitude_start=2.1 --set cpg.engage_ramp=3 --out runs/r": How(("--duration", "10")),
    "reflexwalk optimize studies/cpg_fdb_min_opt/fdb_min.toml --out runs/fdb": How(slow="an optimization"),
    "reflexwalk --help": How(walks=False),
    ".venv/bin/python -m build": How(skip="tests/test_wheel.py builds the wheel"),
    "pip install 'dist/reflexwalk-0.1.0-*.whl'": How(skip="tests/test_wheel.py installs the wheel"),
    "reflexwalk walk": How(SHORT),
    "reflexwalk init my_study": How(walks=False),
    "reflexwalk run walk_slopes --params fbl_paper/sol01": How(SHORT),
    "reflexwalk run my_study/scenarios/push.toml --out runs/push": How(("--duration", "10"), needs=("my_study",)),
}


def test_every_readme_command_is_known() -> None:
    commands = readme_commands()
    assert sorted(set(commands) - set(HOW)) == [], "a README example the test does not run: add it to HOW"
    assert sorted(set(HOW) - set(commands)) == [], "HOW names a command the README no longer shows"


@pytest.fixture(scope="module")
def scratch(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A folder like the checkout after `make walk`: the data folders (read only) and runs/walk/."""
    folder = tmp_path_factory.mktemp("readme")
    for name in ("scenarios", "params", "studies"):
        os.symlink(ROOT / name, folder / name)
    _reflexwalk(folder, ["walk", "--duration", "3"])
    return folder


def _reflexwalk(cwd: Path, args: list[str]) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "reflexwalk.cli", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=1800)


def _run(command: str, how: How, cwd: Path) -> subprocess.CompletedProcess[str]:
    argv = shlex.split(command) + list(how.extra)
    if argv[0] == "reflexwalk":
        return _reflexwalk(cwd, argv[1:])
    assert argv[:2] == ["python", "-m"], command
    return subprocess.run([sys.executable, *argv[1:]], cwd=cwd, capture_output=True, text=True, timeout=600)


def _dirty_tracked() -> set[str]:
    """The tracked files of the checkout's data folders that differ from the index (new files are not counted:
    in a shared checkout others add theirs)."""
    done = subprocess.run(["git", "diff", "--name-only", "--", "studies", "params", "scenarios"], cwd=ROOT,
                          capture_output=True, text=True, check=True)
    return set(done.stdout.split())


def _case(command: str) -> object:
    how = HOW.get(command, How(skip="not in HOW (test_every_readme_command_is_known)"))
    marks = [pytest.mark.slow] if how.slow else []
    if how.skip:
        marks.append(pytest.mark.skip(reason=how.skip))
    return pytest.param(command, marks=marks, id=command[:90])


@pytest.mark.parametrize("command", [_case(c) for c in readme_commands()])
def test_readme_example(command: str, scratch: Path) -> None:
    how = HOW[command]
    for needed in how.needs:
        if not (scratch / needed).exists():
            pytest.skip(f"{needed} comes from an earlier README command (run the whole file)")
    before = _dirty_tracked()
    done = _run(command, how, scratch)
    assert done.returncode in how.exits, f"{command}: exit {done.returncode}\n{done.stderr[-3000:]}"
    if how.walks:
        text = done.stdout + done.stderr
        assert "FELL" not in text and "fell:" not in text, f"{command} ended in a fall:\n{done.stdout[-2000:]}"
    assert _dirty_tracked() - before == set(), f"{command} changed committed files"


def test_the_engage_ramp_example_needs_its_ramp(tmp_path: Path) -> None:
    """What the example's comment says: without the ramp the same start falls (at about 7 s)."""
    done = _reflexwalk(ROOT, ["run", "scenarios/walk_flat.toml", "--params", "params/3fbl_speed.toml", "--set",
                              "supraspinal.frequency_start=1.4", "--set", "supraspinal.amplitude_start=2.1", "--set",
                              "cpg.engage_ramp=0", "--duration", "10", "--out", str(tmp_path / "r0")])
    assert done.returncode == 0 and done.stdout.startswith("FELL at "), done.stdout + done.stderr


def test_the_wheel_build_command_finds_build() -> None:
    """The README's wheel command, in the checkout (which has a build/ folder once the FMU is built): a plain
    `python -m build` there failed ('build' is a package and cannot be directly executed, or no module)."""
    command = next(c for c in readme_commands() if c.endswith("-m build"))
    interpreter = shlex.split(command)[0]
    (ROOT / "build").mkdir(exist_ok=True)
    done = subprocess.run([str(ROOT / interpreter) if "/" in interpreter else interpreter, "-m", "build",
                           "--version"], cwd=ROOT, capture_output=True, text=True, timeout=120,
                          env={k: v for k, v in os.environ.items() if k != "VIRTUAL_ENV"})
    assert done.returncode == 0, done.stderr
