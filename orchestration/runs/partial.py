"""What a stopped study keeps: the rows it finished, in its output folder, read back by `--resume`.

On Ctrl-C or SIGTERM a study command writes the rows done so far to `<out>/<NAME>.partial.json` (the other
files of the folder stay as they were) and says how to continue; `--resume` then walks only the rest. The file
also holds the study's settings (`config`), so a resume with other settings is refused instead of mixing two
studies. A study that completes replaces its folder whole, which removes the partial file.
"""

from __future__ import annotations

import json
import shlex
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from ..errors import UserError
from .atomic import write_text_atomic
from .folder import OutputFolder


class PartialRows:
    """The finished rows of one study, keyed by a text that identifies the walk (e.g. its reproduce command)."""

    def __init__(self, folder: OutputFolder, name: str, config: Mapping[str, Any]) -> None:
        self.folder = folder
        self.name = name
        self.config = json.loads(json.dumps(dict(config), default=str))  # as it reads back
        self.rows: dict[str, dict[str, Any]] = {}

    @property
    def file_name(self) -> str:
        return f"{self.name}.partial.json"

    @property
    def path(self) -> Path:
        return self.folder.target / self.file_name

    @property
    def shown(self) -> str:
        """The path as the user gave the folder."""
        return str(Path(self.folder.shown) / self.file_name)

    def load(self, resume: bool) -> dict[str, dict[str, Any]]:
        """With `resume`, the rows kept by a stopped run of the same study (UserError if none or another)."""
        if not resume:
            return self.rows
        if not self.path.is_file():
            raise UserError(f"--resume: {self.shown} not found; nothing to resume (run without --resume)")
        try:
            data = json.loads(self.path.read_text(encoding="utf-8"))
            rows, config = data["rows"], data["config"]
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise UserError(f"--resume: {self.shown} is not a partial study file ({exc})") from None
        if config != self.config:
            differ = sorted(k for k in set(config) | set(self.config) if config.get(k) != self.config.get(k))
            raise UserError(f"--resume: {self.shown} was written with other settings ({', '.join(differ)}); "
                            "run without --resume to start again")
        self.rows.update(rows)
        return self.rows

    def save(self) -> None:
        """Write the rows into the output folder, keeping its other files."""
        text = json.dumps({"config": self.config, "rows": self.rows}, indent=1, default=str) + "\n"
        self.folder.write(lambda tmp: write_text_atomic(tmp / self.file_name, text), keep_existing=True)

    def stop(self, command: str, total: int, unit: str, resume_command: str) -> str:
        """Keep the finished rows (if any) and return the one line to print when the study was stopped."""
        from . import interrupt

        head = f"{command}: stopped by {interrupt.received() or 'SIGINT'} after {len(self.rows)}/{total} {unit}"
        if not self.rows:
            return f"{head}; nothing to keep; start again with: {resume_command}"
        self.save()
        return f"{head}, kept in {self.shown}; continue with: {resume_command} --resume"


def command_line(argv: Sequence[str], drop: str = "--resume") -> str:
    """`reflexwalk ARGS` as typed (from the CLI's argument list), without `drop`."""
    return shlex.join(["reflexwalk", *(a for a in argv if a != drop)])
