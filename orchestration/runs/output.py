"""What a run leaves in its output folder: trace.csv, trace.json (provenance), summary.json, report.png."""

from __future__ import annotations

import dataclasses
import json
import platform
from pathlib import Path
from typing import Any

import numpy as np

from reflexwalk.mechanics import Terrain, TerrainConfig

from .. import __version__
from .atomic import write_json_atomic
from ..gait.cycles import joint_angle_correlation
from ..gait.symmetry import gait_symmetry
from ..report import write_report
from ..simulation import RunResult
from .trace_io import Trace, read_trace, write_trace

TRACE_CSV = "trace.csv"
TRACE_JSON = "trace.json"
SUMMARY_JSON = "summary.json"
REPORT_PNG = "report.png"


def trace_summary(trace: Trace, summary: dict[str, Any]) -> dict[str, Any]:
    """Add the metrics that need the full trace (cycle-normalised kinematics)."""
    summary = dict(summary)
    summary["joint_angle_correlation"] = joint_angle_correlation(trace)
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


def write_run(out_dir: Path, result: RunResult, title: str) -> dict[str, Any]:
    """Write all outputs of a run; returns the final summary."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    summary = dict(result.summary)
    provenance = dict(result.provenance)
    provenance.update({
        "reflexwalk_version": __version__,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "stop_reason": result.stop_reason,
        "fmu_messages": result.fmu_messages[-50:],
    })
    write_json_atomic(out_dir / TRACE_JSON, provenance)
    if result.trace is not None and len(result.trace.time) > 1:
        write_trace(out_dir / TRACE_CSV, result.trace.time, result.trace.names, result.trace.values)
        summary = trace_summary(result.trace, summary)
        write_json_atomic(out_dir / SUMMARY_JSON, summary)
        write_report(out_dir / REPORT_PNG, result.trace, summary, title, terrain_of(provenance))
    else:
        write_json_atomic(out_dir / SUMMARY_JSON, summary)
    return summary


def regenerate_report(run_dir: Path) -> Path:
    """`reflexwalk report RUN_DIR`: redraw report.png (and the trace metrics) from trace.csv."""
    run_dir = Path(run_dir)
    trace = read_trace(run_dir / TRACE_CSV)
    summary_path = run_dir / SUMMARY_JSON
    summary = json.loads(summary_path.read_text(encoding="utf-8")) if summary_path.exists() else {}
    summary = trace_summary(trace, summary)
    write_json_atomic(summary_path, summary)
    provenance_path = run_dir / TRACE_JSON
    provenance = json.loads(provenance_path.read_text(encoding="utf-8")) if provenance_path.exists() else {}
    title = provenance.get("scenario", {}).get("name", run_dir.name)
    write_report(run_dir / REPORT_PNG, trace, summary, title, terrain_of(provenance))
    return run_dir / REPORT_PNG
