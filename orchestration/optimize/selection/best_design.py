"""The fittest design of an optimization run (finished or stopped), as the parameter values a file would ship.

Shared by the commands that ship a study's result (`reflexwalk.cpg.speed.speed_model`,
`reflexwalk.cpg.fdb_min.fdb_min_result`): the CONFIG's start file with the fittest candidate of the run's history on
top, in the optimizer's own staged order (a tie goes to the earliest candidate).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..config import OptimizeConfig, load_config
from ..fitness import Fitness, best_index, stage_names
from ..run import candidate_overrides, load_start
from ..run_folder import RunFolder


def best_record(records: list[dict[str, Any]], names: tuple[str, ...]) -> dict[str, Any]:
    """The fittest of the history records (the optimizer's lexicographic order)."""
    fitnesses = [Fitness.of_record(r, names) for r in records]
    return records[best_index(fitnesses)]


@dataclass(frozen=True)
class BestDesign:
    config: OptimizeConfig
    folder: RunFolder
    generations_done: int
    names: tuple[str, ...]  # the fitness stages' names
    record: dict[str, Any]  # its history record (generation, index, stage, value, terrains ...)
    values: dict[str, Any]  # the start file with the candidate on top, by parameter name (design variables kept)


def best_design(config_path: Path, run_dir: Path) -> BestDesign:
    config = load_config(config_path)
    folder = RunFolder(Path(run_dir).resolve())
    done = int(folder.read_checkpoint()["generations_done"])
    names = stage_names(config.fitness)
    record = best_record(folder.read_history(done * config.population), names)
    base, _ = load_start(config)
    values = candidate_overrides(config, base, np.array(record["unit_point"]))
    return BestDesign(config, folder, done, names, record, values)
