"""What stops a lower feedback share that keeps the FBL's gait? Walks on the line between two fdb_min results.

    .venv/bin/python studies/cpg_fdb_min_opt/line_probe.py [--out studies/cpg_fdb_min_opt/line_probe.csv]

Each walk takes the CPG shares a fraction t of the way from the greedy search's result with the gait criterion
(params/3fbl_fdb_min_paper_kinds.toml, 85.3 % of all feedbacks; its kinds) to the limping one's
(params/3fbl_fdb_min_limping.toml, 32.7 %), optionally at another descending command (omega, mu), and is judged
by the fdb_min objective (reflexwalk.cpg.fdb_min.fdb_min_objective: 60 s flat, the gait criterion against the
GH2010 FBL). Rows "osc": the same shares with every CPG an oscillator (HF <- TLF excepted), also with the CPG
share phased in over 4 s (`cpg.engage_ramp`, column engage_ramp_s).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from reflexwalk.cpg.fdb_min.fdb_min_objective import evaluate
from reflexwalk.cpg.pathways import PATHWAYS
from reflexwalk.cpg.studies import write_csv
from reflexwalk.optimize.evaluation import EvaluationRequest
from reflexwalk.params import load_params

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
#: (t, omega Hz, mu, kinds, engage ramp s): the start file's own command is omega 0.950237, mu 1.0
PROBES = [(0.0, None, None, "file", 0.0), (0.25, None, None, "file", 0.0), (0.5, None, None, "file", 0.0),
          (0.75, None, None, "file", 0.0), (0.5, 0.950237, 1.4, "file", 0.0), (0.5, 1.2, 1.4, "file", 0.0),
          (0.75, 1.2, 1.6, "file", 0.0), (0.5, None, None, "osc", 0.0), (0.8, None, None, "osc", 0.0),
          (0.5, None, None, "osc", 4.0), (0.8, None, None, "osc", 4.0)]


def probe(t: float, omega: float | None, mu: float | None, kinds: str, engage_ramp_s: float) -> dict[str, object]:
    greedy = load_params(HERE / "start.toml")  # = params/3fbl_fdb_min_paper_kinds.toml with every kind set
    limping = load_params(ROOT / "params" / "3fbl_fdb_min_limping.toml")
    values = dict(greedy)
    for p in PATHWAYS:
        key = f"cpg.{p.name}.alpha"
        if kinds == "osc":
            if p.name != "HF_from_trunk_lean":
                values[key] = (1.0 - t) * float(greedy[key])
                values[f"cpg.{p.name}.type"] = 1
        else:
            values[key] = (1.0 - t) * float(greedy[key]) + t * float(limping.get(key, 1.0))
    if omega is not None:
        values["supraspinal.frequency_start"] = omega
    if mu is not None:
        values["supraspinal.amplitude_start"] = mu
    values["cpg.engage_ramp"] = engage_ramp_s
    request = EvaluationRequest(overrides=values, unit_point=(), terrain_seed=0, duration_s=60.0,
                                scenario=ROOT / "scenarios" / "walk_flat.toml")
    summary = evaluate(request)
    measures = summary["objective_measures"]
    return {"t": t, "kinds": kinds, "engage_ramp_s": engage_ramp_s, "omega": values["supraspinal.frequency_start"],
            "mu": values.get("supraspinal.amplitude_start", 1.0), "feedback_all": round(measures["feedback_all"], 4),
            "fell": summary["fell"], "fall_time_s": summary.get("fall_time_s"),
            "steady_speed_m_s": summary.get("steady_speed_m_s"), "stage": summary["objective_stage"],
            "value": summary["objective_value"],
            **{k: measures[k] for k in measures if k.startswith(("lr_r_", "fbl_r_"))},
            "gait_failures": measures["gait_failures"]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=HERE / "line_probe.csv")
    args = parser.parse_args()
    rows = []
    for t, omega, mu, kinds, ramp in PROBES:
        rows.append(probe(t, omega, mu, kinds, ramp))
        print(rows[-1], flush=True)
    write_csv(args.out, rows, tuple(rows[0]))


if __name__ == "__main__":
    main()
