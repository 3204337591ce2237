"""Issue 17's checks of a 3FBL speed model: 60 s at every speed of its map, reached directly and stepwise.

    .venv/bin/python studies/cpg_speed_coopt/check_speeds.py [PARAMS] [--out DIR] [--workers 2]

PARAMS (default params/3fbl_speed.toml) carries a measured `[speed_map]` (docs/cpg.md). Every walk is flat
ground, speed commands only (the master turns them into omega and mu through the map; reflex gains never
change), the nominal command until 8 s (the CPGs engage at 5 s), then:

- `direct`: a 1 s ramp to the speed, then 60 s at it (69 s in all);
- `stepped`: up the map from its slowest speed, 6 s at each lower speed (1 s ramps), then 60 s at the speed:
  the timing of the modulability optimization walk (studies/cpg_speed_coopt/modulability.toml).

The reached speed is the CoM advance from 2 s after the ramp to the speed ends to the end of the walk, over that
time. Writes DIR/holds.csv and DIR/holds.md (one row per speed and approach: fell at, reached, error).
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
NOMINAL_OMEGA_HZ, NOMINAL_MU = 0.950237, 1.0
SETTLE_S, RAMP_S, STEP_HOLD_S, HOLD_S, SKIP_S = 8.0, 1.0, 6.0, 60.0, 2.0


def schedule(speeds: list[float], target: float, stepped: bool) -> tuple[list[tuple[float, float]], float]:
    """(time_s, speed_m_s) points after the nominal command, and the time the ramp to `target` ends."""
    points: list[tuple[float, float]] = []
    t = SETTLE_S
    for speed in [s for s in speeds if s < target] if stepped else []:
        points += [(t + RAMP_S, speed), (t + RAMP_S + STEP_HOLD_S, speed)]
        t += RAMP_S + STEP_HOLD_S
    points.append((t + RAMP_S, target))
    return points, t + RAMP_S


def walk(job: tuple[str, float, bool]) -> dict[str, Any]:
    from reflexwalk.params import load_params, load_speed_map
    from reflexwalk.scenario import RecordConfig, SupraspinalPoint, load_scenario
    from reflexwalk.simulation import simulate

    params_file, target, stepped = job
    speed_map = load_speed_map(Path(params_file))
    assert speed_map is not None
    points, reached_at = schedule(list(speed_map.speed_m_s), target, stepped)
    supraspinal = [SupraspinalPoint(0.0, NOMINAL_OMEGA_HZ, NOMINAL_MU),
                   SupraspinalPoint(SETTLE_S, NOMINAL_OMEGA_HZ, NOMINAL_MU)]
    supraspinal += [SupraspinalPoint(t, speed_m_s=s) for t, s in points]
    duration = reached_at + HOLD_S
    scenario = dataclasses.replace(load_scenario(ROOT / "scenarios" / "walk_flat.toml"), duration_s=duration,
                                   params=load_params(Path(params_file)), params_file=Path(params_file).resolve(),
                                   record=RecordConfig(interval_s=0.01, channels=["body.com.x"]),
                                   supraspinal=tuple(supraspinal))
    result = simulate(scenario, record=True)
    fell = bool(result.summary["fell"])
    t, x = result.trace.time, result.trace["body.com.x"]
    sel = t >= reached_at + SKIP_S
    reached = None if fell or sel.sum() < 3 else float((x[sel][-1] - x[sel][0]) / (t[sel][-1] - t[sel][0]))
    return {"speed_m_s": target, "approach": "stepped" if stepped else "direct", "duration_s": duration,
            "fall_time_s": result.summary.get("fall_time_s") if fell else None, "reached_m_s": reached,
            "error_m_s": None if reached is None else reached - target}


def main(argv: list[str] | None = None) -> int:
    from reflexwalk.params import load_speed_map

    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("params", type=Path, nargs="?", default=ROOT / "params" / "3fbl_speed.toml")
    p.add_argument("--out", type=Path, default=HERE / "checks")
    p.add_argument("--workers", type=int, default=2)
    args = p.parse_args(argv)
    speed_map = load_speed_map(args.params)
    if speed_map is None:
        p.error(f"{args.params}: no [speed_map] table; expected a 3FBL speed model (docs/cpg.md)")
    speeds = list(speed_map.speed_m_s)
    jobs = [(str(args.params), s, False) for s in speeds]
    jobs += [(str(args.params), s, True) for s in speeds[1:]]
    with ProcessPoolExecutor(args.workers) as ex:
        rows = list(ex.map(walk, jobs))
    args.out.mkdir(parents=True, exist_ok=True)
    with (args.out / "holds.csv").open("w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)

    def cell(value: float | None, fmt: str) -> str:
        return "-" if value is None else format(value, fmt)

    lines = [f"60 s holds of {args.params.name} (studies/cpg_speed_coopt/check_speeds.py)", "",
             "| command [m/s] | approach | 60 s at the command | reached [m/s] | error [m/s] |",
             "|---|---|---|---|---|"]
    for r in rows:
        walked = "walked" if r["fall_time_s"] is None else f"fell at {r['fall_time_s']:.1f} s"
        lines.append(f"| {r['speed_m_s']:.3f} | {r['approach']} | {walked} | {cell(r['reached_m_s'], '.3f')} | "
                     f"{cell(r['error_m_s'], '+.3f')} |")
    (args.out / "holds.md").write_text("\n".join(lines) + "\n", encoding="utf-8")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
