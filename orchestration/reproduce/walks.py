"""Walks for the reproduced results: single recorded walks, and study cells (the 3FBL studies' `Cell`s).

Cells go through the studies' own Dask runner (`reflexwalk.cpg.studies.run_cells`) for full runs, in chunks whose
rows are appended to `cells.csv` in the result folder: an interrupted run resumes where it stopped (a cell is
skipped when its label is already in cells.csv). Quick runs walk the cells one by one in this process (starting a
Dask cluster would cost more than the walks).
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from ..cpg.runs import run, scenario_with
from ..cpg.studies import KEEP, Cell
from ..errors import UserError
from ..resources import project_dir
from ..simulation import RunResult
from .core import WALK, Context, read_rows_csv, write_rows_csv

CHUNK = 4  # cells per Dask batch between two checkpoints of cells.csv
_WALKS: dict[tuple[str, float, str], RunResult] = {}


def recorded_walk(params: Path, duration_s: float, scenario: Path = WALK) -> RunResult:
    """One recorded walk (memoised within the process: several results use the same reference walk)."""
    key = (str(params), float(duration_s), str(scenario))
    if key not in _WALKS:
        _WALKS[key] = run(scenario_with(scenario, params_file=params, duration_s=duration_s))
    return _WALKS[key]


def _label_key(label: Mapping[str, Any]) -> str:
    return json.dumps({k: f"{v:.6g}" if isinstance(v, float) else str(v) for k, v in label.items()}, sort_keys=True)


def _parse(value: str) -> Any:
    if value in ("True", "False"):
        return value == "True"
    try:
        return float(value)
    except ValueError:
        return value if value != "" else None


def study_rows(ctx: Context, cells: Sequence[Cell], study_csv: Path) -> list[dict[str, Any]]:
    """The rows of a committed study (`reflexwalk cpg grid|replacement|alpha` output) for these cells; the study's
    provenance (command, commit) goes into ctx.notes, so the result says where its numbers come from."""
    if not study_csv.is_file():
        raise UserError(f"{study_csv}: no committed study here (run its command, see docs/cpg.md)")
    by_key = {}
    for r in read_rows_csv(study_csv):
        parsed = {k: _parse(v) for k, v in r.items()}
        label = {k: parsed[k] for k in cells[0].label}
        by_key[_label_key(label)] = parsed
    missing = [c.label for c in cells if _label_key(c.label) not in by_key]
    if missing:
        raise UserError(f"{study_csv}: has no row for {missing[0]} ({len(missing)} cells missing)")
    provenance = study_csv.parent / "provenance.json"
    info = json.loads(provenance.read_text(encoding="utf-8")) if provenance.exists() else {}
    ctx.notes.append(f"numbers read from the committed study {study_csv.relative_to(project_dir())} (not rerun): "
                     f"`{info.get('command', '?')}` at commit {str(info.get('git_head', '?'))[:10]}"
                     f"{' with local changes' if info.get('local_changes') else ''}")
    return [by_key[_label_key(c.label)] for c in cells]


def walk_cells(ctx: Context, cells: Sequence[Cell], params: Path, duration_s: float,
               checkpoint: str = "cells.csv", study_csv: Path | None = None) -> list[dict[str, Any]]:
    """Rows (label + summary metrics) of every cell, in cell order; resumes from ctx.out/checkpoint.
    With ctx.studies, the rows of `study_csv` instead (nothing is walked)."""
    if ctx.studies:
        if study_csv is None:
            raise UserError("--from-studies: this result has no committed study; run it without --from-studies")
        return study_rows(ctx, cells, study_csv)
    path = ctx.out / checkpoint
    done: dict[str, dict[str, Any]] = {}
    if path.exists():
        for r in read_rows_csv(path):
            if r.get("duration_s") == f"{duration_s:g}" and r.get("params") == params.name:
                done[r["key"]] = {k: _parse(v) for k, v in r.items()}
    rows_by_key = dict(done)
    todo = [c for c in cells if _label_key(c.label) not in done]

    def record(batch: Sequence[Cell], results: Sequence[Mapping[str, Any]]) -> None:
        for c, r in zip(batch, results, strict=True):
            rows_by_key[_label_key(c.label)] = {**c.label, **{k: r.get(k) for k in KEEP}, "error": r.get("error"),
                                                "key": _label_key(c.label), "params": params.name,
                                                "duration_s": f"{duration_s:g}"}
        write_rows_csv(path, list(rows_by_key.values()))

    if todo and ctx.quick:
        for c in todo:
            result = run(scenario_with(WALK, params_file=params, duration_s=duration_s), c.overrides, record=False)
            record([c], [{k: result.summary.get(k) for k in KEEP}])
    elif todo:
        from reflexwalk.optimize.dask_pool import dask_client

        from ..cpg.studies import run_cells

        with dask_client(ctx.scheduler, ctx.workers) as client:
            for i in range(0, len(todo), CHUNK):
                batch = todo[i:i + CHUNK]
                record(batch, run_cells(batch, params, duration_s, client=client))
    return [rows_by_key[_label_key(c.label)] for c in cells]
