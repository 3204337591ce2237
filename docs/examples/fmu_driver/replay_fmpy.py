"""Replay a trace's recorded sensor inputs into NeuromuscularController.fmu with fmpy; print the six torques.

    .venv/bin/python docs/examples/fmu_driver/replay_fmpy.py build/NeuromuscularController.fmu \
        runs/walk/trace.csv [--params params/gh2010.toml] > torques.csv

The same replay as replay.c (docs/fmu_in_your_tool.md): the FMU inputs among the trace's columns, row 0's
inputs set in initialisation mode, then for each row k >= 1 row k's inputs, fmi2DoStep(t_{k-1}, t_k - t_{k-1})
and the torques, which are row k's. The output is the same text as replay.c's, byte for byte. `--params` sets
the FMU parameters of a parameter file (its keys are FMU parameter names, docs/conventions.md); without it every
parameter keeps its start value (the Geyer & Herr 2010 set). A 3FBL file's `[speed_map]` table is not for the FMU and is
skipped.
"""

from __future__ import annotations

import argparse
import csv
import shutil
import sys
import tomllib
from pathlib import Path
from typing import Any

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

NON_FMU_TABLES = ("speed_map",)  # a 3FBL file's speed map is read by the master, not by the FMU (docs/cpg.md)
TORQUES = [f"{side}.{joint}.torque" for side in ("left", "right") for joint in ("hip", "knee", "ankle")]


def flatten(table: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """A parameter file's nested TOML tables as FMU names: [reflex] G_SOL = 1.2 -> reflex.G_SOL."""
    flat: dict[str, Any] = {}
    for key, value in table.items():
        if not prefix and key in NON_FMU_TABLES:
            continue
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            flat.update(flatten(value, name + "."))
        else:
            flat[name] = value
    return flat


def replay(fmu_path: Path, trace_path: Path, parameters: dict[str, Any]) -> list[list[float]]:
    """Rows of [time, six torques], one per trace row."""
    md = read_model_description(str(fmu_path))
    variables = {v.name: v for v in md.modelVariables}
    with open(trace_path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        table = [[float(cell) for cell in row] for row in reader]
    if header[0] != "time":
        raise SystemExit(f"{trace_path}: the first column is {header[0]!r}, not time")
    columns = [i for i, name in enumerate(header) if i > 0 and name in variables
               and variables[name].causality == "input" and variables[name].type == "Real"]
    input_vrs = [variables[header[i]].valueReference for i in columns]
    torque_vrs = [variables[name].valueReference for name in TORQUES]
    print(f"replay: {len(columns)} of the trace's {len(header) - 1} columns are FMU inputs", file=sys.stderr)

    unzipdir = extract(str(fmu_path))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName="replay")
    rows: list[list[float]] = []
    try:
        fmu.instantiate()
        t_previous = table[0][0]
        fmu.setupExperiment(startTime=t_previous)
        fmu.enterInitializationMode()
        for name, value in parameters.items():
            v = variables.get(name)
            if v is None or v.causality != "parameter":
                raise SystemExit(f"no FMU parameter {name}")
            if v.type == "Boolean":
                fmu.setBoolean([v.valueReference], [bool(value)])
            elif v.type in ("Integer", "Enumeration"):
                fmu.setInteger([v.valueReference], [int(value)])
            else:
                fmu.setReal([v.valueReference], [float(value)])
        for k, row in enumerate(table):
            fmu.setReal(input_vrs, [row[i] for i in columns])
            t = row[0]
            if k == 0:
                fmu.exitInitializationMode()  # the initial muscle equilibrium for row 0's joint angles
            else:
                fmu.doStep(currentCommunicationPoint=t_previous, communicationStepSize=t - t_previous)
            rows.append([t, *fmu.getReal(torque_vrs)])
            t_previous = t
        fmu.terminate()
    finally:
        fmu.freeInstance()
        shutil.rmtree(unzipdir, ignore_errors=True)
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("fmu", type=Path, help="build/NeuromuscularController.fmu")
    parser.add_argument("trace", type=Path, help="a trace.csv with the FMU inputs among its columns")
    parser.add_argument("--params", type=Path, help="a parameter file (params/*.toml)")
    args = parser.parse_args()
    parameters = flatten(tomllib.loads(args.params.read_text())) if args.params else {}
    rows = replay(args.fmu, args.trace, parameters)
    out = ['"time",' + ",".join(f'"{name}"' for name in TORQUES)]
    out += [",".join(format(x, ".17g") for x in row) for row in rows]
    sys.stdout.write("\n".join(out) + "\n")
    print(f"replay: {len(rows)} rows", file=sys.stderr)


if __name__ == "__main__":
    main()
