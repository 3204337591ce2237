"""Committed results are not a default output: a command writes into files git tracks only when asked.

Study commands (`robustness`, the `cpg` studies, `cpg models`, `cpg speedmap`, `cpg fdbmin`) write to
`runs/...` by default. Their committed results (under `studies/` and `params/`) are rewritten only with
`--update-committed`, the option for whoever maintains the studies: it makes the committed place the default
and allows writing over tracked files. Without it, an output that would overwrite a tracked file is refused
before any work, so a user's first try never dirties the checkout.
"""

from __future__ import annotations

import argparse
import os
import subprocess
from pathlib import Path

from ..errors import UserError

OPTION = "--update-committed"


def tracked_files(path: Path | str) -> list[str]:
    """The files git tracks at `path` (a file, or anything under a folder); [] outside a git work tree."""
    target = Path(os.path.realpath(path))
    base = target if target.is_dir() else target.parent
    while not base.exists():
        base = base.parent
    try:
        done = subprocess.run(["git", "-C", str(base), "ls-files", "-z", "--full-name", "--", str(target)],
                              capture_output=True, timeout=60, check=False)
    except (OSError, subprocess.TimeoutExpired):
        return []
    if done.returncode != 0:  # not a work tree, or the path is outside it
        return []
    return [name for name in done.stdout.decode(errors="replace").split("\0") if name]


def refuse_committed(path: Path | str, update_committed: bool, what: str = "--out") -> None:
    """UserError if writing `path` would overwrite tracked files and `update_committed` was not given."""
    if update_committed:
        return
    files = tracked_files(path)
    if files:
        raise UserError(f"{what} {path}: holds committed results ({len(files)} tracked file"
                        f"{'s' if len(files) > 1 else ''}, e.g. {files[0]}); write elsewhere (e.g. under runs/, the "
                        f"default), or add {OPTION} to update them on purpose")


def add_option(parser: argparse.ArgumentParser, committed: str) -> None:
    """`--update-committed`: write to `committed` (the default) and allow overwriting tracked files there."""
    parser.add_argument(OPTION, action="store_true",
                        help=f"maintainers: write the committed results ({committed} by default) and allow "
                        "overwriting files tracked by git (default: outputs go under runs/ and tracked files are "
                        "refused)")
