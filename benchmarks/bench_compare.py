"""Benchmark of `reflexwalk compare --report` on two 20 s runs (issue 26 item 5: under 20 s on an idle machine).

    .venv/bin/python benchmarks/bench_compare.py [--runs DIR] [--repeats 3] [--rev REV] [--baseline REV]
    .venv/bin/python benchmarks/bench_compare.py --phases

Each repeat runs the whole command line in a fresh process (start-up, reading both traces, the tube both ways,
gait cycles, the report with its PNGs and interactive page), as a user waits for it. Prints the median wall and
CPU time. The two runs are made once in DIR (default /tmp/bench_compare_runs): walk_flat for 20 s, and the same
with reflex.G_VAS=1.2.

--rev REV times a commit's package (its orchestration/ and mechanics/, taken with git archive) instead of the
working tree (which other work in progress may be changing); --baseline REV times another commit in alternation
with it, so the ratio holds on a loaded machine (this machine's perf has no instruction counter, so the ratio of
CPU times side by side is the load-independent figure). --phases times the parts in this process:
reading, comparing, the PNGs, the interactive page.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from io import BytesIO
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
CLI = [sys.executable, "-c", "import sys; from reflexwalk.cli import main; sys.exit(main())"]


def make_runs(folder: Path) -> tuple[Path, Path]:
    """Two 20 s walks that differ (G_VAS 1.15 vs 1.2), made once and reused."""
    runs = (folder / "a", folder / "b")
    extra = ([], ["--set", "reflex.G_VAS=1.2"])
    for out, more in zip(runs, extra, strict=True):
        if not (out / "trace.csv").is_file():
            subprocess.run([*CLI, "run", "scenarios/walk_flat.toml", "--duration", "20", "--out", str(out), *more],
                           cwd=REPO, check=True, stdout=subprocess.DEVNULL)
    return runs


def baseline_tree(rev: str, folder: Path) -> Path:
    """The reflexwalk package at `rev`, importable from folder (orchestration/ as reflexwalk/)."""
    archive = subprocess.run(["git", "archive", rev, "orchestration", "mechanics"], cwd=REPO, check=True,
                             capture_output=True).stdout
    with tarfile.open(fileobj=BytesIO(archive)) as tar:
        tar.extractall(folder, filter="data")
    package = folder / "reflexwalk"
    (folder / "orchestration").rename(package)
    (folder / "mechanics").rename(package / "mechanics")
    # the package finds its scenarios and norms as a source checkout does (reflexwalk.resources)
    for name in ("pyproject.toml", "controller_c", "scenarios", "params"):
        (folder / name).symlink_to(REPO / name)
    return folder


def time_once(a: Path, b: Path, report: Path, pythonpath: Path | None) -> tuple[float, float]:
    """Wall and CPU seconds of one `compare A B --report` process."""
    env = dict(os.environ)
    if pythonpath is not None:
        env["PYTHONPATH"] = str(pythonpath)
    command = [*CLI, "compare", str(a), str(b), "--report", str(report)]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(command, cwd=REPO, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode not in (0, 1):
        raise SystemExit(f"compare failed (exit {done.returncode}): {done.stderr.strip()}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def phases(a: Path, b: Path, report: Path) -> None:
    from reflexwalk.compare.command import compare_traces, load
    from reflexwalk.compare.report import write_report
    from reflexwalk.visual import compare_view

    start = time.perf_counter()
    base, new = load(str(a)), load(str(b))
    read = time.perf_counter()
    result = compare_traces(base, new)
    compared = time.perf_counter()
    original = compare_view.write_compare_view
    compare_view.write_compare_view = lambda res, d: Path(d) / "interactive.html"  # PNGs and index alone
    try:
        write_report(result, report)
    finally:
        compare_view.write_compare_view = original
    pngs = time.perf_counter()
    original(result, report)
    page = time.perf_counter()
    print(f"read both traces {read - start:.2f} s, compare ({len(result.signals)} signals, both ways, cycles) "
          f"{compared - read:.2f} s, {len(result.signals) + len(result.gait.channels if result.gait else [])} PNGs "
          f"and index.html {pngs - compared:.2f} s, interactive.html {page - pngs:.2f} s")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--runs", type=Path, default=Path(tempfile.gettempdir()) / "bench_compare_runs",
                        help="folder of the two 20 s runs (made if missing)")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--rev", metavar="REV", help="time this commit's package instead of the working tree")
    parser.add_argument("--baseline", metavar="REV", help="also time this commit's package, alternating")
    parser.add_argument("--phases", action="store_true", help="time the parts in this process, once")
    args = parser.parse_args()
    a, b = make_runs(args.runs)
    with tempfile.TemporaryDirectory() as tmp:
        if args.phases:
            phases(a, b, Path(tmp) / "report")
            return
        label = args.rev or "working tree"
        variants: dict[str, Path | None] = {label: None}
        if args.rev:
            variants[label] = baseline_tree(args.rev, Path(tmp) / "rev")
        if args.baseline:
            variants[args.baseline] = baseline_tree(args.baseline, Path(tmp) / "baseline")
        results: dict[str, list[tuple[float, float]]] = {name: [] for name in variants}
        for _ in range(args.repeats):
            for name, path in variants.items():
                results[name].append(time_once(a, b, Path(tmp) / "report", path))
        with open("/proc/loadavg") as f:
            load = f.read().split()[0]
        print(f"reflexwalk compare RUN_A RUN_B --report (two 20 s runs), {args.repeats} repeats, "
              f"load average at the end {load}")
        medians = {}
        for name, rows in results.items():
            wall, cpu = (statistics.median(column) for column in zip(*rows, strict=True))
            medians[name] = (wall, cpu)
            print(f"{name:<14} median wall {wall:6.2f} s (min {min(r[0] for r in rows):.2f}, max "
                  f"{max(r[0] for r in rows):.2f}), CPU {cpu:6.2f} s")
        if args.baseline:
            new, old = medians[label], medians[args.baseline]
            print(f"{label} / {args.baseline}: wall {new[0] / old[0]:.3f}, CPU {new[1] / old[1]:.3f}")


if __name__ == "__main__":
    main()
