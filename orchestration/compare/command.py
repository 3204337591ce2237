"""``reflexwalk compare BASE NEW``: tube comparison of every common signal, plus gait cycles for walks.

Exit codes: 0 all comparisons pass, 1 differences found, 2 unusable input (one line on stderr).
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass
from pathlib import Path

from reflexwalk.compare.gait import CycleTolerances, GaitComparison, compare_walks, is_walk, symmetry_lines
from reflexwalk.compare.golden import select_columns
from reflexwalk.compare.tube import DEFAULT_TOLERANCE, TubeResult, compare_signal
from reflexwalk.runs.atomic import json_safe, write_text_atomic
from reflexwalk.runs.trace_io import Trace, TraceError, read_trace

TRACE_FILE_IN_RUN_DIR = "trace.csv"
EXIT_PASSED, EXIT_DIFFERENT, EXIT_UNUSABLE = 0, 1, 2


class UnusableInput(Exception):
    """A user mistake or unusable trace; the message is printed as one line and the exit code is 2."""


@dataclass
class Comparison:
    base: Trace
    new: Trace
    tolerance: float
    signals: dict[str, TubeResult]
    skipped: list[str]  # BASE columns NEW lacks
    gait: GaitComparison | None
    notes: list[str]

    @property
    def passed(self) -> bool:
        return all(r.valid for r in self.signals.values()) and (self.gait is None or self.gait.passed)

    def as_json(self) -> dict[str, object]:
        return {
            "signals": {n: r.as_json() for n, r in self.signals.items()},
            "passed": self.passed,
            "tolerance": self.tolerance,
            "base": self.base.source,
            "new": self.new.source,
            "skipped_signals": self.skipped,
            "cycles": self.gait.as_json() if self.gait is not None else None,
            "notes": self.notes,
        }


def resolve_trace_path(argument: str) -> Path:
    """A trace CSV, or a run directory containing trace.csv."""
    path = Path(argument)
    if path.is_dir():
        inner = path / TRACE_FILE_IN_RUN_DIR
        if not inner.is_file():
            raise UnusableInput(f"{path}: a directory without {TRACE_FILE_IN_RUN_DIR}; expected a trace CSV "
                                "or a run directory containing one")
        return inner
    if not path.exists():
        raise UnusableInput(f"{path}: no such file or directory; expected a trace CSV or a run directory")
    return path


def load(argument: str) -> Trace:
    try:
        return read_trace(resolve_trace_path(argument))
    except TraceError as error:
        raise UnusableInput(str(error)) from None


def compare_traces(base: Trace, new: Trace, *, tolerance: float = DEFAULT_TOLERANCE,
                   patterns: list[str] | None = None, cycles: bool | None = None,
                   cycle_tolerances: CycleTolerances | None = None) -> Comparison:
    """Tube verdict per selected common signal; gait cycles if ``cycles`` (None: when both are walks)."""
    common = [n for n in base.names if new.has(n)]
    skipped = [n for n in base.names if not new.has(n)]
    if not common:
        raise UnusableInput(f"no common signals: BASE {base.source} has {base.names[:5]}..., NEW {new.source} "
                            f"has {new.names[:5]}...; expected some columns with the same names")
    selected = select_columns(common, patterns)
    if not selected:
        raise UnusableInput(f"no common signal matches --signals {' '.join(patterns or [])} "
                            f"({len(common)} common signals, e.g. {', '.join(common[:5])})")
    if not (new.time[0] <= base.time[-1]):
        raise UnusableInput(f"no common time: NEW {new.source} starts at {new.time[0]} s, after BASE "
                            f"{base.source} ends at {base.time[-1]} s")
    notes = [f"{len(skipped)} BASE signals are missing in NEW and were skipped"] if skipped else []
    signals = {n: compare_signal(n, base.time, base[n], new.time, new[n], tolerance) for n in selected}
    gait = None
    walks = is_walk(base) and is_walk(new)
    if cycles or (cycles is None and walks):
        try:
            gait = compare_walks(base, new, selected, cycle_tolerances)
        except ValueError as error:
            raise UnusableInput(f"--cycles: {error}") from None
        notes += gait.notes
    elif cycles is None:
        notes.append("gait-cycle comparison skipped: the traces are not both walks (ground forces of both "
                     "feet with complete cycles)")
    return Comparison(base=base, new=new, tolerance=tolerance, signals=signals, skipped=skipped, gait=gait,
                      notes=notes)


def summary_lines(result: Comparison) -> list[str]:
    failed = [r for r in result.signals.values() if not r.valid]
    lines = [f"tube (tolerance {result.tolerance}): {len(result.signals) - len(failed)} of "
             f"{len(result.signals)} signals valid"]
    for r in sorted(failed, key=lambda r: -r.max_error)[:20]:
        lines.append(f"  {r.name}: invalid, {r.n_errors} of {r.n_compared} samples outside the tube, "
                     f"largest error {r.max_error:.6g}")
    if len(failed) > 20:
        lines.append(f"  ... and {len(failed) - 20} more invalid signals")
    if result.gait is not None:
        g = result.gait
        bad = [c for c in g.channels.values() if not c.passed]
        lines.append(f"gait cycles: {len(g.channels) - len(bad)} of {len(g.channels)} channels inside the band"
                     f" (cycles BASE {sum(len(v) for v in g.base_walk.spans.values())}, NEW "
                     f"{sum(len(v) for v in g.new_walk.spans.values())})")
        for c in bad[:20]:
            lines.append(f"  {c.name}: {c.n_outside_band} of 101 points outside the band, RMSE {c.rmse:.4g}, "
                         f"max difference {c.max_difference:.4g}")
        for m in g.metrics.values():
            lines.append(f"  {m.name}: BASE {m.base:.5g}, NEW {m.new:.5g}, relative difference "
                         f"{m.relative_difference:.3g} (tolerance {m.tolerance}) {'ok' if m.passed else 'FAILED'}")
        for e in g.events:
            lines.append(f"  {e.side} {e.kind}: {e.n_base} BASE / {e.n_new} NEW events, largest time difference "
                         f"{e.max_abs_difference:.4g} s {'ok' if e.passed else 'FAILED'}")
        lines += symmetry_lines(g)
    lines += [f"note: {n}" for n in result.notes]
    lines.append("PASSED" if result.passed else "DIFFERENCES FOUND")
    return lines


def configure_parser(p: argparse.ArgumentParser) -> None:
    p.description = ("Regression comparison of two traces: csv-compare tube per signal, and gait cycles "
                     "when both traces are walks. Exit 0 all pass, 1 differences, 2 unusable input.")
    p.add_argument("base", metavar="BASE", help="reference trace CSV or run directory with trace.csv")
    p.add_argument("new", metavar="NEW", help="trace CSV or run directory to check against BASE")
    p.add_argument("--tolerance", type=float, default=DEFAULT_TOLERANCE,
                   help="relative tube width in time, csv-compare's meaning (default %(default)s)")
    p.add_argument("--signals", nargs="+", metavar="PATTERN",
                   help="compare only signals matching these shell patterns, e.g. 'left.*' trunk.pitch")
    p.add_argument("--cycles", action="store_true",
                   help="require the gait-cycle comparison (default: done when both traces are walks)")
    p.add_argument("--json", type=Path, metavar="FILE", help="write the verdicts as JSON")
    p.add_argument("--report", type=Path, metavar="DIR", help="write an HTML report with plots")


def run(args: argparse.Namespace) -> int:
    try:
        if not 0.0 <= args.tolerance <= 1.0:
            raise UnusableInput(f"--tolerance {args.tolerance} is out of range; expected a relative width in [0, 1]")
        base, new = load(args.base), load(args.new)
        result = compare_traces(base, new, tolerance=args.tolerance, patterns=args.signals,
                                cycles=True if args.cycles else None)
        for line in summary_lines(result):
            print(line)
        if args.json is not None:
            write_text_atomic(args.json, json.dumps(json_safe(result.as_json()), indent=2) + "\n")
        if args.report is not None:
            from reflexwalk.compare.report import write_report  # matplotlib only when asked for

            index = write_report(result, args.report)
            print(f"report: {index}")
    except UnusableInput as error:
        print(f"reflexwalk compare: error: {error}", file=sys.stderr)
        return EXIT_UNUSABLE
    except OSError as error:
        print(f"reflexwalk compare: error: {error}", file=sys.stderr)
        return EXIT_UNUSABLE
    return EXIT_PASSED if result.passed else EXIT_DIFFERENT


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="reflexwalk compare")
    configure_parser(parser)
    return run(parser.parse_args(argv))
