"""Output folders are transactions: written in full beside the target, then swapped in with one rename.

Every command that writes a folder (`run`, `walk`, `robustness`, the `cpg` studies, `compare --report`,
the golden update) goes through `OutputFolder`:

1. `OutputFolder(target, owned=...)` checks the path before any work (not empty, no NUL, not an existing
   file, not the current folder, nothing foreign in it that the replacement would delete) and `probe()`
   proves that the folder can be created and written, without leaving anything behind;
2. `write(fill)` creates a fresh sibling temporary folder `.NAME.partial-PID-XXXX`, lets `fill(tmp)` write
   everything into it, then replaces the target in one step: `renameat2(RENAME_EXCHANGE)` swaps the two
   folders atomically (Linux >= 3.15), or `rename` when there was no target. The old contents, now in the
   temporary folder, are deleted afterwards. Where the exchange is not supported (another OS or file
   system) the old folder is first renamed aside to `.NAME.old-PID-XXXX`; a later write recovers it if the
   process died between the two renames.

An exception, Ctrl-C or SIGTERM before the swap deletes the temporary folder and leaves the target exactly
as it was. Once the swap has begun, SIGINT and SIGTERM wait (`interrupt.held`) until the new contents are in
place and the old ones deleted, and then stop the command; `written` then says that the target holds the
complete new contents. A SIGKILL leaves at most a temporary folder of a dead process, which the next write to
the same target removes.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import re
import secrets
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

from ..errors import UserError
from .interrupt import held

T = TypeVar("T")
_PARTIAL, _OLD = "partial", "old"
_AT_FDCWD = -100
_RENAME_EXCHANGE = 2


def _temp_pattern(name: str) -> re.Pattern[str]:
    return re.compile(rf"^\.{re.escape(name)}\.({_PARTIAL}|{_OLD})-(\d+)-")


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _exchange(a: Path, b: Path) -> bool:
    """Atomically swap the folders a and b; False if this system cannot (then nothing happened)."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    renameat2.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint]
    if renameat2(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    err = ctypes.get_errno()
    if err in (22, 38, 95):  # EINVAL, ENOSYS, EOPNOTSUPP: this file system does not exchange
        return False
    raise OSError(err, os.strerror(err), str(b))


def _limit(existing: str, name: str, default: int) -> int:
    try:
        return int(os.pathconf(existing, name))
    except (OSError, ValueError):
        return default


def check_folder_path(text: str, shown: str, expected: str) -> Path:
    """The absolute path of a folder a command will create or replace, checked before any work.

    UserError, starting with `shown` (e.g. "--out runs/x"), if it cannot be one: a NUL, a name or a path
    longer than the file system allows (ENAMETOOLONG), an existing file there (`expected` says what was
    wanted instead) or above it, or a place that cannot be looked at.
    """
    if "\0" in text:
        raise UserError(f"{shown}: a path cannot contain a NUL character")
    absolute = os.path.realpath(text)
    existing = absolute
    while not os.path.isdir(existing) and existing != os.path.dirname(existing):
        existing = os.path.dirname(existing)
    name_max = _limit(existing, "PC_NAME_MAX", 255)
    for part in Path(absolute).parts:
        size = len(os.fsencode(part))
        if size > name_max:
            raise UserError(f"{shown}: the name {part[:12]}... is {size} bytes long; a name may have at most "
                            f"{name_max}")
    path_max = _limit(existing, "PC_PATH_MAX", 4096)
    if len(os.fsencode(absolute)) >= path_max:
        raise UserError(f"{shown}: the path is {len(os.fsencode(absolute))} bytes long; a path may have at "
                        f"most {path_max - 1}")
    typed = Path(text)
    for above in typed.parents:  # as the user wrote it, so the message names their path
        if above != Path(".") and os.path.lexists(above) and not os.path.isdir(above):
            raise UserError(f"{shown}: {above} is a file, so no folder can be made under it")
    try:
        os.stat(absolute)
    except FileNotFoundError:
        return Path(absolute)
    except OSError as exc:
        raise UserError(f"{shown}: cannot look at {absolute} ({exc.strerror})") from None
    if not os.path.isdir(absolute):
        raise UserError(f"{shown}: exists and is not a folder; {expected}")
    return Path(absolute)


def _fsync_dir(path: Path) -> None:
    with contextlib.suppress(OSError):
        fd = os.open(path, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


class OutputFolder:
    """One output folder of a command, replaced whole by `write` (see the module docstring).

    `owned(name)` says which entries of an existing target the command may replace (None: any). A target
    holding other entries is refused before any work, so a replacement never deletes a user's files.
    `what` names the argument in messages (e.g. "--out").
    """

    def __init__(self, target: Path | str, *, owned: Callable[[str], bool] | None = None,
                 what: str = "--out") -> None:
        text = os.fspath(target)
        self.what = what
        self.shown = text
        if not text.strip():
            raise UserError(f"{what} {text!r}: expected a folder name")
        if "\0" in text:
            raise UserError(f"{what} {text!r}: a path cannot contain a NUL character")
        self.target = check_folder_path(text, f"{what} {text}", "give a folder path")
        self.written = False  # True once the new contents are in place (what a stop signal then left)
        if self.target == Path(self.target.anchor):
            raise UserError(f"{what} {text}: the root folder cannot be an output folder")
        cwd = Path(os.path.realpath(os.getcwd()))
        if self.target == cwd or self.target in cwd.parents:
            raise UserError(f"{what} {text}: this is the current folder or one above it; "
                            "give a folder of its own, e.g. runs/NAME")
        if owned is not None and self.target.is_dir():
            try:
                entries = sorted(os.listdir(self.target))
            except OSError as exc:
                raise UserError(f"{what} {text}: cannot read the folder ({exc.strerror})") from None
            foreign = [e for e in entries if not owned(e)]
            if foreign:
                raise UserError(f"{what} {text}: the folder holds {foreign[0]!r}, which this command does "
                                "not write and would delete; give a new or empty folder, or an earlier "
                                "output folder of the same command")

    @property
    def parent(self) -> Path:
        return self.target.parent

    def probe(self) -> None:
        """Prove that the folder can be created and written (UserError naming the place if not); leaves
        no trace: nothing is created if the parent folders do not exist yet."""
        base = self.parent
        while not base.exists():
            base = base.parent
        if not base.is_dir():
            raise UserError(f"{self.what} {self.shown}: {base} is a file, so no folder can be made under it")
        try:
            with held():  # a signal between the two calls would leave the probe folder behind
                Path(tempfile.mkdtemp(prefix=f".{self.target.name}.probe-", dir=base)).rmdir()
        except OSError as exc:
            raise UserError(f"{self.what} {self.shown}: cannot write in {base} ({exc.strerror})") from None

    def _clean_stale(self) -> None:
        """Remove temporary folders of dead processes; put back a target renamed aside by one."""
        pattern = _temp_pattern(self.target.name)
        for entry in sorted(self.parent.iterdir()):
            match = pattern.match(entry.name)
            if not match or _alive(int(match.group(2))):
                continue
            if match.group(1) == _OLD and not self.target.exists():
                os.rename(entry, self.target)
            else:
                shutil.rmtree(entry, ignore_errors=True)

    def write(self, fill: Callable[[Path], T], *, keep_existing: bool = False) -> T:
        """Let `fill(tmp)` write the new contents into a fresh temporary folder, then swap it in.

        With `keep_existing` the temporary folder starts as a copy of the current target (for commands
        that add files to a study folder). Returns what `fill` returns.
        """
        tmp: Path | None = None
        self.written = False
        try:
            try:
                self.parent.mkdir(parents=True, exist_ok=True)
                self._clean_stale()
                with held():  # the temporary folder never exists without `tmp` naming it
                    tmp = Path(tempfile.mkdtemp(prefix=f".{self.target.name}.{_PARTIAL}-{os.getpid()}-",
                                                dir=self.parent))
            except OSError as exc:
                raise UserError(f"{self.what} {self.shown}: cannot write in {self.parent} ({exc.strerror})") from None
            os.chmod(tmp, 0o777 & ~_umask())  # mkdtemp makes 0700; give the folder the usual permissions
            if keep_existing and self.target.is_dir():
                shutil.copytree(self.target, tmp, symlinks=True, dirs_exist_ok=True)
            value = fill(tmp)
            _fsync_dir(tmp)
            with held():  # the swap and the removal of the old contents finish once begun (issue 28)
                self._swap_in(tmp)
                self.written = True
                shutil.rmtree(tmp, ignore_errors=True)  # after an exchange it holds the old contents
                _fsync_dir(self.parent)
            return value
        finally:
            if tmp is not None and not self.written:
                with held():  # a second Ctrl-C does not leave half a temporary folder
                    shutil.rmtree(tmp, ignore_errors=True)

    def _swap_in(self, tmp: Path) -> None:
        if not self.target.exists():
            os.rename(tmp, self.target)
            return
        if _exchange(tmp, self.target):
            return
        aside = self.parent / f".{self.target.name}.{_OLD}-{os.getpid()}-{secrets.token_hex(4)}"
        os.rename(self.target, aside)
        try:
            os.rename(tmp, self.target)
        except OSError:
            os.rename(aside, self.target)  # the previous folder goes back: nothing changed
            raise
        os.rename(aside, tmp)  # deleted by write() like the exchanged old contents


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
