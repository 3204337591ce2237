"""Convergence plot of a run: the score (stage + squashed value, see `fitness.score`) of every candidate and
of the best so far, against the number of candidates evaluated; the stages are labelled with the names of the
run's objective (`fitness.stage_names`: the walk objective's or an evaluator module's STAGE_NAMES)."""

from __future__ import annotations

import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..fitness import STAGE_NAMES


def plot_title(config: Any, generations: int) -> str:
    """The plot's title: the run's CONFIG (an `OptimizeConfig`) and how many generations it has done."""
    return (f"{config.source.name}: {config.algorithm}, population {config.population}, seed {config.seed}, "
            f"{generations} generations")


def plot_convergence(path: Path, scores: Sequence[float], population: int, title: str,
                     names: Sequence[str] = STAGE_NAMES) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    values = np.asarray(scores, dtype=float)
    count = np.arange(1, len(values) + 1)
    fig, ax = plt.subplots(figsize=(8, 4.5), layout="constrained")
    ax.scatter(count, values, s=6, color="0.6", label="candidate (worst terrain)")
    if len(values):
        ax.step(count, np.maximum.accumulate(values), where="post", color="C0", lw=2, label="best so far")
    for stage, name in enumerate(names):
        ax.axhline(stage, color="0.85", lw=0.8, zorder=0)
        ax.text(1.0, stage + 0.5, f" stage {stage}: {name}", transform=ax.get_yaxis_transform(),
                va="center", fontsize=8, color="0.4")
    for generation in range(population, len(values), population):
        ax.axvline(generation + 0.5, color="0.93", lw=0.5, zorder=0)
    ax.set_xlabel("candidates evaluated")
    ax.set_ylabel("score = stage + value squashed into [0, 1)")
    ax.set_ylim(-0.1, len(names) + 0.1)
    ax.set_title(title, fontsize=10)
    ax.legend(loc="upper left", fontsize=8)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: Sequence[str] | None = None) -> int:
    """Redraw a run's convergence plot from its history, e.g. one kept in a study folder."""
    import argparse
    import json

    from ..config import OptimizeConfigError, load_config
    from ..fitness import Fitness, score, stage_names

    p = argparse.ArgumentParser(prog="python -m reflexwalk.optimize.figures.convergence_plot",
                                description=main.__doc__)
    p.add_argument("config", type=Path, help="the run's CONFIG (its fitness names the stages)")
    p.add_argument("history", type=Path, help="the run's history.jsonl")
    p.add_argument("--out", type=Path, default=None, help="default: convergence.png next to the history")
    args = p.parse_args(argv)
    try:
        config = load_config(args.config)
        records = [json.loads(line) for line in args.history.read_text().splitlines() if line.strip()]
    except (OptimizeConfigError, OSError, json.JSONDecodeError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    names = stage_names(config.fitness)
    scores = [score(Fitness.of_record(r, names), config.fitness) for r in records]
    out = args.out or args.history.with_name("convergence.png")
    plot_convergence(out, scores, config.population, plot_title(config, len({r["generation"] for r in records})),
                     names)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
