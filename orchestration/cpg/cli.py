"""`reflexwalk cpg ...`: the 3FBL commands (docs/cpg.md).

    reflexwalk cpg models   [--base FILE] [--out DIR]  FBL reference walk -> DIR/3fbl_<model>.toml
    reflexwalk cpg passive  [--params FILE]          section 3.2.1 check (predictor vs feedback r >= 0.98)
    reflexwalk cpg grid     MODEL [--params FILE]    omega x mu 11 x 11 grid on Dask -> grid.csv + heat maps
    reflexwalk cpg replacement [--out DIR]           beta sweep per pathway -> feedback sensitivity table
    reflexwalk cpg alpha    [--out DIR]              alpha sweeps, cst and osc -> Figure 6 plots
    reflexwalk cpg transition [--out DIR]            speed-transition scenario -> speed over time plot
    reflexwalk cpg fdbmin   [--base FILE]            fdb_min procedure (--kinds osc_first) -> 3fbl_fdb_min*.toml
    reflexwalk cpg speedmap MODEL [--grid CSV]       measured speed map from the grid -> [speed_map] of the params

Outputs go under runs/ by default. The committed files (params/, studies/) are rewritten only with
--update-committed, for whoever maintains the studies (docs/cpg.md).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..resources import params_dir, project_dir
from ..runs import committed

PARAMS_DIR = params_dir()  # the shipped parameter sets (read)
MODELS_OUT = "runs/cpg_models"
SPEEDMAP_OUT = "runs/cpg_speedmap"


def _example(q: argparse.ArgumentParser, text: str) -> None:
    q.epilog = f"example:\n  {text}"
    q.formatter_class = argparse.RawDescriptionHelpFormatter


def configure_parser(p: argparse.ArgumentParser) -> None:
    p.description = (__doc__ or "").split("\n\n", 1)[-1]  # the table; reflexwalk.cli adds the line above it
    sub = p.add_subparsers(dest="cpg_command", metavar="COMMAND", required=True)

    q = sub.add_parser("models", help="write the 3FBL parameter files from the FBL reference walk",
                       description="Walk the FBL gait, learn the CPG shapes from it and write one parameter "
                       "file per 3FBL model (3fbl_<model>.toml).")
    q.add_argument("--out", metavar="DIR", help=f"output folder (default {MODELS_OUT}; with --update-committed "
                   "params/ of the checkout, else of the current folder)")
    q.add_argument("--duration", type=float, default=30.0, metavar="S", help="reference walk length (30 s)")
    q.add_argument("--base", metavar="FILE", help="FBL parameter file (path or shipped name, as `reflexwalk run "
                   "--params`) whose gains the models get and whose walk the CPG shapes are learnt from (default: "
                   "scenarios/walk_flat.toml's own, params/gh2010.toml)")
    committed.add_option(q, "params/")
    _example(q, f"reflexwalk cpg models --base fbl_paper/sol01 --out runs/sol01   -> runs/sol01/3fbl_*.toml "
              f"(default {MODELS_OUT}/)")

    q = sub.add_parser("passive", help="check that each CPG predictor follows its feedback (the CPGs do not act)",
                       description="The passive check (paper 3.2.1): the CPGs run without acting; each "
                       "predictor must follow its feedback (r >= 0.98).")
    q.add_argument("--params", default=str(PARAMS_DIR / "3fbl_passive.toml"), metavar="FILE")
    q.add_argument("--duration", type=float, default=20.0, metavar="S")
    q.add_argument("--out", metavar="FILE", help="also write the result (the printed table and whether it passed) "
                   "to this JSON file")
    _example(q, "reflexwalk cpg passive --duration 20")

    q = sub.add_parser("speedmap", help="write a model's measured speed map into a copy of its parameter file",
                       description="Measure a model's speed map from its omega x mu grid and write its parameter "
                       "file with the [speed_map] table.")
    q.add_argument("model", metavar="MODEL", help="3FBL model name: params/3fbl_<MODEL>.toml")
    q.add_argument("--grid", metavar="CSV", help="grid study (default studies/cpg_grid_<MODEL>/grid.csv)")
    q.add_argument("--params", metavar="FILE", help="parameter file to read (default params/3fbl_<MODEL>.toml)")
    q.add_argument("--out", metavar="FILE", help=f"parameter file to write (default {SPEEDMAP_OUT}/3fbl_<MODEL>.toml; "
                   "with --update-committed the --params file itself)")
    committed.add_option(q, "params/3fbl_<MODEL>.toml")
    _example(q, f"reflexwalk cpg speedmap hipB_SOLcst                 -> {SPEEDMAP_OUT}/3fbl_hipB_SOLcst.toml")

    from .fdb_min import fdb_min_search
    from .studies import configure_study_parsers

    configure_study_parsers(sub)
    fdb_min_search.configure_parser(sub)


def _models(args: argparse.Namespace) -> int:
    from ..resources import resolve_params
    from .model_files import base_name, reference_patterns, write_model_files
    from .runs import check_model_file

    out = Path(args.out or (project_dir() / "params" if args.update_committed else MODELS_OUT))
    committed.refuse_committed(out, args.update_committed)
    base = None
    command = f"reflexwalk cpg models --duration {args.duration:g}"  # the same header wherever it writes
    if args.base is not None:
        base = resolve_params(args.base)
        check_model_file(base)  # a mistake in it: one line naming it, before the reference walk
        command += f" --base {base_name(base)}"
    # without --base exactly the call it always was (the default reference walk, scenarios/walk_flat.toml's own file)
    ref = reference_patterns(duration_s=args.duration) if base is None else \
        reference_patterns(duration_s=args.duration, base=base)
    for path in write_model_files(out, ref, command):
        print(f"wrote {path}")
    print(f"omega = {ref.patterns.frequency_hz:.4f} Hz from {ref.patterns.n_cycles} gait cycles")
    return 0


def _passive(args: argparse.Namespace) -> int:
    from .passive import correlations, format_result
    from .runs import check_model_file, run, scenario_with

    check_model_file(Path(args.params))
    result = run(scenario_with(params_file=Path(args.params), duration_s=args.duration))
    if result.trace is None or result.fell:
        print(f"reflexwalk cpg passive: the walk did not complete: {result.stop_reason}", file=sys.stderr)
        return 1
    check = correlations(result.trace)
    text = format_result(check)
    print(text)
    if args.out:
        import json

        from ..runs.atomic import write_text_atomic

        worst, r = check.worst_muscle_pathway
        write_text_atomic(Path(args.out), json.dumps(
            {"params": str(args.params), "duration_s": args.duration, "passed": check.passed,
             "worst_muscle_pathway": worst, "worst_r": r, "correlation": check.correlation}, indent=2) + "\n")
    return 0 if check.passed else 1


def _speedmap(args: argparse.Namespace) -> int:
    import tomllib

    from ..errors import UserError
    from ..params import NON_FMU_TABLES, flatten
    from ..runs.atomic import write_text_atomic
    from .runs import check_model_file
    from .speed.speed_map import from_grid, with_speed_map

    grid = Path(args.grid) if args.grid else project_dir() / "studies" / f"cpg_grid_{args.model}" / "grid.csv"
    params = Path(args.params) if args.params else PARAMS_DIR / f"3fbl_{args.model}.toml"
    for path, what in ((grid, "grid study"), (params, "parameter file")):
        if not path.is_file():
            raise UserError(f"{path}: {what} not found")
    out = Path(args.out) if args.out else params if args.update_committed else \
        Path(SPEEDMAP_OUT) / f"3fbl_{args.model}.toml"
    committed.refuse_committed(out, args.update_committed)
    values = check_model_file(params)  # what the copy keeps: a mistake in it names this file, not the copy
    try:
        speed_map = from_grid(grid)
    except (KeyError, ValueError) as exc:
        raise UserError(f"{grid}: no speed map: {exc}") from None
    try:
        source = str(grid.resolve().relative_to(project_dir()))
    except ValueError:
        source = str(grid)
    speed_map = type(speed_map)(speed_map.speed_m_s, speed_map.omega_hz, speed_map.mu, source=source)
    text = with_speed_map(params.read_text(encoding="utf-8"), speed_map)
    try:
        kept = flatten({k: v for k, v in tomllib.loads(text).items() if k not in NON_FMU_TABLES})
    except tomllib.TOMLDecodeError:
        kept = {}
    if kept != values:
        raise UserError(f"{params}: its [speed_map] table could not be replaced without changing its other values; "
                        "move the table to the end of the file")
    write_text_atomic(out, text)
    low, high = speed_map.range_m_s
    print(f"{out}: speed map {low:.3f} .. {high:.3f} m/s through {len(speed_map.speed_m_s)} grid cells of {grid}")
    return 0


def run(args: argparse.Namespace) -> int:
    if args.cpg_command == "speedmap":
        return _speedmap(args)
    if args.cpg_command == "models":
        return _models(args)
    if args.cpg_command == "passive":
        return _passive(args)
    if args.cpg_command == "fdbmin":
        from .fdb_min.fdb_min_search import run as run_fdb_min

        return run_fdb_min(args)
    from .studies import run_study

    return run_study(args)


def main(argv: list[str] | None = None) -> int:
    """Stand-alone entry (until `cpg` is registered in reflexwalk.cli)."""
    p = argparse.ArgumentParser(prog="reflexwalk cpg", formatter_class=argparse.RawDescriptionHelpFormatter)
    configure_parser(p)
    return run(p.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
