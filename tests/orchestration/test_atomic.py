"""Atomic writes: no half-written file, no leftover temporary, the usual permissions."""

import os
import stat
from pathlib import Path

import pytest

from reflexwalk.runs.atomic import write_bytes_atomic, write_json_atomic, write_text_atomic


def test_written_file_has_umask_permissions_and_no_temporary(tmp_path: Path) -> None:
    old = os.umask(0o022)
    try:
        write_text_atomic(tmp_path / "sub" / "a.txt", "x\n")
        write_json_atomic(tmp_path / "b.json", {"v": float("nan"), "w": 1.5})
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "sub" / "a.txt").stat().st_mode) == 0o644  # mkstemp alone gives 0600
    assert (tmp_path / "b.json").read_text() == '{\n  "v": null,\n  "w": 1.5\n}\n'  # NaN is not JSON
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["a.txt", "b.json", "sub"]


def test_failed_write_keeps_the_old_file(tmp_path: Path) -> None:
    target = tmp_path / "a.txt"
    target.write_text("old\n")
    with pytest.raises(TypeError):
        write_bytes_atomic(target, "not bytes")  # type: ignore[arg-type]  # fails inside the temporary file
    assert target.read_text() == "old\n"
    assert [p.name for p in tmp_path.iterdir()] == ["a.txt"]
