"""Side-by-side benchmark of the co-simulation against another checkout of the project, interleaved in one run.

The machine is shared (a background optimisation loads both cores), so absolute times move by a factor of two
from minute to minute. This script therefore runs the two code versions alternately, each run in its own fresh
process (old, new, old, new, ...), all with the same controller FMU file, and prints medians and the ratio
new / old. The Newton iteration and Jacobian counts (`Mechanics.solver_counts()`) do not depend on the load.

    git worktree add /tmp/rw_old HEAD              # the version to compare against
    .venv/bin/python benchmarks/bench_walk_compare.py --compare-to /tmp/rw_old [--repeats 7] [--duration 10]
    .venv/bin/python benchmarks/bench_walk_compare.py --compare-to /tmp/rw_old --check-bits \\
        --scenario scenarios/push.toml --duration 10

`--instructions` counts the machine instructions per exchange step instead (valgrind's cachegrind, the
difference of a run of `--duration` and one of a third of it, so that start-up cancels): a load-independent
figure of the CPU work, about 50 times slower to obtain.

`--check-bits` runs each version once with the full trace recorded and compares every recorded value bit for
bit (for changes that must not change the trajectory); where they differ it prints the largest deviations and
the two gait summaries. `--mechanics-option NAME=VALUE` (repeatable) sets a `MechanicsConfig` field in the
*new* version only (for options whose default keeps the old behaviour).

Each worker process imports `reflexwalk` from the checkout it was given (orchestration/, mechanics/ and
fmu_build/ of that folder, the layout of pyproject.toml), so the two versions never share a module.
"""

from __future__ import annotations

import argparse
import ast
import importlib.abc
import importlib.util
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
_PACKAGES = {"reflexwalk": "orchestration", "reflexwalk.mechanics": "mechanics", "reflexwalk.fmu_build": "fmu_build"}
SUMMARY_KEYS = ("duration_s", "fell", "distance_m", "steady_speed_m_s", "stride_length_m", "stride_time_s",
                "n_strides", "metabolic_energy_j")


class _TreeFinder(importlib.abc.MetaPathFinder):
    """Import the three top-level packages of reflexwalk from one checkout (ahead of the editable install)."""

    def __init__(self, tree: Path) -> None:
        self.tree = tree

    def find_spec(self, fullname: str, path: Any = None, target: Any = None) -> importlib.machinery.ModuleSpec | None:
        folder = _PACKAGES.get(fullname)
        if folder is None:
            return None
        directory = self.tree / folder
        return importlib.util.spec_from_file_location(fullname, directory / "__init__.py",
                                                      submodule_search_locations=[str(directory)])


# ---------------------------------------------------------------------------------------------- worker side
def _worker(args: argparse.Namespace) -> None:
    """One simulation with the code of `args.worker`; prints one JSON line."""
    sys.meta_path.insert(0, _TreeFinder(Path(args.worker).resolve()))
    import dataclasses

    import numpy as np

    from reflexwalk import simulation
    from reflexwalk.scenario import load_scenario

    options = json.loads(args.options)
    instances: list[Any] = []

    class CountingMechanics(simulation.Mechanics):  # keeps the instance for its solver counts
        def __init__(self, cfg: Any) -> None:
            super().__init__(dataclasses.replace(cfg, **options) if options else cfg)
            instances.append(self)

    simulation.Mechanics = CountingMechanics
    base = load_scenario(Path(args.scenario))
    record = args.trace_out is not None or args.record

    def timed(duration: float) -> tuple[Any, float]:
        cpu0 = time.process_time()
        result = simulation.simulate(dataclasses.replace(base, duration_s=duration), fmu_path=Path(args.fmu),
                                     record=record)
        return result, time.process_time() - cpu0

    # CPU time per step: the difference of a run of the full duration and one of a tenth of it, in this process
    # (so that the set-up of a run, about 0.2 s, cancels)
    single = args.trace_out is not None or args.single
    short, cpu_short = (None, 0.0) if single else timed(args.duration / 10.0)
    result, cpu = timed(args.duration)
    mech = instances[-1]
    iterations, jacobians = mech.solver_counts()
    n = max(1, result.timing.n_steps)
    cpu_us = 1e6 * (cpu - cpu_short) / max(1, n - (short.timing.n_steps if short is not None else 0))
    out = {"split_us": result.timing.per_step_us(), "cpu_us": cpu_us, "steps": result.timing.n_steps,
           "iterations": iterations, "jacobians": jacobians, "stop_reason": result.stop_reason,
           "summary": {k: result.summary.get(k) for k in SUMMARY_KEYS}}
    if args.trace_out is not None:
        trace = result.trace
        np.savez(args.trace_out, time=trace.time, values=trace.values, names=np.array(trace.names))
    print(json.dumps(out))


# ---------------------------------------------------------------------------------------------- parent side
def _run(tree: Path, args: argparse.Namespace, fmu: Path, options: dict[str, Any],
         trace_out: Path | None = None, duration: float | None = None, valgrind: bool = False) -> dict[str, Any]:
    cmd = [sys.executable, str(Path(__file__).resolve()), "--worker", str(tree), "--scenario", str(args.scenario),
           "--duration", str(duration or args.duration), "--fmu", str(fmu), "--options", json.dumps(options)]
    if args.record:
        cmd += ["--record"]
    if trace_out is not None:
        cmd += ["--trace-out", str(trace_out)]
    if valgrind:
        cmd += ["--single"]  # one run per process: the instruction count is the difference of two processes
        cmd = ["valgrind", "--tool=cachegrind", "--cache-sim=no", "--cachegrind-out-file=/dev/null", *cmd]
    done = subprocess.run(cmd, capture_output=True, text=True, check=False, env=dict(os.environ))
    if done.returncode != 0:
        raise SystemExit(f"worker for {tree} failed:\n{done.stderr}")
    out = json.loads(done.stdout.strip().splitlines()[-1])
    if valgrind:  # "==pid== I   refs:      1,234,567"
        refs = [line for line in done.stderr.splitlines() if "I   refs:" in line or "I refs:" in line]
        out["instructions"] = int(refs[-1].split(":")[1].replace(",", "").strip())
    return out


def _instructions(args: argparse.Namespace, old: Path, new: Path, fmu: Path, options: dict[str, Any]) -> None:
    short = args.duration / 3.0
    print(f"scenario {args.scenario}, record={args.record}: instructions per exchange step, ({args.duration:g} s "
          f"run - {short:g} s run) / steps, valgrind cachegrind")
    jobs = {}
    with ThreadPoolExecutor(max_workers=4) as pool:  # instruction counts do not depend on the load
        for side, tree, opts in (("old", old, {}), ("new", new, options)):
            jobs[side] = (pool.submit(_run, tree, args, fmu, opts, valgrind=True),
                          pool.submit(_run, tree, args, fmu, opts, duration=short, valgrind=True))
    per_step = {}
    for side, (long_job, short_job) in jobs.items():
        long_run, short_run = long_job.result(), short_job.result()
        steps = long_run["steps"] - short_run["steps"]
        per_step[side] = (long_run["instructions"] - short_run["instructions"]) / steps
        print(f"  {side}: {per_step[side] / 1e3:.1f} k instructions per step ({steps} steps; Newton iterations "
              f"{(long_run['iterations'] - short_run['iterations']) / steps:.3f}, Jacobians "
              f"{(long_run['jacobians'] - short_run['jacobians']) / steps:.3f} per step)")
    print(f"  new / old: {per_step['new'] / per_step['old']:.3f}")


def _parse_options(items: list[str]) -> dict[str, Any]:
    options = {}
    for item in items:
        name, _, text = item.partition("=")
        try:
            options[name] = ast.literal_eval(text)
        except (ValueError, SyntaxError):
            options[name] = text
    return options


def _uptime() -> str:
    try:
        return Path("/proc/loadavg").read_text().split(" ", 3)[:3].__str__()
    except OSError:
        return "?"


def _timing(args: argparse.Namespace, old: Path, new: Path, fmu: Path, options: dict[str, Any]) -> None:
    print(f"scenario {args.scenario}, {args.duration:g} s, record={args.record}, {args.repeats} interleaved runs "
          "per version, "
          f"FMU {fmu}; load average before {_uptime()}")
    runs: dict[str, list[dict[str, Any]]] = {"old": [], "new": []}
    for _ in range(args.repeats):
        runs["old"].append(_run(old, args, fmu, {}))
        runs["new"].append(_run(new, args, fmu, options))
    print(f"load average after {_uptime()}")
    print("cpu: process CPU time per step, (run of the duration - run of a tenth) / steps, both in one process")
    print("pairs: median of new/old over the adjacent (old, new) pairs of runs (the load changes less within one)")
    print(f"{'us per step (median)':<24}{'old':>10}{'new':>10}{'new/old':>10}{'pairs':>8}   old min/max      "
          "new min/max")
    rows = [(key, lambda r, k=key: r["split_us"][k]) for key in ("total", "mechanics", "fmu", "master")]
    rows.append(("cpu", lambda r: r["cpu_us"]))
    for label, get in rows:
        o = [get(r) for r in runs["old"]]
        n = [get(r) for r in runs["new"]]
        mo, mn = statistics.median(o), statistics.median(n)
        pairs = statistics.median(b / a for a, b in zip(o, n, strict=True))
        print(f"{label:<24}{mo:>10.1f}{mn:>10.1f}{mn / mo:>10.3f}{pairs:>8.3f}   {min(o):6.1f}/{max(o):<6.1f}   "
              f"{min(n):6.1f}/{max(n):<6.1f}")
    for side in ("old", "new"):
        r = runs[side][0]
        steps = max(1, r["steps"])
        print(f"{side}: {r['steps']} steps, Newton iterations {r['iterations'] / steps:.4f} / step, Jacobians "
              f"{r['jacobians'] / steps:.4f} / step, real-time factor (median) "
              f"{1e3 / statistics.median(x['split_us']['total'] for x in runs[side]):.2f}, stop: {r['stop_reason']}")


def _check_bits(args: argparse.Namespace, old: Path, new: Path, fmu: Path, options: dict[str, Any]) -> None:
    import numpy as np

    with tempfile.TemporaryDirectory() as tmp:
        results = {}
        traces = {}
        for side, tree, opts in (("old", old, {}), ("new", new, options)):
            path = Path(tmp) / f"{side}.npz"
            results[side] = _run(tree, args, fmu, opts, trace_out=path)
            with np.load(path) as data:
                traces[side] = {k: data[k] for k in ("time", "values", "names")}
    a, b = traces["old"], traces["new"]
    same_names = list(a["names"]) == list(b["names"])
    same = same_names and a["values"].shape == b["values"].shape and a["values"].tobytes() == b["values"].tobytes() \
        and a["time"].tobytes() == b["time"].tobytes()
    print(f"{args.scenario}, {args.duration:g} s: {a['values'].shape[0]} rows x {a['values'].shape[1]} channels; "
          f"traces bitwise identical: {same}")
    for side in ("old", "new"):
        r = results[side]
        print(f"  {side}: iterations {r['iterations']}, Jacobians {r['jacobians']}, stop {r['stop_reason']}, "
              f"summary {r['summary']}")
    if same or not same_names:
        return
    rows = min(a["values"].shape[0], b["values"].shape[0])
    diff = np.abs(a["values"][:rows] - b["values"][:rows])
    first = np.argwhere(diff > 0)
    print(f"  first differing row: t = {a['time'][first[0][0]]:.3f} s" if len(first) else "  lengths differ")
    names = [str(n) for n in a["names"]]
    order = np.argsort(diff.max(axis=0))[::-1][:6]
    print("  largest deviations: " + ", ".join(f"{names[i]} {diff[:, i].max():.3g}" for i in order))
    if all(f"pose.HAT.{c}" in names for c in ("x", "y", "angle")):
        from reflexwalk.mechanics import BodyParameters
        from reflexwalk.mechanics.kinematics import BodyLayout

        dx, dy = BodyLayout.from_parameters(BodyParameters()).distal[0]  # hip on the HAT, local frame

        def hip(values: np.ndarray) -> np.ndarray:
            x, y, ang = (values[:rows, names.index(f"pose.HAT.{c}")] for c in ("x", "y", "angle"))
            return np.stack((x + dx * np.cos(ang) - dy * np.sin(ang), y + dx * np.sin(ang) + dy * np.cos(ang)))

        hip_diff = np.abs(hip(a["values"]) - hip(b["values"])).max(axis=1)
        print(f"  max |difference| hip x {hip_diff[0] * 1e3:.3g} mm, hip y {hip_diff[1] * 1e3:.3g} mm")
    joints = [i for i, n in enumerate(names) if n.endswith(".angle") and n.split(".")[1] in ("hip", "knee", "ankle")]
    if joints:
        print(f"  max |difference| joint angles {np.degrees(diff[:, joints].max()):.3g} deg")
    if "trunk.pitch" in names:
        print(f"  max |difference| trunk pitch {np.degrees(diff[:, names.index('trunk.pitch')].max()):.3g} deg")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--compare-to", type=Path, help="the other checkout (e.g. a git worktree of the old commit)")
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--duration", type=float, default=10.0)
    parser.add_argument("--scenario", type=Path, default=REPO / "scenarios" / "walk_flat.toml")
    parser.add_argument("--fmu", type=Path, default=None, help="controller FMU for both versions (default: the "
                        "project's build, built once here)")
    parser.add_argument("--check-bits", action="store_true", help="compare the full traces bit for bit instead")
    parser.add_argument("--instructions", action="store_true", help="count instructions per step (valgrind)")
    parser.add_argument("--record", action="store_true", help="record the scenario's trace channels as "
                        "`reflexwalk run` does (default: no trace, as the optimizer runs)")
    parser.add_argument("--mechanics-option", action="append", default=[], metavar="NAME=VALUE",
                        help="MechanicsConfig field for the new version only (repeatable)")
    parser.add_argument("--worker", help=argparse.SUPPRESS)
    parser.add_argument("--options", default="{}", help=argparse.SUPPRESS)
    parser.add_argument("--trace-out", default=None, help=argparse.SUPPRESS)
    parser.add_argument("--single", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        _worker(args)
        return
    if args.compare_to is None:
        parser.error("--compare-to DIR is required")
    args.scenario = args.scenario.resolve()
    if args.fmu is None:
        from reflexwalk.simulation import default_fmu_path

        args.fmu = default_fmu_path()
    options = _parse_options(args.mechanics_option)
    old, new = args.compare_to.resolve(), REPO
    if args.check_bits:
        _check_bits(args, old, new, args.fmu.resolve(), options)
    elif args.instructions:
        _instructions(args, old, new, args.fmu.resolve(), options)
    else:
        _timing(args, old, new, args.fmu.resolve(), options)


if __name__ == "__main__":
    main()
