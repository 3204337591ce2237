"""`reflexwalk export body|ssp|fmu SCENARIO --out FILE`: the walker of one scenario as standard FMI artefacts
(docs/fmu_walker.md). A scenario the body FMU cannot represent is refused with one line naming the feature."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ..errors import UserError

KINDS: dict[str, tuple[str, str, str]] = {
    "body": ("Export the body of a scenario as an FMI 2.0 Co-Simulation FMU (pythonfmu).", "body.fmu",
             "reflexwalk export body walk_flat --out body.fmu"),
    "ssp": ("Export controller FMU + body FMU, connected at 1 ms, as an SSP 1.0 package.", "walker.ssp",
            "reflexwalk export ssp walk_flat --out walker.ssp"),
    "fmu": ("Export the whole walker as one container FMU (controller + body coupled inside at 1 ms).",
            "walker.fmu", "reflexwalk export fmu walk_flat --out walker.fmu"),
}
"""kind: (its --help line, the default --out, its example)."""


def configure_parser(p: argparse.ArgumentParser) -> None:
    p.description = ("The body FMU needs Python with numpy and exudyn in the process that runs it (fmpy, "
                     "libcosimpy); see docs/fmu_walker.md.")
    sub = p.add_subparsers(dest="kind", required=True, metavar="KIND")
    for kind, (line, default_out, example) in KINDS.items():
        q = sub.add_parser(kind, help=line[0].lower() + line[1:].rstrip("."), description=line,
                           epilog=f"example:\n  {example}\n", formatter_class=argparse.RawDescriptionHelpFormatter)
        q.add_argument("scenario", metavar="SCENARIO", help="scenario TOML file, or the name of a shipped one")
        q.add_argument("--out", default=default_out, metavar="FILE", help=f"file to write (default {default_out})")
        q.add_argument("--params", metavar="FILE", help="controller parameter file or shipped name (replaces the "
                       "scenario's)")
        q.add_argument("--seed", type=int, metavar="N", help="seed (selects the random terrain)")
        q.add_argument("--duration", type=float, metavar="S", help="stop time of the default experiment")


def _scenario(args: argparse.Namespace) -> Any:
    from ..scenario import load_with_options

    return load_with_options(args.scenario, duration_s=args.duration, seed=args.seed, params=args.params)


def run(args: argparse.Namespace) -> int:
    from ..resources import default_fmu_path
    from .body_fmu import build_body_fmu, check_exportable
    from .container import build_container_fmu
    from .ssp import build_ssp

    scenario = _scenario(args)
    check_exportable(scenario)  # before the controller FMU is built
    out = Path(args.out)
    if out.is_dir():
        raise UserError(f"--out {args.out}: is a folder; expected a file name such as {KINDS[args.kind][1]}")
    builders: dict[str, Callable[[], Path]] = {
        "body": lambda: build_body_fmu(scenario, out),
        "ssp": lambda: build_ssp(scenario, out, default_fmu_path()),
        "fmu": lambda: build_container_fmu(scenario, out, default_fmu_path()),
    }
    written = builders[args.kind]()
    if args.kind == "ssp":
        _warn_about_libcosim(scenario)
    print(written)
    return 0


def _warn_about_libcosim(scenario: Any) -> None:
    """One line on stderr when the parameter set sets Enumeration parameters, which libcosim drops."""
    import sys

    from ..fmu_interface import read_interface
    from ..params import check_params
    from ..resources import default_fmu_path
    from .ssp import enumeration_parameters_set

    fmu = default_fmu_path()
    names = enumeration_parameters_set(check_params(scenario.params, read_interface(fmu), str(scenario.name)), fmu)
    if names:
        print(f"reflexwalk export: warning: {len(names)} Enumeration parameters of {scenario.params_file.name} are "
              f"set away from their defaults ({', '.join(names[:3])}{', ...' if len(names) > 3 else ''}); the SSV "
              "carries them, but libcosim ignores Enumeration variables and runs with their defaults",
              file=sys.stderr)
