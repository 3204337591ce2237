"""The run folder DIR: evaluation history, checkpoint, best parameters.

- `history.jsonl`: one JSON object per candidate (generation, index, parameters, stage, value, loss, terrain
  seeds, per-terrain results with wall time, worker and error). Appended and fsync'ed once per generation.
  Floats are written with repr precision, so they read back bit-identical; non-finite numbers are `null`.
- `checkpoint.json`: written atomically (temp file + rename) after the history of a generation is on disk;
  it says how many generations are complete. Lines of the history beyond that count belong to an
  interrupted generation and are dropped on resume.
- `best.toml`: the fittest candidate so far as a `params/` file (the starting point with the candidate's
  values on top), so `reflexwalk run --params DIR/best.toml` walks it.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from reflexwalk.runs.atomic import json_safe, write_text_atomic

from .config import OptimizeConfigError

HISTORY = "history.jsonl"
CHECKPOINT = "checkpoint.json"
BEST = "best.toml"
PLOT = "convergence.png"
CHECKPOINT_FORMAT = 1




class RunFolder:
    def __init__(self, path: Path) -> None:
        self.path = Path(path)

    @property
    def history_path(self) -> Path:
        return self.path / HISTORY

    @property
    def checkpoint_path(self) -> Path:
        return self.path / CHECKPOINT

    def create(self) -> None:
        """Start a fresh run; refuses a folder that already holds one."""
        if self.checkpoint_path.exists() or self.history_path.exists():
            raise OptimizeConfigError(
                f"{self.path}: already holds an optimization run; pass --resume to continue it or choose "
                "another --out folder")
        self.path.mkdir(parents=True, exist_ok=True)

    def append_generation(self, records: Iterable[dict[str, Any]]) -> None:
        lines = "".join(json.dumps(json_safe(r), sort_keys=True) + "\n" for r in records)
        with self.history_path.open("a", encoding="utf-8") as fh:
            fh.write(lines)
            fh.flush()
            os.fsync(fh.fileno())

    def write_checkpoint(self, data: dict[str, Any]) -> None:
        write_text_atomic(self.checkpoint_path, json.dumps(json_safe({"format": CHECKPOINT_FORMAT, **data}),
                                                          indent=1, sort_keys=True) + "\n")

    def read_checkpoint(self) -> dict[str, Any]:
        try:
            data = json.loads(self.checkpoint_path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise OptimizeConfigError(f"{self.checkpoint_path}: no checkpoint to resume from") from None
        except (OSError, json.JSONDecodeError) as exc:
            raise OptimizeConfigError(f"{self.checkpoint_path}: unreadable checkpoint ({exc})") from None
        if data.get("format") != CHECKPOINT_FORMAT:
            raise OptimizeConfigError(
                f"{self.checkpoint_path}: checkpoint format {data.get('format')!r}; expected {CHECKPOINT_FORMAT}")
        return data

    def read_history(self, n_records: int) -> list[dict[str, Any]]:
        """The first `n_records` records; the file is cut back to them (drops an interrupted generation)."""
        try:
            lines = self.history_path.read_text(encoding="utf-8").splitlines(keepends=True)
        except FileNotFoundError:
            lines = []
        if len(lines) < n_records:
            raise OptimizeConfigError(
                f"{self.history_path}: holds {len(lines)} complete records, the checkpoint needs {n_records}")
        kept = lines[:n_records]
        try:
            records = [json.loads(line) for line in kept]
        except json.JSONDecodeError as exc:
            raise OptimizeConfigError(f"{self.history_path}: corrupt record ({exc})") from None
        if len(lines) > n_records:
            write_text_atomic(self.history_path, "".join(kept))
        return records
