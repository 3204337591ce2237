"""`reflexwalk run` as a user runs it, against another checkout: whole processes, alternating, median of pairs.

Each pair runs `reflexwalk run SCENARIO --duration D --out DIR` once with this checkout and once with the other
(old, new, old, new, ...), each in a fresh Python process that imports `reflexwalk` from its own tree (start-up,
the walk with the scenario's default recording, writing trace.csv, summary.json and report.png: the whole
command). It prints the median wall time of each side, the median ratio old/new of adjacent pairs, the
real-time factor of the whole command (simulated time / wall time) and of the stepping loop as `run` prints it,
and the load average before and after.

    git worktree add /tmp/rw_old 0b3f501
    .venv/bin/python benchmarks/bench_cli_run.py --compare-to /tmp/rw_old [--pairs 6] [--duration 10]

Each side uses its own checkout's FMU (built into its build/ by the warm-up run if missing): the command as a
user of that version gets it.
"""

from __future__ import annotations

import argparse
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_walk_compare import _uptime  # noqa: E402

LAUNCH = ("import sys; from pathlib import Path; sys.path.insert(0, {bench!r}); "
          "from bench_walk_compare import _TreeFinder; sys.meta_path.insert(0, _TreeFinder(Path({tree!r}))); "
          "from reflexwalk.cli import main; sys.exit(main(sys.argv[1:]))")
FACTOR = re.compile(r"\(([\d.]+)x real time\)")


def _command(tree: Path, args: list[str]) -> list[str]:
    code = LAUNCH.format(bench=str(Path(__file__).resolve().parent), tree=str(tree))
    return [sys.executable, "-c", code, *args]


def _run(tree: Path, scenario: Path, duration: float, out: Path) -> tuple[float, float | None]:
    args = ["run", str(scenario), "--duration", str(duration), "--out", str(out)]
    start = time.perf_counter()
    done = subprocess.run(_command(tree, args), capture_output=True, text=True, check=False)
    wall = time.perf_counter() - start
    if done.returncode != 0:
        raise SystemExit(f"{tree}: reflexwalk run failed:\n{done.stderr[-2000:]}")
    match = FACTOR.search(done.stdout + done.stderr)
    return wall, float(match.group(1)) if match else None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--compare-to", type=Path, required=True)
    parser.add_argument("--scenario", type=Path, default=REPO / "scenarios" / "walk_flat.toml")
    parser.add_argument("--duration", type=float, default=10.0)
    parser.add_argument("--pairs", type=int, default=6)
    args = parser.parse_args()
    old, new = args.compare_to.resolve(), REPO
    print(f"reflexwalk run {args.scenario.name} --duration {args.duration:g}: {args.pairs} alternating pairs, "
          f"load {_uptime()}")
    walls: dict[str, list[float]] = {"old": [], "new": []}
    loops: dict[str, list[float]] = {"old": [], "new": []}
    with tempfile.TemporaryDirectory(prefix="reflexwalk-bench-") as tmp:
        for side, tree in (("old", old), ("new", new)):  # warm-up: FMU builds, caches
            _run(tree, args.scenario, 1.0, Path(tmp) / f"warm_{side}")
        for k in range(args.pairs):
            for side, tree in (("old", old), ("new", new)):
                wall, loop = _run(tree, args.scenario, args.duration, Path(tmp) / f"{side}{k}")
                walls[side].append(wall)
                if loop is not None:
                    loops[side].append(loop)
    for side in ("old", "new"):
        wall = statistics.median(walls[side])
        loop = f", stepping loop {statistics.median(loops[side]):.1f}x" if loops[side] else ""
        print(f"  {side}: median {wall:.2f} s (min {min(walls[side]):.2f}, max {max(walls[side]):.2f}); whole "
              f"command {args.duration / wall:.1f}x real time{loop}")
    ratios = [o / n for o, n in zip(walls["old"], walls["new"], strict=True)]
    print(f"  old / new: {statistics.median(ratios):.2f} (median of adjacent pairs; min {min(ratios):.2f}, "
          f"max {max(ratios):.2f}), load {_uptime()}")


if __name__ == "__main__":
    main()
