"""How a 3FBL model's measured speed map is derived from its omega x mu grid study (the study side; the map itself,
as a model's parameter file carries it, is `reflexwalk.params.SpeedMap`).

The map is measured, not modelled: it is a path through the walking cells of the model's omega x mu grid study
(`reflexwalk cpg grid MODEL`, grid.csv), along which the steady speed rises strictly, chosen to span the widest
speed range:

- cells are neighbours when they touch on the grid (8-neighbourhood: one step in omega, mu or both);
- among all paths of walking neighbours whose speed rises by at least `MIN_STEP_M_S` per step, the one with
  the largest last-minus-first speed is kept (dynamic programming over the cells in order of speed; ties:
  the longer path, then grid order);
- a speed between two points maps to the linear interpolation of their (omega, mu).

`reflexwalk cpg speedmap MODEL` writes it as the `[speed_map]` table at the end of `params/3fbl_<MODEL>.toml`.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ...params import SPEED_MAP_TABLE as TABLE
from ...params import SpeedMap

#: Consecutive map points differ in speed by at least this: two grid cells closer than that are within the
#: stride-to-stride fluctuation of a 30 s walk's steady speed, so their order along the path would be noise.
MIN_STEP_M_S = 0.02


@dataclass(frozen=True)
class GridCell:
    omega: float
    mu: float
    speed: float


def walking_cells(rows: Sequence[Mapping[str, Any]]) -> list[GridCell]:
    """The cells of a grid.csv (as read by csv.DictReader) that walked, with a finite steady speed."""
    cells = []
    for r in rows:
        if str(r.get("fell", "")).strip().lower() in ("true", "1"):
            continue
        try:
            speed = float(r["steady_speed_m_s"])
        except (TypeError, ValueError):
            continue
        if math.isfinite(speed):
            cells.append(GridCell(float(r["omega"]), float(r["mu"]), speed))
    return cells


def widest_monotone_path(cells: Sequence[GridCell], min_step_m_s: float = MIN_STEP_M_S) -> list[GridCell]:
    """The path of touching walking cells with strictly rising speed and the largest speed span (module doc)."""
    omegas = sorted({c.omega for c in cells})
    mus = sorted({c.mu for c in cells})
    index = {(omegas.index(c.omega), mus.index(c.mu)): c for c in cells}
    # Grid positions of the cells, from the grid's own axes (cells that walked define the axes they span; a
    # missing row or column between two walking cells breaks the neighbourhood, as it should).
    order = sorted(index, key=lambda ij: (index[ij].speed, ij))
    start: dict[tuple[int, int], float] = {}
    length: dict[tuple[int, int], int] = {}
    previous: dict[tuple[int, int], tuple[int, int] | None] = {}
    for ij in order:
        here = index[ij]
        best: tuple[float, int, tuple[int, int] | None] = (here.speed, 1, None)
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                nb = (ij[0] + di, ij[1] + dj)
                if nb == ij or nb not in index or nb not in start or not index[nb].speed <= here.speed - min_step_m_s:
                    continue
                candidate = (start[nb], length[nb] + 1, nb)
                # lowest start speed first, then the longer path
                if (candidate[0], -candidate[1]) < (best[0], -best[1]):
                    best = candidate
        start[ij], length[ij], previous[ij] = best
    if not order:
        return []
    end = max(order, key=lambda ij: (index[ij].speed - start[ij], length[ij]))
    path = [end]
    while previous[path[-1]] is not None:
        path.append(previous[path[-1]])  # type: ignore[arg-type]
    return [index[ij] for ij in reversed(path)]


def from_grid(grid_csv: Path) -> SpeedMap:
    """The speed map of a grid study (ValueError if fewer than two walking cells form a rising path)."""
    with open(grid_csv, newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    path = widest_monotone_path(walking_cells(rows))
    if len(path) < 2:
        raise ValueError(f"{grid_csv}: fewer than two neighbouring walking cells with different speeds; no map")
    return SpeedMap(tuple(c.speed for c in path), tuple(c.omega for c in path), tuple(c.mu for c in path),
                    source=str(grid_csv))


def _toml_list(values: Sequence[float]) -> str:
    return "[" + ", ".join(f"{v:.6g}" for v in values) + "]"


def with_speed_map(text: str, speed_map: SpeedMap) -> str:
    """A parameter file's text with its `[speed_map]` table (if present) removed and `speed_map` as the last table;
    the tables after an old `[speed_map]` are kept."""
    marker = f"\n[{TABLE}]\n"
    head, found, rest = text.partition(marker)
    if found:
        after = rest.find("\n[")  # the next table's header ends the old map
        if after >= 0:
            head = head.rstrip("\n") + "\n\n" + rest[after + 1:]
    head = head.rstrip("\n") + "\n"
    return (head + f"\n[{TABLE}]\n# measured by `reflexwalk cpg speedmap` (docs/cpg.md): speed [m/s] -> omega [Hz], "
            "mu\n"
            f"source = \"{speed_map.source}\"\nspeed_m_s = {_toml_list(speed_map.speed_m_s)}\n"
            f"omega_hz = {_toml_list(speed_map.omega_hz)}\nmu = {_toml_list(speed_map.mu)}\n")
