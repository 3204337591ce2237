"""The human-likeness figures of parameter sets side by side (issue 13), for params/README.md.

    python -m reflexwalk.optimize.figures.gait_figures params/gh2010.toml params/fbl_paper/sol01.toml ... \
        [--duration 20] [--survival runs/validate20/walks.jsonl]

Each file walks `scenarios/walk_flat.toml` for `--duration` seconds (recorded at 1 kHz) and is scored
against the adult norm (`reflexwalk.gait.norm_score`, steady window after 5 s, left leg); `--survival` adds
each file's survival rate from a `validate --jsonl` file. Prints one Markdown table, one row per file.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
from pathlib import Path
from typing import Any

from reflexwalk.gait.cycles import human_norm_scores
from reflexwalk.gait.human_measures import human_measures
from reflexwalk.gait.norms import DEFAULT_NORM, NORM_LABELS
from reflexwalk.params import load_params
from reflexwalk.runs.output import write_run
from reflexwalk.scenario import load_scenario
from reflexwalk.simulation import simulate

from ...resources import scenarios_dir
from ..config import FitnessConfig
from ..fitness import human_cost
from ..selection.validate import read_jsonl, survival


def figures(params_file: Path, duration: float, norm: str = DEFAULT_NORM, out_dir: Path | None = None,
            ) -> dict[str, Any]:
    """One flat walk of `params_file`: its summary with the `human_norm` block, the optimizer's "human"
    measures and their cost under the default weights (`fitness.human_cost`); `out_dir` keeps the run."""
    scenario = load_scenario(scenarios_dir() / "walk_flat.toml")
    scenario = dataclasses.replace(scenario, duration_s=duration, params=load_params(params_file),
                                   params_file=params_file.resolve())
    result = simulate(scenario)
    out = dict(result.summary)
    if result.trace is not None:
        out["human_norm"] = human_norm_scores(result.trace, norm)
        out["human"] = human_measures(result.trace, norm)
        out["human_cost"] = human_cost(out["human"], FitnessConfig(humanlike=True))
        if out_dir is not None:
            write_run(out_dir / params_file.stem, result, title=f"{params_file.name}, flat, {duration:g} s", norm=norm)
    return out


def _f(value: Any, fmt: str) -> str:
    return format(value, fmt) if isinstance(value, (int, float)) and math.isfinite(value) else "-"


def to_markdown(rows: list[tuple[str, dict[str, Any]]], surv: dict[str, dict[str, Any]], duration: float) -> str:
    label = rows[0][1].get("human_norm", {}).get("label", NORM_LABELS[DEFAULT_NORM]) if rows else ""
    head = (f"| parameter file | flat {duration:g} s: speed (m/s) | CoT (J/(kg m)) | r hip / knee / ankle | "
            "RMSE hip / knee / ankle (deg) | ROM ratio hip / knee / ankle | offset hip / knee / ankle (deg) | "
            "in band hip / knee / ankle | GRF humps / trough (BW) | impact (BW) | stance (%) | "
            "trunk pitch SD (deg) | human cost | survival (60 s, fresh slope terrains) |")
    lines = [f"Against the {label}:", "", head, "|" + "---|" * 14]
    for name, s in rows:
        h = s.get("human_norm") or {}

        def three(key: str, fmt: str, h: dict[str, Any] = h) -> str:
            return " / ".join(_f((h.get(j) or {}).get(key), fmt) for j in ("hip", "knee", "ankle"))

        g = h.get("grf") or {}
        sv = surv.get(name)
        rate = f"walked {sv['walked']} of {sv['n']}" if sv else "-"
        fell = f" (fell at {s['fall_time_s']:.1f} s on flat)" if s.get("fell") else ""
        lines.append(
            f"| `{name}`{fell} | {_f(s.get('steady_speed_m_s'), '.3f')} | {_f(s.get('cot_j_per_kg_m'), '.2f')} | "
            f"{three('r', '.3f')} | {three('rmse_deg', '.1f')} | {three('rom_ratio', '.2f')} | "
            f"{three('mean_offset_deg', '+.1f')} | {three('in_band', '.2f')} | "
            f"{_f(g.get('first_peak_bw'), '.2f')} / {_f(g.get('second_peak_bw'), '.2f')} / "
            f"{_f(g.get('trough_bw'), '.2f')} | {_f(g.get('impact_bw'), '.2f')} | {_f(g.get('stance_pct'), '.1f')} | "
            f"{_f((s.get('human') or {}).get('trunk_pitch_sd_deg'), '.2f')} | {_f(s.get('human_cost'), '.2f')} | "
            f"{rate} |")
    ref = rows[0][1].get("human_norm", {}).get("grf_norm") if rows else None
    if ref:
        lines.append(f"| adult norm | - | - | 1 | 0 | 1 | 0 | 1 | {ref['first_peak_bw']:.2f} / "
                     f"{ref['second_peak_bw']:.2f} / {ref['trough_bw']:.2f} | - | {ref['stance_pct']:.0f} | - | 0 "
                     "| - |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m reflexwalk.optimize.figures.gait_figures", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("files", nargs="+", type=Path)
    parser.add_argument("--duration", type=float, default=20.0)
    parser.add_argument("--survival", type=Path, default=None, help="a `validate --jsonl` file")
    parser.add_argument("--out", type=Path, default=None, help="keep each walk (trace, summary, report) in OUT/<name>")
    args = parser.parse_args(argv)
    for f in args.files:
        if not f.is_file():
            parser.exit(2, f"gait_figures: parameter file {f} does not exist\n")
    if args.survival is not None and not args.survival.is_file():
        parser.exit(2, f"gait_figures: --survival {args.survival} does not exist\n")
    surv = survival(read_jsonl(args.survival)) if args.survival is not None else {}
    rows = [(f.name, figures(f, args.duration, out_dir=args.out)) for f in args.files]
    print(to_markdown(rows, surv, args.duration), end="")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
