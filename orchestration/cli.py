"""The `reflexwalk` command line: build, run, walk, report, compare, optimize.

Exit status: 0 success (a fall is a result, not an error), 1 differences found (compare) or a bug (with its
traceback), 2 a user mistake (one line naming the file, key or argument), 130 stopped by Ctrl-C, 143 by
SIGTERM (the output folder is then left as it was; docs/outputs.md).
"""

from __future__ import annotations

import argparse
import sys
import tomllib
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from . import __version__
from .errors import UserError

WALK_SCENARIO = "walk_flat"  # a shipped scenario (reflexwalk.resources)

EXAMPLES = """\
examples:
  reflexwalk walk                                   build if needed, walk 20 s on flat ground -> runs/walk/
  reflexwalk run scenarios/push.toml --out runs/push
  reflexwalk run walk_slopes --params fbl_paper/sol01  shipped scenario and parameter set by name -> runs/walk_slopes/
  reflexwalk init my_study                          copy the shipped scenarios/ and params/ into my_study/
  reflexwalk run scenarios/walk_slopes.toml --out runs/slopes --seed 3 --duration 30
  reflexwalk run scenarios/walk_flat.toml --out runs/k --set reflex.G_VAS=1.2 --set reflex.k_d=0.2
  reflexwalk report runs/push                       redraw report.png from trace.csv
  reflexwalk compare runs/a runs/b --json cmp.json  regression-compare two traces
  reflexwalk build                                  (re)build the controller FMU and print where it is
  reflexwalk build --platforms all                  the same FMU with Windows, macOS and Linux binaries
  reflexwalk build --fmi3                           also build/NeuromuscularController_fmi3.fmu (FMI 3.0)
  reflexwalk optimize studies/optimize/quick_fbl.toml --out runs/opt
  reflexwalk cpg models                             the 3FBL parameter files from the FBL walk -> runs/cpg_models/
  reflexwalk cpg grid hipA                          the omega x mu grid of 3FBL_hipA (Figure 8) -> runs/cpg_grid_hipA/
  reflexwalk robustness                             push and initial-speed sweeps -> runs/robustness/
"""


COMMAND_HELP = {
    "build": ("Build the controller FMU if its sources changed, and print where it is.",
              ("reflexwalk build", "reflexwalk build --platforms all --fmi3")),
    "run": ("Run one scenario and write its run folder: trace, provenance, summary and report.",
            ("reflexwalk run scenarios/push.toml --out runs/push",
             "reflexwalk run walk_slopes --params fbl_paper/sol01 --duration 10")),
    "walk": ("Walk on flat ground with the Geyer & Herr 2010 gains (building the FMU if needed).",
             ("reflexwalk walk", "reflexwalk walk --duration 5 --out runs/short")),
    "init": ("Copy the shipped scenarios and parameter files into a folder of your own, for editing.",
             ("reflexwalk init my_study",)),
    "report": ("Redraw a run folder's report.png from its trace.csv.",
               ("reflexwalk report runs/walk", "reflexwalk report runs/walk --norm schwartz2008")),
    "compare": ("Regression-compare two traces: a csv-compare tube per signal and the gait cycles.",
                ("reflexwalk compare runs/walk runs/k --json cmp.json",)),
    "optimize": ("Optimize the reflex parameters from a CONFIG file (PSO / CMA-ES on Dask).",
                 ("reflexwalk optimize studies/optimize/quick_fbl.toml --out runs/opt",)),
    "cpg": ("3FBL: learn the CPG shapes, check them and run the model studies (Dzeladini et al. 2014).",
            ("reflexwalk cpg models", "reflexwalk cpg grid hipB --n 5 --duration 10")),
    "robustness": ("Sweep trunk pushes and initial speeds of a gait, and tabulate which it survives.",
                   ("reflexwalk robustness", "reflexwalk robustness --duration 10 --out runs/rob10")),
    "animate": ("Film the walker of a run folder as an MP4 or GIF.",
                ("reflexwalk animate runs/walk", "reflexwalk animate runs/walk --out walk.gif --from 5 --to 10")),
    "view": ("Write a run folder's interactive page view.html (walker playback beside the plots).",
             ("reflexwalk view runs/walk",)),
    "reproduce": ("Put the seed paper's results beside this project's, one result or all.",
                  ("reflexwalk reproduce --list", "reflexwalk reproduce fig8 --quick --out runs/reproduce")),
    "export": ("Export the walker of a scenario for other FMI tools: body FMU, SSP package or one container FMU.",
               ("reflexwalk export ssp walk_flat --out walker.ssp",
                "reflexwalk export fmu walk_flat --out walker.fmu")),
}
"""Every subcommand's --help: the line that says what it does, then its examples (tests/orchestration/
test_cli_help.py walks them all)."""


def _describe(p: argparse.ArgumentParser, name: str) -> None:
    """The one-line description and the examples of `name` on its parser; the details the command's own module
    gives (its docstring) follow the line. A command missing from COMMAND_HELP keeps its own texts (and fails
    tests/orchestration/test_cli_help.py) rather than breaking the whole command line."""
    if name not in COMMAND_HELP:
        return
    line, examples = COMMAND_HELP[name]
    p.description = f"{line}\n\n{p.description.strip()}" if p.description else line
    own = f"\n\n{p.epilog}" if p.epilog else ""
    p.epilog = ("example:\n" if len(examples) == 1 else "examples:\n") + "".join(f"  {e}\n" for e in examples) + own
    p.formatter_class = argparse.RawDescriptionHelpFormatter


def _parse_set(items: Sequence[str]) -> dict[str, Any]:
    """`--set NAME=VALUE` -> {NAME: value}, VALUE read as a TOML value (1.2, 3, true)."""
    values: dict[str, Any] = {}
    for item in items:
        name, sep, text = item.partition("=")
        if not sep or not name.strip():
            raise UserError(f"--set {item!r}: expected NAME=VALUE, e.g. --set reflex.G_SOL=1.3")
        try:
            values[name.strip()] = tomllib.loads(f"v = {text.strip()}")["v"]
        except tomllib.TOMLDecodeError:
            raise UserError(f"--set {item!r}: {text!r} is not a number or true/false") from None
    return values


def _norm_label(summary: dict[str, Any]) -> str:
    block = summary.get("human_norm")
    return str(block.get("label")) if isinstance(block, dict) else "n/a"


def _symmetry_line(summary: dict[str, Any]) -> list[str]:
    """Left/right symmetry (reflexwalk.gait.symmetry, issue 17); nothing when the run has none."""
    sym = summary.get("gait_symmetry") or {}
    if not sym:
        return []
    from .gait import symmetry

    return [f"  left/right      {symmetry.describe(sym)}"]


def _print_summary(summary: dict[str, Any], out_dir: Path) -> None:
    def num(key: str, fmt: str = ".3f", unit: str = "") -> str:
        value = summary.get(key)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or value != value:
            return "n/a"
        return f"{value:{fmt}}{unit}"

    if summary.get("fell"):
        status = f"FELL at {num('fall_time_s', '.2f', ' s')}: {summary.get('fall_reason')}"
    elif summary.get("stop_reason"):
        status = f"STOPPED: {summary['stop_reason']}"
    else:
        status = f"walked {num('duration_s', '.1f', ' s')} without falling"
    corr = summary.get("joint_angle_correlation") or {}
    corr_text = ", ".join(f"{j} {v:.2f}" for j, v in corr.items() if isinstance(v, float) and v == v) or "n/a"
    lines = [
        status,
        f"  distance        {num('distance_m', '.2f', ' m')}",
        f"  steady speed    {num('steady_speed_m_s', '.3f', ' m/s')}",
        f"  stride          {num('stride_length_m', '.3f', ' m')} in {num('stride_time_s', '.3f', ' s')}"
        f" ({num('cadence_steps_per_min', '.0f', ' steps/min')}), duty factor {num('duty_factor', '.3f')}",
        f"  gait harmony    gr0 {num('gr0', '.2f')}, gr1 {num('gr1', '.2f')}, gr2 {num('gr2', '.2f')}"
        " (golden ratio 1.62)",
        f"  energy          {num('metabolic_energy_j', '.0f', ' J')}, CoT {num('cot_j_per_kg_m', '.2f', ' J/(kg m)')}",
        f"  vs human norm   {corr_text} (joint-angle correlation, {_norm_label(summary)})",
        *_symmetry_line(summary),
        f"  wall time       {num('wall_time_s', '.1f', ' s')} ({num('realtime_factor', '.1f', 'x real time')})",
        f"  outputs         {out_dir}/",
    ]
    print("\n".join(lines))


def cmd_build(args: argparse.Namespace) -> int:
    from reflexwalk.fmu_build import FmuBuildError, build_fmu

    from .resources import checkout_root, default_fmu_path, fmu_build_dir, shipped_fmu

    if args.platforms != "native":
        from reflexwalk.fmu_build.platforms import build_fmu_platforms, parse_platforms

        try:
            chosen = parse_platforms(args.platforms)
        except FmuBuildError as exc:
            raise UserError(f"--platforms: {exc}") from None
        print(build_fmu_platforms(fmu_build_dir(), chosen, force=args.force))
        if args.fmi3:
            from reflexwalk.fmu_build.fmi3 import build_fmu3_platforms

            print(build_fmu3_platforms(fmu_build_dir(), chosen, force=args.force))
        return 0
    path = build_fmu(fmu_build_dir(), force=True) if args.force else default_fmu_path()
    print(path)
    from .native.library import NativeUnavailable, build_library

    try:  # the master's compiled exchange step (docs/performance.md), beside the FMU; stdout stays the FMU path
        print(f"(the compiled exchange step: {build_library(force=args.force)})", file=sys.stderr)
    except NativeUnavailable as exc:
        print(f"(no compiled exchange step: {exc}; runs use the Python master)", file=sys.stderr)
    if args.fmi3:
        from reflexwalk.fmu_build.fmi3 import build_fmu3

        print(build_fmu3(fmu_build_dir(), force=args.force))
    if checkout_root() is None:
        how = "shipped in the wheel" if path == shipped_fmu() else "compiled from the shipped C sources"
        print(f"(the FMU every run uses: {how}; `reflexwalk build --force` compiles into {fmu_build_dir()})",
              file=sys.stderr)
    return 0


def cmd_init(args: argparse.Namespace) -> int:
    from .resources import params_dir, scenarios_dir
    from .runs.atomic import write_bytes_atomic
    from .runs.folder import check_folder_path

    check_folder_path(args.dir, args.dir, "expected a new folder for init")
    target = Path(args.dir)
    pairs = [(src, target / folder.name / src.relative_to(folder)) for folder in (scenarios_dir(), params_dir())
             for pattern in ("*", "*/*.toml", "*/README.md")  # the families of params/ (fbl_paper/) too
             for src in sorted(folder.glob(pattern)) if src.is_file()]
    existing = [str(dst) for _, dst in pairs if dst.exists()]
    if existing:
        raise UserError(f"{existing[0]}: already exists ({len(existing)} of the example files do); "
                        "choose a new DIR, nothing was copied")
    for src, dst in pairs:
        try:
            write_bytes_atomic(dst, src.read_bytes())
        except OSError as exc:  # e.g. no permission, a full disk: the user's place, not a bug
            raise UserError(f"{dst}: cannot write the copy of {src.name} ({exc.strerror})") from None
    print(f"copied {len(pairs)} files into {target}/scenarios and {target}/params; try:\n"
          f"  reflexwalk run {target / 'scenarios' / 'walk_slopes.toml'} --duration 5")
    return 0


def _run_and_write(scenario_path: str, out_dir: str, args: argparse.Namespace) -> int:
    """Check everything, probe --out, simulate, then replace the run folder whole (runs/folder.py)."""
    from .runs import interrupt
    from .runs.output import run_folder, write_run_folder
    from .runs.progress import heartbeat
    from .scenario import load_with_options
    from .simulation import RunInterrupted, simulate

    folder = run_folder(out_dir)
    scenario = load_with_options(scenario_path, duration_s=getattr(args, "duration", None),
                                 seed=getattr(args, "seed", None), params=getattr(args, "params", None))
    overrides = _parse_set(getattr(args, "set", None) or [])
    folder.probe()
    try:
        simulated = [0.0]  # off a terminal: a line every 20 s with the simulated time and the time left

        def walked(seconds: float) -> None:
            simulated[0] = seconds

        with heartbeat(f"reflexwalk {args.command}: {scenario.name}",
                       done=lambda: (simulated[0], scenario.duration_s)):
            result = simulate(scenario, overrides=overrides, progress=True if sys.stderr.isatty() else walked,
                              master=getattr(args, "master", "native"))
    except RunInterrupted as stop:
        if not getattr(args, "keep_partial", False):
            print(f"reflexwalk {args.command}: {stop.result.stop_reason}; {out_dir} is left as it was",
                  file=sys.stderr)
            return interrupt.exit_status()
        try:
            write_run_folder(folder, stop.result, title=scenario.name, norm=args.norm)
        except KeyboardInterrupt:
            return _stopped_while_writing(args, folder, out_dir, "the partial run")
        print(f"reflexwalk {args.command}: {stop.result.stop_reason}; the partial run is in {out_dir} "
              "(summary.json: complete = false)", file=sys.stderr)
        return interrupt.exit_status()
    try:
        summary = write_run_folder(folder, result, title=scenario.name, norm=args.norm)
        _print_summary(summary, Path(out_dir))
        if getattr(args, "animate", False) and result.trace is not None and len(result.trace.time) > 1:
            from .visual.cli import animate_run  # issue 14

            print(f"  animation       {animate_run(Path(out_dir), progress=sys.stderr.isatty())}")
    except KeyboardInterrupt:
        return _stopped_while_writing(args, folder, out_dir, "the complete new run")
    return 0


def _stopped_while_writing(args: argparse.Namespace, folder: Any, out_dir: str, what: str) -> int:
    """Ctrl-C or SIGTERM once the run was over: say which of the two states DIR is in (runs/folder.py)."""
    from .runs import interrupt

    signal_name = interrupt.received() or "SIGINT"
    if folder.written:
        state = f"{out_dir} holds {what}"
    else:
        state = f"{out_dir} is left as it was"
    print(f"reflexwalk {args.command}: stopped by {signal_name} while writing the run; {state}", file=sys.stderr)
    return interrupt.exit_status()


def cmd_run(args: argparse.Namespace) -> int:
    out = args.out if args.out is not None else str(Path("runs") / Path(args.scenario).name.removesuffix(".toml"))
    return _run_and_write(args.scenario, out, args)


def cmd_walk(args: argparse.Namespace) -> int:
    return _run_and_write(WALK_SCENARIO, args.out, args)


def cmd_report(args: argparse.Namespace) -> int:
    from .runs.output import regenerate_report

    run_dir = Path(args.run_dir)
    if "\0" in args.run_dir or not (run_dir / "trace.csv").is_file():
        raise UserError(f"{args.run_dir}: no trace.csv here; expected the output folder of `reflexwalk run`")
    print(regenerate_report(run_dir, norm=args.norm))
    return 0


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The whole command line, or with `command` (what main() finds in argv) that command's options only: the
    other commands are listed with their help line but their modules are not imported (they were a fifth of a
    `reflexwalk run`'s start-up)."""
    parser = argparse.ArgumentParser(
        prog="reflexwalk",
        description="Reflex-based (Geyer & Herr 2010) and CPG-extended (Dzeladini et al. 2014) human walking: "
        "a controller FMU co-simulated with an exudyn body at 1 ms.",
        epilog=EXAMPLES,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"reflexwalk {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("build", help="build the controller FMU if needed and print where it is")
    p.add_argument("--force", action="store_true", help="rebuild even if nothing changed")
    p.add_argument("--platforms", default="native", metavar="LIST",
                   help="'native' (default, CMake with the system compiler), 'all' (linux64, aarch64-linux, "
                        "win64, darwin64, aarch64-darwin, cross-compiled with zig) or a comma-separated list")
    p.add_argument("--fmi3", action="store_true",
                   help="also build the FMI 3.0 twin build/NeuromuscularController_fmi3.fmu")
    p.set_defaults(func=cmd_build)

    def run_options(p: argparse.ArgumentParser) -> None:
        p.add_argument("--params", metavar="FILE", help="controller parameter file or shipped name, e.g. "
                       "fbl_paper/sol01 (replaces the scenario's)")
        p.add_argument("--duration", type=float, metavar="S", help="simulated time in seconds")
        p.add_argument("--seed", type=int, metavar="N", help="seed (selects the random terrain)")
        p.add_argument("--set", action="append", metavar="NAME=VALUE",
                       help="set one FMU parameter on top of the parameter file (repeatable)")
        p.add_argument("--keep-partial", action="store_true",
                       help="on Ctrl-C, write the partial run to DIR marked complete = false "
                            "(default: DIR is left as it was)")
        p.add_argument("--animate", action="store_true", help="also write DIR/walk.mp4 (reflexwalk animate)")
        p.add_argument("--master", choices=("native", "python"), default="native",
                       help="exchange step: native (compiled, the default) or python (the readable reference "
                            "path; the same trace bit for bit, slower)")
        norm_option(p)

    def norm_option(p: argparse.ArgumentParser) -> None:
        from .gait.norms import DEFAULT_NORM, NORM_LABELS

        p.add_argument("--norm", choices=sorted(NORM_LABELS), default=DEFAULT_NORM,
                       help="human reference of summary.json and report.png: " +
                       "; ".join(f"{k} = {v}" for k, v in NORM_LABELS.items()) + " (default %(default)s)")

    p = sub.add_parser("run", help="run a scenario file")
    p.add_argument("scenario", metavar="SCENARIO", help="scenario TOML file, or the name of a shipped one "
                   "(e.g. walk_flat, walk_slopes, push; an unknown name lists them all)")
    p.add_argument("--out", metavar="DIR", help="output folder, replaced whole when the run is written "
                   "(docs/outputs.md; default runs/<scenario name>)")
    run_options(p)
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("walk", help="the main job: build if needed and walk on flat ground")
    p.add_argument("--out", default="runs/walk", metavar="DIR", help="output folder (default runs/walk)")
    run_options(p)
    p.set_defaults(func=cmd_walk)

    p = sub.add_parser("init", help="copy the shipped scenarios and parameter files into DIR for editing")
    p.add_argument("dir", metavar="DIR", help="folder to create (scenarios/ and params/ go inside)")
    p.set_defaults(func=cmd_init)

    p = sub.add_parser("report", help="regenerate a run's report.png from its trace.csv")
    p.add_argument("run_dir", metavar="RUN_DIR")
    norm_option(p)
    p.set_defaults(func=cmd_report)

    for name, module in MODULE_COMMANDS:
        if command is None or command == name:
            _add_module_command(sub, name, module)
        else:
            sub.add_parser(name, help=name)  # listed in --help (with COMMAND_HELP's line); never parsed
    for name, p in sub.choices.items():
        _describe(p, name)
    for listed in sub._choices_actions:  # `reflexwalk --help` lists each command with its own line's words
        if listed.dest not in COMMAND_HELP:
            continue
        line = COMMAND_HELP[listed.dest][0].rstrip(".")
        listed.help = line[0].lower() + line[1:] if line[1:2].islower() else line
    return parser


# Subcommands implemented in their own modules: each module provides configure_parser(p, name) or
# configure_parser(p), and run(args) (or sets func itself); their help lines are COMMAND_HELP's.
MODULE_COMMANDS = (
    ("compare", "reflexwalk.compare"),
    ("optimize", "reflexwalk.optimize.cli"),
    ("cpg", "reflexwalk.cpg.cli"),
    ("robustness", "reflexwalk.robustness"),
    ("export", "reflexwalk.export.cli"),
    ("animate", "reflexwalk.visual.cli"),  # issue 14: animate, view, reproduce
    ("view", "reflexwalk.visual.cli"),
    ("reproduce", "reflexwalk.reproduce.cli"),
)


def _add_module_command(sub: Any, name: str, module: str) -> None:
    import importlib

    mod = importlib.import_module(module)
    p = sub.add_parser(name, help=name, formatter_class=argparse.RawDescriptionHelpFormatter)
    if hasattr(mod, "COMMANDS"):  # a module with several commands (visual.cli)
        mod.configure_parser(p, name)
    else:
        mod.configure_parser(p)
        p.set_defaults(func=mod.run)


def _command_in(argv: Sequence[str]) -> str | None:
    """The subcommand main() will run: the first argument that is not an option (None for `--help` alone)."""
    known = {name for name, _ in MODULE_COMMANDS} | set(COMMAND_HELP)
    for arg in argv:
        if not arg.startswith("-"):
            return arg if arg in known else None
    return None


def main(argv: Sequence[str] | None = None) -> int:
    from .runs import interrupt

    with interrupt.installed():  # first, so that Ctrl-C while the modules load is a clean stop too
        command = "reflexwalk"
        try:
            arguments = sys.argv[1:] if argv is None else list(argv)
            args = build_parser(_command_in(arguments)).parse_args(arguments)
            args.argv = arguments  # a stopped study's "continue with" line
            command = f"reflexwalk {args.command}"
            return int(args.func(args) or 0)
        except UserError as exc:
            print(f"{command}: error: {exc}", file=sys.stderr)
            return 2
        except KeyboardInterrupt:
            print(f"{command}: stopped by {interrupt.received() or 'SIGINT'}", file=sys.stderr)
            return interrupt.exit_status()


if __name__ == "__main__":
    sys.exit(main())
