"""The optimization loop: ask a generation, evaluate every candidate on every terrain on Dask, score each
candidate by its worst terrain, tell, checkpoint.

Resuming replays the history instead of unpickling an optimizer: a fresh optimizer with the same seed is
asked for each completed generation, the candidates are checked against the recorded ones (bit for bit) and
the recorded losses are told. The optimizers are deterministic functions of seed and losses, so the state
after the replay is the state at the interruption, and the run continues as if it had never stopped. Replay
costs milliseconds per generation, needs no pickle of library internals (which break across nevergrad/cma
versions) and detects a changed config or library: the replayed candidates would differ, and the run stops.
"""

from __future__ import annotations

import inspect
import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .algorithms import make_optimizer
from .config import SIMULATION_EVALUATOR, OptimizeConfig, OptimizeConfigError
from .dask_pool import DEFAULT_DASHBOARD, EvaluationPool, dask_client
from .evaluation import SUMMARY_KEYS, EvaluationOutcome, EvaluationRequest, load_evaluator
from .fitness import FAILED, Fitness, best_index, score, stage_fitness, stage_names, to_loss, worst
from .run_folder import BEST, PLOT, RunFolder

SYNTHETIC_MODULE = "reflexwalk.optimize.synthetic"  # the stand-in evaluator of the tests: it walks no FMU

log = logging.getLogger("reflexwalk.optimize")


@dataclass(frozen=True)
class GenerationReport:
    """Progress after one generation (what the CLI prints)."""

    generation: int  # 1-based, completed
    generations: int
    best: Fitness
    generation_best: Fitness
    evaluations_per_s: float
    failed: int  # failed evaluations (candidate x terrain) in this generation

    def line(self) -> str:
        def show(f: Fitness) -> str:
            return f"stage {f.stage} ({f.stage_name}) value {f.value:.6g}"

        return (f"generation {self.generation}/{self.generations}: best {show(self.best)}; "
                f"this generation {show(self.generation_best)}; {self.evaluations_per_s:.2f} evaluations/s"
                + (f"; {self.failed} failed" if self.failed else ""))


@dataclass(frozen=True)
class OptimizeResult:
    best: Fitness
    best_parameters: dict[str, float]
    generations_done: int
    out_dir: Path


def terrain_seeds(config: OptimizeConfig, generation: int) -> list[int]:
    """Seeds of the random terrains for a (0-based) generation; the same set for all generations unless
    `new_terrains_each_generation`."""
    entropy = [config.seed, 0x7E44A1, generation] if config.new_terrains_each_generation else [config.seed, 0x7E44A1]
    return [int(s) & 0x7FFFFFFF for s in np.random.SeedSequence(entropy).generate_state(config.terrains)]


def load_start(config: OptimizeConfig) -> tuple[dict[str, Any], np.ndarray]:
    """The starting parameter file (the base of every candidate) and the start point in [0, 1]^n."""
    from reflexwalk.params import load_params

    base = load_params(config.start) if config.start is not None else {}
    unit = []
    for parameter in config.parameters:
        if parameter.name not in base:
            raise OptimizeConfigError(
                f"{config.start}: does not set the open parameter {parameter.name!r} (needed as starting point)")
        u = parameter.to_unit(float(base[parameter.name]))
        if not 0.0 <= u <= 1.0:
            log.warning("start value %s = %g lies outside its range [%g, %g]; starting from the nearest bound",
                        parameter.name, base[parameter.name], parameter.lower, parameter.upper)
        unit.append(min(max(u, 0.0), 1.0))
    return base, np.array(unit, dtype=float)


def check_evaluator(config: OptimizeConfig) -> None:
    """The evaluator imports here and accepts the CONFIG's options (else every evaluation would fail)."""
    function_path, options = config.evaluator.function, config.evaluator.options
    try:
        function = load_evaluator(function_path)
    except (ImportError, AttributeError) as exc:
        raise OptimizeConfigError(f"{config.source}: key 'evaluator.function' = {function_path!r}; cannot "
                                  f"import it ({type(exc).__name__}: {exc})") from None
    try:
        inspect.signature(function).bind(None, **options)
    except TypeError as exc:
        raise OptimizeConfigError(f"{config.source}: key 'evaluator.options' = {options!r}; {function_path} "
                                  f"does not take them ({exc})") from None


def candidate_overrides(config: OptimizeConfig, base: dict[str, Any], unit_point: np.ndarray) -> dict[str, Any]:
    overrides = dict(base)
    for parameter, u in zip(config.parameters, unit_point, strict=True):
        overrides[parameter.name] = parameter.from_unit(float(u))
    return overrides


def _terrain_record(seed: int, outcome: EvaluationOutcome, fitness: Fitness) -> dict[str, Any]:
    return {"seed": seed, "stage": fitness.stage, "value": fitness.value, "wall_time_s": outcome.wall_time_s,
            "worker": outcome.worker, "error": outcome.error,
            "summary": {k: outcome.summary[k] for k in SUMMARY_KEYS if k in outcome.summary}}


def _terrain_fitness(outcome: EvaluationOutcome, config: OptimizeConfig) -> tuple[Fitness, EvaluationOutcome]:
    if outcome.error is None:
        try:
            return stage_fitness(outcome.summary, config.fitness), outcome
        except (KeyError, TypeError, ValueError) as exc:
            outcome.error = f"malformed summary from the evaluator ({type(exc).__name__}: {exc})"
    return FAILED, outcome


class Optimization:
    """One run in one folder; `run()` does (or resumes) it."""

    def __init__(self, config: OptimizeConfig, out_dir: Path) -> None:
        self.config = config
        self.folder = RunFolder(Path(out_dir).resolve())  # workers elsewhere need absolute paths
        check_evaluator(config)
        self.base, self.start_unit = load_start(config)
        self.optimizer = make_optimizer(config, self.start_unit)
        self.generations_done = 0
        self.best: Fitness | None = None
        self.best_record: dict[str, Any] | None = None
        self.scores: list[float] = []
        self.fmu_path: Path | None = None
        self.fmu_sha256: str | None = None

    # -- bookkeeping -------------------------------------------------------------------------------------

    def _note(self, records: list[dict[str, Any]]) -> None:
        names = stage_names(self.config.fitness)
        fitnesses = [Fitness.of_record(r, names) for r in records]
        self.scores.extend(score(f, self.config.fitness) for f in fitnesses)
        i = best_index(fitnesses)
        if self.best is None or fitnesses[i].key() > self.best.key():
            self.best, self.best_record = fitnesses[i], records[i]
            self._write_best()

    def _write_best(self) -> None:
        from reflexwalk.params import write_params

        record = self.best_record
        assert record is not None and self.best is not None
        overrides = candidate_overrides(self.config, self.base, np.array(record["unit_point"]))
        header = (f"Best candidate of `reflexwalk optimize {self.config.source}` (seed {self.config.seed}, "
                  f"{self.config.algorithm})\ngeneration {record['generation']}, candidate {record['index']}: "
                  f"stage {self.best.stage} ({self.best.stage_name}), value {self.best.value:.6g} "
                  f"(worst of terrains {record['terrain_seeds']})")
        write_params(self.folder.path / BEST, overrides, header=header)

    def _checkpoint(self, elapsed_s: float) -> None:
        self.folder.write_checkpoint({
            "config_digest": self.config.digest(), "config": str(self.config.source),
            "generations_done": self.generations_done, "population": self.config.population,
            "records": self.generations_done * self.config.population, "elapsed_s": elapsed_s,
            "fmu_sha256": self.fmu_sha256,
            "best": None if self.best is None or self.best_record is None else {
                "stage": self.best.stage, "value": self.best.value,
                "generation": self.best_record["generation"], "index": self.best_record["index"]}})

    def _resume(self) -> float:
        checkpoint = self.folder.read_checkpoint()
        if checkpoint.get("config_digest") != self.config.digest():
            raise OptimizeConfigError(
                f"{self.folder.checkpoint_path}: was written for a different configuration than "
                f"{self.config.source} (only 'generations' and 'timeout_s' may change on resume)")
        recorded = checkpoint.get("fmu_sha256")
        # a run of another evaluator made before those froze an FMU has none on record: it goes on with this copy
        old_run = recorded is None and self.config.evaluator.function != SIMULATION_EVALUATOR
        if recorded != self.fmu_sha256 and not old_run:
            raise OptimizeConfigError(
                f"{self.folder.path}: the frozen controller FMU is not the one the run started with")
        done = int(checkpoint["generations_done"])
        records = self.folder.read_history(done * self.config.population)
        for generation in range(done):
            asked = self.optimizer.ask()
            chunk = records[generation * self.config.population:(generation + 1) * self.config.population]
            recorded = np.array([r["unit_point"] for r in chunk], dtype=float)
            if asked.shape != recorded.shape or not np.array_equal(asked, recorded):
                raise OptimizeConfigError(
                    f"{self.folder.path}: replaying the history diverges at generation {generation + 1}; the "
                    "optimizer library or the configuration changed since the run started")
            self.optimizer.tell(asked, [r["loss"] for r in chunk])
            self.generations_done = generation + 1
            self._note(chunk)
        return float(checkpoint.get("elapsed_s", 0.0))

    # -- one generation ----------------------------------------------------------------------------------

    def _generation(self, pool: EvaluationPool) -> GenerationReport:
        config = self.config
        generation = self.generations_done
        points = self.optimizer.ask()
        seeds = terrain_seeds(config, generation)
        requests = [EvaluationRequest(overrides=candidate_overrides(config, self.base, point),
                                      unit_point=tuple(float(u) for u in point), terrain_seed=seed,
                                      duration_s=config.duration_s, scenario=config.scenario,
                                      fmu_path=self.fmu_path)
                    for point in points for seed in seeds]
        started = time.perf_counter()
        outcomes = pool.map(config.evaluator.function, config.evaluator.options, requests)
        elapsed = time.perf_counter() - started

        records, losses, failed = [], [], 0
        for index, point in enumerate(points):
            terrain_results = [_terrain_fitness(o, config)
                               for o in outcomes[index * len(seeds):(index + 1) * len(seeds)]]
            for seed, (_, outcome) in zip(seeds, terrain_results, strict=True):
                if outcome.error is not None:
                    failed += 1
                    log.warning("generation %d candidate %d terrain %d: failed evaluation: %s",
                                generation + 1, index, seed, outcome.error)
            fitness = worst(f for f, _ in terrain_results)
            loss = to_loss(fitness, config.fitness)
            losses.append(loss)
            records.append({
                "generation": generation + 1, "index": index, "stage": fitness.stage, "value": fitness.value,
                "loss": loss, "unit_point": [float(u) for u in point],
                "parameters": {p.name: p.from_unit(float(u)) for p, u in zip(config.parameters, point, strict=True)},
                "terrain_seeds": seeds,
                "wall_time_s": sum(o.wall_time_s for _, o in terrain_results if math.isfinite(o.wall_time_s)),
                "terrains": [_terrain_record(seed, o, f) for seed, (f, o) in zip(seeds, terrain_results, strict=True)],
            })
        self.optimizer.tell(points, losses)
        self.folder.append_generation(records)
        self.generations_done += 1
        self._note(records)
        assert self.best is not None
        generation_fitnesses = [Fitness(r["stage"], r["value"], stage_names(config.fitness)) for r in records]
        generation_best = generation_fitnesses[best_index(generation_fitnesses)]
        return GenerationReport(self.generations_done, config.generations, self.best, generation_best,
                                len(requests) / elapsed if elapsed > 0 else math.inf, failed)

    def run(self, client: Any, resume: bool = False,
            on_generation: Callable[[GenerationReport], None] | None = None) -> OptimizeResult:
        if resume and not self.folder.checkpoint_path.exists() and self.folder.path.is_dir():
            # interrupted before its first checkpoint: nothing to continue, so the run starts cleanly; history
            # lines without a checkpoint belong to a generation that was never saved (issue 28)
            log.info("%s: no generation was saved yet; starting from the beginning", self.folder.path)
            self.folder.read_history(0)
            resume = False
        elif resume:
            self.folder.read_checkpoint()  # a missing or unreadable checkpoint is reported before anything else
        else:
            self.folder.create()
        self._freeze_fmu()
        if resume:
            elapsed_before = self._resume()
            log.info("resuming %s after %d of %d generations", self.folder.path, self.generations_done,
                     self.config.generations)
        else:
            elapsed_before = 0.0
            self._checkpoint(0.0)  # from here on, an interrupt at any moment leaves a run that --resume continues
        pool = EvaluationPool(client, self.config.timeout_s)
        started = time.perf_counter()
        try:
            while self.generations_done < self.config.generations:
                report = self._generation(pool)
                self._checkpoint(elapsed_before + time.perf_counter() - started)
                if on_generation is not None:
                    on_generation(report)
        finally:
            self.write_plot()
        assert self.best is not None and self.best_record is not None
        return OptimizeResult(self.best, candidate_overrides(self.config, self.base,
                                                             np.array(self.best_record["unit_point"])),
                              self.generations_done, self.folder.path)

    def _freeze_fmu(self) -> None:
        """Every evaluator that walks the controller walks one fixed copy of the FMU in the run folder (see
        simulation_evaluator.py): the project's FMU is rebuilt whenever its C sources change, and an evaluator
        that walked it would mix two controllers in one run, or fail while a build is broken (a run of
        studies/cpg_speed_direct lost 13 generations so). Only the synthetic stand-in walks nothing."""
        if self.config.evaluator.function.startswith(SYNTHETIC_MODULE + ":"):
            return
        from .simulation_evaluator import check_open_parameters, freeze_fmu

        self.fmu_path, self.fmu_sha256 = freeze_fmu(self.folder.path)
        if self.config.evaluator.function == SIMULATION_EVALUATOR:  # the others take design variables too
            check_open_parameters(self.fmu_path, self.config.parameters, self.config.source)
            self._check_start_and_scenario()

    def _check_start_and_scenario(self) -> None:
        """The CONFIG's scenario and start values, checked once here: on the workers a mistake in them failed
        every evaluation, and the start's values were blamed on the scenario as overrides (issue 28)."""
        from reflexwalk.fmu_interface import read_interface
        from reflexwalk.params import check_params
        from reflexwalk.scenario import load_scenario

        assert self.fmu_path is not None
        interface = read_interface(self.fmu_path)
        if self.config.scenario is not None:
            scenario = load_scenario(self.config.scenario)  # its errors name the scenario file or its parameter file
            check_params(scenario.params, interface, f"{scenario.params_file} (via {scenario.source})")
        open_names = {p.name for p in self.config.parameters}  # each candidate sets these within their ranges
        fixed = {name: value for name, value in self.base.items() if name not in open_names}
        check_params(fixed, interface, f"{self.config.start} (the start of {self.config.source})")

    def write_plot(self) -> None:
        if not self.scores:
            return
        from .figures.convergence_plot import plot_convergence, plot_title

        plot_convergence(self.folder.path / PLOT, self.scores, self.config.population,
                         plot_title(self.config, self.generations_done), stage_names(self.config.fitness))


def optimize(config: OptimizeConfig, out_dir: Path, *, client: Any = None, scheduler: str | None = None,
             n_workers: int | None = None, resume: bool = False,
             on_generation: Callable[[GenerationReport], None] | None = None,
             dashboard_address: str = DEFAULT_DASHBOARD) -> OptimizeResult:
    """Run (or with `resume`, continue) an optimization into `out_dir`.

    Evaluations go to `client` if given, else to the cluster at `scheduler`, else to an embedded
    LocalCluster with `n_workers` processes (default: one per core) and its dashboard at `dashboard_address`.
    """
    optimization = Optimization(config, Path(out_dir))
    if client is not None:
        return optimization.run(client, resume, on_generation)
    with dask_client(scheduler, n_workers, config.worker_death_retries, dashboard_address) as own_client:
        return optimization.run(own_client, resume, on_generation)
