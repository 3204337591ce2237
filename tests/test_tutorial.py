"""Every command of docs/tutorial.md runs and writes what the tutorial says it writes (issue 29 item 1).

The commands are read from the tutorial's ```sh blocks: comments dropped, continuation lines joined, a here-document
(`cat > FILE <<'EOF'` ... `EOF`) kept whole with its lines. They run in tutorial order, each with bash, in one
scratch folder that stands for the fresh clone: it sees the checkout's scenarios/, params/ and studies/ (as
symlinks, read only), has this interpreter's bin folder (the .venv) first on PATH, and runs `reflexwalk` as this
interpreter's `-m reflexwalk.cli`.

What differs from a user's session, and why:
- **Shorter walks.** Where the command takes `--duration`, the test appends a shorter one (argparse keeps the last),
  e.g. the 20 s walks become 8 s: `make walk` and the sol01 run alike, so that `compare` still sees two traces of
  the same length; the push walk 10 s (its first push is at 8 s); the speed scenario 19 s (the hold of its first speed
  command, 9 to 18 s, with the reached speed beside the command).
- **Not run:** `git clone URL reflexwalk` and `cd reflexwalk` (the scratch folder is the clone) and
  `. .venv/bin/activate` (PATH is set instead). `make walk` runs as the `reflexwalk walk` that is its recipe in the
  Makefile (checked here); the set-up part of it is what `make test` itself needs.

Each command must exit 0 (`compare` 1: the tutorial says the two gaits differ), write the files of its WRITES
entry, report no fall, and leave every file git tracks as it was. The pictures of the tutorial are the outputs
named in PICTURE, downscaled: `python tests/test_tutorial.py --pictures` runs the commands at their full length
and rewrites docs/images/tutorial_*.png from them.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TUTORIAL = ROOT / "docs" / "tutorial.md"
IMAGES = ROOT / "docs" / "images"
MAX_PICTURE_BYTES = 200_000


def tutorial_commands(text: str | None = None) -> list[str]:
    """The commands of the tutorial's sh blocks, in order: comments removed, continuations joined, heredocs whole."""
    text = TUTORIAL.read_text(encoding="utf-8") if text is None else text
    commands: list[str] = []
    for block in re.findall(r"```sh\n(.*?)```", text, flags=re.S):
        lines = block.splitlines()
        i = 0
        while i < len(lines):
            line = lines[i]
            i += 1
            if not line.strip() or line.lstrip().startswith("#"):
                continue
            heredoc = re.search(r"<<\s*'?(\w+)'?", line)
            if heredoc:
                body = [line]
                while i < len(lines) and lines[i] != heredoc.group(1):
                    body.append(lines[i])
                    i += 1
                body.append(lines[i] if i < len(lines) else "")
                i += 1
                commands.append("\n".join(body))
                continue
            command = re.sub(r"\s+#.*$", "", line).strip()
            while command.endswith("\\") and i < len(lines):
                command = command[:-1].rstrip() + " " + re.sub(r"\s+#.*$", "", lines[i]).strip()
                i += 1
            commands.append(command)
    return commands


@dataclass(frozen=True)
class How:
    """How the test runs one tutorial command: `extra` appended, `skip` (why not run), the exit statuses it
    may give, the files it must write (relative to the clone) and the output it must print."""
    extra: str = ""
    skip: str = ""
    exits: tuple[int, ...] = (0,)
    writes: tuple[str, ...] = ()
    prints: str = ""
    walks: bool = True


RUN_FOLDER = ("trace.csv", "trace.json", "summary.json", "report.png")
HOW: dict[str, How] = {
    "git clone URL reflexwalk": How(skip="the scratch folder stands for the clone"),
    "cd reflexwalk": How(skip="the scratch folder stands for the clone"),
    "make walk": How("--duration 8", writes=tuple(f"runs/walk/{f}" for f in RUN_FOLDER), prints="outputs"),
    ". .venv/bin/activate": How(skip="the test puts the environment's bin folder first on PATH"),
    "reflexwalk --help": How(prints="usage: reflexwalk", walks=False),
    "reflexwalk report runs/walk --norm schwartz2008": How(writes=("runs/walk/report.png", "runs/walk/summary.json")),
    "reflexwalk run scenarios/push.toml --out runs/push": How("--duration 10",
                                                              writes=tuple(f"runs/push/{f}" for f in RUN_FOLDER)),
    "reflexwalk run scenarios/walk_flat.toml --params params/fbl_paper/sol01.toml --out runs/sol01":
        How("--duration 8", writes=tuple(f"runs/sol01/{f}" for f in RUN_FOLDER)),
    "reflexwalk compare runs/walk runs/sol01 --signals 'left.*.angle' --report runs/compare_sol01":
        How(exits=(1,), writes=("runs/compare_sol01/index.html", "runs/compare_sol01/cycle_left.ankle.angle.png"),
            prints="DIFFERENCES FOUND"),
    "mkdir -p runs": How(walks=False),
    "reflexwalk cpg transition --scenario runs/speed.toml --out runs/speed":
        How("--duration 19", writes=("runs/speed/speed.png", "runs/speed/summary.json"), prints="(command 1.200 m/s)"),
}
HEREDOC_WRITES = {"cat > runs/speed.toml": "runs/speed.toml"}

#: docs/images/<name>: the output of the command it is taken from, right after that command (a later one may
#: rewrite the file: `report --norm` redraws runs/walk/report.png).
PICTURE: dict[str, tuple[str, str]] = {
    "tutorial_walk_report.png": ("make walk", "runs/walk/report.png"),
    "tutorial_report_children.png": ("reflexwalk report runs/walk --norm schwartz2008", "runs/walk/report.png"),
    "tutorial_push_report.png": ("reflexwalk run scenarios/push.toml --out runs/push", "runs/push/report.png"),
    "tutorial_compare_ankle.png": ("reflexwalk compare runs/walk runs/sol01 --signals 'left.*.angle' --report "
                                   "runs/compare_sol01", "runs/compare_sol01/cycle_left.ankle.angle.png"),
    "tutorial_speed.png": ("reflexwalk cpg transition --scenario runs/speed.toml --out runs/speed",
                           "runs/speed/speed.png"),
}


def _how(command: str) -> How:
    for prefix, target in HEREDOC_WRITES.items():
        if command.startswith(prefix):
            return How(writes=(target,), walks=False)
    return HOW[command]


def test_every_tutorial_command_is_known() -> None:
    commands = [c for c in tutorial_commands() if not any(c.startswith(p) for p in HEREDOC_WRITES)]
    assert sorted(set(commands) - set(HOW)) == [], "a tutorial command the test does not run: add it to HOW"
    assert sorted(set(HOW) - set(commands)) == [], "HOW names a command the tutorial no longer shows"
    assert len([c for c in tutorial_commands() if "<<" in c]) == len(HEREDOC_WRITES)


def test_the_parser_keeps_heredocs_and_drops_comments() -> None:
    text = "```sh\nmake walk   # note\n# a comment\ncat > a.toml <<'EOF'\nx = 1  # kept\n\nEOF\necho \\\n  b\n```\n"
    assert tutorial_commands(text) == ["make walk", "cat > a.toml <<'EOF'\nx = 1  # kept\n\nEOF", "echo b"]


def test_make_walk_is_reflexwalk_walk() -> None:
    """The test runs `make walk` as its recipe's walk (the set-up part is the environment the test runs in)."""
    makefile = (ROOT / "Makefile").read_text(encoding="utf-8")
    recipe = re.search(r"^walk:.*\n((?:\t.*\n)+)", makefile, flags=re.M)
    assert recipe is not None
    assert recipe.group(1).strip() == "$(VENV)/bin/reflexwalk walk"


def test_the_pictures_are_committed_small_and_shown() -> None:
    text = TUTORIAL.read_text(encoding="utf-8")
    shown = set(re.findall(r"!\[[^\]]*\]\(images/(tutorial_[^)]+\.png)\)", text))
    assert shown == set(PICTURE), "every picture of the tutorial comes from a command in PICTURE"
    for name, (command, output) in PICTURE.items():
        assert command in HOW and output in _how(command).writes, name
        path = IMAGES / name
        assert path.is_file(), f"{path} missing: python tests/test_tutorial.py --pictures"
        assert path.stat().st_size < MAX_PICTURE_BYTES, f"{name}: {path.stat().st_size} bytes"


def _clone(folder: Path) -> None:
    for name in ("scenarios", "params", "studies"):
        os.symlink(ROOT / name, folder / name)


def _run(command: str, how: How, cwd: Path, full: bool) -> subprocess.CompletedProcess[str]:
    if command == "make walk":
        command = "reflexwalk walk"  # its recipe (test_make_walk_is_reflexwalk_walk)
    if how.extra and not full:
        command = f"{command} {how.extra}"
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}")
    env.pop("VIRTUAL_ENV", None)
    # `reflexwalk` is this interpreter's, whether or not its bin folder has the console script
    script = f'reflexwalk() {{ "{sys.executable}" -m reflexwalk.cli "$@"; }}\n{command}'
    return subprocess.run(["bash", "-e", "-c", script], cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=1800)


def _tracked_changes() -> str:
    """Changes to files git tracks (untracked ones are left out: a long optimization writes its run folder under
    studies/ meanwhile, and no tutorial command can write there: the clone's studies/ is read only by use)."""
    done = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--", "studies", "params",
                           "scenarios"], cwd=ROOT, capture_output=True, text=True, check=True)
    return done.stdout


def run_tutorial(folder: Path, full: bool = False, pictures: Path | None = None) -> None:
    """Run the tutorial's commands in `folder` (a fresh clone's stand-in); with `pictures`, copy each PICTURE
    output there right after its command."""
    _clone(folder)
    for command in tutorial_commands():
        how = _how(command)
        if how.skip:
            continue
        before = _tracked_changes()
        done = _run(command, how, folder, full)
        out = done.stdout + done.stderr
        assert done.returncode in how.exits, f"{command}: exit {done.returncode}\n{out[-3000:]}"
        for written in how.writes:
            assert (folder / written).is_file(), f"{command}: did not write {written}\n{out[-2000:]}"
        assert how.prints in out, f"{command}: {how.prints!r} not in its output\n{out[-2000:]}"
        if how.walks:
            assert "FELL" not in out and "fell:" not in out and "fell at" not in out, f"{command} fell:\n{out}"
        assert _tracked_changes() == before, f"{command} changed files git tracks"
        if pictures is not None:
            for name, (source, output) in PICTURE.items():
                if source == command:
                    shutil.copyfile(folder / output, pictures / name)


def test_the_tutorial_runs(tmp_path: Path) -> None:
    run_tutorial(tmp_path)


def _write_pictures() -> None:
    """Run the tutorial at full length and write docs/images/tutorial_*.png, downscaled below MAX_PICTURE_BYTES."""
    from PIL import Image

    with tempfile.TemporaryDirectory() as scratch, tempfile.TemporaryDirectory() as raw:
        run_tutorial(Path(scratch), full=True, pictures=Path(raw))
        for name in PICTURE:
            image = Image.open(Path(raw) / name).convert("RGB")
            width = min(image.width, 900)
            while True:
                small = image.resize((width, round(image.height * width / image.width)), Image.LANCZOS)
                small = small.quantize(colors=128, method=Image.Quantize.MEDIANCUT)
                small.save(IMAGES / name, optimize=True)
                if (IMAGES / name).stat().st_size < MAX_PICTURE_BYTES:
                    break
                width = int(width * 0.85)
            print(f"{IMAGES / name}: {small.width}x{small.height}, {(IMAGES / name).stat().st_size} bytes")


if __name__ == "__main__":
    if sys.argv[1:] != ["--pictures"]:
        sys.exit("usage: python tests/test_tutorial.py --pictures   (rewrites docs/images/tutorial_*.png)")
    _write_pictures()
