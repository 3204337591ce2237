"""`reflexwalk animate RUN_DIR` and `reflexwalk view RUN_DIR` (docs/visual.md)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..errors import UserError
from ..runs.output import ANIMATION_MP4, VIEW_HTML


def configure_animate(p: argparse.ArgumentParser) -> None:
    p.description = ("The walker of a run folder as a video: body at its true proportions, terrain, ground-force "
                     "arrows, muscles coloured by activation, time stamp; the camera follows the hip.")
    p.add_argument("run_dir", metavar="RUN_DIR", help="output folder of `reflexwalk run`")
    p.add_argument("--out", metavar="FILE", help="walk.mp4 (default, in RUN_DIR) or a .gif")
    p.add_argument("--from", dest="t_from", type=float, metavar="T", help="start time (s)")
    p.add_argument("--to", dest="t_to", type=float, metavar="T", help="end time (s)")
    p.add_argument("--speed", type=float, default=0.5, help="playback speed x real time (default 0.5)")
    p.add_argument("--fps", type=float, default=25.0, help="frames per second of the video (default 25)")
    p.add_argument("--size", default="960x540", metavar="WxH", help="frame size in pixels (default 960x540)")


def _size(text: str) -> tuple[int, int]:
    w, sep, h = text.lower().partition("x")
    try:
        size = (int(w), int(h))
    except ValueError:
        size = (0, 0)
    if not sep or not (64 <= size[0] <= 4096 and 64 <= size[1] <= 4096):
        raise UserError(f"--size {text!r}: expected WIDTHxHEIGHT in pixels, each 64..4096, e.g. 960x540")
    return size


def animate_run(run_dir: Path, out: Path | None = None, *, t_from: float | None = None, t_to: float | None = None,
                speed: float = 0.5, fps: float = 25.0, size: tuple[int, int] = (960, 540),
                progress: bool = True) -> Path:
    """Write the video of a run folder; returns its path."""
    from .animate import WalkerFigure, write_video
    from .geometry import frame_times, walker_frames
    from .run_folder import load_run

    if not (0.01 <= speed <= 100):
        raise UserError(f"--speed {speed!r}: expected a playback factor in [0.01, 100]")
    if not (1 <= fps <= 120):
        raise UserError(f"--fps {fps!r}: expected 1..120 frames per second")
    out = Path(out) if out is not None else Path(run_dir) / ANIMATION_MP4
    if out.suffix.lower() not in (".mp4", ".gif"):
        raise UserError(f"--out {out}: expected a .mp4 or .gif file name")
    run = load_run(run_dir)
    try:
        times = frame_times(run.trace, fps, speed, t_from, t_to)
    except ValueError as exc:
        raise UserError(f"--from/--to: {exc}") from None
    figure = WalkerFigure(walker_frames(run.trace, times), run.terrain, run.title, size)
    try:
        return write_video(out, figure, fps=fps, progress=progress)
    finally:
        figure.close()


def run_animate(args: argparse.Namespace) -> int:
    path = animate_run(Path(args.run_dir), Path(args.out) if args.out else None, t_from=args.t_from, t_to=args.t_to,
                       speed=args.speed, fps=args.fps, size=_size(args.size), progress=sys.stderr.isatty())
    print(path)
    return 0


def configure_view(p: argparse.ArgumentParser) -> None:
    p.description = ("RUN_DIR/view.html: one self-contained page (no server, no network) with walker playback "
                     "(play/pause, time slider) synchronised with plots of recorded channels, the summary and "
                     "the provenance.")
    p.add_argument("run_dir", metavar="RUN_DIR", help="output folder of `reflexwalk run`")
    p.add_argument("--out", metavar="FILE", help="output page (default RUN_DIR/view.html)")
    p.add_argument("--channel", action="append", default=[], metavar="NAME",
                   help="also plot this recorded channel over time (repeatable; see docs/outputs.md)")
    p.add_argument("--fps", type=float, default=20.0, help="walker frames per simulated second (default 20)")


def run_view(args: argparse.Namespace) -> int:
    from .view import write_view

    out = Path(args.out) if args.out else Path(args.run_dir) / VIEW_HTML
    print(write_view(Path(args.run_dir), out, channels=args.channel, fps=args.fps))
    return 0


COMMANDS = (("animate", configure_animate, run_animate), ("view", configure_view, run_view))


def configure_parser(p: argparse.ArgumentParser, name: str) -> None:
    """The options of the visual subcommand `name` of the `reflexwalk` parser."""
    for command, configure, func in COMMANDS:
        if command == name:
            configure(p)
            p.set_defaults(func=func)
