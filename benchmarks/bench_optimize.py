"""Throughput of the optimizer's Dask evaluation pool: evaluations per minute with 1 and 2 workers and the
parallel efficiency E = rate(2) / (2 rate(1)).

    .venv/bin/python benchmarks/bench_optimize.py                  # synthetic, ~1.5 s of CPU per evaluation
    .venv/bin/python benchmarks/bench_optimize.py --real           # also the walking simulation, if built

The synthetic evaluation is a fixed amount of CPU work (calibrated once, before the clusters start), so CPU
contention shows up as it would with the simulation. Every configuration is timed `--repeats` times on the
same cluster and the median is reported (the machine is shared; single timings are noisy). Each timed batch
holds `--per-worker` evaluations per worker, which is what one generation gives a worker in a real run.
The same work in a plain process pool (no Dask) is timed as well: it is what the machine itself can give,
and "workers busy" (evaluation time / (workers x wall time)) separates Dask's overhead from CPU contention.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


@dataclass
class Measurement:
    evaluator: str
    workers: int
    evaluations: int
    wall_s: list[float]  # one per repeat: the whole batch
    busy_s: list[float]  # one per repeat: summed wall time of the evaluations inside the workers
    client_cpu_s: list[float]  # one per repeat: CPU time of this process (client, and scheduler if embedded)

    @property
    def dispatch_efficiency(self) -> float:
        """Share of worker time spent evaluating (1 = no scheduling overhead or idle workers)."""
        return statistics.median(b / (self.workers * w) for b, w in zip(self.busy_s, self.wall_s, strict=True))

    @property
    def median_s(self) -> float:
        return statistics.median(self.wall_s)

    @property
    def per_minute(self) -> float:
        return 60.0 * self.evaluations / self.median_s


def calibrate(target_s: float) -> int:
    """Iterations of the synthetic work that take `target_s` on one idle core. The fastest of 3 probes is the
    least disturbed by other jobs (a calibration, not a measurement, so not the median)."""
    from reflexwalk.optimize.synthetic import burn_cpu

    probe = 100_000
    times = []
    for _ in range(3):
        started = time.perf_counter()
        burn_cpu(probe)
        times.append(time.perf_counter() - started)
    return max(1, round(probe * target_s / min(times)))


def synthetic_requests(n: int):
    from reflexwalk.optimize.evaluation import EvaluationRequest

    return [EvaluationRequest(overrides={}, unit_point=(0.5, 0.5, 0.5), terrain_seed=i, duration_s=20.0,
                              scenario=None) for i in range(n)]


def real_requests(n: int, duration_s: float, fmu_path: Path):
    from reflexwalk.optimize.config import load_config
    from reflexwalk.optimize.evaluation import EvaluationRequest
    from reflexwalk.optimize.run import load_start, terrain_seeds

    config = load_config(REPO / "studies/optimize/paper_fbl.toml")
    base, start = load_start(config)
    seeds = (terrain_seeds(config, 0) * n)[:n]
    return [EvaluationRequest(overrides=dict(base), unit_point=tuple(start), terrain_seed=s,
                              duration_s=duration_s, scenario=config.scenario, fmu_path=fmu_path) for s in seeds]


def real_unavailable(duration_s: float, fmu_path: Path) -> str | None:
    """Why the walking simulation cannot be timed here (None if it can): one evaluation in this process."""
    from reflexwalk.optimize.evaluation import run_evaluation

    try:
        request = real_requests(1, duration_s, fmu_path)[0]
    except Exception as exc:  # noqa: BLE001 - any reason is reported, the synthetic case still runs
        return f"{type(exc).__name__}: {exc}"
    outcome = run_evaluation("reflexwalk.optimize.simulation_evaluator:evaluate", {}, request)
    return outcome.error


def measure(label: str, function: str, options: dict, make_requests, workers: int, per_worker: int,
            repeats: int) -> Measurement:
    from reflexwalk.optimize.dask_pool import EvaluationPool, dask_client

    n = workers * per_worker
    with dask_client(n_workers=workers) as client:
        pool = EvaluationPool(client, timeout_s=3600.0)
        pool.map(function, options, make_requests(workers))  # warm-up: imports on every worker
        walls, busy, cpu = [], [], []
        for _ in range(repeats):
            started, cpu_started = time.perf_counter(), time.process_time()
            outcomes = pool.map(function, options, make_requests(n))
            walls.append(time.perf_counter() - started)
            cpu.append(time.process_time() - cpu_started)
            busy.append(sum(o.wall_time_s for o in outcomes))
            errors = [o.error for o in outcomes if o.error]
            if errors:
                raise RuntimeError(f"{label}: {len(errors)} evaluations failed, first: {errors[0]}")
    return Measurement(label, workers, n, walls, busy, cpu)


def _burn(iterations: int) -> float:
    from reflexwalk.optimize.synthetic import burn_cpu

    started = time.perf_counter()
    burn_cpu(iterations)
    return time.perf_counter() - started


def measure_plain_processes(iterations: int, workers: int, per_worker: int, repeats: int) -> Measurement:
    """The same work in a plain process pool, without Dask: what the machine itself gives."""
    import multiprocessing

    n = workers * per_worker
    with multiprocessing.get_context("spawn").Pool(workers) as pool:
        pool.map(_burn, [1] * workers)
        walls, busy, cpu = [], [], []
        for _ in range(repeats):
            started, cpu_started = time.perf_counter(), time.process_time()
            times = pool.map(_burn, [iterations] * n, chunksize=1)
            walls.append(time.perf_counter() - started)
            cpu.append(time.process_time() - cpu_started)
            busy.append(sum(times))
    return Measurement("processes", workers, n, walls, busy, cpu)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=1.5, help="synthetic evaluation length on one core")
    parser.add_argument("--per-worker", type=int, default=4, help="evaluations per worker in one timed batch")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--real", action="store_true", help="also time the walking simulation")
    parser.add_argument("--real-duration", type=float, default=5.0, help="simulated seconds per real evaluation")
    parser.add_argument("--json", type=Path, help="also write the results to this file")
    args = parser.parse_args(argv)

    print(f"load average before: {', '.join(f'{x:.2f}' for x in os.getloadavg())} on {os.cpu_count()} cores")
    iterations = calibrate(args.seconds)
    cases = [("synthetic", "reflexwalk.optimize.synthetic:evaluate", {"work_iterations": iterations},
              synthetic_requests)]
    scratch = Path(tempfile.mkdtemp(prefix="bench-optimize-"))
    if args.real:
        try:
            from reflexwalk.optimize.simulation_evaluator import freeze_fmu

            fmu_path, _ = freeze_fmu(scratch)  # as in a run: one frozen copy for all workers
            reason = real_unavailable(args.real_duration, fmu_path)
        except Exception as exc:  # noqa: BLE001 - e.g. the FMU does not build right now
            reason = f"{type(exc).__name__}: {exc}".splitlines()[0]
        if reason is None:
            cases.append(("simulation", "reflexwalk.optimize.simulation_evaluator:evaluate", {},
                          lambda n: real_requests(n, args.real_duration, fmu_path)))
        else:
            print(f"simulation: skipped ({reason[:300]})")

    results = []
    pairs = {"no Dask": [measure_plain_processes(iterations, w, args.per_worker, args.repeats) for w in (1, 2)]}
    for label, function, options, make_requests in cases:
        pairs[label] = [measure(label, function, options, make_requests, w, args.per_worker, args.repeats)
                        for w in (1, 2)]
    for label, pair in pairs.items():
        efficiency = pair[1].per_minute / (2 * pair[0].per_minute)
        for m in pair:
            print(f"{label:10s} {m.workers} worker(s): {m.per_minute:7.1f} evaluations/min "
                  f"({m.evaluations} evaluations, median {m.median_s:.2f} s of {len(m.wall_s)}: "
                  f"{', '.join(f'{w:.2f}' for w in m.wall_s)}; workers busy {100 * m.dispatch_efficiency:.0f} %; "
                  f"client CPU {statistics.median(m.client_cpu_s):.2f} s)")
        print(f"{label:10s} parallel efficiency 2 vs 1 worker: {100 * efficiency:.1f} %")
        results.append({"evaluator": label, "efficiency": efficiency,
                        "per_minute": {m.workers: m.per_minute for m in pair},
                        "wall_s": {m.workers: m.wall_s for m in pair},
                        "busy_s": {m.workers: m.busy_s for m in pair},
                        "client_cpu_s": {m.workers: m.client_cpu_s for m in pair},
                        "evaluations": {m.workers: m.evaluations for m in pair}})
    shutil.rmtree(scratch, ignore_errors=True)
    if args.json:
        args.json.write_text(json.dumps({"synthetic_iterations": iterations, "seconds": args.seconds,
                                         "results": results}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
