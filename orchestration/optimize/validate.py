"""Validate parameter sets on terrains an optimization never saw (issue 5 deliverable).

    python -m reflexwalk.optimize.validate params/fbl_opt_seed1.toml [...] [--duration 60] [--workers 2]

Each file walks `scenarios/walk_flat.toml` and `scenarios/walk_slopes.toml` with the terrain seeds
VALIDATION_SEEDS, for `--duration` seconds each. The optimizer's own terrain seeds are listed in its
`history.jsonl`; check that VALIDATION_SEEDS are not among them (params/README.md says they are not).
Prints a Markdown table of the metrics (speed, stride, CoT, gait harmony, joint-angle correlation) for
params/README.md.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

from reflexwalk.gait.cycles import joint_angle_correlation
from reflexwalk.params import load_params
from reflexwalk.resources import scenarios_dir
from reflexwalk.scenario import load_scenario
from reflexwalk.simulation import default_fmu_path, simulate

VALIDATION_SEEDS = (11, 12, 13)


def _one(job: tuple[str, str, int | None, float, str]) -> dict[str, Any]:
    params_file, scenario_file, seed, duration, fmu = job
    scenario = load_scenario(Path(scenario_file))
    changes: dict[str, Any] = {"duration_s": duration, "params": load_params(Path(params_file)),
                               "params_file": Path(params_file).resolve()}
    if seed is not None:
        changes["seed"] = seed
    result = simulate(dataclasses.replace(scenario, **changes), fmu_path=Path(fmu))
    summary = dict(result.summary)
    summary["joint_angle_correlation"] = joint_angle_correlation(result.trace) if result.trace else {}
    summary["terrain"] = "flat" if seed is None else f"slopes seed {seed}"
    summary["params_file"] = params_file
    return summary


def validate(files: list[Path], duration: float, workers: int) -> list[dict[str, Any]]:
    fmu = str(default_fmu_path())
    flat = str(scenarios_dir() / "walk_flat.toml")
    slopes = str(scenarios_dir() / "walk_slopes.toml")
    jobs = []
    for f in files:
        jobs.append((str(f), flat, None, duration, fmu))
        jobs += [(str(f), slopes, s, duration, fmu) for s in VALIDATION_SEEDS]
    with ProcessPoolExecutor(max_workers=workers) as pool:
        return list(pool.map(_one, jobs))


def _f(value: Any, fmt: str) -> str:
    return format(value, fmt) if isinstance(value, (int, float)) and math.isfinite(value) else "-"


def to_markdown(rows: list[dict[str, Any]], duration: float) -> str:
    lines = [f"| parameter file | terrain ({duration:g} s) | fell | steady speed (m/s) | stride (m / s) | "
             "CoT (J/(kg m)) | gr0 / gr1 / gr2 | hip / knee / ankle correlation |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        corr = r.get("joint_angle_correlation") or {}
        fell = f"at {r['fall_time_s']:.1f} s" if r["fell"] else "no"
        lines.append(
            f"| `{Path(r['params_file']).name}` | {r['terrain']} | {fell} | {_f(r['steady_speed_m_s'], '.3f')} | "
            f"{_f(r['stride_length_m'], '.3f')} / {_f(r['stride_time_s'], '.3f')} | {_f(r['cot_j_per_kg_m'], '.2f')} | "
            f"{_f(r['gr0'], '.2f')} / {_f(r['gr1'], '.2f')} / {_f(r['gr2'], '.2f')} | "
            f"{_f(corr.get('hip'), '.2f')} / {_f(corr.get('knee'), '.2f')} / {_f(corr.get('ankle'), '.2f')} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m reflexwalk.optimize.validate", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("files", nargs="+", type=Path, help="parameter files")
    parser.add_argument("--duration", type=float, default=60.0)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args(argv)
    print(to_markdown(validate(args.files, args.duration, args.workers), args.duration), end="")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
