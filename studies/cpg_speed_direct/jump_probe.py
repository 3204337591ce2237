"""How fast can the final jump of a speed sweep be? The sweep walked again with its last ramp stretched.

    .venv/bin/python studies/cpg_speed_direct/jump_probe.py [--out studies/cpg_speed_direct/jump_probe.csv]

Both shipped sweeps end with a 2 s ramp from the slowest to the fastest speed of their model's map (issue 17's
"one jump across the whole range"). Each row walks the sweep unchanged up to the start of that ramp and then takes
`ramp_s` for it, with 10 s at the fastest speed after it: does the model survive, and when does it fall?
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

from reflexwalk.cpg.studies import write_csv
from reflexwalk.scenario import load_scenario
from reflexwalk.simulation import simulate

ROOT = Path(__file__).resolve().parents[2]
SWEEPS = ("speed_sweep", "speed_sweep_direct")
RAMPS_S = (2.0, 3.0, 4.0, 6.0, 8.0)


def walk(sweep: str, ramp_s: float) -> dict[str, object]:
    scenario = load_scenario(ROOT / "scenarios" / f"{sweep}.toml")
    points = list(scenario.supraspinal)
    start = points[-2].time_s
    points[-1] = dataclasses.replace(points[-1], time_s=start + ramp_s)
    scenario = dataclasses.replace(scenario, supraspinal=tuple(points), duration_s=start + ramp_s + 10.0)
    summary = simulate(scenario, record=False).summary
    return {"sweep": sweep, "params": scenario.params_file.name if scenario.params_file else "",
            "jump_from_s": start, "ramp_s": ramp_s, "to_speed_m_s": points[-1].speed_m_s,
            "fell": summary["fell"], "fall_time_s": summary.get("fall_time_s")}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "jump_probe.csv")
    args = parser.parse_args()
    rows = []
    for sweep in SWEEPS:
        for ramp in RAMPS_S:
            rows.append(walk(sweep, ramp))
            print(rows[-1], flush=True)
    write_csv(args.out, rows, tuple(rows[0]))


if __name__ == "__main__":
    main()
