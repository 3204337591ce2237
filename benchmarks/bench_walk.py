"""Benchmark of the co-simulation: microseconds per 1 ms exchange step, split into mechanics, FMU and master
overhead, and the real-time factor of 10 s of walking (issue 4 target: at least 10x real time).

    .venv/bin/python benchmarks/bench_walk.py [--repeats 5] [--duration 10] [--record] [--fmu PATH]

Prints the median over the repeats (and the min/max spread) of every figure. The machine is shared, so compare
two versions with benchmarks/bench_walk_compare.py (interleaved runs, bitwise trace check, instruction counts).
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
from pathlib import Path

from reflexwalk.scenario import load_scenario
from reflexwalk.simulation import default_fmu_path, simulate

REPO = Path(__file__).resolve().parents[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--duration", type=float, default=10.0)
    parser.add_argument("--record", action="store_true", help="also record the full trace (as `run` does)")
    parser.add_argument("--scenario", default=str(REPO / "scenarios" / "walk_flat.toml"))
    parser.add_argument("--fmu", default=None, help="controller FMU to use (default: the project's build)")
    args = parser.parse_args()

    fmu = Path(args.fmu) if args.fmu else default_fmu_path()
    scenario = dataclasses.replace(load_scenario(Path(args.scenario)), duration_s=args.duration)
    rows = []
    for _ in range(args.repeats):
        result = simulate(scenario, fmu_path=fmu, record=args.record)
        split = result.timing.per_step_us()
        split["realtime_factor"] = result.summary["realtime_factor"]
        split["simulated_s"] = result.summary["duration_s"]
        rows.append(split)
    print(f"scenario {scenario.name}, {args.duration:g} s, record={args.record}, {args.repeats} repeats "
          f"(simulated {rows[0]['simulated_s']:.3f} s, fell: {result.summary['fell']})")
    print(f"{'figure':<22}{'median':>10}{'min':>10}{'max':>10}")
    for key, unit in (("total", "us/step"), ("mechanics", "us/step"), ("fmu", "us/step"), ("master", "us/step"),
                      ("realtime_factor", "x")):
        values = [r[key] for r in rows]
        print(f"{key + ' (' + unit + ')':<22}{statistics.median(values):>10.2f}{min(values):>10.2f}"
              f"{max(values):>10.2f}")


if __name__ == "__main__":
    main()
