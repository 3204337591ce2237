"""PSO and CMA-ES wrappers: deterministic in the seed, candidates in [0, 1], settings as configured."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from optimize_helpers import write_config
from reflexwalk.optimize.algorithms import make_optimizer
from reflexwalk.optimize.config import load_config


def sphere_losses(points: np.ndarray) -> list[float]:
    return [float(np.sum((p - 0.3) ** 2)) for p in points]


def trajectory(config, start: np.ndarray, generations: int = 4) -> np.ndarray:
    optimizer = make_optimizer(config, start)
    asked = []
    for _ in range(generations):
        points = optimizer.ask()
        asked.append(points)
        optimizer.tell(points, sphere_losses(points))
    return np.array(asked)


@pytest.mark.parametrize("algorithm", ["pso", "cmaes"])
def test_same_seed_same_candidates_other_seed_others(tmp_path: Path, algorithm: str) -> None:
    config = load_config(write_config(tmp_path, algorithm=algorithm, population=5))
    start = np.array([0.5, 0.5, 0.1])
    first = trajectory(config, start)
    np.random.seed(0)  # the global NumPy generator must not matter (cma uses it internally)
    np.random.rand(17)
    assert np.array_equal(first, trajectory(config, start))
    assert not np.allclose(first, trajectory(replace(config, seed=4), start))
    assert first.shape == (4, 5, 3) and first.min() >= 0.0 and first.max() <= 1.0


def test_pso_starts_from_the_start_point_and_improves(tmp_path: Path) -> None:
    config = load_config(write_config(tmp_path, population=8))
    start = np.array([0.9, 0.1, 0.5])
    optimizer = make_optimizer(config, start)
    first = optimizer.ask()
    assert np.array_equal(first[0], start)  # include_start: the starting point is particle 0
    optimizer.tell(first, sphere_losses(first))
    best = min(sphere_losses(first))
    for _ in range(15):
        points = optimizer.ask()
        losses = sphere_losses(points)
        optimizer.tell(points, losses)
        best = min(best, *losses)
    # 8 particles x 16 generations on a 3-D sphere: far better than the best random start.
    assert best < 0.1 * min(sphere_losses(first))


def test_pso_uses_the_constriction_settings(tmp_path: Path) -> None:
    config = load_config(write_config(tmp_path, extra="[pso]\ncognitive = 2.05\nsocial = 1.5\nconstriction = 0.7"))
    inner = make_optimizer(config, np.full(3, 0.5))._optimizer._config  # nevergrad's ConfPSO
    assert (inner.omega, inner.phip, inner.phig) == (0.7, pytest.approx(0.7 * 2.05), pytest.approx(0.7 * 1.5))


def test_cmaes_starts_around_the_start_point(tmp_path: Path) -> None:
    config = load_config(write_config(tmp_path, algorithm="cmaes", population=50,
                                      extra="[cmaes]\nsigma0 = 0.05"))
    points = make_optimizer(config, np.array([0.2, 0.5, 0.8])).ask()
    # 50 draws with sigma 0.05: the sample mean lies within ~4 standard errors (0.03) of the start.
    assert np.allclose(points.mean(axis=0), [0.2, 0.5, 0.8], atol=0.03)
