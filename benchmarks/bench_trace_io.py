"""Benchmark of trace writing and reading: a 20 s trace at 1 ms with 250 columns (the size of a `run` trace).

    .venv/bin/python benchmarks/bench_trace_io.py [--repeats 5]

Prints the median and spread of format (compiled rows, and Python's formatting: the same bytes), write and read
times.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from reflexwalk.runs.trace_io import format_trace, read_trace, write_trace


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    t = np.arange(20001) * 0.001
    rng = np.random.default_rng(0)
    values = np.sin(np.outer(t, rng.uniform(1, 10, 250))) * rng.uniform(0.1, 1000, 250)
    names = [f"s{j}" for j in range(250)]
    timings: dict[str, list[float]] = {"format": [], "format (Python)": [], "write": [], "read": []}
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "trace.csv"
        for _ in range(args.repeats):
            for key, action in (("format", lambda: format_trace(t, names, values)),
                                ("format (Python)", lambda: format_trace(t, names, values, native=False)),
                                ("write", lambda: write_trace(path, t, names, values)),
                                ("read", lambda: read_trace(path))):
                start = time.perf_counter()
                action()
                timings[key].append(time.perf_counter() - start)
        size = path.stat().st_size
    print(f"20 s x 1 ms x 250 columns ({size / 1e6:.1f} MB), {args.repeats} repeats")
    for key, values_s in timings.items():
        print(f"{key:<16} median {statistics.median(values_s):.3f} s  "
              f"(min {min(values_s):.3f}, max {max(values_s):.3f})")


if __name__ == "__main__":
    main()
