"""Validate parameter sets on terrains an optimization never saw (issues 5 and 13).

    python -m reflexwalk.optimize.selection.validate params/fbl_paper/sol01.toml [...] [--duration 60] [--workers 2]
    python -m reflexwalk.optimize.selection.validate params/*.toml --seeds 1001-1020 --no-flat --jsonl runs/v20.jsonl

Each file walks `scenarios/walk_flat.toml` (unless `--no-flat`) and `scenarios/walk_slopes.toml` with the
terrain seeds `--seeds` (default VALIDATION_SEEDS), for `--duration` seconds each. The optimizer's own terrain
seeds are listed in its `history.jsonl` and the final selection's in `seeds.SELECTION_SEEDS`; seeds that any
of them used are refused here. Jobs run terrain by terrain (every file on the first terrain, then the next), so
an interrupted run still compares the files on the same terrains; with `--jsonl` every finished walk is
appended at once and a restarted run skips the walks already in the file. Prints a Markdown table of the
metrics (speed, stride, CoT, gait harmony, joint-angle correlation) and each file's survival rate
("walked 17 of 20 slope terrains") for params/README.md.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

from reflexwalk.gait.cycles import joint_angle_correlation
from reflexwalk.params import load_params
from reflexwalk.resources import scenarios_dir
from reflexwalk.scenario import load_scenario
from reflexwalk.simulation import default_fmu_path, simulate

from .seeds import SELECTION_SEEDS, VALIDATION_SEEDS

Job = tuple[str, str, int | None, float, str, bool]


def parse_seeds(text: str) -> tuple[int, ...]:
    """'1001-1020' or '11,12,13' (or a mix: '11,1001-1003') -> terrain seeds."""
    seeds: list[int] = []
    for part in text.split(","):
        part = part.strip()
        try:
            if "-" in part:
                lo, hi = (int(x) for x in part.split("-", 1))
                if hi < lo:
                    raise ValueError
                seeds += range(lo, hi + 1)
            else:
                seeds.append(int(part))
        except ValueError:
            raise argparse.ArgumentTypeError(f"--seeds: {part!r} is not a seed or a range lo-hi") from None
    return tuple(seeds)


def _one(job: Job) -> dict[str, Any]:
    params_file, scenario_file, seed, duration, fmu, record = job
    scenario = load_scenario(Path(scenario_file))
    changes: dict[str, Any] = {"duration_s": duration, "params": load_params(Path(params_file)),
                               "params_file": Path(params_file).resolve()}
    if seed is not None:
        changes["seed"] = seed
    result = simulate(dataclasses.replace(scenario, **changes), fmu_path=Path(fmu), record=record)
    summary = dict(result.summary)
    summary["joint_angle_correlation"] = joint_angle_correlation(result.trace) if result.trace else {}
    summary["terrain"] = "flat" if seed is None else f"slopes seed {seed}"
    summary["terrain_seed"] = seed
    summary["params_file"] = params_file
    return summary


def _key(params_file: str, terrain: str) -> str:
    return f"{Path(params_file).name}|{terrain}"


def jobs_for(files: list[Path], seeds: tuple[int, ...], duration: float, flat: bool,
             record: bool = True) -> list[Job]:
    """Terrain-major job list: every file on one terrain before the next terrain."""
    fmu = str(default_fmu_path())
    flat_s = str(scenarios_dir() / "walk_flat.toml")
    slopes = str(scenarios_dir() / "walk_slopes.toml")
    jobs: list[Job] = [(str(f), flat_s, None, duration, fmu, record) for f in files] if flat else []
    for s in seeds:
        jobs += [(str(f), slopes, s, duration, fmu, record) for f in files]
    return jobs


def _append_jsonl(path: Path, row: dict[str, Any]) -> None:
    with open(path, "a", encoding="utf-8") as fh:
        fh.write(json.dumps(row, default=str) + "\n")
        fh.flush()
        os.fsync(fh.fileno())


def read_jsonl(path: Path) -> list[dict[str, Any]]:
    if not path.exists():
        return []
    return [json.loads(line) for line in path.read_text(encoding="utf-8").splitlines() if line.strip()]


def validate(files: list[Path], duration: float, workers: int, seeds: tuple[int, ...] = VALIDATION_SEEDS,
             flat: bool = True, jsonl: Path | None = None, record: bool = True) -> list[dict[str, Any]]:
    jobs = jobs_for(files, seeds, duration, flat, record)
    done: dict[str, dict[str, Any]] = {}
    if jsonl is not None:
        jsonl.parent.mkdir(parents=True, exist_ok=True)  # before the first walk, not after it
        done = {_key(r["params_file"], r["terrain"]): r for r in read_jsonl(jsonl)
                if float(r.get("validation_duration_s", -1)) == duration}
    todo = [j for j in jobs if _key(j[0], "flat" if j[2] is None else f"slopes seed {j[2]}") not in done]
    if workers <= 1:
        results = map(_one, todo)
        pool = None
    else:
        pool = ProcessPoolExecutor(max_workers=workers)
        results = pool.map(_one, todo)
    try:
        for row in results:
            row["validation_duration_s"] = duration
            done[_key(row["params_file"], row["terrain"])] = row
            if jsonl is not None:
                _append_jsonl(jsonl, row)
    finally:
        if pool is not None:
            pool.shutdown()
    return [done[_key(j[0], "flat" if j[2] is None else f"slopes seed {j[2]}")] for j in jobs]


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


def survival(rows: list[dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Per parameter file: slope terrains walked for the full duration, and the falls (seed, time)."""
    out: dict[str, dict[str, Any]] = {}
    for r in rows:
        if r.get("terrain_seed") is None and r["terrain"] == "flat":
            continue
        s = out.setdefault(Path(r["params_file"]).name, {"walked": 0, "n": 0, "falls": []})
        s["n"] += 1
        if r["fell"]:
            s["falls"].append((r["terrain"].removeprefix("slopes seed "), float(r["fall_time_s"])))
        else:
            s["walked"] += 1
    return out


def survival_markdown(rows: list[dict[str, Any]], duration: float) -> str:
    lines = [f"| parameter file | survival ({duration:g} s walks) | falls (terrain seed at time) |", "|---|---|---|"]
    for name, s in survival(rows).items():
        falls = ", ".join(f"{seed} at {t:.1f} s" for seed, t in s["falls"]) or "none"
        lines.append(f"| `{name}` | walked {s['walked']} of {s['n']} | {falls} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m reflexwalk.optimize.selection.validate", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("files", nargs="+", type=Path, help="parameter files")
    parser.add_argument("--duration", type=float, default=60.0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--seeds", type=parse_seeds, default=VALIDATION_SEEDS,
                        help="slope terrain seeds, e.g. 1001-1020 (default 11,12,13)")
    parser.add_argument("--no-flat", action="store_true", help="skip the flat-ground walk")
    parser.add_argument("--jsonl", type=Path, default=None, help="append each walk here; resume from it")
    parser.add_argument("--no-trace", action="store_true",
                        help="survival and summary only: no trace, so no joint-angle correlation (about 25 %% faster)")
    args = parser.parse_args(argv)
    for f in args.files:
        if not f.is_file():
            parser.exit(2, f"validate: parameter file {f} does not exist\n")
    clash = set(args.seeds) & set(SELECTION_SEEDS)
    if clash:
        parser.exit(2, f"validate: --seeds {sorted(clash)} are the final selection's terrains "
                       f"(seeds.SELECTION_SEEDS); choose unseen seeds\n")
    rows = validate(args.files, args.duration, args.workers, args.seeds, not args.no_flat, args.jsonl,
                    not args.no_trace)
    print(to_markdown(rows, args.duration), end="")
    print()
    print(survival_markdown(rows, args.duration), end="")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
