"""A 3FBL model's measured speed map: commanded speed [m/s] -> (omega [Hz], mu), shipped in its parameter file.

Users think in speed; the FMU takes omega and mu (paper section 2.7). The map is measured, not modelled: it is a
path through the walking cells of the model's omega x mu grid study (`reflexwalk cpg grid MODEL`, grid.csv),
along which the steady speed rises strictly, chosen to span the widest speed range:

- cells are neighbours when they touch on the grid (8-neighbourhood: one step in omega, mu or both);
- among all paths of walking neighbours whose speed rises by at least `MIN_STEP_M_S` per step, the one with
  the largest last-minus-first speed is kept (dynamic programming over the cells in order of speed; ties:
  the longer path, then grid order);
- a speed between two points maps to the linear interpolation of their (omega, mu).

`reflexwalk cpg speedmap MODEL` writes it as the `[speed_map]` table at the end of `params/3fbl_<MODEL>.toml`;
`reflexwalk.params.load_params` leaves that table out of the FMU parameters. A scenario's
`[[supraspinal]] speed_m_s = ...` goes through it (`reflexwalk.scenario`). A speed outside the map is refused.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ...errors import ParamsError

TABLE = "speed_map"
#: Consecutive map points differ in speed by at least this: two grid cells closer than that are within the
#: stride-to-stride fluctuation of a 30 s walk's steady speed, so their order along the path would be noise.
MIN_STEP_M_S = 0.02


@dataclass(frozen=True)
class SpeedMap:
    """Points of the map in order of rising speed; omega [Hz] and mu at each."""

    speed_m_s: tuple[float, ...]
    omega_hz: tuple[float, ...]
    mu: tuple[float, ...]
    source: str = ""

    def __post_init__(self) -> None:
        n = len(self.speed_m_s)
        if n < 2 or len(self.omega_hz) != n or len(self.mu) != n:
            raise ValueError(f"a speed map needs >= 2 points with speed_m_s, omega_hz and mu of equal length; got "
                             f"{n}, {len(self.omega_hz)}, {len(self.mu)}")
        if not all(math.isfinite(v) for v in (*self.speed_m_s, *self.omega_hz, *self.mu)):
            raise ValueError("a speed map holds finite numbers only")
        if not all(b > a for a, b in zip(self.speed_m_s, self.speed_m_s[1:], strict=False)):
            raise ValueError(f"speed_m_s = {list(self.speed_m_s)}; expected strictly rising speeds")

    @property
    def range_m_s(self) -> tuple[float, float]:
        return self.speed_m_s[0], self.speed_m_s[-1]

    def command(self, speed_m_s: float) -> tuple[float, float]:
        """(omega, mu) for a speed inside the map; ValueError outside it."""
        low, high = self.range_m_s
        if not (math.isfinite(speed_m_s) and low <= speed_m_s <= high):
            raise ValueError(f"speed_m_s = {speed_m_s!r} lies outside the model's speed map "
                             f"[{low:.3f}, {high:.3f}] m/s")
        return (float(np.interp(speed_m_s, self.speed_m_s, self.omega_hz)),
                float(np.interp(speed_m_s, self.speed_m_s, self.mu)))

    def as_table(self) -> dict[str, Any]:
        return {"source": self.source, "speed_m_s": list(self.speed_m_s), "omega_hz": list(self.omega_hz),
                "mu": list(self.mu)}


def from_table(table: Any, where: str) -> SpeedMap:
    """The `[speed_map]` table of a parameter file; ParamsError naming `where` if malformed."""
    if not isinstance(table, Mapping):
        raise ParamsError(f"{where}: [{TABLE}] must be a table with speed_m_s, omega_hz and mu lists")
    unknown = set(table) - {"source", "speed_m_s", "omega_hz", "mu"}
    if unknown:
        raise ParamsError(f"{where}: [{TABLE}] has unknown key(s) {', '.join(sorted(unknown))}; "
                          "allowed: source, speed_m_s, omega_hz, mu")
    try:
        lists = [table[k] for k in ("speed_m_s", "omega_hz", "mu")]
        if not all(isinstance(v, list) and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)
                   for v in lists):
            raise ValueError("speed_m_s, omega_hz and mu must be lists of numbers")
        return SpeedMap(*(tuple(float(x) for x in v) for v in lists), source=str(table.get("source", "")))
    except (KeyError, ValueError) as exc:
        raise ParamsError(f"{where}: [{TABLE}]: {exc}") from None


def load_speed_map(params_file: Path) -> SpeedMap | None:
    """The speed map of a parameter file, or None if it has none."""
    from ...config_tables import read_toml

    table = read_toml(Path(params_file), "parameter file", ParamsError)
    return None if TABLE not in table else from_table(table[TABLE], str(params_file))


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
    """A parameter file's text with its `[speed_map]` table (the last table, if present) replaced by `speed_map`."""
    marker = f"\n[{TABLE}]\n"
    head = text.split(marker)[0].rstrip("\n") + "\n"
    return (head + f"\n[{TABLE}]\n# measured by `reflexwalk cpg speedmap` (docs/cpg.md): speed [m/s] -> omega [Hz], "
            "mu\n"
            f"source = \"{speed_map.source}\"\nspeed_m_s = {_toml_list(speed_map.speed_m_s)}\n"
            f"omega_hz = {_toml_list(speed_map.omega_hz)}\nmu = {_toml_list(speed_map.mu)}\n")
