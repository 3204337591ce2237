"""Does a design keep walking after the modulability walk ends? (docs/cpg.md, "36 generations")

    .venv/bin/python studies/cpg_speed/best_g21/check_last_hold.py [--workers 2]

The optimization walk (studies/cpg_speed/modulability.toml) ends at 43 s, 6 s after the ramp to its last command
(1.4 Hz, mu 2.1). This walks every design of studies/cpg_speed/history.jsonl that reached stage 2 with a span
above 0.55 m/s and walked the whole path, through the same schedule, but holds the last command to 67 s (30 s),
and writes studies/cpg_speed/best_g21/last_hold.csv: the fall time (empty = walked to 67 s), the speed over 40 to
43 s (the optimization's measuring window of the last command) and over 57 to 67 s.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import json
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[2]
NOMINAL = (0.950237, 1.0)


def walk(record: dict[str, Any]) -> dict[str, Any]:
    """The extended command walk of one history record."""
    from reflexwalk.optimize.config import load_config
    from reflexwalk.optimize.modulability import PathSettings, split_design
    from reflexwalk.optimize.run import candidate_overrides, load_start
    from reflexwalk.scenario import RecordConfig, SupraspinalPoint, load_scenario
    from reflexwalk.simulation import simulate

    config = load_config(ROOT / "studies" / "cpg_speed" / "modulability.toml")
    opts = config.evaluator.options
    settings = PathSettings(tuple((float(o), float(m)) for o, m in opts["commands"]), opts["settle_s"],
                            opts["ramp_s"], opts["hold_s"], opts["measure_s"], opts["target_span_m_s"],
                            opts["smooth_limit"])
    schedule = settings.schedule(NOMINAL)[:-1]  # the last point ends the last hold: keep its command instead
    base, _ = load_start(config)
    overrides = split_design(candidate_overrides(config, base, np.array(record["unit_point"])))
    scenario = dataclasses.replace(load_scenario(ROOT / "scenarios" / "walk_flat.toml"), duration_s=67.0,
                                   record=RecordConfig(interval_s=0.01, channels=["body.com.x"]),
                                   supraspinal=tuple(SupraspinalPoint(*p) for p in schedule))
    result = simulate(scenario, overrides=overrides, record=True)
    t, x = result.trace.time, result.trace["body.com.x"]

    def speed(a: float, b: float) -> float | None:
        sel = (t >= a) & (t <= b)
        return float((x[sel][-1] - x[sel][0]) / (t[sel][-1] - t[sel][0])) if sel.sum() > 2 else None

    fall = result.summary.get("fall_time_s") if result.summary.get("fell") else None
    return {"generation": record["generation"], "index": record["index"], "span_m_s": record["value"],
            "fall_time_s": fall, "speed_40_43_m_s": speed(40.0, 43.0), "speed_57_67_m_s": speed(57.0, 67.0)}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--workers", type=int, default=2)
    args = p.parse_args(argv)
    records = [json.loads(line) for line in
               (ROOT / "studies" / "cpg_speed" / "history.jsonl").read_text(encoding="utf-8").splitlines()]
    top = sorted((r for r in records if r["stage"] == 2 and r["value"] > 0.55
                  and not r["terrains"][0]["summary"]["fell"]), key=lambda r: -r["value"])
    with ProcessPoolExecutor(args.workers) as ex:
        rows = list(ex.map(walk, top))
    out = HERE / "last_hold.csv"
    with out.open("w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    print(f"wrote {out}: {len(rows)} designs, {sum(r['fall_time_s'] is None for r in rows)} walk to 67 s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
