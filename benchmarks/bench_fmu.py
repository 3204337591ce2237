"""Benchmark of one 1 ms fmi2DoStep (20 muscle sub-steps) of the controller FMU.

Reports medians over repeats (the machine is shared, single runs are noisy):
- C: the harness controller_c/bench/bench_fmu.c (built with the FMU) calls the FMU binary through
  dlopen: fmi2SetReal(16 inputs) + fmi2DoStep + fmi2GetReal(6 torques) per step;
- fmpy: the same loop from Python with preallocated ctypes arrays.

Usage: .venv/bin/python benchmarks/bench_fmu.py [--steps 2000] [--repeats 11] [--baseline OLD.fmu]

--baseline compares with another build (an .fmu or its .so) of the same variable table (same GUID), e.g. of an
older commit:
  git worktree add /tmp/rw_old <commit>
  (cd /tmp/rw_old && /path/to/.venv/bin/python -m fmu_build /tmp/rw_old/build)
  .venv/bin/python benchmarks/bench_fmu.py --baseline /tmp/rw_old/build/NeuromuscularController.fmu
The C harness then runs the two binaries alternately, repeat by repeat, so that load from other processes
hits both alike; it reports both medians (wall clock, and CPU time of the thread, which other processes disturb
less), the medians of the per-repeat ratios and whether the two produced bitwise the same torques, with the load
average before and after.
"""

from __future__ import annotations

import argparse
import ctypes
import json
import os
import statistics
import subprocess
import time
import zipfile
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from reflexwalk.fmu_build import build_fmu, cmake_build_dir

ROOT = Path(__file__).resolve().parents[1]
H = 0.001
STANCE_INPUTS = [3.054, 3.054, 1.4835, 0.0, 0.0, 0.0, 2.4435, 3.054, 1.5708, 0.0, 0.0, 0.0, 0.1, 0.0, 784.8, 0.0]
INPUT_NAMES = [f"{leg}.{joint}.{q}" for leg in ("left", "right") for q in ("angle", "angular_velocity")
               for joint in ("hip", "knee", "ankle")] + ["trunk.pitch", "trunk.pitch_rate", "left.ground_force",
                                                          "right.ground_force"]
TORQUES = [f"{leg}.{joint}.torque" for leg in ("left", "right") for joint in ("hip", "knee", "ankle")]


def fmu_binary(path: Path, unzip: Path) -> Path:
    """The controller binary: `path` itself if it is a .so, else extracted from the FMU archive into `unzip`."""
    if path.suffix == ".so":
        return path
    zipfile.ZipFile(path).extractall(unzip)
    return unzip / "binaries" / "linux64" / "NeuromuscularController.so"


def bench_c(fmu: Path, build_dir: Path, steps: int, repeats: int, baseline: Path | None = None) -> dict:
    """Median us per step of the C harness; with a baseline, both binaries interleaved (see the module doc)."""
    command = [str(cmake_build_dir(build_dir) / "rw_bench"), str(fmu_binary(fmu, build_dir / "fmu" / "bench_unzipped")),
               str(steps), str(repeats)]
    if baseline is not None:
        command.append(str(fmu_binary(baseline.resolve(), build_dir / "fmu" / "bench_baseline_unzipped")))
    load_before = os.getloadavg()
    out = subprocess.run(command, capture_output=True, text=True, check=True)
    report = json.loads(out.stdout)
    if baseline is not None:
        report["baseline"]["path"] = str(baseline)
        report["load_average_1min"] = {"before": load_before[0], "after": os.getloadavg()[0]}
    return report


def bench_fmpy(fmu: Path, steps: int, repeats: int) -> dict[str, float]:
    """Median us per step of a Python master with preallocated ctypes arrays."""
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    slave = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(fmu)),
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bench")
    slave.instantiate()
    vr_in = (ctypes.c_uint * 16)(*[vr[n] for n in INPUT_NAMES])
    vr_out = (ctypes.c_uint * 6)(*[vr[n] for n in TORQUES])
    u = (ctypes.c_double * 16)(*STANCE_INPUTS)
    y = (ctypes.c_double * 6)()
    per_step = []
    for _ in range(repeats):
        slave.reset()
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.fmi2SetReal(slave.component, vr_in, 16, u)
        slave.exitInitializationMode()
        t0 = time.perf_counter()
        for n in range(steps):
            u[15] = 400.0 if (n // 300) % 2 else 0.0
            slave.fmi2SetReal(slave.component, vr_in, 16, u)
            slave.fmi2DoStep(slave.component, n * H, H, 1)
            slave.fmi2GetReal(slave.component, vr_out, 6, y)
        per_step.append((time.perf_counter() - t0) / steps * 1e6)
    slave.terminate()
    slave.freeInstance()
    return {"median_us_per_step": statistics.median(per_step), "min_us_per_step": min(per_step),
            "max_us_per_step": max(per_step), "steps": steps, "repeats": repeats}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=11)
    parser.add_argument("--build-dir", type=Path, default=ROOT / "build")
    parser.add_argument("--baseline", type=Path, help="another build (.fmu or .so) to compare with, interleaved")
    args = parser.parse_args(argv)
    fmu = build_fmu(args.build_dir)
    report = {"c_harness": bench_c(fmu, args.build_dir.resolve(), args.steps, args.repeats, args.baseline),
              "fmpy_preallocated": bench_fmpy(fmu, args.steps, args.repeats),
              "target_c_us_per_step": 10.0}
    print(json.dumps(report, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
