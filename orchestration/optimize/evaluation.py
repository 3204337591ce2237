"""One evaluation = one candidate on one terrain, run on a Dask worker by a pluggable evaluator.

An evaluator is any importable function `evaluate(request: EvaluationRequest, **options) -> Mapping` that
returns a simulation summary with at least the keys `fitness.stage_fitness` reads ("fell", "distance_m",
"steady_speed_m_s", "knee_overextension_rad_s", "cot_j_per_kg_m"). It is named in the CONFIG as
"package.module:function" so that worker processes import it themselves. `run_evaluation` (the Dask task)
never raises: an exception becomes an `EvaluationOutcome` with `error` set, which counts as a failed
evaluation.
"""

from __future__ import annotations

import importlib
import math
import time
import traceback
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

# The summary keys kept in the history (besides the fitness); missing ones are skipped.
SUMMARY_KEYS = ("fell", "fall_time_s", "distance_m", "steady_speed_m_s", "mean_speed_m_s",
                "metabolic_energy_j", "cot_j_per_kg_m", "knee_overextension_rad_s", "duration_s",
                "human",  # the human-likeness measures, when the evaluator computes them
                # an evaluator's own objective (modulability.py)
                "objective_stage", "objective_value", "commands_walked", "command_speeds_m_s",
                "objective_measures")  # fdb_min_objective.py: its criterion measures and feedback share


@dataclass(frozen=True)
class EvaluationRequest:
    """Everything a worker needs; plain data, cheap to send."""

    overrides: dict[str, float]  # FMU parameter name -> value: the starting point with the candidate on top
    unit_point: tuple[float, ...]  # the candidate in normalised [0, 1] coordinates (open parameters' order)
    terrain_seed: int
    duration_s: float
    scenario: Path | None
    fmu_path: Path | None = None  # the run's frozen copy of the controller FMU (simulation evaluator)


@dataclass
class EvaluationOutcome:
    summary: dict[str, Any] = field(default_factory=dict)
    error: str | None = None  # one line; None when the evaluation ran
    wall_time_s: float = math.nan
    worker: str = ""


def load_evaluator(path: str) -> Callable[..., Mapping[str, Any]]:
    """Import "package.module:function"; raises ImportError/AttributeError with the path in the message."""
    module_name, _, function_name = path.partition(":")
    module = importlib.import_module(module_name)
    function = getattr(module, function_name, None)
    if not callable(function):
        raise AttributeError(f"{path}: module {module_name!r} has no function {function_name!r}")
    return function


def _worker_name() -> str:
    try:
        from distributed import get_worker

        return str(get_worker().address)
    except (ImportError, ValueError):
        return "local"


def run_evaluation(function_path: str, options: Mapping[str, Any], request: EvaluationRequest) -> EvaluationOutcome:
    """The Dask task. Catches every exception of the evaluator and reports it as a failed evaluation."""
    started = time.perf_counter()
    outcome = EvaluationOutcome(worker=_worker_name())
    try:
        evaluate = load_evaluator(function_path)
        outcome.summary = dict(evaluate(request, **dict(options)))
    except Exception as exc:  # noqa: BLE001 - any evaluator failure is a failed evaluation, by design
        last = traceback.extract_tb(exc.__traceback__)[-1] if exc.__traceback__ else None
        where = f" at {Path(last.filename).name}:{last.lineno}" if last else ""
        outcome.error = f"{type(exc).__name__}: {exc}{where}".replace("\n", " ")
    outcome.wall_time_s = time.perf_counter() - started
    return outcome
