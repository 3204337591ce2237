"""What a run leaves in its output folder: trace.csv, trace.json (provenance), summary.json, report.png.

The folder is replaced whole (runs/folder.py): `write_run_folder` writes all four files into a temporary
sibling folder and swaps it in only when every one is written.
"""

from __future__ import annotations

import dataclasses
import json
import platform
from pathlib import Path
from typing import Any

import numpy as np

from reflexwalk.mechanics import Terrain, TerrainConfig

from .. import __version__
from ..errors import UserError
from .atomic import write_json_atomic
from ..gait.cycles import human_norm_scores, joint_angle_correlation
from ..gait.norms import DEFAULT_NORM
from ..gait.symmetry import gait_symmetry
from .folder import OutputFolder
from .report import write_report
from ..simulation import RunResult
from . import channels as ch
from .trace_io import Trace, TraceError, read_trace, write_trace

TRACE_CSV = "trace.csv"
TRACE_JSON = "trace.json"
SUMMARY_JSON = "summary.json"
REPORT_PNG = "report.png"
RUN_FILES = (TRACE_CSV, TRACE_JSON, SUMMARY_JSON, REPORT_PNG)
VIEW_HTML = "view.html"  # reflexwalk view RUN_DIR
ANIMATION_MP4 = "walk.mp4"  # reflexwalk animate RUN_DIR (or run --animate)
ANIMATION_GIF = "walk.gif"
DERIVED_FILES = (VIEW_HTML, ANIMATION_MP4, ANIMATION_GIF)
"""Files that `view` and `animate` add to a run folder from its trace. A new run into the folder replaces it
whole, so they go with the old run (they would show the old walk); `run --animate` draws the new walk.mp4."""


def is_run_file(name: str) -> bool:
    """The entries a run folder may hold (an earlier run's files and the pictures made from them): what
    `run --out DIR` may replace."""
    return name in RUN_FILES or name in DERIVED_FILES


def run_folder(out_dir: Path | str) -> OutputFolder:
    """The checked output folder of a run (UserError now if it cannot be one)."""
    return OutputFolder(out_dir, owned=is_run_file)


def completion(result: RunResult) -> dict[str, Any]:
    """summary.json's statement of how the run ended: `complete` is false only for an interrupted run."""
    if result.interrupted:
        ended = "interrupted"
    elif result.stop_reason is None:
        ended = "reached its duration"
    elif result.summary.get("fell"):
        ended = "fell"
    else:
        ended = "stopped early"
    return {"complete": not result.interrupted, "ended": ended, "stop_reason": result.stop_reason}


REPORT_CHANNELS = [*ch.GROUND_FORCES, *ch.JOINT_ANGLES, "body.com.vx",
                   *[n for n in ch.MECHANICS_CHANNELS if n.startswith("pose.")]]
"""The channels report.png and the cycle metrics need; a trace recorded without them gets neither."""


def missing_report_channels(trace: Trace) -> list[str]:
    return [n for n in REPORT_CHANNELS if not trace.has(n)]


def trace_summary(trace: Trace, summary: dict[str, Any], norm: str = DEFAULT_NORM) -> dict[str, Any]:
    """Add the metrics that need the full trace (cycle-normalised kinematics against the human `norm`)."""
    summary = dict(summary)
    summary["joint_angle_correlation"] = joint_angle_correlation(trace, norm)
    summary["human_norm"] = human_norm_scores(trace, norm)
    summary["gait_symmetry"] = gait_symmetry(trace)
    return summary


def terrain_of(provenance: dict[str, Any]) -> Terrain | None:
    """The run's terrain, rebuilt from its provenance (None if it cannot be)."""
    table = provenance.get("scenario", {}).get("terrain")
    if not isinstance(table, dict):
        return None
    fields = {f.name: f for f in dataclasses.fields(TerrainConfig)}
    values = {k: tuple(v) if isinstance(v, list) else v for k, v in table.items() if k in fields}
    try:
        return Terrain(TerrainConfig(**values))
    except (TypeError, ValueError):
        return None


def write_run(out_dir: Path, result: RunResult, title: str, norm: str = DEFAULT_NORM) -> dict[str, Any]:
    """Write all outputs of a run against the human `norm` (adults by default); returns the final summary."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    summary = dict(result.summary)
    summary.update(completion(result))
    provenance = dict(result.provenance)
    provenance.update({
        "reflexwalk_version": __version__,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "stop_reason": result.stop_reason,
        "complete": not result.interrupted,
        "fmu_messages": result.fmu_messages[-50:],
    })
    write_json_atomic(out_dir / TRACE_JSON, provenance)
    if result.trace is not None and len(result.trace.time) > 1:
        write_trace(out_dir / TRACE_CSV, result.trace.time, result.trace.names, result.trace.values)
        missing = missing_report_channels(result.trace)
        if missing:
            summary["report"] = (f"not drawn: [record] channels leave out {missing[0]!r} "
                                 f"and {len(missing) - 1} more that report.png needs")
            write_json_atomic(out_dir / SUMMARY_JSON, summary)
            return summary
        summary = trace_summary(result.trace, summary, norm)
        write_json_atomic(out_dir / SUMMARY_JSON, summary)
        write_report(out_dir / REPORT_PNG, result.trace, summary, title, terrain_of(provenance), norm)
    else:
        write_json_atomic(out_dir / SUMMARY_JSON, summary)
    return summary


def write_run_folder(folder: OutputFolder, result: RunResult, title: str, norm: str = DEFAULT_NORM) -> dict[str, Any]:
    """Replace the run folder whole with this run's outputs (nothing changes if writing fails)."""
    return folder.write(lambda tmp: write_run(tmp, result, title, norm))


def _read_json(path: Path) -> dict[str, Any]:
    """A run's JSON file, {} if absent; UserError if damaged."""
    if not path.exists():
        return {}
    try:
        value = json.loads(path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise UserError(f"{path}: not a JSON file written by reflexwalk ({exc})") from None
    if not isinstance(value, dict):
        raise UserError(f"{path}: expected a JSON object, found {type(value).__name__}")
    return value


def regenerate_report(run_dir: Path, norm: str = DEFAULT_NORM) -> Path:
    """`reflexwalk report RUN_DIR`: redraw report.png (and the trace metrics) from trace.csv."""
    run_dir = Path(run_dir)
    try:
        trace = read_trace(run_dir / TRACE_CSV)
    except TraceError as exc:
        raise UserError(f"{exc}; `reflexwalk run` writes it again") from None
    missing = missing_report_channels(trace)
    if missing:
        raise UserError(f"{run_dir / TRACE_CSV}: no column {missing[0]!r} (and {len(missing) - 1} more "
                        "that report.png needs); run again with [record] channels that include them")
    summary = _read_json(run_dir / SUMMARY_JSON)
    summary = trace_summary(trace, summary, norm)
    provenance = _read_json(run_dir / TRACE_JSON)
    write_json_atomic(run_dir / SUMMARY_JSON, summary)
    title = provenance.get("scenario", {}).get("name", run_dir.name)
    write_report(run_dir / REPORT_PNG, trace, summary, title, terrain_of(provenance), norm)
    return run_dir / REPORT_PNG
