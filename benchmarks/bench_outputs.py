"""Benchmark of the outputs a user waits for after a walk: `reflexwalk animate` and `reflexwalk view` of a 20 s run
(issue 26 item 5: animate under 30 s, view under 10 s and at most 4 MB, on an idle machine).

    .venv/bin/python benchmarks/bench_outputs.py [--run RUN_DIR] [--repeats 3] [--baseline REV]

Without --run it first walks scenarios/walk_flat.toml for 20 s into a temporary folder. Each command runs as the
user runs it (a fresh `reflexwalk` process, start-up included); the medians of --repeats runs are printed with
the wall time, the CPU time of the process and its children (ffmpeg included) and the output size in MB.

Wall times depend on the load of the machine (printed before and after). `--baseline REV` also runs the visual
package of git revision REV (its orchestration/visual/ loaded in place of today's, everything else today's),
alternating with the current one, and prints the ratios old / new of the medians: that ratio, and the CPU
times, move much less with the load than the wall times do.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
TARGETS = {"animate": 30.0, "view": 10.0}  # s, idle machine
VIEW_MAX_MB = 4.0

# runs a command of a visual package copied to PACKAGE_DIR, as reflexwalk.visual_base (relative imports resolve
# against today's reflexwalk)
BASELINE_RUNNER = """
import sys, types, importlib
import reflexwalk
package = types.ModuleType("reflexwalk.visual_base")
package.__path__ = [sys.argv[1]]
sys.modules["reflexwalk.visual_base"] = package
cli = importlib.import_module("reflexwalk.visual_base.cli")
from pathlib import Path
command, run_dir, out = sys.argv[2:5]
if command == "animate":
    cli.animate_run(Path(run_dir), Path(out), progress=False)
else:
    importlib.import_module("reflexwalk.visual_base.view").write_view(Path(run_dir), Path(out))
"""


def _timed(cmd: list[str]) -> tuple[float, float]:
    """(wall s, CPU s of the process and its children) of one command."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, cwd=REPO)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def _command(which: str, command: str, run_dir: Path, out: Path, baseline_dir: Path | None) -> list[str]:
    if which == "baseline":
        assert baseline_dir is not None
        return [sys.executable, "-c", BASELINE_RUNNER, str(baseline_dir), command, str(run_dir), str(out)]
    return [sys.executable, "-m", "reflexwalk.cli", command, str(run_dir), "--out", str(out)]


def _extract_baseline(rev: str, into: Path) -> Path:
    """orchestration/visual/ of git revision `rev` as plain files in `into`."""
    names = subprocess.run(["git", "ls-tree", "--name-only", f"{rev}:orchestration/visual"], check=True,
                           capture_output=True, text=True, cwd=REPO).stdout.split()
    for name in names:
        if name.endswith(".py"):
            text = subprocess.run(["git", "show", f"{rev}:orchestration/visual/{name}"], check=True,
                                  capture_output=True, text=True, cwd=REPO).stdout
            (into / name).write_text(text, encoding="utf-8")
    return into


def _frames(run_dir: Path) -> int:
    """Frames of `animate` at its defaults (25 fps at half speed: 50 frames per simulated second)."""
    from reflexwalk.runs.trace_io import read_trace
    from reflexwalk.visual.geometry import frame_times

    return len(frame_times(read_trace(run_dir / "trace.csv"), 25.0, 0.5))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--run", type=Path, help="run folder to show (default: a fresh 20 s walk_flat run)")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--baseline", metavar="REV", help="also time orchestration/visual of this git revision")
    parser.add_argument("--only", choices=("animate", "view"), help="time one command only")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        run_dir = args.run
        if run_dir is None:
            run_dir = tmp / "walk"
            subprocess.run([sys.executable, "-m", "reflexwalk.cli", "run", "scenarios/walk_flat.toml", "--out",
                            str(run_dir), "--duration", "20"], check=True, stdout=subprocess.DEVNULL, cwd=REPO)
        baseline_dir = None
        if args.baseline:
            baseline_dir = _extract_baseline(args.baseline, Path(tempfile.mkdtemp(dir=tmp)))
        sides = ["current", *(["baseline"] if baseline_dir else [])]
        commands = [args.only] if args.only else ["animate", "view"]
        results: dict[tuple[str, str], dict[str, list[float]]] = {
            (side, c): {"wall": [], "cpu": [], "mb": []} for side in sides for c in commands}
        load_before = os.getloadavg()
        for _ in range(args.repeats):
            for command in commands:
                for side in sides:  # alternating, so both sides see the same load
                    out = tmp / f"{side}.{'mp4' if command == 'animate' else 'html'}"
                    wall, cpu = _timed(_command(side, command, run_dir, out, baseline_dir))
                    r = results[(side, command)]
                    r["wall"].append(wall)
                    r["cpu"].append(cpu)
                    r["mb"].append(out.stat().st_size / 1e6)
        load_after = os.getloadavg()
        frames = _frames(run_dir)
    print(f"run {run_dir}: {frames} animate frames; {args.repeats} repeats; load average "
          f"{load_before[0]:.2f} before, {load_after[0]:.2f} after (targets hold for an idle machine)")
    for command in commands:
        for side in sides:
            r = results[(side, command)]
            wall, cpu, mb = (statistics.median(r[k]) for k in ("wall", "cpu", "mb"))
            line = (f"{command:<8} {side:<9} wall median {wall:6.1f} s (min {min(r['wall']):.1f}, max "
                    f"{max(r['wall']):.1f})  CPU {cpu:6.1f} s  {mb:5.2f} MB")
            if command == "animate":
                line += f"  {1000 * cpu / frames:5.1f} ms CPU per frame"
            if side == "current":
                ok = wall < TARGETS[command] and (command != "view" or mb <= VIEW_MAX_MB)
                line += f"  target < {TARGETS[command]:g} s" + (f", <= {VIEW_MAX_MB:g} MB" if command == "view" else "")
                line += ": met" if ok else f": not met at load {load_after[0]:.1f}"
            print(line)
        if baseline_dir:
            old, new = results[("baseline", command)], results[("current", command)]
            print(f"{command:<8} old / new: wall {statistics.median(old['wall']) / statistics.median(new['wall']):.1f}x"
                  f", CPU {statistics.median(old['cpu']) / statistics.median(new['cpu']):.1f}x"
                  f", size {statistics.median(old['mb']) / statistics.median(new['mb']):.1f}x")


if __name__ == "__main__":
    main()
