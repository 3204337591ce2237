"""`reflexwalk reproduce`: the seed paper's results, each beside this project's (docs/reproduction.md).

    reflexwalk reproduce --list                          the reproducible results
    reflexwalk reproduce NAME --out DIR [--quick]        one result -> DIR/RESULT.md, figure (PNG, SVG), CSV
    reflexwalk reproduce all --out DIR [--quick]         every result, and DIR/reproduction.md
    reflexwalk reproduce all --docs                      ... and docs/reproduction.md

Heavy results (Table 4, Figures 6 and 8) run on the Dask pool (`--scheduler ADDRESS`, or a local cluster of
`--workers` processes) and resume after an interruption (cells.csv in the result folder). `all --resume` keeps
results already done in their folder, in whichever mode they were run (the table says which).

Ctrl-C or SIGTERM stops with one line that says what was kept and the command that continues: `all` keeps the
results it finished (continue with `--resume`), a heavy result its walked cells (the same command continues).
"""

from __future__ import annotations

import argparse
import json
import shlex
import subprocess
import sys
import time
from pathlib import Path

from ..errors import UserError
from ..resources import project_dir
from ..runs import interrupt
from ..runs.partial import command_line
from .core import Context, Outcome, Row
from .registry import BY_NAME, RESULTS
from .report import STATUS_JSON, Done, reproduction_markdown, write_result

DOCS = project_dir() / "docs" / "reproduction.md"


def configure_parser(p: argparse.ArgumentParser) -> None:
    p.description = __doc__
    p.add_argument("name", nargs="?", metavar="NAME", help="a result (see --list) or 'all'")
    p.add_argument("--list", action="store_true", help="name every reproducible result")
    p.add_argument("--out", default="runs/reproduce", metavar="DIR", help="output folder (default runs/reproduce)")
    p.add_argument("--quick", action="store_true", help="short walks, coarse grids (under a minute per result)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="Dask scheduler for heavy results (default: local)")
    p.add_argument("--workers", type=int, default=1, metavar="N", help="local Dask workers (default 1)")
    p.add_argument("--from-studies", action="store_true",
                   help="table4, fig6, fig8: read the committed full studies (studies/cpg_*) instead of walking")
    p.add_argument("--resume", action="store_true",
                   help="all: keep results already done in their folder (full or quick; the table says which)")
    p.add_argument("--docs", action="store_true", help="all: also write docs/reproduction.md")


def _git() -> str:
    done = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=project_dir(), capture_output=True, text=True)
    return done.stdout.strip() if done.returncode == 0 else "unknown"


def reproduce(name: str, out: Path, *, quick: bool, scheduler: str | None = None, workers: int = 1,
              studies: bool = False) -> Done:
    result = BY_NAME[name]
    out.mkdir(parents=True, exist_ok=True)
    start = time.monotonic()
    ctx = Context(out, quick and not studies, scheduler, workers, studies=studies)
    outcome = result.run(ctx)
    outcome.notes += ctx.notes
    done = Done(result, outcome, ctx.mode, time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), _git(),
                time.monotonic() - start)
    write_result(out, done)
    return done


def _load_done(name: str, out: Path, quick: bool) -> Done | None:
    """A finished result rebuilt from its status.json (for `all --resume`); with --quick only a quick one."""
    path = out / STATUS_JSON
    if not path.exists():
        return None
    status = json.loads(path.read_text(encoding="utf-8"))
    mode = status.get("mode", "quick" if status.get("quick") else "full")
    if quick and mode != "quick":
        return None
    rows = []
    for r in status["rows"]:
        row = Row.__new__(Row)
        row.key, row.detail = r["key"], r["detail"]
        from .core import paper_values

        row.paper, row.verdict = paper_values()[r["key"]], r["verdict"]
        row.project = _Text(r["project"])
        rows.append(row)
    return Done(BY_NAME[name], Outcome(rows, list(status.get("notes", []))), mode, status["when"], status["git"],
                status["wall_s"])


class _Text(str):
    """A project value read back from status.json (already formatted)."""


def _print(done: Done) -> None:
    for row in done.outcome.rows:
        print(f"  {row.paper['quantity'][:70]:70s} paper {row.paper_text():>14s}  project {row.project_text():>14s}"
              f"  {row.verdict}")


def run(args: argparse.Namespace) -> int:
    if args.list:
        for r in RESULTS:
            print(f"{r.name:11s} {r.source:34s} {r.title}")
        return 0
    if not args.name:
        raise UserError("expected a result NAME or 'all' (see `reflexwalk reproduce --list`)")
    if args.name != "all" and args.name not in BY_NAME:
        raise UserError(f"{args.name!r}: not a reproducible result; expected one of {', '.join(BY_NAME)} or all")
    if args.workers < 1:
        raise UserError(f"--workers {args.workers}: expected at least 1")
    out = Path(args.out)
    names = list(BY_NAME) if args.name == "all" else [args.name]
    done: list[Done] = []
    try:
        _run_results(args, out, names, done)
    except KeyboardInterrupt:
        print(_stopped_line(args, out, names, done), file=sys.stderr)
        return interrupt.exit_status()
    if args.name == "all":
        from ..runs.atomic import write_text_atomic

        command = "reflexwalk reproduce " + shlex.join(sys.argv[2:] if len(sys.argv) > 2 else ["all"])
        text = reproduction_markdown(done, command)
        write_text_atomic(out / "reproduction.md", text)
        if args.docs:
            write_text_atomic(DOCS, text)
            print(f"wrote {DOCS}")
    return 0


def _run_results(args: argparse.Namespace, out: Path, names: list[str], done: list[Done]) -> None:
    """Run (or, with --resume, keep) each named result, appending it to `done` as it finishes."""
    for name in names:
        folder = out / name if args.name == "all" else out
        previous = _load_done(name, folder, args.quick) if args.resume else None
        studies = args.from_studies and BY_NAME[name].heavy
        if args.from_studies and not studies and args.name != "all":
            raise UserError(f"--from-studies: {name} has no committed study; run it without --from-studies")
        d = previous or reproduce(name, folder, quick=args.quick, scheduler=args.scheduler, workers=args.workers,
                                  studies=studies)
        print(f"{name}: {folder / 'RESULT.md'}{' (kept)' if previous else ''}")
        _print(d)
        done.append(d)


def _stopped_line(args: argparse.Namespace, out: Path, names: list[str], done: list[Done]) -> str:
    """The one line of a stopped `reproduce`: what is kept and the command that continues."""
    head = f"reflexwalk reproduce: stopped by {interrupt.received() or 'SIGINT'}"
    again = command_line(getattr(args, "argv", None) or ["reproduce", *names])
    if args.name != "all":
        if BY_NAME[args.name].heavy and any(out.glob("*.csv")):
            return f"{head}; the cells walked so far are kept in {out}; continue with: {again}"
        return f"{head}; {out} holds no new result; start again with: {again}"
    head += f" after {len(done)}/{len(names)} results"
    if not done:
        return f"{head}; nothing to keep; start again with: {again}"
    return f"{head}, kept in {out}; continue with: {again} --resume"
