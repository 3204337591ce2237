"""Controller parameter files (`params/*.toml`): FMU parameter names as TOML tables.

`[reflex]` / `G_SOL = 1.2` sets the FMU parameter `reflex.G_SOL`. Values are checked against the FMU's own
declaration (type, min, max) before anything runs, so the FMU is the single source of truth for what a
parameter means.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import tomli_w

from .config_tables import read_toml
from .errors import ParamsError
from .fmu_interface import FmuInterface
from .runs.atomic import write_text_atomic

ParamValue = float | int | bool


def flatten(table: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested TOML tables -> dotted names (`{"reflex": {"G_SOL": 1.2}}` -> `{"reflex.G_SOL": 1.2}`)."""
    flat: dict[str, Any] = {}
    for key, value in table.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            flat.update(flatten(value, f"{name}."))
        else:
            flat[name] = value
    return flat


def nest(values: Mapping[str, Any]) -> dict[str, Any]:
    """Dotted names -> nested tables (inverse of `flatten`)."""
    root: dict[str, Any] = {}
    for name, value in sorted(values.items()):
        *path, leaf = name.split(".")
        node = root
        for part in path:
            node = node.setdefault(part, {})
        node[leaf] = value
    return root


SPEED_MAP_TABLE = "speed_map"
#: Tables of a parameter file that are not FMU parameters: a 3FBL model's measured speed map (SpeedMap below,
#: read by the master for `[[supraspinal]] speed_m_s`).
NON_FMU_TABLES = (SPEED_MAP_TABLE,)


def load_params(path: Path) -> dict[str, ParamValue]:
    """Read a parameter file into `{fmu_parameter_name: value}` (no range check; see `check_params`)."""
    table = read_toml(Path(path), "parameter file", ParamsError)
    return flatten({k: v for k, v in table.items() if k not in NON_FMU_TABLES})


class SourcedValues(dict):
    """Parameter values gathered from several files, with the file (and table) that set each one.

    A scenario's values are its parameter file's with its [overrides] on top; `check_params` blames a bad value
    on the file that holds it, not on the parameter file it was read with (issue 28).
    """

    def __init__(self, values: Mapping[str, Any] = (), sources: Mapping[str, str] | None = None) -> None:
        super().__init__(values)
        self.sources: dict[str, str] = dict(sources or {})

    def set_from(self, values: Mapping[str, Any], source: str) -> None:
        """Put `values` on top, as set by `source` (e.g. "s.toml [overrides]")."""
        self.update(values)
        self.sources.update({name: source for name in values})


def check_params(values: Mapping[str, Any], interface: FmuInterface, source: str) -> dict[str, ParamValue]:
    """Refuse unknown names, wrong types, non-finite or out-of-range values; `source` names the origin (a
    value of SourcedValues with a source of its own is blamed on that one)."""
    parameters = interface.parameters
    checked: dict[str, ParamValue] = {}
    sources = getattr(values, "sources", {})
    default_source = source
    for name, value in values.items():
        source = sources.get(name, default_source)
        var = parameters.get(name)
        if var is None:
            close = [p for p in parameters if p.split(".")[-1] == name.split(".")[-1]]
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise ParamsError(f"{source}: {name!r} is not a parameter of the controller FMU{hint}")
        if var.type == "Boolean":
            if not isinstance(value, bool):
                raise ParamsError(f"{source}: {name} = {value!r}; expected true or false")
        elif var.type == "Integer":
            if isinstance(value, bool) or not isinstance(value, int):
                raise ParamsError(f"{source}: {name} = {value!r}; expected an integer")
        else:
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ParamsError(f"{source}: {name} = {value!r}; expected a number ({var.unit or '1'})")
            value = float(value)
            if not math.isfinite(value):
                raise ParamsError(f"{source}: {name} = {value!r}; expected a finite number")
        if not isinstance(value, bool):
            low = var.min if var.min is not None else -math.inf
            high = var.max if var.max is not None else math.inf
            if not low <= value <= high:
                unit = f" {var.unit}" if var.unit and var.unit != "1" else ""  # "1": dimensionless
                raise ParamsError(f"{source}: {name} = {value!r}; allowed range is [{low:g}, {high:g}]{unit}")
        checked[name] = value
    return checked


def write_params(path: Path, values: Mapping[str, ParamValue], header: str = "") -> None:
    """Write a parameter file atomically (temp file in the same folder, then rename)."""
    body = tomli_w.dumps(nest(values))
    comment = "".join(f"# {line}\n" if line else "#\n" for line in header.splitlines())
    write_text_atomic(Path(path), comment + ("\n" if comment else "") + body)


@dataclass(frozen=True)
class SpeedMap:
    """A 3FBL model's measured speed map, the `[speed_map]` table of its parameter file: commanded speed [m/s] ->
    (omega [Hz], mu), points in order of rising speed, linear in between (paper section 2.7: users think in
    speed, the FMU takes omega and mu). A scenario's `[[supraspinal]] speed_m_s = ...` goes through it
    (`reflexwalk.scenario`); a speed outside the map is refused. How a map is measured from a grid study:
    `reflexwalk.cpg.speed.speed_map`."""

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


def speed_map_from_table(table: Any, where: str) -> SpeedMap:
    """The `[speed_map]` table of a parameter file; ParamsError naming `where` if malformed."""
    if not isinstance(table, Mapping):
        raise ParamsError(f"{where}: [{SPEED_MAP_TABLE}] must be a table with speed_m_s, omega_hz and mu lists")
    unknown = set(table) - {"source", "speed_m_s", "omega_hz", "mu"}
    if unknown:
        raise ParamsError(f"{where}: [{SPEED_MAP_TABLE}] has unknown key(s) {', '.join(sorted(unknown))}; "
                          "allowed: source, speed_m_s, omega_hz, mu")
    try:
        lists = [table[k] for k in ("speed_m_s", "omega_hz", "mu")]
        if not all(isinstance(v, list) and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)
                   for v in lists):
            raise ValueError("speed_m_s, omega_hz and mu must be lists of numbers")
        return SpeedMap(*(tuple(float(x) for x in v) for v in lists), source=str(table.get("source", "")))
    except (KeyError, ValueError) as exc:
        raise ParamsError(f"{where}: [{SPEED_MAP_TABLE}]: {exc}") from None


def load_speed_map(params_file: Path) -> SpeedMap | None:
    """The speed map of a parameter file, or None if it has none."""
    table = read_toml(Path(params_file), "parameter file", ParamsError)
    return None if SPEED_MAP_TABLE not in table else speed_map_from_table(table[SPEED_MAP_TABLE], str(params_file))
