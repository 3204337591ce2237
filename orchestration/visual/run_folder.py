"""A run folder as the visual commands read it: trace, summary, provenance, terrain."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from reflexwalk.mechanics import Terrain

from ..errors import UserError
from ..runs.output import SUMMARY_JSON, TRACE_CSV, TRACE_JSON, terrain_of
from ..runs.trace_io import Trace, TraceError, read_trace
from .geometry import missing_channels


@dataclass
class RunFolder:
    path: Path
    trace: Trace
    summary: dict[str, Any]
    provenance: dict[str, Any]
    terrain: Terrain | None

    @property
    def title(self) -> str:
        return str(self.provenance.get("scenario", {}).get("name", self.path.name))


def _json(path: Path) -> dict[str, Any]:
    if not path.exists():
        return {}
    try:
        value = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise UserError(f"{path}: not valid JSON ({exc.msg}, line {exc.lineno})") from None
    return value if isinstance(value, dict) else {}


def load_run(run_dir: Path | str, *, need_walker: bool = True) -> RunFolder:
    """Read a `reflexwalk run` output folder; a UserError names what is missing."""
    run_dir = Path(run_dir)
    if not (run_dir / TRACE_CSV).is_file():
        raise UserError(f"{run_dir}: no {TRACE_CSV} here; expected the output folder of `reflexwalk run`")
    try:
        trace = read_trace(run_dir / TRACE_CSV)
    except TraceError as exc:
        raise UserError(str(exc)) from None
    if len(trace.time) < 2:
        raise UserError(f"{run_dir / TRACE_CSV}: fewer than two samples, nothing to show")
    if need_walker:
        missing = missing_channels(trace)
        if missing:
            raise UserError(f"{run_dir / TRACE_CSV}: the walker needs the pose channels (pose.<segment>.x|y|angle);"
                            f" missing {missing[0]} and {len(missing) - 1} more. Record them (docs/outputs.md)")
    provenance = _json(run_dir / TRACE_JSON)
    return RunFolder(run_dir, trace, _json(run_dir / SUMMARY_JSON), provenance, terrain_of(provenance))
