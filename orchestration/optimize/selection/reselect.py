"""Pick the final parameter set of an optimization on longer walks over fresh terrains (a selection set).

    python -m reflexwalk.optimize.selection.reselect CONFIG RUN_DIR \
        --out studies/optimize/quick_fbl/fbl_opt_seedN.toml [--top 5] [--duration 60]

Why: an optimization scores each candidate on a few short terrains (quick_fbl: 3 x 15 s), so its best candidate can
be the one that was luckiest there; the quick seed-2 and seed-3 bests fell on an unseen terrain after 54 s and 26 s
(studies/optimize/quick_fbl/README.md). This step re-walks the `top` fittest distinct candidates of
RUN_DIR/history.jsonl on the SELECTION_SEEDS terrains for `duration` seconds each and keeps the candidate whose
worst walk is fittest under the CONFIG's own staged fitness. The selection terrains are disjoint from the
optimization's and from the validation terrains (`validate.VALIDATION_SEEDS`), which therefore stay unseen:
selection set vs test set.
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import json
import math
import sys
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

from ..config import OptimizeConfig, OptimizeConfigError, load_config
from ..evaluation import EvaluationRequest
from ..fitness import Fitness, stage_fitness, worst
from ..run import candidate_overrides, load_start
from ..run_folder import RunFolder
from ..simulation_evaluator import evaluate
from .seeds import SELECTION_SEEDS, VALIDATION_SEEDS

TOP = 5
DURATION_S = 60.0


@dataclasses.dataclass(frozen=True)
class Candidate:
    generation: int
    index: int
    fitness: Fitness  # in the optimization
    unit_point: tuple[float, ...]


def top_candidates(history: list[dict[str, Any]], top: int) -> list[Candidate]:
    """The `top` fittest records with distinct parameter points, fittest first (ties: earlier record first)."""
    def value(record: dict[str, Any]) -> float:
        return -math.inf if record["value"] is None else float(record["value"])  # failed: stored as null

    ranked = sorted(enumerate(history), key=lambda ir: (-ir[1]["stage"], -value(ir[1]), ir[0]))
    out: list[Candidate] = []
    seen: set[tuple[float, ...]] = set()
    for _, record in ranked:
        point = tuple(float(u) for u in record["unit_point"])
        if point in seen:
            continue
        seen.add(point)
        out.append(Candidate(record["generation"], record["index"], Fitness(record["stage"], value(record)), point))
        if len(out) == top:
            break
    return out


def selection_walk(config: OptimizeConfig) -> Callable[[EvaluationRequest], Any]:
    """The optimizer's own evaluator with the CONFIG's `[evaluator] options` (e.g. the human stage's measures,
    without which every stage-5 value would be -inf)."""
    return functools.partial(evaluate, **config.evaluator.options)


def reselect(config: OptimizeConfig, run_dir: Path, *, top: int = TOP, duration_s: float = DURATION_S,
             workers: int = 2) -> tuple[Candidate, list[dict[str, Any]]]:
    """Re-walk the top candidates; returns the chosen one and one row per candidate (its walks and worst fitness)."""
    from reflexwalk.simulation import default_fmu_path

    folder = RunFolder(Path(run_dir))
    checkpoint = folder.read_checkpoint()
    history = folder.read_history(int(checkpoint["records"]))
    used = {int(s) for record in history for s in record["terrain_seeds"]}
    if used & set(SELECTION_SEEDS) or set(VALIDATION_SEEDS) & set(SELECTION_SEEDS):
        raise OptimizeConfigError(f"{run_dir}: the selection terrains {SELECTION_SEEDS} overlap the optimization's "
                                  f"or the validation terrains")
    candidates = top_candidates(history, top)
    base, _ = load_start(config)
    fmu = default_fmu_path()
    requests = [EvaluationRequest(overrides=candidate_overrides(config, base, np.array(c.unit_point)),
                                  unit_point=c.unit_point, terrain_seed=seed, duration_s=duration_s,
                                  scenario=config.scenario, fmu_path=fmu)
                for c in candidates for seed in SELECTION_SEEDS]
    with ProcessPoolExecutor(max_workers=workers) as pool:
        summaries = [dict(s) for s in pool.map(selection_walk(config), requests)]
    rows = []
    for i, c in enumerate(candidates):
        walks = summaries[i * len(SELECTION_SEEDS):(i + 1) * len(SELECTION_SEEDS)]
        fitness = worst(stage_fitness(s, config.fitness) for s in walks)
        rows.append({"generation": c.generation, "index": c.index, "optimization_fitness": c.fitness,
                     "selection_fitness": fitness, "walks": walks})
    best = max(range(len(rows)), key=lambda i: (rows[i]["selection_fitness"].key(), -i))
    return candidates[best], rows


def write_selected(out: Path, config: OptimizeConfig, run_dir: Path, chosen: Candidate, rows: list[dict[str, Any]],
                   duration_s: float) -> None:
    from reflexwalk.params import write_params

    base, _ = load_start(config)
    lines = [f"  generation {r['generation']}, candidate {r['index']}: optimization stage "
             f"{r['optimization_fitness'].stage} value {r['optimization_fitness'].value:.4g}; selection stage "
             f"{r['selection_fitness'].stage} value {r['selection_fitness'].value:.4g}; fell "
             f"{[w['fell'] for w in r['walks']]}" for r in rows]
    header = (f"Optimized FBL parameters: `reflexwalk optimize {config.source}` (seed {config.seed}, "
              f"{config.algorithm}) in {run_dir},\n"
              f"then `python -m reflexwalk.optimize.selection.reselect`: "
              f"the {len(rows)} fittest distinct candidates re-walked "
              f"{duration_s:g} s on the selection terrains {list(SELECTION_SEEDS)} (worst counts):\n"
              + "\n".join(lines) + "\n"
              f"Chosen: generation {chosen.generation}, candidate {chosen.index}.")
    write_params(out, candidate_overrides(config, base, np.array(chosen.unit_point)), header=header)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m reflexwalk.optimize.selection.reselect", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("config", type=Path, help="the optimization's CONFIG")
    parser.add_argument("run_dir", type=Path, help="its run folder (history.jsonl, checkpoint.json)")
    parser.add_argument("--out", type=Path, required=True, help="parameter file to write")
    parser.add_argument("--top", type=int, default=TOP)
    parser.add_argument("--duration", type=float, default=DURATION_S)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args(argv)
    try:
        config = load_config(args.config)
        chosen, rows = reselect(config, args.run_dir, top=args.top, duration_s=args.duration, workers=args.workers)
    except (OptimizeConfigError, OSError, KeyError, json.JSONDecodeError) as exc:
        print(f"reselect: {exc}", file=sys.stderr)
        return 2
    for r in rows:
        print(f"generation {r['generation']:>2} candidate {r['index']}: optimization {r['optimization_fitness'].key()} "
              f"-> selection {r['selection_fitness'].key()}", flush=True)
    write_selected(args.out, config, args.run_dir, chosen, rows, args.duration)
    print(f"chose generation {chosen.generation} candidate {chosen.index}; wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
