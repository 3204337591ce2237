"""Where the osc-first fdb_min loses its robustness: the push sweep along the search's accepted designs.

    .venv/bin/python studies/cpg_fdb_min_osc/robustness_path.py [--workers 2]   # about 5 min on 2 cores

The osc-first search (`reflexwalk cpg fdbmin --kinds osc_first`, trials.csv here) accepted designs one by one on its way
from the FBL (100 % feedback) to params/3fbl_fdb_min.toml (39.7 %). Each accepted design, and the FBL itself, walks
20 s of scenarios/walk_flat.toml with one horizontal trunk push of 0.2 s at 8 s (the FBL robustness study's
pushes, `reflexwalk robustness`), for every force in FORCES_N. A design's push tolerance in one direction is the
largest force it survives with every smaller force of that direction survived too. Writes robustness_path.csv
(one row per design and force) and robustness_path.png (tolerance against feedback share) here. The paper
reports 40 N for its FBL and 28 N for its fdb_min (0.25 s pushes, section 3.3.1).
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import shlex
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

from reflexwalk.cpg.fdb_min.fdb_min_objective import feedback_share
from reflexwalk.cpg.fdb_min.push_check import PUSH_WALK_S
from reflexwalk.cpg.models import cpg_parameters
from reflexwalk.cpg.runs import scenario_with
from reflexwalk.cpg.studies import write_csv
from reflexwalk.mechanics import Push
from reflexwalk.robustness import PUSH_DURATION_S, PUSH_START_S
from reflexwalk.simulation import default_fmu_path, simulate

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
BASE = ROOT / "params" / "3fbl_passive.toml"  # the search's base file (its trials' --params)
FORCES_N = (-200.0, -150.0, -100.0, -50.0, -25.0, 25.0, 50.0, 75.0)


def accepted_designs(trials: Path) -> list[tuple[str, dict[str, float | int]]]:
    """(label, overrides) of the FBL and of every accepted trial, in the order the search accepted them."""
    designs: list[tuple[str, dict[str, float | int]]] = [("FBL (no CPG acting)", cpg_parameters({}))]
    seen = set()
    with open(trials, encoding="utf-8", newline="") as fh:
        for row in csv.DictReader(fh):
            # a batch walks several shares; the search keeps the first one that is accepted
            if row["walks"] != "True" or (row["pass"], row["pathway"]) in seen:
                continue
            seen.add((row["pass"], row["pathway"]))
            words = shlex.split(row["reproduce"])
            sets = [words[i + 1] for i, w in enumerate(words) if w == "--set"]
            overrides = {k: int(v) if k.endswith(".type") else float(v) for k, v in (s.split("=", 1) for s in sets)}
            designs.append((f"pass {row['pass']}: {row['pathway']} {row['kind']} {row['alpha']}", overrides))
    return designs


def _walk(job: tuple[int, dict[str, float | int], float, str]) -> dict[str, Any]:
    index, overrides, force, fmu = job
    scenario = dataclasses.replace(scenario_with(params_file=BASE, duration_s=PUSH_WALK_S),
                                   pushes=(Push(force_n=force, start_s=PUSH_START_S, duration_s=PUSH_DURATION_S),))
    s = simulate(scenario, overrides=overrides, fmu_path=Path(fmu), record=False).summary
    return {"design": index, "force_n": force, "fell": s["fell"], "fall_time_s": s["fall_time_s"]}


def tolerance(rows: list[dict[str, Any]], sign: float) -> float:
    """Largest |force| of one direction survived with every smaller one of that direction survived (0 if none)."""
    best = 0.0
    for r in sorted((r for r in rows if r["force_n"] * sign > 0), key=lambda r: abs(r["force_n"])):
        if r["fell"]:
            break
        best = abs(r["force_n"])
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    designs = accepted_designs(HERE / "trials.csv")
    fmu = str(default_fmu_path())
    jobs = [(i, o, f, fmu) for i, (_, o) in enumerate(designs) for f in FORCES_N]
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        walks = list(pool.map(_walk, jobs))
    rows = []
    for i, (label, overrides) in enumerate(designs):
        mine = [w for w in walks if w["design"] == i]
        share = feedback_share(overrides)
        rows.append({"design": i, "label": label, "feedback_all": round(share["all"], 4),
                     "forward_tolerance_n": tolerance(mine, 1.0), "backward_tolerance_n": tolerance(mine, -1.0),
                     **{f"fell_{int(w['force_n']):+d}N": w["fell"] for w in mine}})
        print(rows[-1], flush=True)
    write_csv(HERE / "robustness_path.csv", rows, tuple(rows[0]))
    plot(rows)


def plot(rows: list[dict[str, Any]]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    share = [100 * r["feedback_all"] for r in rows]
    fig, ax = plt.subplots(figsize=(7, 4), constrained_layout=True)
    ax.plot(share, [r["forward_tolerance_n"] for r in rows], "o-", label="forward push survived")
    ax.plot(share, [r["backward_tolerance_n"] for r in rows], "s-", label="backward push survived")
    ax.invert_xaxis()
    ax.set_xlabel("feedback activity, all 15 feedbacks (%) (the search goes right)")
    ax.set_ylabel("largest push survived (N, 0.2 s at 8 s)")
    ax.set_title("osc-first fdb_min search: push tolerance of each accepted design")
    ax.legend()
    fig.savefig(HERE / "robustness_path.png", dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    main()
