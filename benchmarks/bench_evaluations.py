"""Optimizer throughput in evaluations per core-hour: the candidates of `studies/optimize/quick_fbl.toml` evaluated
by one long-lived worker process, as a Dask worker evaluates them, for two checkouts side by side.

Each round runs one worker process per checkout (old, new, old, new, ...). A worker evaluates the same
`--evaluations` candidates (the CONFIG's start point with seeded perturbations of its open parameters, on the
CONFIG's scenario and terrain seeds, for its duration) through that checkout's own evaluator
(`reflexwalk.optimize.simulation_evaluator.evaluate`), and reports the process CPU time per evaluation after the
first one (which pays the imports). Evaluations per core-hour = 3600 / that time. The median over rounds and the
median ratio of adjacent pairs are printed, with the load average.

    git worktree add /tmp/rw_old 0b3f501
    .venv/bin/python benchmarks/bench_evaluations.py --compare-to /tmp/rw_old [--rounds 3] [--evaluations 6]

Both versions use the FMU given by `--fmu` (default: this checkout's), so only the master and the mechanics
differ. CPU time on a loaded machine is inflated for both sides alike; the ratio is the figure to quote.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
import tomllib
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_walk_compare import _TreeFinder, _uptime  # noqa: E402  (the same per-checkout import)


def _worker(args: argparse.Namespace) -> None:
    sys.meta_path.insert(0, _TreeFinder(Path(args.worker).resolve()))
    import numpy as np

    from reflexwalk.optimize.evaluation import EvaluationRequest
    from reflexwalk.optimize.simulation_evaluator import evaluate
    from reflexwalk.params import load_params

    config = tomllib.loads(Path(args.config).read_text())
    start = load_params(REPO / config["start"])
    rng = np.random.default_rng(1)
    requests = []
    for k in range(args.evaluations + 1):
        overrides = dict(start)
        for name, (low, high) in config["parameters"].items():
            base = float(start.get(name, 0.5 * (low + high)))
            overrides[name] = float(np.clip(base + 0.02 * (high - low) * rng.normal(), low, high))
        requests.append(EvaluationRequest(overrides=overrides, unit_point=(), terrain_seed=k % config["terrains"],
                                          duration_s=float(config["duration_s"]),
                                          scenario=REPO / config["scenario"], fmu_path=Path(args.fmu)))
    evaluate(requests[0])  # imports, first FMU load
    cpu0, wall0 = time.process_time(), time.perf_counter()
    simulated = 0.0
    for request in requests[1:]:
        summary = evaluate(request)
        simulated += float(summary["duration_s"])
    cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
    print(json.dumps({"cpu_per_evaluation_s": cpu / args.evaluations, "wall_per_evaluation_s": wall / args.evaluations,
                      "simulated_s": simulated}))


def _run(tree: Path, args: argparse.Namespace) -> dict:
    cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", str(tree), "--config", str(args.config),
           "--evaluations", str(args.evaluations), "--fmu", str(args.fmu)]
    done = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise SystemExit(f"worker for {tree} failed:\n{done.stderr}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--compare-to", type=Path, help="the other checkout (required)")
    parser.add_argument("--config", type=Path, default=REPO / "studies" / "optimize" / "quick_fbl.toml")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--evaluations", type=int, default=6)
    parser.add_argument("--fmu", type=Path, default=None)
    parser.add_argument("--worker", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.fmu is None:
        sys.meta_path.insert(0, _TreeFinder(REPO))
        from reflexwalk.resources import default_fmu_path

        args.fmu = default_fmu_path()
    if args.worker:
        _worker(args)
        return
    if args.compare_to is None:
        parser.error("--compare-to is required")
    print(f"{args.config.name}: {args.evaluations} evaluations per worker, {args.rounds} rounds, load {_uptime()}")
    results: dict[str, list[dict]] = {"old": [], "new": []}
    for _ in range(args.rounds):
        for side, tree in (("old", args.compare_to), ("new", REPO)):
            results[side].append(_run(tree, args))
    for side in ("old", "new"):
        cpu = statistics.median(r["cpu_per_evaluation_s"] for r in results[side])
        print(f"  {side}: {cpu:.3f} s CPU per evaluation -> {3600 / cpu:.0f} evaluations per core-hour "
              f"(simulated {results[side][0]['simulated_s'] / args.evaluations:.1f} s per evaluation)")
    ratios = [o["cpu_per_evaluation_s"] / n["cpu_per_evaluation_s"] for o, n in zip(results["old"], results["new"],
                                                                                  strict=True)]
    print(f"  throughput new / old: {statistics.median(ratios):.2f} (median of adjacent pairs), load {_uptime()}")


if __name__ == "__main__":
    main()
