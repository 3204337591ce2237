"""Output folders are transactions (reflexwalk.runs.folder): replaced whole, or left exactly as they were."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from reflexwalk.errors import UserError
from reflexwalk.runs import folder as folder_module
from reflexwalk.runs.folder import OutputFolder
from reflexwalk.runs.output import is_run_file


def snapshot(path: Path) -> dict[str, bytes]:
    """Every file under `path` with its bytes (the folder's exact state)."""
    return {str(p.relative_to(path)): p.read_bytes() for p in sorted(path.rglob("*")) if p.is_file()}


def strays(parent: Path) -> list[str]:
    return sorted(p.name for p in parent.iterdir() if ".partial-" in p.name or ".old-" in p.name)


def _previous_run(tmp_path: Path) -> Path:
    out = tmp_path / "run"
    out.mkdir()
    for name, text in (("trace.csv", "old trace"), ("trace.json", "{}"), ("summary.json", "{}"),
                       ("report.png", "old png")):
        (out / name).write_text(text)
    return out


def _fill_new(tmp: Path) -> str:
    (tmp / "trace.json").write_text("new")
    (tmp / "summary.json").write_text("new")
    return "done"


@pytest.mark.parametrize("exchange", [True, False], ids=["renameat2-exchange", "rename-aside"])
def test_write_replaces_the_folder_whole(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, exchange: bool) -> None:
    out = _previous_run(tmp_path)
    if not exchange:  # a system without RENAME_EXCHANGE: the two-rename fallback
        monkeypatch.setattr(folder_module, "_exchange", lambda a, b: False)
    assert OutputFolder(out, owned=is_run_file).write(_fill_new) == "done"
    # the old trace.csv and report.png are gone: nothing of the previous run survives beside the new one
    assert snapshot(out) == {"summary.json": b"new", "trace.json": b"new"}
    assert strays(tmp_path) == []


@pytest.mark.parametrize("error", [RuntimeError("bug"), KeyboardInterrupt(), SystemExit(143)])
def test_a_failed_write_leaves_the_folder_exactly_as_it_was(tmp_path: Path, error: BaseException) -> None:
    out = _previous_run(tmp_path)
    before = snapshot(out)

    def fill(tmp: Path) -> None:
        (tmp / "trace.json").write_text("half")
        raise error

    with pytest.raises(type(error)):
        OutputFolder(out, owned=is_run_file).write(fill)
    assert snapshot(out) == before
    assert strays(tmp_path) == [], "no temporary folder is left after a normal exit"


def test_a_new_folder_and_its_parents_are_created(tmp_path: Path) -> None:
    out = tmp_path / "a" / "b" / "run"
    OutputFolder(out).write(_fill_new)
    assert snapshot(out) == {"summary.json": b"new", "trace.json": b"new"}


def test_keep_existing_adds_to_a_copy(tmp_path: Path) -> None:
    out = _previous_run(tmp_path)
    OutputFolder(out).write(lambda tmp: (tmp / "report.png").write_text("redrawn"), keep_existing=True)
    assert snapshot(out)["report.png"] == b"redrawn" and snapshot(out)["trace.csv"] == b"old trace"


@pytest.mark.parametrize(
    ("target", "fragment"),
    [
        ("", "expected a folder name"),
        ("a\0b", "NUL"),
        (".", "current folder"),
        ("afile", "exists and is not a folder"),
        ("foreign", "'notes.txt', which this command does not write"),
    ],
)
def test_unusable_targets_are_refused_before_any_work(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                       target: str, fragment: str) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "afile").write_text("x")
    (tmp_path / "foreign").mkdir()
    (tmp_path / "foreign" / "notes.txt").write_text("the user's")
    with pytest.raises(UserError, match=fragment):
        OutputFolder(target, owned=is_run_file)
    assert (tmp_path / "foreign" / "notes.txt").read_text() == "the user's"


def test_probe_finds_unwritable_places_without_leaving_anything(tmp_path: Path) -> None:
    (tmp_path / "afile").write_text("x")
    with pytest.raises(UserError, match="is a file, so no folder can be made under it"):
        OutputFolder(tmp_path / "afile" / "x" / "run").probe()
    with pytest.raises(UserError, match="cannot write in /proc"):
        OutputFolder("/proc/reflexwalk_run").probe()
    OutputFolder(tmp_path / "new" / "deeper" / "run").probe()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"], "the probe creates nothing"


def test_temporaries_of_killed_processes_are_removed_by_the_next_write(tmp_path: Path) -> None:
    out = _previous_run(tmp_path)
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True,
                          text=True, check=True)
    pid = int(dead.stdout)
    (tmp_path / f".run.partial-{pid}-abc").mkdir()
    (tmp_path / f".run.partial-{os.getpid()}-live").mkdir()  # a live writer's folder is not touched
    OutputFolder(out, owned=is_run_file).write(_fill_new)
    assert strays(tmp_path) == [f".run.partial-{os.getpid()}-live"]


def test_a_folder_renamed_aside_by_a_killed_process_is_put_back(tmp_path: Path) -> None:
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True,
                          text=True, check=True)
    aside = tmp_path / f".run.old-{int(dead.stdout)}-abc"
    aside.mkdir()
    (aside / "trace.csv").write_text("old trace")
    folder = OutputFolder(tmp_path / "run", owned=is_run_file)

    def fill(tmp: Path) -> None:
        raise RuntimeError("fails before the swap")

    with pytest.raises(RuntimeError):
        folder.write(fill)
    assert snapshot(tmp_path / "run") == {"trace.csv": b"old trace"}


def test_a_run_folder_with_its_view_and_animation_can_be_run_into_again(tmp_path: Path) -> None:
    """`view` and `animate` add view.html and walk.mp4 to a run folder; a new `run --out` into it replaces the
    folder whole, those pictures of the old walk included (before: refused as files run does not write)."""
    from reflexwalk.cli import main

    out = tmp_path / "x"
    assert main(["run", "walk_flat", "--duration", "0.3", "--out", str(out)]) == 0
    (out / "view.html").write_text("<html>old walk</html>")
    (out / "walk.mp4").write_bytes(b"old walk")
    (out / "notes.txt").write_text("mine")  # a user's own file still stops a run from replacing the folder
    assert main(["run", "walk_flat", "--duration", "0.3", "--out", str(out)]) == 2
    (out / "notes.txt").unlink()
    assert main(["run", "walk_flat", "--duration", "0.4", "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["report.png", "summary.json", "trace.csv", "trace.json"]
    assert is_run_file("view.html") and is_run_file("walk.mp4") and not is_run_file("notes.txt")
