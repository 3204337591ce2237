"""Is Geyer's ground law what keeps every FBL gait above issue 13's 1.5 BW? Each shipped FBL set (and the best
designs of the two human-like probes) walked on flat ground twice: with the published contact and with the one
contact change of foot_slap.py that removed most of the slap, the vertical relaxation speed v_y,max x10.

    .venv/bin/python studies/foot_slap/contact_sets.py        # writes contact_sets.md here

The second column set is a study of the model, not a model of this project: the shipped body keeps GH2010's
contact (v_y,max = 0.03 m/s, mechanics/parameters.py). Every figure is the run's own summary.json entry against
the adult norm (`human_norm`, docs/outputs.md): impact = the largest 1 kHz vertical-force sample of the steady
window.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import reflexwalk.simulation as simulation
from reflexwalk.mechanics.parameters import ContactParameters
from reflexwalk.params import load_params
from reflexwalk.runs.output import trace_summary
from reflexwalk.scenario import load_scenario

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
DURATION_S = 20.0
QUICK = "studies/optimize/quick_fbl"  # the small-budget sets, shipped in params/ when this study ran
SETS = ["params/gh2010.toml", *(f"{QUICK}/fbl_opt_seed{n}.toml" for n in (1, 2, 3, 4)), "params/fbl_humanlike.toml",
        "studies/optimize/humanlike_probes/impact/best.toml", "studies/optimize/humanlike_probes/band/best.toml"]
CONTACTS: list[tuple[str, dict[str, float]]] = [
    ("published (v_y,max 0.03 m/s)", {}),
    ("v_y,max x10 (0.3 m/s)", {"normal_relaxation_speed": 0.3}),
]


def walk(params_file: Path, contact: dict[str, float]) -> dict[str, Any]:
    """The summary of a flat walk of DURATION_S with these parameters and contact changes."""
    scenario = load_scenario(REPO / "scenarios" / "walk_flat.toml")
    scenario = dataclasses.replace(scenario, duration_s=DURATION_S, params=load_params(params_file),
                                   params_file=params_file, contact=dataclasses.replace(ContactParameters(), **contact))
    result = simulation.simulate(scenario)
    return trace_summary(result.trace, result.summary)  # what summary.json holds: human_norm needs the trace


def cells(summary: dict[str, Any]) -> list[str]:
    if summary["fell"]:
        return [f"fell at {summary['fall_time_s']:.1f} s"] + ["-"] * 5
    norm = summary.get("human_norm") or {}
    r = " / ".join(f"{norm[j]['r']:.3f}" for j in ("hip", "knee", "ankle"))

    def number(value: Any, fmt: str) -> str:
        return format(value, fmt) if isinstance(value, float) and math.isfinite(value) else "-"

    return [f"{summary['steady_speed_m_s']:.3f}", f"{summary['cot_j_per_kg_m']:.2f}",
            number(norm["grf"]["impact_bw"], ".2f"), r, number(norm["hip"]["rom_ratio"], ".2f"),
            number(norm["grf"]["stance_pct"], ".1f")]


def main() -> int:
    header = ["speed (m/s)", "CoT", "impact (BW)", "r hip / knee / ankle", "hip ROM ratio", "stance (%)"]
    lines = ["| set | contact | " + " | ".join(header) + " |", "|---" * (2 + len(header)) + "|"]
    for name in SETS:
        for label, contact in CONTACTS:
            summary = walk(REPO / name, contact)
            lines.append(f"| `{name}` | {label} | " + " | ".join(cells(summary)) + " |")
            print(lines[-1], flush=True)
    text = (f"# Flat ground, {DURATION_S:g} s, with the published contact and with v_y,max x10\n\n"
            "Written by `studies/foot_slap/contact_sets.py`. Issue 13's targets: impact <= 1.5 BW, r >= 0.95, hip ROM "
            "ratio within 1 +- 0.25, stance 60-64 %, CoT <= 3.0.\n\n" + "\n".join(lines) + "\n")
    out = HERE / "contact_sets.md"
    tmp = out.with_suffix(".tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
