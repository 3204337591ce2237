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


def test_pso_sigma_sets_the_initial_velocities_and_around_start_the_spread(tmp_path: Path) -> None:
    def first_two(extra: str) -> tuple[np.ndarray, np.ndarray]:
        config = load_config(write_config(tmp_path, population=40, extra=extra))
        optimizer = make_optimizer(config, np.full(3, 0.5))
        first = optimizer.ask()
        optimizer.tell(first, sphere_losses(first))
        return first, optimizer.ask()

    small_first, small_second = first_two("[pso]\nsigma = 0.05\ninclude_start = false")
    large_first, large_second = first_two("[pso]\nsigma = 1.0\ninclude_start = false")
    # Uniform initial positions either way (std of U(0, 1) = 0.29; 120 draws, so +-0.03).
    assert abs(small_first.std() - 0.29) < 0.03 and abs(large_first.std() - 0.29) < 0.03
    # The first move scales with sigma: sigma = 1 throws many coordinates onto a bound, sigma = 0.05 few.
    at_bound = [float(np.mean((s == 0.0) | (s == 1.0))) for s in (small_second, large_second)]
    assert at_bound[0] < 0.1 < 0.3 < at_bound[1]
    # The attraction to the bests moves both alike; the velocity term makes the large-sigma steps longer.
    assert np.abs(small_second - small_first).mean() < 0.8 * np.abs(large_second - large_first).mean()

    near, _ = first_two("[pso]\nsigma = 0.05\ninitialization = 'around_start'\ninclude_start = false")
    assert np.abs(near - 0.5).max() < 0.05 * 5  # normal draws around the start; 5 sigma never reached in 120
