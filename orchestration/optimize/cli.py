"""`reflexwalk optimize CONFIG --out DIR [--scheduler ADDRESS] [--resume]`.

The lead's `reflexwalk.cli` wires this in with `configure_parser` and `run`; `main` runs it standalone
(`python -m reflexwalk.optimize.cli`). Mistakes in the CONFIG or the run folder print one line and exit 2;
Ctrl-C or SIGTERM exits 130 and says what was saved: a checkpoint (continue with --resume; from the first
generation when none was complete) or nothing yet (run the command again).
"""

from __future__ import annotations

import argparse
import logging
import signal
import sys
import threading
from pathlib import Path

from ..errors import UserError
from ..runs.folder import check_folder_path
from .config import load_config
from .dask_pool import DEFAULT_DASHBOARD, check_dashboard_address

EXIT_USER_ERROR = 2
EXIT_INTERRUPTED = 130


def configure_parser(p: argparse.ArgumentParser) -> None:
    p.add_argument("config", type=Path, metavar="CONFIG", help="optimization config (TOML), see docs/optimize.md")
    p.add_argument("--out", type=Path, required=True, metavar="DIR",
                   help="run folder: history.jsonl, checkpoint.json, best.toml, convergence.png")
    p.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="address of a running Dask scheduler (default: an embedded LocalCluster, one worker "
                        "process per core)")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="worker processes of the embedded cluster (default: number of cores)")
    p.add_argument("--resume", action="store_true", help="continue the run in DIR from its checkpoint")
    p.add_argument("--dashboard", metavar="HOST:PORT", default=None,
                   help=f"where the embedded cluster's Dask dashboard listens (default {DEFAULT_DASHBOARD}: this "
                        "machine only, a free port); it has no authentication, so another address exposes it")


def _log_to_stderr() -> None:
    """Warnings of the run (failed evaluations, restarted workers) go to stderr, once."""
    logger = logging.getLogger("reflexwalk.optimize")
    if not logger.handlers:
        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(logging.Formatter("%(levelname)s: %(message)s"))
        logger.addHandler(handler)
        logger.setLevel(logging.INFO)
        logger.propagate = False


def _interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


def _dashboard(args: argparse.Namespace) -> str:
    """The checked --dashboard address; only the embedded cluster has one to place."""
    value = getattr(args, "dashboard", None)
    if value is None:
        return DEFAULT_DASHBOARD
    if args.scheduler is not None:
        raise UserError(f"--dashboard {value}: only for the embedded cluster; the scheduler at {args.scheduler} "
                        "serves its own dashboard")
    return check_dashboard_address(value)


def _interrupted(out: Path) -> str:
    """What an interrupt left in the run folder, and how to go on from there (issue 28)."""
    from .run_folder import RunFolder

    try:
        done = int(RunFolder(out).read_checkpoint()["generations_done"])
    except (UserError, OSError, KeyError, TypeError, ValueError):
        return (f"interrupted before anything was saved in {out}; run the same command again to start from the "
                "beginning")
    if done == 0:
        return (f"interrupted in generation 1, before any generation was saved; --resume starts it from the "
                f"beginning (run folder {out})")
    return f"interrupted; continue with --resume ({done} complete generations are saved in {out})"


def run(args: argparse.Namespace) -> int:
    from .run import optimize

    _log_to_stderr()
    # `kill` (SIGTERM) stops like Ctrl-C: the cluster shuts down, the last complete generation stays checkpointed.
    in_main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _interrupt) if in_main_thread else None
    try:
        config = load_config(args.config)
        check_folder_path(str(args.out), f"--out {args.out}", "expected a run folder")
        dashboard = _dashboard(args)
        if args.workers is not None and args.workers < 1:
            raise UserError(f"--workers {args.workers}: expected at least 1")
        result = optimize(config, args.out, scheduler=args.scheduler, n_workers=args.workers,
                          resume=args.resume, on_generation=lambda report: print(report.line(), flush=True),
                          dashboard_address=dashboard)
    except UserError as exc:
        print(f"reflexwalk optimize: {exc}", file=sys.stderr)
        return EXIT_USER_ERROR
    except KeyboardInterrupt:
        print(f"reflexwalk optimize: {_interrupted(args.out)}", file=sys.stderr)
        return EXIT_INTERRUPTED
    finally:
        if in_main_thread:
            signal.signal(signal.SIGTERM, previous)
    print(f"best: stage {result.best.stage} ({result.best.stage_name}) value {result.best.value:.6g}; "
          f"parameters in {result.out_dir / 'best.toml'}")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="reflexwalk optimize", description=__doc__.splitlines()[0])
    configure_parser(parser)
    return run(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())
