"""Is a faster but not bitwise-identical mechanics option the same gait? The checks of issue #16.

Runs a scenario twice, with the default `MechanicsConfig` and with the given options, and compares the two
walks at cycle level (steady strides, docs/compare.md):

- steady speed and stride length (from `reflexwalk.compare.gait.analyse_walk`): within 1 %;
- cycle-mean joint angles (6 joints and the trunk, 101 points per cycle, touchdown to touchdown, on the
  cycles of the channel's side after the steady-window start): RMSE between the two means within 0.5 deg;
- cost of transport: within 2 %;

and prints the Newton iterations and Jacobians per step of both runs (machine-independent cost figures).

    .venv/bin/python benchmarks/gait_equivalence.py --mechanics-option newton_relative_tolerance=1e-5 \\
        [--scenario scenarios/walk_flat.toml] [--duration 20]

Exit 0 if every check passes, 1 otherwise.
"""

from __future__ import annotations

import argparse
import ast
import dataclasses
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np

from reflexwalk import simulation
from reflexwalk.compare.gait import analyse_walk
from reflexwalk.gait.cycles import CycleView
from reflexwalk.runs.trace_io import Trace
from reflexwalk.scenario import load_scenario

REPO = Path(__file__).resolve().parents[1]
JOINT_CHANNELS = [f"{s}.{j}.angle" for s in ("left", "right") for j in ("hip", "knee", "ankle")] + ["trunk.pitch"]
LIMITS = {"speed": 0.01, "stride_length": 0.01, "cot": 0.02}  # relative
ANGLE_RMSE_DEG = 0.5


def run(scenario: Any, options: dict[str, Any]) -> tuple[Trace, tuple[float, float]]:
    """Simulate with MechanicsConfig options; the trace and (Newton iterations, Jacobians) per step."""
    made: list[Any] = []
    original = simulation.Mechanics

    class Configured(original):  # type: ignore[misc, valid-type]
        def __init__(self, cfg: Any) -> None:
            super().__init__(dataclasses.replace(cfg, **options))
            made.append(self)

    simulation.Mechanics = Configured
    try:
        result = simulation.simulate(scenario)
    finally:
        simulation.Mechanics = original
    if result.trace is None or result.fell:
        raise SystemExit(f"run with {options or 'the defaults'} did not walk: {result.stop_reason}")
    iterations, jacobians = made[-1].solver_counts()
    steps = max(1, result.timing.n_steps)
    return result.trace, (iterations / steps, jacobians / steps)


def cycle_mean(trace: Trace, channel: str) -> np.ndarray:
    side = "right" if channel.startswith("right.") else "left"
    view = CycleView.of(trace, side)
    return view.normalised(trace, channel).mean(axis=0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scenario", type=Path, default=REPO / "scenarios" / "walk_flat.toml")
    parser.add_argument("--duration", type=float, default=20.0)
    parser.add_argument("--mechanics-option", action="append", default=[], metavar="NAME=VALUE", required=True)
    args = parser.parse_args()
    options = {}
    for item in args.mechanics_option:
        name, _, text = item.partition("=")
        options[name] = ast.literal_eval(text)
    scenario = dataclasses.replace(load_scenario(args.scenario), duration_s=args.duration)
    base, base_cost = run(scenario, {})
    new, new_cost = run(scenario, options)
    ok = True
    print(f"{args.scenario.name}, {args.duration:g} s: defaults vs {options}")
    print(f"  Newton iterations / step {base_cost[0]:.3f} -> {new_cost[0]:.3f}, Jacobians / step "
          f"{base_cost[1]:.3f} -> {new_cost[1]:.3f}")
    mb, mn = analyse_walk(base).metrics, analyse_walk(new).metrics
    for key, limit in LIMITS.items():
        rel = (mn[key] - mb[key]) / mb[key]
        passed = abs(rel) <= limit
        ok &= passed
        print(f"  {key:<14} {mb[key]:.5g} -> {mn[key]:.5g}  {100 * rel:+.3f} %  (limit {100 * limit:g} %) "
              f"{'ok' if passed else 'FAIL'}")
    for channel in JOINT_CHANNELS:
        rmse = math.degrees(float(np.sqrt(np.mean((cycle_mean(new, channel) - cycle_mean(base, channel)) ** 2))))
        passed = rmse <= ANGLE_RMSE_DEG
        ok &= passed
        print(f"  cycle-mean {channel:<18} RMSE {rmse:.3f} deg (limit {ANGLE_RMSE_DEG}) {'ok' if passed else 'FAIL'}")
    print("same gait" if ok else "NOT the same gait by these checks")
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
