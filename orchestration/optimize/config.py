"""The optimization CONFIG file (TOML): schema, defaults and strict validation.

Every mistake (unknown key, wrong type, out-of-range value) is reported as one line naming the file, the key,
the value and what is allowed (`OptimizeConfigError`, which the CLI turns into exit status 2). Relative paths
in a CONFIG are resolved against the project root: the nearest folder above the CONFIG that holds a
`pyproject.toml`, or the CONFIG's own folder when there is none. The layout is documented in
`docs/optimize.md`; `studies/optimize/paper_fbl.toml` is the paper's study and holds the default list of open
parameters.
"""

from __future__ import annotations

import hashlib
import importlib
import json
import math
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Literal

from ..config_tables import read_toml
from ..errors import UserError

ALGORITHMS = ("pso", "cmaes")
PSO_TRANSFORMS = ("identity", "arctan")
PSO_INITIALIZATIONS = ("uniform", "around_start")
FITNESS_OBJECTIVES = ("walk", "evaluator")
SIMULATION_EVALUATOR = "reflexwalk.optimize.simulation_evaluator:evaluate"
DEFAULT_START = "params/gh2010.toml"
# The one data file with the paper's 25 open parameters and the authors' ranges (model.md 4.6).
DEFAULT_PARAMETERS_FILE = "studies/optimize/paper_fbl.toml"


class OptimizeConfigError(UserError):
    """A CONFIG file (or a run folder) holds something that is not allowed; the message says what and where."""


@dataclass(frozen=True)
class OpenParameter:
    """One optimized FMU parameter and its search range; the optimizer sees it normalised to [0, 1]."""

    name: str
    lower: float
    upper: float

    def to_unit(self, value: float) -> float:
        return (value - self.lower) / (self.upper - self.lower)

    def from_unit(self, u: float) -> float:
        return self.lower + u * (self.upper - self.lower)


@dataclass(frozen=True)
class FitnessConfig:
    """Stage constraints of the lexicographic fitness (paper 2.3; [HWN] `_stageExtensionNode.xml`)."""

    d_lim_m: float = 10.0  # stage 1 -> 2: walked at least this far ([HWN]: 10 m)
    require_no_fall: bool = True  # stage 1 -> 2 also needs the walker upright at the end of the run
    target_speed_m_s: float = 1.3  # the paper's gaits walk at ~1.3 m/s
    speed_tolerance_m_s: float = 0.07  # stage 2 -> 3: |v_target - v_steady| below this ([HWN]: 0.07 m/s)
    # Stage 3 -> 4: knee overextension integral below this. Supplementary Table 4 of the paper (the real
    # threshold) is not available; 0.1 rad s is "a few degrees for a few tens of ms per step" over 20 s.
    knee_limit_rad_s: float = 0.1
    # "walk": the stages above from the walk's summary; "evaluator": the evaluator's own staged objective
    # (its summary's objective_stage / objective_value, e.g. reflexwalk.optimize.modulability, issue 17).
    objective: Literal["walk", "evaluator"] = "walk"
    # Issue 13, the human stage (docs/optimize.md): off by default (the paper's four stages). When on, stage 4
    # passes when CoT <= cot_limit and stage 5 minimises human_cost (fitness.py) of the evaluator's "human"
    # measures (needs `[evaluator] options = {human_measures = true}`).
    humanlike: bool = False
    cot_limit_j_per_kg_m: float = 3.0  # issue 13 target: CoT <= 3.0 J/(kg m)
    grf_weight: float = 1.0  # per BW of the stances' mean peak vertical force above 1.5 BW
    band_weight: float = 0.2  # per deg of mean distance outside the adult bands, summed over the joints
    stance_weight: float = 0.2  # per % of stance outside [stance_min_pct, stance_max_pct]
    stance_min_pct: float = 60.0  # issue 13 target 60-64 % (adults about 62 %)
    stance_max_pct: float = 64.0
    trunk_weight: float = 0.2  # per deg of trunk-pitch standard deviation in the steady window
    # Optional energy term of the human stage: cot_weight per J/(kg m) of CoT above cot_target. With it, the gate
    # cot_limit can be looser than the target (a gait with TA pre-activation, which removes the foot slap, costs
    # more than the paper's gaits; issue 13), and stage 5 trades energy against the other terms.
    cot_weight: float = 0.0
    cot_target_j_per_kg_m: float = 3.0
    # Optional shape term: shape_weight per unit of the left leg's Pearson r below shape_r_min, summed over hip,
    # knee and ankle (issue 13's r >= 0.95). The band distance stays the joint-angle term; this one lets a probe
    # ask for the correlation target itself (studies/optimize/humanlike_probes/ankle.toml).
    shape_weight: float = 0.0
    shape_r_min: float = 0.95
    # With objective = "evaluator": the module of the evaluator function, whose STAGE_NAMES and STAGE_SCALES name
    # and scale its stages (fitness.py). Set by load_config from [evaluator] function, not a CONFIG key.
    stages_module: str = ""


HUMAN_STAGE_KEYS = ("humanlike", "cot_limit_j_per_kg_m", "grf_weight", "band_weight", "stance_weight",
                    "stance_min_pct", "stance_max_pct", "trunk_weight")
#: Human-stage keys added later: left out of the digest while cot_weight is 0, so earlier runs keep theirs.
COT_TERM_KEYS = ("cot_weight", "cot_target_j_per_kg_m")
SHAPE_TERM_KEYS = ("shape_weight", "shape_r_min")


@dataclass(frozen=True)
class PsoConfig:
    """PSO settings in the constriction form of Clerc & Kennedy (2002), as used by the authors ([HWN])."""

    cognitive: float = 2.05
    social: float = 2.05
    constriction: float = 0.729
    transform: Literal["identity", "arctan"] = "identity"  # nevergrad's map between particle space and [0, 1]
    include_start: bool = True  # the starting point is one particle of the first generation
    initialization: Literal["uniform", "around_start"] = "uniform"  # first particles: over the ranges / near start
    # nevergrad's sigma, in normalised units: the scale of the initial velocities (and, around_start, of the
    # initial positions). sigma = 1 sends half the coordinates to a bound in generation 2; 0.1 is of the order
    # of the authors' maximum velocity 0.3, which nevergrad cannot clamp.
    sigma: float = 0.1

    @property
    def inertia(self) -> float:
        return self.constriction

    @property
    def phi_personal(self) -> float:
        return self.constriction * self.cognitive

    @property
    def phi_global(self) -> float:
        return self.constriction * self.social


@dataclass(frozen=True)
class CmaesConfig:
    sigma0: float = 0.2  # initial step size, in units of the normalised [0, 1] ranges


@dataclass(frozen=True)
class EvaluatorConfig:
    """`function` is "module:callable"; `options` are passed to it as keyword arguments."""

    function: str = SIMULATION_EVALUATOR
    options: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class OptimizeConfig:
    source: Path
    parameters: tuple[OpenParameter, ...]
    algorithm: Literal["pso", "cmaes"] = "pso"
    population: int = 24
    generations: int = 100
    seed: int = 1
    start: Path | None = None  # parameter file with the starting point; also the base of every candidate
    scenario: Path | None = None  # scenario with a random terrain; its seed is replaced per terrain
    duration_s: float = 20.0
    terrains: int = 5
    new_terrains_each_generation: bool = False
    timeout_s: float = 600.0  # wall time of one evaluation (one candidate on one terrain)
    worker_death_retries: int = 1  # embedded cluster only: reruns of an evaluation whose worker died
    fitness: FitnessConfig = field(default_factory=FitnessConfig)
    pso: PsoConfig = field(default_factory=PsoConfig)
    cmaes: CmaesConfig = field(default_factory=CmaesConfig)
    evaluator: EvaluatorConfig = field(default_factory=EvaluatorConfig)

    @property
    def budget(self) -> int:
        """Candidates evaluated in the whole run (each on `terrains` terrains)."""
        return self.population * self.generations

    def digest(self) -> str:
        """Fingerprint of everything that decides the candidates and their fitness."""
        data = asdict(self)
        for key in ("source", "generations", "timeout_s"):  # these may change on resume
            data.pop(key)
        if not self.fitness.humanlike:  # the human stage's settings (issue 13) do not matter then, and runs
            # made before it existed keep their digest
            for key in HUMAN_STAGE_KEYS:
                data["fitness"].pop(key)
        for weight, keys in (("cot_weight", COT_TERM_KEYS), ("shape_weight", SHAPE_TERM_KEYS)):
            if not (self.fitness.humanlike and getattr(self.fitness, weight) > 0.0):  # an optional term that is off
                for key in keys:
                    data["fitness"].pop(key)
        if self.fitness.objective == "walk":  # the default objective: runs made before it existed keep their digest
            data["fitness"].pop("objective")
        data["fitness"].pop("stages_module")  # derived from the evaluator function, which counts
        # The start and scenario files count by their parsed content, not by where the checkout lies: a run
        # resumes in any clone, and an edited start file (values, not comments) is refused.
        for key in ("start", "scenario"):
            path = getattr(self, key)
            data[key] = None if path is None else read_toml(path, f"{key} file of {self.source}", OptimizeConfigError)
        text = json.dumps(data, sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


# --- validation helpers -----------------------------------------------------------------------------------


class _Where:
    """Formats the one-line error messages: `<file>: key '<key>' = <value>: expected <what>`."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def error(self, key: str, value: Any, expected: str) -> OptimizeConfigError:
        return OptimizeConfigError(f"{self.path}: key '{key}' = {value!r}; expected {expected}")


def _number(where: _Where, key: str, value: Any, *, low: float = -math.inf, high: float = math.inf,
            low_open: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise where.error(key, value, "a finite number")
    if value < low or value > high or (low_open and value == low):
        if high == math.inf:
            allowed = f"a number {'>' if low_open else '>='} {low:g}"
        else:
            allowed = f"a number in {'(' if low_open else '['}{low:g}, {high:g}]"
        raise where.error(key, value, allowed)
    return float(value)


def _integer(where: _Where, key: str, value: Any, *, low: int, high: int | None = None) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise where.error(key, value, "an integer")
    if value < low or (high is not None and value > high):
        raise where.error(key, value, f"an integer >= {low}" if high is None else f"an integer in [{low}, {high}]")
    return value


def _boolean(where: _Where, key: str, value: Any) -> bool:
    if not isinstance(value, bool):
        raise where.error(key, value, "true or false")
    return value


def _string(where: _Where, key: str, value: Any, choices: tuple[str, ...] | None = None) -> str:
    if not isinstance(value, str) or (choices is not None and value not in choices):
        raise where.error(key, value, "one of " + ", ".join(map(repr, choices)) if choices else "a string")
    return value


def _table(where: _Where, key: str, value: Any) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise where.error(key, value, "a table")
    return value


Checker = Callable[[_Where, str, Any], Any]

_TOP: dict[str, Checker] = {
    "algorithm": lambda w, k, v: _string(w, k, v, ALGORITHMS),
    "population": lambda w, k, v: _integer(w, k, v, low=2, high=10_000),
    "generations": lambda w, k, v: _integer(w, k, v, low=1),
    "seed": lambda w, k, v: _integer(w, k, v, low=0, high=2**32 - 1),
    "start": _string,
    "scenario": _string,
    "duration_s": lambda w, k, v: _number(w, k, v, low=0.0, low_open=True),
    "terrains": lambda w, k, v: _integer(w, k, v, low=1, high=100),
    "new_terrains_each_generation": _boolean,
    "timeout_s": lambda w, k, v: _number(w, k, v, low=0.0, low_open=True),
    "worker_death_retries": lambda w, k, v: _integer(w, k, v, low=0, high=10),
}
_FITNESS: dict[str, Checker] = {
    "d_lim_m": lambda w, k, v: _number(w, k, v, low=0.0, low_open=True),
    "require_no_fall": _boolean,
    "target_speed_m_s": lambda w, k, v: _number(w, k, v, low=0.0, low_open=True),
    "speed_tolerance_m_s": lambda w, k, v: _number(w, k, v, low=0.0, low_open=True),
    "knee_limit_rad_s": lambda w, k, v: _number(w, k, v, low=0.0),
    "humanlike": _boolean,
    "cot_limit_j_per_kg_m": lambda w, k, v: _number(w, k, v, low=0.0, low_open=True),
    "grf_weight": lambda w, k, v: _number(w, k, v, low=0.0),
    "band_weight": lambda w, k, v: _number(w, k, v, low=0.0),
    "stance_weight": lambda w, k, v: _number(w, k, v, low=0.0),
    "stance_min_pct": lambda w, k, v: _number(w, k, v, low=0.0, high=100.0),
    "stance_max_pct": lambda w, k, v: _number(w, k, v, low=0.0, high=100.0),
    "trunk_weight": lambda w, k, v: _number(w, k, v, low=0.0),
    "cot_weight": lambda w, k, v: _number(w, k, v, low=0.0),
    "cot_target_j_per_kg_m": lambda w, k, v: _number(w, k, v, low=0.0, low_open=True),
    "shape_weight": lambda w, k, v: _number(w, k, v, low=0.0),
    "shape_r_min": lambda w, k, v: _number(w, k, v, low=-1.0, high=1.0),
    "objective": lambda w, k, v: _string(w, k, v, FITNESS_OBJECTIVES),
}
_PSO: dict[str, Checker] = {
    "cognitive": lambda w, k, v: _number(w, k, v, low=0.0, high=10.0),
    "social": lambda w, k, v: _number(w, k, v, low=0.0, high=10.0),
    "constriction": lambda w, k, v: _number(w, k, v, low=0.0, high=1.0, low_open=True),
    "transform": lambda w, k, v: _string(w, k, v, PSO_TRANSFORMS),
    "include_start": _boolean,
    "initialization": lambda w, k, v: _string(w, k, v, PSO_INITIALIZATIONS),
    "sigma": lambda w, k, v: _number(w, k, v, low=0.0, high=1.0, low_open=True),
}
_CMAES: dict[str, Checker] = {
    "sigma0": lambda w, k, v: _number(w, k, v, low=0.0, high=1.0, low_open=True),
}
_EVALUATOR: dict[str, Checker] = {
    "function": lambda w, k, v: _callable_path(w, k, v),
    "options": _table,
}
_SECTIONS = {"fitness": _FITNESS, "pso": _PSO, "cmaes": _CMAES, "evaluator": _EVALUATOR}


def _callable_path(where: _Where, key: str, value: Any) -> str:
    text = _string(where, key, value)
    module, _, name = text.partition(":")
    if not module or not name or not all(part.isidentifier() for part in module.split(".") + [name]):
        raise where.error(key, value, 'a "package.module:function" path')
    return text


def _check_keys(where: _Where, prefix: str, table: Mapping[str, Any], schema: Mapping[str, Checker]) -> dict:
    values = {}
    for key, value in table.items():
        full = f"{prefix}{key}"
        if key not in schema:
            raise OptimizeConfigError(
                f"{where.path}: unknown key '{full}'; allowed: {', '.join(prefix + k for k in schema)}"
            )
        values[key] = schema[key](where, full, value)
    return values


def _parameters(where: _Where, table: Mapping[str, Any]) -> tuple[OpenParameter, ...]:
    result = []
    for name, bounds in table.items():
        key = f"parameters.{name}"
        parts = name.split(".")
        if len(parts) < 2 or not all(p.isidentifier() for p in parts):
            raise OptimizeConfigError(
                f"{where.path}: parameter name '{name}' is not a dotted FMU parameter name like 'reflex.G_SOL'"
            )
        if (not isinstance(bounds, list) or len(bounds) != 2
                or any(isinstance(b, bool) or not isinstance(b, (int, float)) or not math.isfinite(b)
                       for b in bounds)):
            raise where.error(key, bounds, "[min, max] with two finite numbers")
        if not bounds[0] < bounds[1]:
            raise where.error(key, bounds, "[min, max] with min < max")
        result.append(OpenParameter(name, float(bounds[0]), float(bounds[1])))
    if not result:
        raise OptimizeConfigError(f"{where.path}: [parameters] is empty; list at least one open parameter")
    return tuple(result)


def project_root(config_path: Path) -> Path:
    """The nearest folder above `config_path` holding a pyproject.toml, else the CONFIG's folder."""
    config_path = config_path.resolve()
    for folder in config_path.parents:
        if (folder / "pyproject.toml").is_file():
            return folder
    return config_path.parent


def default_parameters_file(config_path: Path) -> Path:
    """The default open-parameter list: in the CONFIG's project, else in the project this package lives in."""
    from ..resources import checkout_root

    for folder in (project_root(config_path), checkout_root()):
        if folder is not None and (folder / DEFAULT_PARAMETERS_FILE).is_file():
            return folder / DEFAULT_PARAMETERS_FILE
    raise OptimizeConfigError(
        f"{config_path}: no [parameters] table, and the default list {DEFAULT_PARAMETERS_FILE} was not found")


def _read_toml(path: Path) -> dict[str, Any]:
    return read_toml(path, "config file", OptimizeConfigError)


def load_config(path: Path | str) -> OptimizeConfig:
    """Read and validate a CONFIG file; raises `OptimizeConfigError` with a one-line message."""
    path = Path(path)
    data = _read_toml(path)
    where = _Where(path)
    root = project_root(path)

    top_schema = {**_TOP, **{name: _table for name in _SECTIONS}, "parameters": _table}
    top = _check_keys(where, "", data, top_schema)
    sections = {name: _check_keys(where, f"{name}.", top.pop(name, {}), schema)
                for name, schema in _SECTIONS.items()}

    if "parameters" in top:
        parameters = _parameters(where, top.pop("parameters"))
    else:
        default_file = default_parameters_file(path)
        default_table = _read_toml(default_file).get("parameters")
        parameters = _parameters(_Where(default_file), _table(_Where(default_file), "parameters", default_table))

    def resolve(text: str) -> Path:
        candidate = Path(text)
        return candidate if candidate.is_absolute() else root / candidate

    start = resolve(top.pop("start", DEFAULT_START))
    scenario = resolve(top.pop("scenario")) if "scenario" in top else None
    evaluator = EvaluatorConfig(**sections["evaluator"])
    if evaluator.function == SIMULATION_EVALUATOR and scenario is None:
        raise OptimizeConfigError(
            f"{path}: key 'scenario' is missing; the simulation evaluator needs a scenario with a random terrain"
        )
    if sections["fitness"].get("objective") == "evaluator":
        module = importlib.import_module(evaluator.function.partition(":")[0])  # imported by the check above
        names = getattr(module, "STAGE_NAMES", None)
        if not (isinstance(names, tuple) and len(names) >= 2 and all(isinstance(n, str) for n in names)):
            raise OptimizeConfigError(
                f"{path}: key 'fitness.objective' = 'evaluator': the evaluator's module {module.__name__} must name "
                "its stages in a tuple STAGE_NAMES (index 0 = failed), see docs/optimize.md")
    return OptimizeConfig(
        source=path,
        parameters=parameters,
        start=start,
        scenario=scenario,
        fitness=FitnessConfig(**sections["fitness"], **(
            {"stages_module": evaluator.function.partition(":")[0]}
            if sections["fitness"].get("objective") == "evaluator" else {})),
        pso=PsoConfig(**sections["pso"]),
        cmaes=CmaesConfig(**sections["cmaes"]),
        evaluator=evaluator,
        **top,
    )
