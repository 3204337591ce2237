"""Real-time factor of each way to run the walker, and the trunk height and speed of each beside the native
master's (docs/fmu_walker.md): `.venv/bin/python tests/export/rtf.py [--duration 10] [--plot FILE]`.

The machine's load average is printed with the numbers: on a shared machine they move with it."""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from export_coupling import run_coupled  # noqa: E402
from export_tools import container_run, libcosim_run  # noqa: E402

from reflexwalk.export.body_fmu import build_body_fmu  # noqa: E402
from reflexwalk.export.container import build_container_fmu  # noqa: E402
from reflexwalk.export.ssp import build_ssp  # noqa: E402
from reflexwalk.fmu_interface import read_interface  # noqa: E402
from reflexwalk.params import check_params  # noqa: E402
from reflexwalk.resources import default_fmu_path  # noqa: E402
from reflexwalk.scenario import load_scenario  # noqa: E402
from reflexwalk.simulation import simulate  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--duration", type=float, default=10.0)
    parser.add_argument("--scenario", default="walk_flat")
    parser.add_argument("--plot", type=Path, help="write the trunk height and speed of each tool here (PNG)")
    args = parser.parse_args()
    scenario = dataclasses.replace(load_scenario(ROOT / "scenarios" / f"{args.scenario}.toml"),
                                   duration_s=args.duration)
    controller = default_fmu_path()
    d = args.duration
    print(f"{scenario.name}, {d:g} s; load average before: {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    traces = {}
    rows = []
    for master in ("native", "python"):
        result = simulate(scenario, master=master)
        rows.append((f"reflexwalk master ({master})", result.summary["realtime_factor"]))
        traces.setdefault("native master", result.trace)
    with tempfile.TemporaryDirectory() as tmp:
        body = build_body_fmu(scenario, Path(tmp) / "body.fmu")
        params = check_params(scenario.params, read_interface(controller), "rtf")
        started = time.perf_counter()
        run_coupled(controller, body, params, scenario.n_steps)
        rows.append(("fmpy, two FMUs (tests/export/export_coupling.py)", d / (time.perf_counter() - started)))
        trace, wall = libcosim_run(build_ssp(scenario, Path(tmp) / "walker.ssp", controller), d)
        rows.append(("libcosim, walker.ssp", d / wall))
        traces["libcosim (SSP)"] = trace
        trace, wall = container_run(build_container_fmu(scenario, Path(tmp) / "walker.fmu", controller), d)
        rows.append(("fmpy.simulate_fmu, walker.fmu (container)", d / wall))
        traces["fmpy (container FMU)"] = trace
    for name, rtf in rows:
        print(f"  {name:<52} real-time factor {rtf:5.2f}")
    print(f"load average after: {os.getloadavg()[0]:.1f}")
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, (ax_h, ax_v) = plt.subplots(2, 1, sharex=True, figsize=(8, 5))
        for (label, trace), style in zip(traces.items(), ("-", "--", ":"), strict=True):
            ax_h.plot(trace.time, trace["pose.HAT.y"], style, label=label)
            ax_v.plot(trace.time, trace["body.com.vx"], style, label=label)
        ax_h.set_ylabel("trunk (HAT) COM height [m]")
        ax_v.set_ylabel("body COM speed [m/s]")
        ax_v.set_xlabel("time [s]")
        ax_h.legend(loc="lower right", fontsize=8)
        ax_h.set_title(f"{scenario.name}: the exported walker in each tool")
        fig.tight_layout()
        fig.savefig(args.plot, dpi=110)
        print(f"wrote {args.plot}")


if __name__ == "__main__":
    main()
