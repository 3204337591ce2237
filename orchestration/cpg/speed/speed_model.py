"""Ship the modulability optimization's best design as a 3FBL model with its speed map (issue 17).

    python -m reflexwalk.cpg.speed.speed_model CONFIG RUN_DIR [--out FILE] [--path PATH_CSV]
                                         [--history HISTORY_JSONL] [--update-committed]

--out defaults to runs/speed_model/3fbl_speed.toml, --path and --history to path.csv and history.jsonl next to
--out (the checkpoint goes next to the history). Files git tracks are refused (issue 29). With --update-committed
(maintainers) --out defaults to params/3fbl_speed.toml, --path and --history to the CONFIG's folder (the study's
record), and tracked files may be overwritten.

1. The fittest candidate of RUN_DIR/history.jsonl (the optimizer's own staged order) becomes a parameter file:
   the CONFIG's start file with the candidate on top, its `cpg.<pathway>.cst` design variables turned into FMU
   types (`modulability.split_design`), and a header with the run, the fitness and the speeds it reached.
2. Its command path speeds (measured in its optimization walk: the last `measure_s` of each command's hold) are
   written as a grid-like CSV (omega, mu, fell, steady_speed_m_s), the commands that it held before any fall.
3. `reflexwalk cpg speedmap` then turns that CSV into the file's `[speed_map]` (the same code as for a grid
   study; consecutive path commands touch on the path's own lattice).
4. The history is copied next to the path (`--history`), so the shipped model carries its optimizer history.

The speed map is therefore measured during changes of command, not from 30 s walks per command as a grid cell
is; `scenarios/speed_sweep.toml` and the model's own grid (`reflexwalk cpg grid speed`) are the checks.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path
from typing import Any

from ...errors import exit_status
from ...optimize.modulability import split_design
from ...optimize.selection.best_design import best_design
from ...params import write_params
from ...resources import project_dir
from ...runs import committed
from ..model_files import fbl_base_of
from ..models import mixing_lines
from ..pathways import BY_NAME
from ..runs import check_model_file
from ..studies import write_csv


def path_rows(record: dict[str, Any], commands: list[list[float]]) -> list[dict[str, Any]]:
    speeds = record["terrains"][0]["summary"].get("command_speeds_m_s") or []
    return [{"omega": float(o), "mu": float(m), "fell": k >= len(speeds),
             "steady_speed_m_s": speeds[k] if k < len(speeds) else None}
            for k, (o, m) in enumerate(commands)]


def fixed_gains_name(start: Path | None) -> str:
    """How the header names fixed reflex gains whose start file does not name its FBL base (a start written by
    `speed.rebase` does, as "FBL gains of X"): "GH2010" when they are params/gh2010.toml's (the committed studies'
    starts), else the start file's name."""
    from ...params import load_params
    from ...resources import params_dir

    if start is None:
        return "GH2010"  # no start file: the FMU's defaults, which are GH2010's
    gains = {k: v for k, v in load_params(start).items() if k.startswith("reflex.")}
    gh2010 = {k: v for k, v in load_params(params_dir() / "gh2010.toml").items() if k.startswith("reflex.")}
    return "GH2010" if all(gains.get(k, v) == v for k, v in gh2010.items()) else f"those of {start.name}"


DEFAULT_OUT = Path("runs") / "speed_model" / "3fbl_speed.toml"
COMMITTED_OUT = "params/3fbl_speed.toml"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m reflexwalk.cpg.speed.speed_model", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("config", type=Path)
    p.add_argument("run_dir", type=Path)
    p.add_argument("--out", type=Path, default=None,
                   help=f"parameter file to write (default {DEFAULT_OUT}; with --update-committed {COMMITTED_OUT})")
    p.add_argument("--path", type=Path, default=None,
                   help="default: path.csv next to --out (with --update-committed next to the CONFIG)")
    p.add_argument("--history", type=Path, default=None,
                   help="default: history.jsonl next to --out (with --update-committed next to the CONFIG)")
    committed.add_option(p, f"{COMMITTED_OUT}, path and history in the CONFIG's folder")
    args = p.parse_args(argv)
    return exit_status(lambda: ship(args))


def ship(args: argparse.Namespace) -> int:
    update = bool(args.update_committed)
    args.out = args.out or (project_dir() / COMMITTED_OUT if update else DEFAULT_OUT)
    beside = args.config.parent if update else args.out.parent
    args.path = args.path or beside / "path.csv"
    args.history = args.history or beside / "history.jsonl"
    checkpoint = args.history.with_name("checkpoint.json")
    for path, what in ((args.out, "--out"), (args.path, "--path"), (args.history, "--history"),
                       (checkpoint, "--history")):
        committed.refuse_committed(path, update, what)

    best = best_design(args.config, args.run_dir)
    config, folder, done, names, record = best.config, best.folder, best.generations_done, best.names, best.record
    if config.start is not None:  # its fixed values go into the shipped file (the candidate sets the open ones)
        check_model_file(config.start, source=f"{config.start} (the start of {config.source})",
                         open_names={q.name for q in config.parameters})
    values = split_design(best.values)
    values = {k: v for k, v in values.items() if not k.endswith(".cst")}
    commands = config.evaluator.options["commands"]
    rows = path_rows(record, commands)
    speeds = [r["steady_speed_m_s"] for r in rows if r["steady_speed_m_s"] is not None]
    pathways = dict.fromkeys(q.name.split(".")[1] for q in config.parameters if q.name.split(".")[1] in BY_NAME)
    design = mixing_lines(values, pathways)
    gains = [q.name for q in config.parameters if q.name.startswith("reflex.")]
    named = fbl_base_of(config.start) if config.start is not None else None
    if not gains:
        reflex = (f"Reflex gains: the FBL gains of {named}, fixed." if named else
                  f"Reflex gains: the FBL's ({fixed_gains_name(config.start)}), fixed.")
    else:
        reflex = ("Reflex gains co-optimized" + (f" from the FBL gains of {named}" if named else "")
                  + ", fixed during a walk: "
                  + ", ".join(f"{g.split('.', 1)[1]} {float(values[g]):.3f}" for g in gains) + ".")
    header = (
        "3FBL_speed: speed by omega and mu alone (issue 17), the best design of the modulability optimization\n"
        f"Generated by: python -m reflexwalk.cpg.speed.speed_model {args.config} {args.run_dir} --out {args.out}"
        f"{' --update-committed' if update else ''}\n"
        f"Optimizer: {config.source.name} ({config.algorithm}, population {config.population}, seed {config.seed}), "
        f"{done} generations done; history: {args.history.name} next to {args.path.name}\n"
        f"Best: generation {record['generation']}, candidate {record['index']}: stage {record['stage']} "
        f"({names[record['stage']]}), value {record['value']:.4g}\n"
        f"Command path [omega Hz, mu] {commands}: speeds held {[round(v, 3) for v in speeds]} m/s\n"
        f"{reflex}\n"
        + (f"CPG share phased in over cpg.engage_ramp = {float(values['cpg.engage_ramp']):.2f} s after engagement.\n"
           if "cpg.engage_ramp" in values and float(values["cpg.engage_ramp"]) > 0 else "")
        + "CPG mixing (type 1 osc, 2 cst; alpha = feedback share):\n"
        + "\n".join(design))
    write_params(args.out, values, header=header)
    write_csv(args.path, rows, ("omega", "mu", "fell", "steady_speed_m_s"))
    args.history.parent.mkdir(parents=True, exist_ok=True)
    if not (args.history.exists() and args.history.samefile(folder.path / "history.jsonl")):
        shutil.copyfile(folder.path / "history.jsonl", args.history)
    checkpoint.write_text(json.dumps(folder.read_checkpoint(), indent=2) + "\n")
    print(f"wrote {args.out} (stage {record['stage']} {names[record['stage']]}, value {record['value']:.4g}), "
          f"{args.path}, {args.history}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
