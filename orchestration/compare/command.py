"""``reflexwalk compare BASE NEW``: tube comparison of every common signal, plus gait cycles for walks.

Exit codes: 0 all comparisons pass, 1 differences found, 2 unusable input or not comparable (one line on
stderr). Not comparable: time ranges that differ by more than one sample at either end, or a trace whose run
folder says the run is not complete (summary.json or trace.json `complete = false`); `--overlap` compares the
common time range instead. A run folder's metadata (summary.json, trace.json) that cannot be read as a JSON
object is unusable input. The tube itself (tube.py) is csv-compare's, unchanged; it is run both ways (NEW in
BASE's tube and BASE in NEW's), so a glitch is caught whichever trace has it. A selected channel that only one
trace has is a difference, in either order, unless it is excluded by name (``--exclude``).
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from reflexwalk.compare.gait import CycleTolerances, GaitComparison, compare_walks, is_walk, symmetry_lines
from reflexwalk.compare.golden import select_columns
from reflexwalk.compare.tube import DEFAULT_TOLERANCE, TubeResult, compare_signal
from reflexwalk.errors import UserError
from reflexwalk.runs.atomic import json_safe, write_text_atomic
from reflexwalk.runs.folder import OutputFolder
from reflexwalk.runs.trace_io import Trace, TraceError, read_trace

TRACE_FILE_IN_RUN_DIR = "trace.csv"
METADATA_FILES = ("summary.json", "trace.json")  # beside trace.csv in a run folder (runs/output.py)
EXIT_PASSED, EXIT_DIFFERENT, EXIT_UNUSABLE = 0, 1, 2


class UnusableInput(Exception):
    """A user mistake or unusable trace; the message is printed as one line and the exit code is 2."""


@dataclass
class Comparison:
    base: Trace
    new: Trace
    tolerance: float
    signals: dict[str, TubeResult]  # valid: NEW inside BASE's tube and BASE inside NEW's (r.reverse)
    gait: GaitComparison | None
    notes: list[str]
    missing_in_new: list[str] = field(default_factory=list)  # selected BASE channels NEW lacks: a difference
    missing_in_base: list[str] = field(default_factory=list)  # selected NEW channels BASE lacks: a difference
    excluded: list[str] = field(default_factory=list)  # left out by name (--exclude)
    human_norm: dict[str, object] | None = None  # BASE and NEW against the human norm (compare/norm.py)

    @property
    def skipped(self) -> list[str]:
        """Channels that were not compared: one-sided or excluded."""
        return sorted(self.missing_in_new + self.missing_in_base + self.excluded)

    @property
    def passed(self) -> bool:
        return (all(r.valid for r in self.signals.values()) and not self.missing_in_new
                and not self.missing_in_base and (self.gait is None or self.gait.passed))

    def as_json(self) -> dict[str, object]:
        return {
            "signals": {n: r.as_json() for n, r in self.signals.items()},
            "passed": self.passed,
            "tolerance": self.tolerance,
            "base": self.base.source,
            "new": self.new.source,
            "skipped_signals": self.skipped,
            "one_sided_signals": {"missing_in_new": self.missing_in_new, "missing_in_base": self.missing_in_base},
            "excluded_signals": self.excluded,
            "cycles": self.gait.as_json() if self.gait is not None else None,
            "notes": self.notes,
            "human_norm": self.human_norm,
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
    if "\0" in argument:
        raise UnusableInput(f"{argument!r}: a path cannot contain a NUL character")
    try:
        return read_trace(resolve_trace_path(argument))
    except TraceError as error:
        raise UnusableInput(str(error)) from None


def read_metadata(path: Path) -> dict[str, object]:
    """A run folder's summary.json or trace.json; a truncated or unreadable one is unusable input (a run
    whose provenance is lost cannot be trusted to be the run it claims to be)."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        raise UnusableInput(f"{path}: truncated or unreadable ({error}); expected the run's metadata as a "
                            "JSON object") from None
    if not isinstance(data, dict):
        raise UnusableInput(f"{path}: holds a JSON {type(data).__name__}; expected the run's metadata as a "
                            "JSON object")
    complete = data.get("complete", True)
    if not isinstance(complete, bool):
        raise UnusableInput(f"{path}: complete = {complete!r}; expected true or false")
    return data


def incomplete_run(trace_path: Path) -> str | None:
    """Why the run that wrote `trace_path` is incomplete, from the summary.json and trace.json beside it
    (both are checked to be readable); None if it is complete or nothing says otherwise (a bare CSV, or a
    folder written before the metadata said so)."""
    if trace_path.name != TRACE_FILE_IN_RUN_DIR:
        return None
    for name in METADATA_FILES:
        path = trace_path.parent / name
        if not path.exists():
            continue
        data = read_metadata(path)
        if data.get("complete") is False:
            return f"{path} says complete = false ({data.get('stop_reason') or 'interrupted'})"
    return None


def sample_interval(trace: Trace) -> float:
    """The trace's typical time step (median), 0 for a single sample."""
    return float(np.median(np.diff(trace.time))) if len(trace.time) > 1 else 0.0


def range_mismatch(base: Trace, new: Trace) -> str | None:
    """Why the time ranges cannot be compared whole: an end differs by more than one sample (the larger
    of the two sample intervals; half a step more absorbs rounding of the times themselves)."""
    step = max(sample_interval(base), sample_interval(new))
    slack = 1.5 * step if step > 0 else 0.0
    ends = (("starts", base.time[0], new.time[0]), ("ends", base.time[-1], new.time[-1]))
    for word, b, n in ends:
        if abs(float(b) - float(n)) > slack:
            return (f"BASE {base.source} {word} at {float(b):.6g} s, NEW {new.source} at {float(n):.6g} s "
                    f"(more than one sample, {step:.3g} s, apart)")
    return None


def overlap(base: Trace, new: Trace) -> tuple[Trace, Trace]:
    """Both traces cut to their common time range (`--overlap`)."""
    t0, t1 = max(base.time[0], new.time[0]), min(base.time[-1], new.time[-1])
    if not t0 <= t1:
        raise UnusableInput(f"no common time: BASE {base.source} covers [{base.time[0]}, {base.time[-1]}] s, "
                            f"NEW {new.source} [{new.time[0]}, {new.time[-1]}] s")

    def cut(trace: Trace) -> Trace:
        keep = (trace.time >= t0) & (trace.time <= t1)
        return Trace(time=trace.time[keep], names=trace.names, values=trace.values[keep], source=trace.source)

    return cut(base), cut(new)


def is_report_file(name: str) -> bool:
    """What `compare --report DIR` writes (and may therefore replace)."""
    if name in ("index.html", "interactive.html"):
        return True
    return name.endswith(".png") and name.startswith(("tube_", "cycle_"))


def compare_traces(base: Trace, new: Trace, *, tolerance: float = DEFAULT_TOLERANCE,
                   patterns: list[str] | None = None, cycles: bool | None = None,
                   cycle_tolerances: CycleTolerances | None = None, allow_overlap: bool = False,
                   exclude: list[str] | None = None) -> Comparison:
    """Tube verdict per selected common signal; gait cycles if ``cycles`` (None: when both are walks).

    A signal is valid when NEW lies in BASE's tube (csv-compare's verdict and counts) and BASE in NEW's
    (``TubeResult.reverse``). Selected channels that one trace lacks are differences, unless named in
    ``exclude``. Traces whose time ranges differ by more than one sample are not comparable (UnusableInput)
    unless ``allow_overlap``: then both are cut to their common range first, and a note says so.
    """
    mismatch = range_mismatch(base, new)
    range_note = []
    if mismatch and not allow_overlap:
        raise UnusableInput(f"not comparable: {mismatch}; compare the common range with --overlap")
    if mismatch:
        base, new = overlap(base, new)
        range_note = [f"compared on the common time range [{base.time[0]:.6g}, {base.time[-1]:.6g}] s only "
                      f"(--overlap): {mismatch}"]
    excluded = sorted(set(exclude or []))
    unknown = [n for n in excluded if not base.has(n) and not new.has(n)]
    if unknown:
        raise UnusableInput(f"--exclude {unknown[0]}: no such signal in BASE {base.source} or NEW {new.source}; "
                            "expected the exact name of a column")
    common = [n for n in base.names if new.has(n) and n not in excluded]
    missing_in_new = [n for n in select_columns(base.names, patterns) if not new.has(n) and n not in excluded]
    missing_in_base = [n for n in select_columns(new.names, patterns) if not base.has(n) and n not in excluded]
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
    notes = range_note
    signals = {n: _both_ways(n, base, new, tolerance) for n in selected}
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
    return Comparison(base=base, new=new, tolerance=tolerance, signals=signals, gait=gait, notes=notes,
                      missing_in_new=missing_in_new, missing_in_base=missing_in_base, excluded=excluded)


def _both_ways(name: str, base: Trace, new: Trace, tolerance: float) -> TubeResult:
    """csv-compare's verdict (NEW in BASE's tube), made symmetric: a glitch in BASE widens BASE's own tube
    and hides there, but it lies outside NEW's tube."""
    forward = compare_signal(name, base.time, base[name], new.time, new[name], tolerance)
    reverse = compare_signal(name, new.time, new[name], base.time, base[name], tolerance)
    return replace(forward, valid=forward.valid and reverse.valid, reverse=reverse)


def _names(names: list[str], limit: int = 10) -> str:
    return ", ".join(names[:limit]) + (f", ... ({len(names) - limit} more)" if len(names) > limit else "")


def summary_lines(result: Comparison) -> list[str]:
    failed = [r for r in result.signals.values() if not r.valid]
    lines = [f"tube (tolerance {result.tolerance}): {len(result.signals) - len(failed)} of "
             f"{len(result.signals)} signals valid"]
    for r in sorted(failed, key=lambda r: -max(r.max_error, r.reverse.max_error if r.reverse else 0.0))[:20]:
        line = (f"  {r.name}: invalid, {r.n_errors} of {r.n_compared} NEW samples outside BASE's tube, "
                f"largest error {r.max_error:.6g}")
        if r.reverse is not None and not r.reverse.valid:
            line += (f"; {r.reverse.n_errors} of {r.reverse.n_compared} BASE samples outside NEW's tube, "
                     f"largest error {r.reverse.max_error:.6g}")
        lines.append(line)
    if len(failed) > 20:
        lines.append(f"  ... and {len(failed) - 20} more invalid signals")
    for word, names in (("NEW", result.missing_in_new), ("BASE", result.missing_in_base)):
        if names:
            lines.append(f"missing in {word}: {len(names)} signals ({_names(names)}); a difference "
                         "(--exclude NAME leaves a signal out)")
    if result.excluded:
        lines.append(f"excluded (--exclude): {_names(result.excluded)}")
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
    if result.human_norm is not None:
        from reflexwalk.compare.norm import norm_lines

        lines += norm_lines(result.human_norm)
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
    p.add_argument("--exclude", nargs="+", metavar="NAME", default=[],
                   help="leave these signals out by exact name; without it, a selected signal that only one "
                        "trace has is a difference")
    p.add_argument("--cycles", action="store_true",
                   help="require the gait-cycle comparison (default: done when both traces are walks)")
    p.add_argument("--overlap", action="store_true",
                   help="compare traces of different time ranges, or of incomplete runs, on their common range "
                        "(default: not comparable, exit 2)")
    p.add_argument("--json", type=Path, metavar="FILE", help="write the verdicts as JSON")
    p.add_argument("--report", metavar="DIR", help="write an HTML report with plots (the folder is replaced whole)")
    from reflexwalk.gait.norms import DEFAULT_NORM, NORM_LABELS

    p.add_argument("--norm", choices=sorted(NORM_LABELS), default=DEFAULT_NORM,
                   help="human reference for the BASE/NEW norm figures of walks (default %(default)s, adults; "
                        "schwartz2008 = children)")


def run(args: argparse.Namespace) -> int:
    try:
        if not 0.0 <= args.tolerance <= 1.0:
            raise UnusableInput(f"--tolerance {args.tolerance} is out of range; expected a relative width in [0, 1]")
        report = (OutputFolder(args.report, owned=is_report_file, what="--report")
                  if args.report is not None else None)
        if args.json is not None and ("\0" in str(args.json) or args.json.is_dir() or not str(args.json).strip()):
            raise UnusableInput(f"--json {str(args.json)!r}: expected a file name")
        base, new = load(args.base), load(args.new)
        overlap_ok = getattr(args, "overlap", False)
        for word, argument in (("BASE", args.base), ("NEW", args.new)):
            why = incomplete_run(resolve_trace_path(argument))
            if why and not overlap_ok:
                raise UnusableInput(f"not comparable: {word} comes from an incomplete run: {why}; "
                                    "compare what it has with --overlap")
        if report is not None:
            report.probe()
        result = compare_traces(base, new, tolerance=args.tolerance, patterns=args.signals,
                                cycles=True if args.cycles else None, allow_overlap=overlap_ok,
                                exclude=getattr(args, "exclude", []))
        if result.gait is not None:
            from reflexwalk.compare.norm import compare_norm

            result.human_norm = compare_norm(base, new, getattr(args, "norm", "bovi2011"))
        for line in summary_lines(result):
            print(line)
        if args.json is not None:
            write_text_atomic(args.json, json.dumps(json_safe(result.as_json()), indent=2) + "\n")
        if args.report is not None:
            from reflexwalk.compare.report import write_report  # matplotlib only when asked for

            def fill(tmp: Path) -> Path:
                return write_report(result, tmp)

            report.write(fill)
            print(f"report: {report.target / 'index.html'}")
    except (UnusableInput, UserError) as error:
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
