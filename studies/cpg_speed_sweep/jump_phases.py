"""Does a sweep's final jump walk by luck? The sweep walked again with its jump started a little later.

    .venv/bin/python studies/cpg_speed_sweep/jump_phases.py SCENARIO [SCENARIO ...] [--jump-s 2 3 4 6]
                                                            [--to-speed 1.0 1.2] [--out CSV] [--workers 2]

A walk is deterministic, so one sweep that walks says nothing about how close its jump came to a fall: where in
the gait cycle the jump begins is fixed by the schedule. Each row holds the sweep's slowest speed `delay_s`
longer before its final jump (0 to 0.9 s in 0.1 s steps, about one stride), the rest of the schedule unchanged,
so the jump starts at ten phases of the gait cycle; `--jump-s` also stretches the jump's ramp (the shipped sweeps
take 2 s), and `--to-speed` ends it at a lower speed of the map than the fastest (a smaller jump). The CSV gives,
per scenario, jump duration, target speed and delay, whether the walk fell and when; the survival rate over the
ten delays is the honest figure for "the sweep walks".
"""

from __future__ import annotations

import argparse
import dataclasses
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
DELAYS_S = tuple(round(0.1 * k, 1) for k in range(10))


def walk(job: tuple[str, float, float | None, float | None]) -> dict[str, Any]:
    from reflexwalk.scenario import load_scenario
    from reflexwalk.simulation import simulate

    path, delay, jump_s, to_speed = job
    scenario = load_scenario(Path(path))
    points = list(scenario.supraspinal)
    # the last point ends the jump; the one before it starts it (the end of the slowest hold)
    start, end = points[-2].time_s + delay, points[-1].time_s + delay
    if jump_s is not None:
        end = start + jump_s
    hold_after = scenario.duration_s - points[-1].time_s
    target = points[-1].speed_m_s if to_speed is None else to_speed
    points[-2:] = [dataclasses.replace(points[-2], time_s=start),
                   dataclasses.replace(points[-1], time_s=end, speed_m_s=target)]
    scenario = dataclasses.replace(scenario, supraspinal=tuple(points), duration_s=end + hold_after)
    summary = simulate(scenario, record=False).summary
    return {"scenario": Path(path).name, "params": scenario.params_file.name if scenario.params_file else "",
            "delay_s": delay, "jump_from_s": points[-2].time_s, "jump_s": points[-1].time_s - points[-2].time_s,
            "from_speed_m_s": points[-2].speed_m_s, "to_speed_m_s": target,
            "fell": bool(summary["fell"]), "fall_time_s": summary.get("fall_time_s") if summary["fell"] else None}


def main(argv: list[str] | None = None) -> int:
    from reflexwalk.cpg.studies import write_csv

    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scenarios", type=Path, nargs="+")
    p.add_argument("--out", type=Path, default=HERE / "jump_phases.csv")
    p.add_argument("--jump-s", type=float, nargs="+", default=None,
                   help="durations of the jump's ramp [s] (default: the scenario's own)")
    p.add_argument("--to-speed", type=float, nargs="+", default=None,
                   help="speeds [m/s] the jump ends at (default: the scenario's own, the fastest of the map)")
    p.add_argument("--workers", type=int, default=2)
    args = p.parse_args(argv)
    jobs = [(str(s), d, j, v) for s in args.scenarios for j in (args.jump_s or [None])
            for v in (args.to_speed or [None]) for d in DELAYS_S]
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        rows = list(pool.map(walk, jobs))
    write_csv(args.out, rows, tuple(rows[0]))
    for scenario in args.scenarios:
        for jump, to in dict.fromkeys((r["jump_s"], r["to_speed_m_s"]) for r in rows
                                      if r["scenario"] == scenario.name):
            mine = [r for r in rows
                    if r["scenario"] == scenario.name and (r["jump_s"], r["to_speed_m_s"]) == (jump, to)]
            print(f"{scenario.name}, {jump:g} s jump to {to:.3f} m/s: walked at {sum(not r['fell'] for r in mine)} "
                  f"of {len(mine)} start delays")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
