"""Robustness of a reference gait (issue 4): a push sweep on the trunk and an initial-speed sweep.

The GH2010 hand-tuned gait has a small basin of attraction (docs/walking.md, robustness), so one run proves little;
this study runs the scenario under every perturbation and reports which ones it survives.

    reflexwalk robustness --out studies/robustness [--scenario scenarios/walk_flat.toml] [--workers 2]

Writes `robustness.csv` (one row per run) and
`robustness.md` (the tables the docs quote).
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import io
import math
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

from reflexwalk.mechanics import Push

from .resources import resolve_scenario, scenarios_dir
from .runs.atomic import write_bytes_atomic
from .scenario import load_scenario
from .simulation import default_fmu_path, simulate

PUSH_FORCES_N = (-200.0, -150.0, -100.0, -75.0, -50.0, -25.0, 25.0, 50.0, 75.0, 100.0, 150.0, 200.0)
PUSH_START_S = 8.0  # well inside the steady gait of the 20 s reference run
PUSH_DURATION_S = 0.2
INITIAL_SPEEDS = (1.0, 1.1, 1.2, 1.25, 1.3, 1.35, 1.4, 1.5, 1.6)


@dataclasses.dataclass(frozen=True)
class Case:
    study: str
    value: float  # push force (N) or initial speed (m/s)


def _run_case(args: tuple[str, Case, str, float]) -> dict[str, Any]:
    scenario_path, case, fmu_path, duration = args
    scenario = dataclasses.replace(load_scenario(Path(scenario_path)), duration_s=duration)
    if case.study == "push":
        scenario = dataclasses.replace(
            scenario, pushes=(Push(force_n=case.value, start_s=PUSH_START_S, duration_s=PUSH_DURATION_S),))
    else:
        scenario = dataclasses.replace(
            scenario, initial=dataclasses.replace(scenario.initial, forward_speed_mps=case.value))
    s = simulate(scenario, fmu_path=Path(fmu_path), record=False).summary
    return {
        "study": case.study,
        "value": case.value,
        "fell": s["fell"],
        "fall_time_s": s["fall_time_s"],
        "fall_reason": s["fall_reason"],
        "steady_speed_m_s": s["steady_speed_m_s"],
        "stride_length_m": s["stride_length_m"],
    }


def run_study(scenario_path: Path, workers: int = 2, duration: float = 20.0) -> list[dict[str, Any]]:
    fmu = str(default_fmu_path())
    cases = [Case("push", f) for f in PUSH_FORCES_N] + [Case("initial_speed", v) for v in INITIAL_SPEEDS]
    jobs = [(str(scenario_path), c, fmu, duration) for c in cases]
    with ProcessPoolExecutor(max_workers=workers) as pool:
        return list(pool.map(_run_case, jobs))


def _fmt(value: Any, fmt: str) -> str:
    return format(value, fmt) if isinstance(value, float) and math.isfinite(value) else "-"


def to_markdown(rows: list[dict[str, Any]], scenario_path: Path, duration: float) -> str:
    out = [f"Scenario `{scenario_path.name}`, {duration:g} s per run.\n"]
    out.append(f"Push on the trunk (HAT centre of mass), horizontal, {PUSH_DURATION_S:g} s from t = "
               f"{PUSH_START_S:g} s (forward positive):\n")
    out.append("| force (N) | impulse (N s) | outcome | steady speed (m/s) |\n|---|---|---|---|")
    for r in (r for r in rows if r["study"] == "push"):
        outcome = f"falls at {r['fall_time_s']:.2f} s" if r["fell"] else "walks on"
        out.append(f"| {r['value']:+.0f} | {r['value'] * PUSH_DURATION_S:+.0f} | {outcome} | "
                   f"{_fmt(r['steady_speed_m_s'], '.3f')} |")
    out.append("\nInitial forward speed (all other initial conditions as in the scenario):\n")
    out.append("| initial speed (m/s) | outcome | steady speed (m/s) | stride length (m) |\n|---|---|---|---|")
    for r in (r for r in rows if r["study"] == "initial_speed"):
        outcome = f"falls at {r['fall_time_s']:.2f} s" if r["fell"] else "walks"
        out.append(f"| {r['value']:.2f} | {outcome} | {_fmt(r['steady_speed_m_s'], '.3f')} | "
                   f"{_fmt(r['stride_length_m'], '.3f')} |")
    return "\n".join(out) + "\n"


def configure_parser(parser: argparse.ArgumentParser) -> None:
    parser.description = __doc__
    parser.add_argument("--out", required=True, type=Path, help="output folder")
    parser.add_argument("--scenario", type=Path, default=scenarios_dir() / "walk_flat.toml",
                        help="scenario file or shipped name (default walk_flat)")
    parser.add_argument("--workers", type=int, default=2, help="parallel processes (default 2)")
    parser.add_argument("--duration", type=float, default=20.0, help="simulated seconds per run")


def run(args: argparse.Namespace) -> int:
    args.scenario = resolve_scenario(args.scenario)
    rows = run_study(args.scenario, args.workers, args.duration)
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(rows[0]), lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    write_bytes_atomic(args.out / "robustness.csv", buffer.getvalue().encode())
    write_bytes_atomic(args.out / "robustness.md", to_markdown(rows, args.scenario, args.duration).encode())
    print((args.out / "robustness.md").read_text())
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="reflexwalk robustness", formatter_class=argparse.RawDescriptionHelpFormatter)
    configure_parser(parser)
    return run(parser.parse_args(argv))


if __name__ == "__main__":
    raise SystemExit(main())
