"""The controller FMU alone in libcosim (libcosimpy): 1 s at 1 ms with constant inputs, the torques printed.

    .venv/bin/python docs/examples/fmu_driver/libcosim_standing.py build/NeuromuscularController.fmu

The inputs are a quiet double stance held for the whole run (no body: the controller's open-loop answer to a
fixed posture): Geyer's stance posture (hip 175, knee 175, ankle 85 deg, trunk 6 deg forward), no motion, half
the body weight on each foot. They are set as initial values, which libcosim holds: a real co-simulation
connects them to the body's outputs instead (docs/fmu_in_your_tool.md). libcosim does not show Enumeration
variables, so the limb states are read from their Integer twins `left.limb_state_integer` /
`right.limb_state_integer`. Prints one line per 100 ms: time and the six torques [N m], then the limb states.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

STEP_NS = 1_000_000  # libcosim counts time in ns: 1 ms exchange steps
TORQUES = [f"{side}.{joint}.torque" for side in ("left", "right") for joint in ("hip", "knee", "ankle")]
LIMB_STATES = ["left.limb_state_integer", "right.limb_state_integer"]
DEG = math.pi / 180.0
STANDING = {  # FMU input -> value (SI: rad, rad/s, N); the velocities keep their start value 0
    **{f"{side}.hip.angle": 175.0 * DEG for side in ("left", "right")},
    **{f"{side}.knee.angle": 175.0 * DEG for side in ("left", "right")},
    **{f"{side}.ankle.angle": 85.0 * DEG for side in ("left", "right")},
    "trunk.pitch": 6.0 * DEG,
    "left.ground_force": 392.4,
    "right.ground_force": 392.4,
}


def run(fmu_path: Path, steps: int = 1000, every: int = 100) -> list[list[float]]:
    """Rows of [time, six torques] every `every` steps (after steps every, 2 every, ...), then the limb states."""
    log_output_level(CosimLogLevel.ERROR)
    ex = CosimExecution.from_step_size(step_size=STEP_NS)
    idx = ex.add_local_slave(CosimLocalSlave(fmu_path=str(fmu_path), instance_name="controller"))
    vr = {v.name.decode(): v.reference for v in ex.slave_variables(idx)}
    for name, value in STANDING.items():
        ex.real_initial_value(idx, vr[name], value)
    observer = CosimObserver.create_last_value()
    ex.add_observer(observer=observer)
    rows = []
    for k in range(every, steps + 1, every):
        if not ex.step(step_count=every):
            raise SystemExit(f"libcosim: the step to {k} ms failed")
        rows.append([k * STEP_NS / 1e9, *observer.last_real_values(idx, [vr[n] for n in TORQUES])])
    rows.append([float(x) for x in observer.last_integer_values(idx, [vr[n] for n in LIMB_STATES])])
    return rows


def main() -> None:
    fmu = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("build/NeuromuscularController.fmu")
    rows = run(fmu)
    print('"time",' + ",".join(f'"{n}"' for n in TORQUES))
    for row in rows[:-1]:
        print(",".join([format(row[0], "g"), *(format(x, ".17g") for x in row[1:])]))
    print("limb states (0 SW, 1 ST, 2 STend):", " ".join(str(int(x)) for x in rows[-1]))


if __name__ == "__main__":
    main()
