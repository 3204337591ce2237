"""Robustness of a reference gait (issue 4): a push sweep on the trunk and an initial-speed sweep.

The GH2010 hand-tuned gait has a small basin of attraction (docs/walking.md, robustness), so one run proves little;
this study runs the scenario under every perturbation and reports which ones it survives.

    reflexwalk robustness [--out runs/robustness] [--scenario walk_flat] [--workers 2] [--duration 20]
    reflexwalk robustness --update-committed         maintainers: rewrite studies/robustness/ (committed)

Writes `robustness.csv` (one row per run) and `robustness.md` (the tables the docs quote). Ctrl-C or SIGTERM
keeps the finished runs in `robustness.partial.json`; `--resume` walks only the rest.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import io
import math
import multiprocessing
import signal
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from reflexwalk.mechanics import Push

from .errors import UserError
from .resources import project_dir, resolve_scenario, scenarios_dir
from .runs import committed, interrupt
from .runs.atomic import write_bytes_atomic
from .runs.folder import OutputFolder
from .runs.partial import PartialRows, command_line
from .runs.progress import Progress
from .scenario import duration_problem, load_scenario
from .simulation import default_fmu_path, simulate

PUSH_FORCES_N = (-200.0, -150.0, -100.0, -75.0, -50.0, -25.0, 25.0, 50.0, 75.0, 100.0, 150.0, 200.0)
PUSH_START_S = 8.0  # well inside the steady gait of the 20 s reference run
PUSH_DURATION_S = 0.2
INITIAL_SPEEDS = (1.0, 1.1, 1.2, 1.25, 1.3, 1.35, 1.4, 1.5, 1.6)
DEFAULT_OUT = "runs/robustness"
COMMITTED_OUT = "studies/robustness"


@dataclasses.dataclass(frozen=True)
class Case:
    study: str
    value: float  # push force (N) or initial speed (m/s)

    @property
    def key(self) -> str:
        return f"{self.study} {self.value!r}"


CASES = tuple([Case("push", f) for f in PUSH_FORCES_N] + [Case("initial_speed", v) for v in INITIAL_SPEEDS])


def _run_case(args: tuple[str, Case, str, float]) -> dict[str, Any]:
    scenario_path, case, fmu_path, duration = args
    scenario = dataclasses.replace(load_scenario(Path(scenario_path)), duration_s=duration)
    if case.study == "push":
        scenario = dataclasses.replace(
            scenario, pushes=(Push(force_n=case.value, start_s=PUSH_START_S, duration_s=PUSH_DURATION_S),))
    else:
        scenario = dataclasses.replace(
            scenario, initial=dataclasses.replace(scenario.initial, forward_speed_mps=case.value))
    s = simulate(scenario, fmu_path=Path(fmu_path), record=False).summary
    return {
        "study": case.study,
        "value": case.value,
        "fell": s["fell"],
        "fall_time_s": s["fall_time_s"],
        "fall_reason": s["fall_reason"],
        "steady_speed_m_s": s["steady_speed_m_s"],
        "stride_length_m": s["stride_length_m"],
    }


def _worker_init() -> None:
    """A worker leaves Ctrl-C to the main process (which stops the pool) and ends quietly on SIGTERM."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def run_cases(cases: list[Case], scenario_path: Path, workers: int = 2,
              duration: float = 20.0) -> Iterator[tuple[Case, dict[str, Any]]]:
    """(case, row) as each walk finishes, on `workers` processes; closing the iterator stops the workers."""
    fmu = str(default_fmu_path())
    jobs = [(str(scenario_path), c, fmu, duration) for c in cases]
    pool = multiprocessing.get_context("fork").Pool(workers, initializer=_worker_init)
    try:
        for index, row in pool.imap_unordered(_indexed_case, list(enumerate(jobs))):
            yield cases[index], row
        pool.close()
    finally:
        pool.terminate()
        pool.join()


def _indexed_case(job: tuple[int, tuple[str, Case, str, float]]) -> tuple[int, dict[str, Any]]:
    return job[0], _run_case(job[1])


def run_study(scenario_path: Path, workers: int = 2, duration: float = 20.0) -> list[dict[str, Any]]:
    """Every case, rows in the order of CASES."""
    rows = {case.key: row for case, row in run_cases(list(CASES), scenario_path, workers, duration)}
    return [rows[c.key] for c in CASES]


def _fmt(value: Any, fmt: str) -> str:
    return format(value, fmt) if isinstance(value, float) and math.isfinite(value) else "-"


def to_markdown(rows: list[dict[str, Any]], scenario_path: Path, duration: float) -> str:
    out = [f"Scenario `{scenario_path.name}`, {duration:g} s per run.\n"]
    out.append(f"Push on the trunk (HAT centre of mass), horizontal, {PUSH_DURATION_S:g} s from t = "
               f"{PUSH_START_S:g} s (forward positive):\n")
    out.append("| force (N) | impulse (N s) | outcome | steady speed (m/s) |\n|---|---|---|---|")
    for r in (r for r in rows if r["study"] == "push"):
        outcome = f"falls at {r['fall_time_s']:.2f} s" if r["fell"] else "walks on"
        out.append(f"| {r['value']:+.0f} | {r['value'] * PUSH_DURATION_S:+.0f} | {outcome} | "
                   f"{_fmt(r['steady_speed_m_s'], '.3f')} |")
    out.append("\nInitial forward speed (all other initial conditions as in the scenario):\n")
    out.append("| initial speed (m/s) | outcome | steady speed (m/s) | stride length (m) |\n|---|---|---|---|")
    for r in (r for r in rows if r["study"] == "initial_speed"):
        outcome = f"falls at {r['fall_time_s']:.2f} s" if r["fell"] else "walks"
        out.append(f"| {r['value']:.2f} | {outcome} | {_fmt(r['steady_speed_m_s'], '.3f')} | "
                   f"{_fmt(r['stride_length_m'], '.3f')} |")
    return "\n".join(out) + "\n"


def configure_parser(parser: argparse.ArgumentParser) -> None:
    parser.description = __doc__
    parser.add_argument("--out", metavar="DIR", help=f"output folder, replaced whole when the study ends "
                        f"(default {DEFAULT_OUT}; with --update-committed {COMMITTED_OUT})")
    parser.add_argument("--scenario", type=Path, default=scenarios_dir() / "walk_flat.toml", metavar="FILE",
                        help="scenario file or shipped name (default walk_flat)")
    parser.add_argument("--workers", type=int, default=2, metavar="N", help="parallel processes (default 2)")
    parser.add_argument("--duration", type=float, default=20.0, metavar="S",
                        help="simulated seconds per run (default 20)")
    parser.add_argument("--resume", action="store_true",
                        help="walk only the runs a stopped study did not finish (DIR/robustness.partial.json)")
    committed.add_option(parser, COMMITTED_OUT)


OUTPUT_FILES = ("robustness.csv", "robustness.md")
PARTIAL = "robustness"


def run(args: argparse.Namespace) -> int:
    args.scenario = resolve_scenario(args.scenario)
    update = getattr(args, "update_committed", False)
    out = args.out or str(project_dir() / COMMITTED_OUT if update else DEFAULT_OUT)
    committed.refuse_committed(out, update)
    folder = OutputFolder(out, owned=lambda name: name in OUTPUT_FILES or name == f"{PARTIAL}.partial.json")
    load_scenario(args.scenario)  # a mistake in it: one line now, not one per worker later
    if args.workers < 1:
        raise UserError(f"--workers {args.workers}: expected at least 1")
    problem = duration_problem(args.duration)
    if problem:
        raise UserError(f"--duration {args.duration!r}: {problem}")
    partial = PartialRows(folder, PARTIAL, {"scenario": str(args.scenario), "duration_s": args.duration})
    done = partial.load(getattr(args, "resume", False))
    folder.probe()
    todo = [c for c in CASES if c.key not in done]
    try:
        with Progress(len(CASES), "reflexwalk robustness", done=len(CASES) - len(todo)) as progress:
            for case, row in run_cases(todo, args.scenario, args.workers, args.duration):
                done[case.key] = row
                progress.update()
    except KeyboardInterrupt:
        print(partial.stop("reflexwalk robustness", len(CASES), "runs", command_line(getattr(args, "argv", []))),
              file=sys.stderr)
        return interrupt.exit_status()
    rows = [done[c.key] for c in CASES]
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(rows[0]), lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    markdown = to_markdown(rows, args.scenario, args.duration)

    def fill(tmp: Path) -> None:
        write_bytes_atomic(tmp / "robustness.csv", buffer.getvalue().encode())
        write_bytes_atomic(tmp / "robustness.md", markdown.encode())

    folder.write(fill)  # the folder is replaced whole (reflexwalk.runs.folder), the partial file with it
    print(markdown)
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="reflexwalk robustness", formatter_class=argparse.RawDescriptionHelpFormatter)
    configure_parser(parser)
    args = parser.parse_args(argv)
    args.argv = ["robustness", *(sys.argv[1:] if argv is None else argv)]
    return run(args)


if __name__ == "__main__":
    raise SystemExit(main())
