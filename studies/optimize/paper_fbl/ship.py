"""Write the paper-procedure FBL family into params/fbl_paper/ from the finished seeds of this study.

    .venv/bin/python studies/optimize/paper_fbl/ship.py [--check] [--out DIR] [--update-committed]

A seed counts once its run is complete (all its generations in checkpoint.json) and finish.sh has written its
selection (seedNN/solution.toml) and its validation (seedNN/validation.jsonl: 60 s on flat ground and on the 20
fresh slope terrains 1001-1020). The solutions are numbered as the paper numbers them (Figure 4): solution 1 has
the lowest cost of transport on flat ground. Each params/fbl_paper/solKK.toml is its seed's solution with a
header giving the seed, the budget, the flat-ground CoT and speed and the validation rate; params/fbl_paper/
README.md tabulates them. Without `--update-committed` they go to runs/fbl_paper/ (or `--out DIR`), so a trial
never dirties the checkout; `--check` only prints the table. Run it again when more seeds finish: the numbering
follows the CoT, so files may be renumbered (their headers name their seed).
"""

from __future__ import annotations

import argparse
import json
import sys
import tomllib
from dataclasses import dataclass
from pathlib import Path

from reflexwalk.optimize.selection.seeds import FRESH_SEEDS as VALIDATION_SEEDS
from reflexwalk.optimize.selection.validate import read_jsonl
from reflexwalk.runs import committed

ROOT = Path(__file__).resolve().parents[3]
STUDY = Path(__file__).resolve().parent
sys.path.insert(0, str(STUDY))
import status  # noqa: E402  (this study's status.py: the budget of a run folder)

COMMITTED_OUT = ROOT / "params" / "fbl_paper"
DEFAULT_OUT = Path("runs") / "fbl_paper"
BAR_WALKED = 18  # issue 27: at least 8 of the 10 solutions walk 60 s on at least 18 of the 20 fresh terrains


@dataclass(frozen=True)
class Solution:
    seed: int
    run: Path
    generations: int
    population: int
    evaluations: int
    simulated_s: float
    flat: dict
    slopes: list[dict]

    @property
    def walked(self) -> int:
        return sum(not r["fell"] for r in self.slopes)

    @property
    def falls(self) -> str:
        return ", ".join(f"{r['terrain_seed']} at {r['fall_time_s']:.1f} s" for r in self.slopes if r["fell"]) or "none"


def finished_solution(config: Path) -> Solution | str:
    """The seed of `config` as a Solution, or why it is not finished (one line)."""
    settings = tomllib.loads(config.read_text())
    run = STUDY / config.stem
    checkpoint = run / "checkpoint.json"
    if not checkpoint.is_file():
        return "not started"
    state = json.loads(checkpoint.read_text())
    if state["generations_done"] < settings["generations"]:
        return f"{state['generations_done']} of {settings['generations']} generations"
    if not (run / "solution.toml").is_file():
        return "finished; no selection yet (finish.sh)"
    rows = read_jsonl(run / "validation.jsonl")
    flat = [r for r in rows if r["terrain"] == "flat"]
    slopes = {r["terrain_seed"]: r for r in rows if r["terrain"] != "flat"}
    missing = [s for s in VALIDATION_SEEDS if s not in slopes]
    if not flat or missing:
        return f"finished; validation incomplete ({len(slopes)} of {len(VALIDATION_SEEDS)} terrains, flat " \
               f"{'done' if flat else 'missing'})"
    budget = status.run_row(config)
    return Solution(seed=settings["seed"], run=run, generations=settings["generations"],
                    population=settings["population"], evaluations=budget["evaluations"],
                    simulated_s=budget["simulated_s"], flat=flat[0], slopes=[slopes[s] for s in VALIDATION_SEEDS])


def header(number: int, s: Solution, settings: dict) -> str:
    config = s.run.relative_to(ROOT).with_suffix(".toml")
    flat = s.flat
    return (
        f"Solution {number} of the paper-procedure FBL family (issue 27; studies/optimize/paper_fbl/README.md):\n"
        f"the paper's PSO with its lexicographic stages, every candidate on {settings['terrains']} random slope "
        f"terrains of {settings['duration_s']:g} s (the worst counts).\n"
        f"Seed {s.seed}: {s.population} particles x {s.generations} generations, {s.evaluations} evaluations "
        "(candidate x terrain), "
        f"{s.simulated_s:,.0f} s simulated\n"
        f"(`reflexwalk optimize {config} --out {s.run.relative_to(ROOT)}`), then the final selection on the "
        "terrains 101-103 (`finish.sh`).\n"
        f"Flat ground, 60 s: CoT {flat['cot_j_per_kg_m']:.2f} J/(kg m), steady speed "
        f"{flat['steady_speed_m_s']:.3f} m/s, stride {flat['stride_length_m']:.3f} m / {flat['stride_time_s']:.3f} s.\n"
        f"Validation: walked 60 s on {s.walked} of the {len(VALIDATION_SEEDS)} fresh slope terrains "
        f"{VALIDATION_SEEDS[0]}-{VALIDATION_SEEDS[-1]} (falls: {s.falls}).\n"
        "Numbered by flat-ground CoT, lowest first, as the paper's Figure 4."
    )


def table(solutions: list[Solution], pending: dict[str, str]) -> str:
    lines = ["| solution | seed | CoT flat (J/(kg m)) | steady speed (m/s) | stride (m / s) | worst slope CoT | "
             "walked 60 s on the 20 fresh terrains | falls |",
             "|---|---|---|---|---|---|---|---|"]
    for k, s in enumerate(solutions, 1):
        f = s.flat
        worst = max(r["cot_j_per_kg_m"] for r in s.slopes)
        lines.append(f"| `sol{k:02d}.toml` | {s.seed} | {f['cot_j_per_kg_m']:.2f} | {f['steady_speed_m_s']:.3f} | "
                     f"{f['stride_length_m']:.3f} / {f['stride_time_s']:.3f} | {worst:.2f} | {s.walked} of 20"
                     f"{'' if s.walked >= BAR_WALKED else ' (below 18)'} | {s.falls} |")
    for name, why in pending.items():
        lines.append(f"| (not yet) | {name} | | | | | {why} | |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--check", action="store_true", help="print the table, write nothing")
    parser.add_argument("--out", type=Path, default=None,
                        help=f"folder to write (default {DEFAULT_OUT}; with --update-committed params/fbl_paper)")
    committed.add_option(parser, "params/fbl_paper/")
    args = parser.parse_args(argv)
    out = args.out or (COMMITTED_OUT if args.update_committed else DEFAULT_OUT)
    from reflexwalk.errors import UserError
    from reflexwalk.params import load_params, write_params

    solutions: list[Solution] = []
    pending: dict[str, str] = {}
    for config in sorted(STUDY.glob("seed[0-9][0-9].toml")):
        found = finished_solution(config)
        if isinstance(found, str):
            pending[config.stem] = found
        else:
            solutions.append(found)
    solutions.sort(key=lambda s: s.flat["cot_j_per_kg_m"])
    text = table(solutions, pending)
    if args.check:
        print(text)
        return 0
    try:
        committed.refuse_committed(out, args.update_committed)
    except UserError as exc:
        print(f"ship.py: error: {exc}", file=sys.stderr)
        return 2
    out.mkdir(parents=True, exist_ok=True)
    for old in out.glob("sol[0-9][0-9].toml"):
        old.unlink()
    for k, s in enumerate(solutions, 1):
        settings = tomllib.loads((STUDY / f"{s.run.name}.toml").read_text())
        write_params(out / f"sol{k:02d}.toml", load_params(s.run / "solution.toml"), header=header(k, s, settings))
    met = sum(s.walked >= BAR_WALKED for s in solutions)
    best = solutions[0].flat["cot_j_per_kg_m"] if solutions else float("nan")
    readme = (
        "# The paper-procedure FBL family (issue 27)\n\n"
        "Ten optimizations by the procedure of Dzeladini et al. 2014, section 2.3 (PSO, lexicographic stages, "
        "5 random slope terrains with the worst counting, one random initial swarm per seed), each followed by a "
        "final selection and a validation on 20 fresh terrains. How they were run, their budget and their "
        "convergence: [studies/optimize/paper_fbl](../../studies/optimize/paper_fbl/README.md). Written by "
        "`.venv/bin/python studies/optimize/paper_fbl/ship.py --update-committed` (do not edit by hand).\n\n"
        f"{len(solutions)} of 10 solutions finished; {met} of them walk 60 s on at least {BAR_WALKED} of the 20 "
        f"fresh terrains (1001-1020); the lowest flat-ground CoT is {best:.2f} J/(kg m).\n\n"
        + text + "\n"
    )
    from reflexwalk.runs.atomic import write_text_atomic

    write_text_atomic(out / "README.md", readme)
    print(text)  # after the files: a closed pipe (| head) cannot stop them being written
    return 0


if __name__ == "__main__":
    sys.exit(main())
