"""Scenarios are data: TOML files in `scenarios/` that say what to simulate.

Layout of a scenario file (every key is checked; see `docs/scenarios.md`)::

    name = "walk_flat"
    description = "..."
    duration_s = 20.0
    seed = 1                        # selects the random terrain; recorded in the provenance
    params = "../params/gh2010.toml" # controller parameter file, relative to this file
    [terrain]      # reflexwalk.mechanics.TerrainConfig fields
    [initial]      # reflexwalk.mechanics.InitialState fields
    [contact]      # reflexwalk.mechanics.ContactParameters fields: the ground law, GH2010's by default
    [[push]]       # reflexwalk.mechanics.Push fields, one table per push
    [record]       # RecordConfig fields
    [overrides]    # FMU parameters set on top of the parameter file, e.g. "reflex.G_SOL" = 1.3
    [[supraspinal]] # optional 3FBL schedule: time_s, frequency [Hz], amplitude (or speed_m_s [m/s] through the
                    # params file's speed map); piecewise linear in time, held outside it (docs/cpg.md)
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from reflexwalk.mechanics import ContactParameters, InitialState, Push, TerrainConfig
from reflexwalk.mechanics.terrain import KIND_FIELDS, unused_terrain_fields

from .config_tables import dataclass_from_table, read_toml
from .errors import ScenarioError, UserError
from .params import ParamValue, SourcedValues, flatten, load_params, load_speed_map
from .resources import moved_params, params_dir, resolve_params, resolve_scenario, shipped_file

EXCHANGE_STEP_S = 1e-3  # the co-simulation exchange step (docs/architecture.md); fixed by design


@dataclass(frozen=True)
class RecordConfig:
    """What the trace keeps: every `interval_s` (a whole number of 1 ms steps), channels matching `channels`."""

    interval_s: float = 0.001
    channels: list[str] = field(default_factory=lambda: ["*"])

    def __post_init__(self) -> None:
        if not self.channels:
            raise ValueError("channels = []; expected at least one channel name or pattern, e.g. [\"*\"]")
        steps = self.interval_s / EXCHANGE_STEP_S
        if not (1 <= steps <= 1000 and abs(steps - round(steps)) < 1e-9):
            raise ValueError(
                f"interval_s = {self.interval_s!r}; expected a whole number of 1 ms steps between 0.001 and 1 s"
            )

    @property
    def every_n_steps(self) -> int:
        return round(self.interval_s / EXCHANGE_STEP_S)


@dataclass(frozen=True)
class SupraspinalPoint:
    """One point of the supraspinal schedule at time_s: CPG frequency omega [Hz] and activity mu, or instead a
    speed command `speed_m_s` [m/s] that the master turns into (omega, mu) through the parameter file's measured
    speed map (`reflexwalk.cpg.speed.speed_map`, docs/cpg.md). The FMU only ever receives omega and mu."""

    time_s: float
    frequency: float | None = None
    amplitude: float | None = None
    speed_m_s: float | None = None

    def __post_init__(self) -> None:
        if not (math.isfinite(self.time_s) and self.time_s >= 0.0):
            raise ValueError(f"time_s = {self.time_s!r}; expected a time >= 0 s")
        if self.speed_m_s is not None:
            if self.frequency is not None or self.amplitude is not None:
                raise ValueError(f"speed_m_s = {self.speed_m_s!r} together with frequency/amplitude; expected "
                                 "either speed_m_s alone or frequency and amplitude")
            if not (math.isfinite(self.speed_m_s) and self.speed_m_s > 0.0):
                raise ValueError(f"speed_m_s = {self.speed_m_s!r}; expected a speed > 0 m/s")
            return
        if self.frequency is None or self.amplitude is None:
            raise ValueError("expected frequency and amplitude, or speed_m_s")
        if not (math.isfinite(self.frequency) and 0.05 <= self.frequency <= 10.0):
            raise ValueError(f"frequency = {self.frequency!r}; expected a CPG frequency in [0.05, 10] Hz")
        if not (math.isfinite(self.amplitude) and 0.0 < self.amplitude <= 10.0):
            raise ValueError(f"amplitude = {self.amplitude!r}; expected a CPG activity in (0, 10]")


def resolve_speed_commands(points: tuple[SupraspinalPoint, ...], params_file: Path,
                           where: str) -> tuple[SupraspinalPoint, ...]:
    """The schedule with every speed command replaced by its (omega, mu) from `params_file`'s speed map;
    ScenarioError (one line, naming `where`, the point and the file) without a map or outside it."""
    if not any(p.speed_m_s is not None for p in points):
        return points
    speed_map = load_speed_map(params_file)
    resolved = []
    for i, p in enumerate(points):
        if p.speed_m_s is None:
            resolved.append(p)
            continue
        if speed_map is None:
            raise ScenarioError(f"{where} [[supraspinal]] #{i + 1}: speed_m_s = {p.speed_m_s!r} needs a speed map, "
                                f"and {params_file} has none (make one: reflexwalk cpg speedmap MODEL)")
        try:
            omega, mu = speed_map.command(p.speed_m_s)
        except ValueError as exc:
            raise ScenarioError(f"{where} [[supraspinal]] #{i + 1}: {exc} ({params_file})") from None
        resolved.append(SupraspinalPoint(p.time_s, omega, mu))
    return tuple(resolved)


def supraspinal_series(points: tuple[SupraspinalPoint, ...], times: Any) -> tuple[Any, Any]:
    """omega(t) and mu(t) of a schedule at `times`: linear between points, held outside them."""
    import numpy as np

    t = np.array([p.time_s for p in points])
    return (np.interp(times, t, [p.frequency for p in points]), np.interp(times, t, [p.amplitude for p in points]))


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    duration_s: float
    seed: int
    params_file: Path
    params: dict[str, ParamValue]
    terrain: TerrainConfig = field(default_factory=TerrainConfig)
    pushes: tuple[Push, ...] = ()
    initial: InitialState = field(default_factory=InitialState)
    # the ground law; GH2010's (Geyer 2006) unless a study changes it (docs/scenarios.md, [contact])
    contact: ContactParameters = field(default_factory=ContactParameters)
    record: RecordConfig = field(default_factory=RecordConfig)
    source: Path | None = None
    supraspinal: tuple[SupraspinalPoint, ...] = ()

    @property
    def n_steps(self) -> int:
        return round(self.duration_s / EXCHANGE_STEP_S)

    def resolved_supraspinal(self) -> tuple[SupraspinalPoint, ...]:
        """The schedule in omega and mu: speed commands through this scenario's parameter file's speed map."""
        return resolve_speed_commands(self.supraspinal, self.params_file, str(self.source or self.name))

    def to_provenance(self) -> dict[str, Any]:
        """A JSON-friendly description of everything that determines the run."""
        return {
            "name": self.name,
            "description": self.description,
            "source": str(self.source) if self.source else None,
            "duration_s": self.duration_s,
            "seed": self.seed,
            "params_file": str(self.params_file),
            "terrain": dataclasses.asdict(self.terrain),
            "pushes": [dataclasses.asdict(p) for p in self.pushes],
            "initial": dataclasses.asdict(self.initial),
            "contact": dataclasses.asdict(self.contact),
            "record": dataclasses.asdict(self.record),
            "supraspinal": [dataclasses.asdict(p) for p in self.supraspinal],
        }


MAX_DURATION_S = 3600.0


def duration_problem(duration: float) -> str | None:
    """Why `duration` cannot be a run's duration_s, or None: at least one and a whole number of 1 ms
    steps, at most MAX_DURATION_S (1e-320 is positive but rounds to 0 steps, so it is refused)."""
    if isinstance(duration, bool) or not isinstance(duration, (int, float)):
        return "expected a number of seconds"
    steps = duration / EXCHANGE_STEP_S
    if not (math.isfinite(duration) and 0.0 < duration <= MAX_DURATION_S):
        return f"expected a number in (0, {MAX_DURATION_S:g}] s"
    if round(steps) < 1 or abs(steps - round(steps)) > 1e-6:
        return "expected a whole number of 1 ms steps, at least one"
    return None


def check_runnable(scenario: Scenario) -> None:
    """The checks that involve more than one field, done again after command-line changes (--duration):
    a valid duration, pushes of whole milliseconds, and a trace of at least two rows."""
    where = str(scenario.source or scenario.name)
    problem = duration_problem(scenario.duration_s)
    if problem:
        raise ScenarioError(f"{where}: duration_s = {scenario.duration_s!r}; {problem}")
    rows = scenario.n_steps // scenario.record.every_n_steps + 1
    if rows < 2:
        raise ScenarioError(f"{where} [record]: interval_s = {scenario.record.interval_s!r} with duration_s = "
                            f"{scenario.duration_s!r} gives {rows} trace row; expected interval_s <= duration_s "
                            "(at least two rows)")
    for i, push in enumerate(scenario.pushes):
        try:
            push.step_range()
        except ValueError as exc:
            raise ScenarioError(f"{where} [[push]] #{i + 1}: {exc}") from None


_TOP_LEVEL = {
    "name": str,
    "description": str,
    "duration_s": float,
    "seed": int,
    "params": str,
    "terrain": dict,
    "initial": dict,
    "contact": dict,
    "push": list,
    "record": dict,
    "overrides": dict,
    "supraspinal": list,
}


def _check_top_level(path: Path, table: dict[str, Any]) -> None:
    for key, value in table.items():
        expected = _TOP_LEVEL.get(key)
        if expected is None:
            raise ScenarioError(f"{path}: unknown key {key!r}; allowed keys: {', '.join(sorted(_TOP_LEVEL))}")
        ok = isinstance(value, expected) and not isinstance(value, bool)
        if expected is float:
            ok = isinstance(value, (int, float)) and not isinstance(value, bool)
        if not ok:
            raise ScenarioError(f"{path}: {key} = {value!r}; expected {expected.__name__}")
    for required in ("duration_s", "params"):
        if required not in table:
            raise ScenarioError(f"{path}: missing key {required!r}")


def _params_path(scenario_path: Path, value: str) -> Path:
    """The scenario's `params`: a path relative to the scenario file, else (a bare name such as "gh2010" or
    "fbl_paper/sol01" with no such file beside the scenario) the shipped parameter set of that name, as `--params`
    resolves it; a set that left params/ (resources.MOVED_PARAMS) is refused with a note saying where it went."""
    beside = (scenario_path.parent / value).resolve()
    shipped = None if beside.is_file() else shipped_file(params_dir(), value)
    if shipped is None and not beside.is_file():
        note = moved_params(value)
        if note is not None:
            raise ScenarioError(f"{scenario_path}: params = {value!r}: {note}")
    return beside if shipped is None else shipped.resolve()


def _check_terrain_fields(path: Path, terrain: dict[str, Any]) -> None:
    """A field the chosen kind does not read would be ignored without a word; refuse it (issue 28)."""
    kind = terrain.get("kind", "flat")
    if not isinstance(kind, str) or kind not in KIND_FIELDS:
        return  # an unknown kind is refused by TerrainConfig's own check, with the list of kinds
    known = {f.name for f in dataclasses.fields(TerrainConfig)}  # an unknown key is refused as such, below
    unused = unused_terrain_fields(kind, [name for name in terrain if name in known])
    if unused:
        uses = ", ".join(f for f in KIND_FIELDS[kind] if f != "seed") or "no other field"  # seed: top level
        raise ScenarioError(f"{path} [terrain]: {unused[0]} is not used by kind = {kind!r}; kind {kind!r} uses only "
                            f"{uses} (remove {unused[0]}, or choose the kind that uses it)")


def load_scenario(path: Path) -> Scenario:
    """Read and check a scenario file; raises ScenarioError / ParamsError naming the file and key."""
    path = Path(path)
    table = read_toml(path, "scenario file", ScenarioError)
    _check_top_level(path, table)

    duration = float(table["duration_s"])
    problem = duration_problem(duration)
    if problem:
        raise ScenarioError(f"{path}: duration_s = {duration!r}; {problem}")
    seed = table.get("seed", 0)
    if seed < 0:
        raise ScenarioError(f"{path}: seed = {seed!r}; expected an integer >= 0")

    if "\0" in table["params"]:
        raise ScenarioError(f"{path}: params = {table['params']!r}; a path cannot contain a NUL character")
    params_file = _params_path(path, table["params"])
    params = SourcedValues(load_params(params_file))
    params.set_from(flatten(table.get("overrides", {})), f"{path} [overrides]")  # an error names this file

    if "seed" in table.get("terrain", {}):
        raise ScenarioError(f"{path} [terrain]: 'seed' is set by the top-level key 'seed' (and --seed)")
    _check_terrain_fields(path, table.get("terrain", {}))

    pushes = []
    for i, push_table in enumerate(table.get("push", [])):
        if not isinstance(push_table, dict):
            raise ScenarioError(f"{path}: push[{i}] must be a table ([[push]])")
        pushes.append(dataclass_from_table(Push, push_table, f"{path} [[push]] #{i + 1}"))

    schedule = []
    for i, point in enumerate(table.get("supraspinal", [])):
        if not isinstance(point, dict):
            raise ScenarioError(f"{path}: supraspinal[{i}] must be a table ([[supraspinal]])")
        schedule.append(dataclass_from_table(SupraspinalPoint, point, f"{path} [[supraspinal]] #{i + 1}"))
    for i in range(1, len(schedule)):
        if not schedule[i].time_s > schedule[i - 1].time_s:
            raise ScenarioError(f"{path} [[supraspinal]] #{i + 1}: time_s = {schedule[i].time_s!r} must be later "
                                f"than the previous point's {schedule[i - 1].time_s!r}")

    resolve_speed_commands(tuple(schedule), params_file, str(path))  # a missing map or speed: refused here

    scenario = Scenario(
        name=table.get("name", path.stem),
        description=table.get("description", ""),
        duration_s=duration,
        seed=seed,
        params_file=params_file,
        params=params,
        terrain=dataclass_from_table(TerrainConfig, table.get("terrain", {}), f"{path} [terrain]"),
        pushes=tuple(pushes),
        initial=dataclass_from_table(InitialState, table.get("initial", {}), f"{path} [initial]"),
        contact=dataclass_from_table(ContactParameters, table.get("contact", {}), f"{path} [contact]"),
        record=dataclass_from_table(RecordConfig, table.get("record", {}), f"{path} [record]"),
        source=path.resolve(),
        supraspinal=tuple(schedule),
    )
    check_runnable(scenario)
    return scenario


def load_with_options(text: str | Path, *, duration_s: float | None = None, seed: int | None = None,
                      params: str | Path | None = None) -> Scenario:
    """A scenario file (or a shipped scenario's name) with a command line's --duration, --seed and --params on
    top; UserError naming the option whose value is wrong."""
    scenario = load_scenario(resolve_scenario(text))
    changes: dict[str, Any] = {}
    if duration_s is not None:
        problem = duration_problem(duration_s)
        if problem:
            raise UserError(f"--duration {duration_s!r}: {problem}")
        changes["duration_s"] = float(duration_s)
    if seed is not None:
        if seed < 0:
            raise UserError(f"--seed {seed}: expected an integer >= 0")
        changes["seed"] = seed
    if params is not None:
        params_file = resolve_params(params)
        changes["params"] = load_params(params_file)
        changes["params_file"] = params_file.resolve()
    if changes:
        scenario = dataclasses.replace(scenario, **changes)
        check_runnable(scenario)
    return scenario
