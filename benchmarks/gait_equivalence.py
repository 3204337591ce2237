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
    .venv/bin/python benchmarks/gait_equivalence.py --base-exudyn checked --base-option \\
        newton_relative_tolerance=1e-6 --exudyn fast --mechanics-option newton_relative_tolerance=1e-5

`--exudyn` / `--base-exudyn` choose exudyn's compiled module of each side (`checked`: exudynCPP, `fast`:
exudynCPPfast, the build without range checks; `default`: what reflexwalk.mechanics chooses). The module is
chosen when exudyn is first imported, so each side runs in a process of its own.

Exit 0 if every check passes, 1 otherwise.
"""

from __future__ import annotations

import argparse
import ast
import dataclasses
import json
import math
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

EXUDYN_MODULES = ("default", "checked", "fast")

REPO = Path(__file__).resolve().parents[1]
JOINT_CHANNELS = [f"{s}.{j}.angle" for s in ("left", "right") for j in ("hip", "knee", "ankle")] + ["trunk.pitch"]
LIMITS = {"speed": 0.01, "stride_length": 0.01, "cot": 0.02}  # relative
ANGLE_RMSE_DEG = 0.5


def run(scenario: Any, options: dict[str, Any]) -> tuple[Any, tuple[float, float]]:
    """Simulate with MechanicsConfig options in this process; the trace and (Newton iterations, Jacobians) per
    step."""
    from reflexwalk import simulation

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


def run_in_child(scenario_path: Path, duration: float, options: dict[str, Any],
                 module: str) -> tuple[Any, tuple[float, float], str]:
    """`run` in a fresh process with exudyn's `module`; the trace, the costs and the module that loaded."""
    from reflexwalk.runs.trace_io import Trace

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "trace.npz"
        done = subprocess.run([sys.executable, __file__, "--worker", str(out), "--scenario", str(scenario_path),
                               "--duration", str(duration), "--options", json.dumps(options), "--exudyn", module],
                              capture_output=True, text=True, check=False)
        if done.returncode != 0:
            raise SystemExit(done.stderr.strip() or done.stdout.strip())
        info = json.loads(done.stdout.strip().splitlines()[-1])
        data = np.load(out)
        trace = Trace(time=data["time"], names=[str(n) for n in data["names"]], values=data["values"])
    return trace, tuple(info["cost"]), info["module"]


def _worker(args: argparse.Namespace) -> None:
    if args.exudyn != "default":
        sys.exudynFast = args.exudyn == "fast"
    import exudyn

    from reflexwalk.scenario import RecordConfig, load_scenario

    # every channel at 1 kHz whatever the scenario records (the cost of transport needs the metabolic energy)
    scenario = dataclasses.replace(load_scenario(args.scenario), duration_s=args.duration, record=RecordConfig())
    trace, cost = run(scenario, json.loads(args.options))
    np.savez(args.worker, time=trace.time, values=trace.values, names=np.array(trace.names))
    print(json.dumps({"cost": cost, "module": exudyn._compiledModuleName}))


def _options(items: list[str]) -> dict[str, Any]:
    options = {}
    for item in items:
        name, _, text = item.partition("=")
        options[name] = ast.literal_eval(text)
    return options


def cycle_mean(trace: Any, channel: str) -> np.ndarray:
    from reflexwalk.gait.cycles import CycleView

    side = "right" if channel.startswith("right.") else "left"
    view = CycleView.of(trace, side)
    return view.normalised(trace, channel).mean(axis=0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scenario", type=Path, default=REPO / "scenarios" / "walk_flat.toml")
    parser.add_argument("--duration", type=float, default=20.0)
    parser.add_argument("--mechanics-option", action="append", default=[], metavar="NAME=VALUE",
                        help="MechanicsConfig field of the candidate side (repeatable)")
    parser.add_argument("--base-option", action="append", default=[], metavar="NAME=VALUE",
                        help="MechanicsConfig field of the base side (repeatable; default: the defaults)")
    parser.add_argument("--exudyn", choices=EXUDYN_MODULES, default="default", help="the candidate's module")
    parser.add_argument("--base-exudyn", choices=EXUDYN_MODULES, default="default", help="the base's module")
    parser.add_argument("--worker", help=argparse.SUPPRESS)
    parser.add_argument("--options", default="{}", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        _worker(args)
        return
    from reflexwalk.compare.gait import analyse_walk

    options, base_options = _options(args.mechanics_option), _options(args.base_option)
    base, base_cost, base_module = run_in_child(args.scenario, args.duration, base_options, args.base_exudyn)
    new, new_cost, new_module = run_in_child(args.scenario, args.duration, options, args.exudyn)
    ok = True
    print(f"{args.scenario.name}, {args.duration:g} s: {base_module} {base_options or 'defaults'} vs "
          f"{new_module} {options or 'defaults'}")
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
