"""Convergence plot of a run: the score (stage + squashed value, see `fitness.score`) of every candidate and
of the best so far, against the number of candidates evaluated."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..fitness import STAGE_NAMES


def plot_convergence(path: Path, scores: Sequence[float], population: int, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    values = np.asarray(scores, dtype=float)
    count = np.arange(1, len(values) + 1)
    fig, ax = plt.subplots(figsize=(8, 4.5), layout="constrained")
    ax.scatter(count, values, s=6, color="0.6", label="candidate (worst terrain)")
    if len(values):
        ax.step(count, np.maximum.accumulate(values), where="post", color="C0", lw=2, label="best so far")
    for stage, name in enumerate(STAGE_NAMES):
        ax.axhline(stage, color="0.85", lw=0.8, zorder=0)
        ax.text(1.0, stage + 0.5, f" stage {stage}: {name}", transform=ax.get_yaxis_transform(),
                va="center", fontsize=8, color="0.4")
    for generation in range(population, len(values), population):
        ax.axvline(generation + 0.5, color="0.93", lw=0.5, zorder=0)
    ax.set_xlabel("candidates evaluated")
    ax.set_ylabel("score = stage + value squashed into [0, 1)")
    ax.set_ylim(-0.1, len(STAGE_NAMES) + 0.1)
    ax.set_title(title, fontsize=10)
    ax.legend(loc="upper left", fontsize=8)
    fig.savefig(path, dpi=110)
    plt.close(fig)
