"""`reflexwalk cpg ...`: the 3FBL commands (docs/cpg.md).

    reflexwalk cpg models   [--out params]           FBL reference walk -> params/3fbl_<model>.toml
    reflexwalk cpg passive  [--params FILE]          section 3.2.1 check (predictor vs feedback r >= 0.98)
    reflexwalk cpg grid     MODEL [--out DIR]        omega x mu 11 x 11 grid on Dask -> grid.csv + heat maps
    reflexwalk cpg replacement [--out DIR]           beta sweep per pathway -> feedback sensitivity table
    reflexwalk cpg alpha    [--out DIR]              alpha sweeps, cst and osc -> Figure 6 plots
    reflexwalk cpg transition [--out DIR]            speed-transition scenario -> speed over time plot
    reflexwalk cpg fdbmin   [--base FILE]            fdb_min procedure (--kinds osc_first) -> params/3fbl_fdb_min*.toml
    reflexwalk cpg speedmap MODEL [--grid CSV]       measured speed map from the grid -> [speed_map] of the params
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..resources import params_dir, project_dir

PARAMS_DIR = params_dir()  # the shipped parameter sets (read)


def configure_parser(p: argparse.ArgumentParser) -> None:
    p.description = __doc__
    sub = p.add_subparsers(dest="cpg_command", metavar="COMMAND", required=True)

    q = sub.add_parser("models", help="write params/3fbl_<model>.toml from the FBL reference walk")
    q.add_argument("--out", default=str(project_dir() / "params"), metavar="DIR",
                   help="output folder (default params/ of the checkout, else of the current folder)")
    q.add_argument("--duration", type=float, default=30.0, metavar="S", help="reference walk length (30 s)")

    q = sub.add_parser("passive", help="run the CPGs without acting and correlate them with the feedbacks")
    q.add_argument("--params", default=str(PARAMS_DIR / "3fbl_passive.toml"), metavar="FILE")
    q.add_argument("--duration", type=float, default=20.0, metavar="S")

    q = sub.add_parser("speedmap", help="write the model's measured speed map (from its grid.csv) into its params")
    q.add_argument("model", metavar="MODEL", help="3FBL model name: params/3fbl_<MODEL>.toml")
    q.add_argument("--grid", metavar="CSV", help="grid study (default studies/cpg_grid_<MODEL>/grid.csv)")
    q.add_argument("--params", metavar="FILE", help="parameter file to update (default params/3fbl_<MODEL>.toml)")

    from .fdb_min import fdb_min_search
    from .studies import configure_study_parsers

    configure_study_parsers(sub)
    fdb_min_search.configure_parser(sub)


def _models(args: argparse.Namespace) -> int:
    from .model_files import reference_patterns, write_model_files

    ref = reference_patterns(duration_s=args.duration)
    command = f"reflexwalk cpg models --duration {args.duration:g}"
    for path in write_model_files(Path(args.out), ref, command):
        print(f"wrote {path}")
    print(f"omega = {ref.patterns.frequency_hz:.4f} Hz from {ref.patterns.n_cycles} gait cycles")
    return 0


def _passive(args: argparse.Namespace) -> int:
    from .passive import correlations, format_result
    from .runs import run, scenario_with

    result = run(scenario_with(params_file=Path(args.params), duration_s=args.duration))
    if result.trace is None or result.fell:
        print(f"reflexwalk cpg passive: the walk did not complete: {result.stop_reason}", file=sys.stderr)
        return 1
    check = correlations(result.trace)
    print(format_result(check))
    return 0 if check.passed else 1


def _speedmap(args: argparse.Namespace) -> int:
    from ..errors import UserError
    from ..runs.atomic import write_text_atomic
    from .speed.speed_map import from_grid, with_speed_map

    grid = Path(args.grid) if args.grid else project_dir() / "studies" / f"cpg_grid_{args.model}" / "grid.csv"
    params = Path(args.params) if args.params else PARAMS_DIR / f"3fbl_{args.model}.toml"
    for path, what in ((grid, "grid study"), (params, "parameter file")):
        if not path.is_file():
            raise UserError(f"{path}: {what} not found")
    try:
        speed_map = from_grid(grid)
    except (KeyError, ValueError) as exc:
        raise UserError(f"{grid}: no speed map: {exc}") from None
    try:
        source = str(grid.resolve().relative_to(project_dir()))
    except ValueError:
        source = str(grid)
    speed_map = type(speed_map)(speed_map.speed_m_s, speed_map.omega_hz, speed_map.mu, source=source)
    write_text_atomic(params, with_speed_map(params.read_text(encoding="utf-8"), speed_map))
    low, high = speed_map.range_m_s
    print(f"{params}: speed map {low:.3f} .. {high:.3f} m/s through {len(speed_map.speed_m_s)} grid cells of {grid}")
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
