"""Golden traces: committed reference traces of the canonical scenarios, compared with fresh runs in tests.

    python -m reflexwalk.golden            compare fresh runs with the goldens (exit 1 on a difference)
    python -m reflexwalk.golden --update   regenerate the goldens after a deliberate model change

The goldens are the first seconds of each canonical scenario (trimmed and sampled every 2 ms by
`reflexwalk.compare.make_golden`). The same binary reproduces them exactly; the tube (csv-compare,
tolerance 0.002) absorbs the last-digit differences of another compiler. Read docs/compare.md before
updating: a golden is regenerated only in a commit that changes the model on purpose, and that commit says
what the comparison showed.
"""

from __future__ import annotations

import argparse
import dataclasses
from dataclasses import dataclass
from pathlib import Path

from .compare import compare_traces, make_golden
from .compare.command import summary_lines
from .resources import project_dir, scenarios_dir
from .runs.trace_io import Trace, read_trace, write_trace_object
from .scenario import load_scenario
from .simulation import simulate

REPO = project_dir()  # the goldens belong to the source checkout (tests/golden)
GOLDEN_DIR = REPO / "tests" / "golden"
CHANNELS = [
    "*.hip.angle", "*.knee.angle", "*.ankle.angle", "trunk.pitch", "*.ground_force", "*.ground_force_x",
    "*.torque", "*.limb_state", "*.SOL.activation", "*.VAS.activation", "*.HF.activation", "body.com.x",
    "body.com.y", "metabolic.energy",
]
EVERY_N = 2  # 2 ms: fine enough for touchdown transients (docs/compare.md)


@dataclass(frozen=True)
class GoldenCase:
    name: str
    scenario: Path
    duration_s: float

    @property
    def path(self) -> Path:
        return GOLDEN_DIR / f"{self.name}.csv"


CASES = (
    GoldenCase("walk_flat", scenarios_dir() / "walk_flat.toml", 3.0),
    GoldenCase("walk_slopes", scenarios_dir() / "walk_slopes.toml", 4.0),  # the slopes start at x = 3 m
    GoldenCase("push", GOLDEN_DIR / "push_short.toml", 3.0),  # push.toml's backward push, moved early
)


def fresh_trace(case: GoldenCase) -> Trace:
    """Simulate the case now and trim it like its golden."""
    scenario = dataclasses.replace(load_scenario(case.scenario), duration_s=case.duration_s)
    result = simulate(scenario)
    assert result.trace is not None
    return make_golden(result.trace, CHANNELS, every_n=EVERY_N)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m reflexwalk.golden", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--update", action="store_true", help="overwrite the golden traces with fresh runs")
    args = parser.parse_args(argv)
    failed = 0
    for case in CASES:
        fresh = fresh_trace(case)
        if args.update:
            write_trace_object(case.path, fresh)
            print(f"wrote {case.path.relative_to(REPO)} ({len(fresh.time)} samples, {len(fresh.names)} channels)")
            continue
        result = compare_traces(read_trace(case.path), fresh, cycles=False)
        print(f"{case.name}: {'pass' if result.passed else 'DIFFERENT'}")
        if not result.passed:
            failed += 1
            print("\n".join("  " + line for line in summary_lines(result)))
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
