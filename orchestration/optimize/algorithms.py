"""PSO (nevergrad) and CMA-ES (`cma`) behind one generation-wise ask/tell interface on [0, 1]^n.

Both are deterministic functions of the seed and of the losses told: the same seed and the same losses give
bit-identical candidates. That is what makes resuming by replay exact (see `run.py`).

PSO settings: nevergrad's `ConfPSO` is written with an inertia weight (omega) and acceleration factors
(phip, phig). The authors' constriction form v <- chi (v + c1 r1 (p - x) + c2 r2 (g - x)) with c1 = c2 = 2.05,
chi = 0.729 ([HWN] PSO settings, model.md 5; Clerc & Kennedy 2002) is the same update with
omega = chi, phip = chi c1, phig = chi c2. nevergrad has no velocity clamp, so the authors' maximum velocity
0.3 is not reproduced; positions outside [0, 1] are clipped by the parameter bounds.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from typing import Protocol

import numpy as np

from .config import OptimizeConfig


class GenerationOptimizer(Protocol):
    def ask(self) -> np.ndarray:
        """The next generation, shape (population, n_parameters), every entry in [0, 1]."""

    def tell(self, points: np.ndarray, losses: Sequence[float]) -> None:
        """Losses (lower is better) of the generation returned by the last `ask`, in the same order."""


def _derived_seed(seed: int, purpose: int) -> int:
    """A seed in [1, 2**31) for a library, derived from the run seed (cma treats 0 as "use the clock")."""
    return int(np.random.SeedSequence([seed, purpose]).generate_state(1)[0] % (2**31 - 2)) + 1


class NevergradPso:
    def __init__(self, config: OptimizeConfig, start_unit: np.ndarray) -> None:
        import nevergrad as ng

        n = len(config.parameters)
        pso = config.pso
        with warnings.catch_warnings():
            # nevergrad warns when the bounds are less than 3 sigma apart; here that is intended: the particle
            # space of the "identity" transform is the normalised parameter space in units of sigma.
            warnings.simplefilter("ignore")
            space = ng.p.Array(init=np.asarray(start_unit, dtype=float)).set_mutation(sigma=pso.sigma).set_bounds(
                0.0, 1.0, method="clipping", full_range_sampling=pso.initialization == "uniform")
        space.random_state = np.random.RandomState(_derived_seed(config.seed, 1))
        variant = ng.optimizers.ConfPSO(transform=pso.transform, popsize=config.population,
                                        omega=pso.inertia, phip=pso.phi_personal, phig=pso.phi_global)
        # No budget: the candidates must not depend on `generations`, which may be raised on resume.
        self._optimizer = variant(space, budget=None, num_workers=config.population)
        self._population = config.population
        self._pending: list = []
        self._n = n
        if pso.include_start:
            self._optimizer.suggest(np.asarray(start_unit, dtype=float))

    def ask(self) -> np.ndarray:
        self._pending = [self._optimizer.ask() for _ in range(self._population)]
        return np.array([np.clip(c.value, 0.0, 1.0) for c in self._pending], dtype=float).reshape(-1, self._n)

    def tell(self, points: np.ndarray, losses: Sequence[float]) -> None:
        if len(losses) != len(self._pending):
            raise ValueError(f"told {len(losses)} losses for {len(self._pending)} candidates")
        for candidate, loss in zip(self._pending, losses, strict=True):
            self._optimizer.tell(candidate, float(loss))
        self._pending = []


class CmaEs:
    """`cma.CMAEvolutionStrategy` with bounds [0, 1]. cma draws from NumPy's global generator, so its
    generator state is kept here and swapped in around every call (nothing else can disturb it)."""

    def __init__(self, config: OptimizeConfig, start_unit: np.ndarray) -> None:
        import cma

        outside = np.random.get_state()
        np.random.seed(_derived_seed(config.seed, 2))
        try:
            self._es = cma.CMAEvolutionStrategy(
                np.asarray(start_unit, dtype=float), config.cmaes.sigma0,
                {"popsize": config.population, "bounds": [0.0, 1.0], "seed": np.nan, "verbose": -9,
                 "maxfevals": np.inf, "tolfun": 0.0, "tolx": 0.0, "tolflatfitness": 10**9})
        finally:
            self._state = np.random.get_state()
            np.random.set_state(outside)
        self._pending: list[np.ndarray] = []

    def _with_own_generator(self, call):
        outside = np.random.get_state()
        np.random.set_state(self._state)
        try:
            return call()
        finally:
            self._state = np.random.get_state()
            np.random.set_state(outside)

    def ask(self) -> np.ndarray:
        self._pending = self._with_own_generator(self._es.ask)
        return np.clip(np.array(self._pending, dtype=float), 0.0, 1.0)

    def tell(self, points: np.ndarray, losses: Sequence[float]) -> None:
        if len(losses) != len(self._pending):
            raise ValueError(f"told {len(losses)} losses for {len(self._pending)} candidates")
        pending, self._pending = self._pending, []
        self._with_own_generator(lambda: self._es.tell(pending, [float(v) for v in losses]))


def make_optimizer(config: OptimizeConfig, start_unit: np.ndarray) -> GenerationOptimizer:
    if config.algorithm == "pso":
        return NevergradPso(config, start_unit)
    return CmaEs(config, start_unit)
