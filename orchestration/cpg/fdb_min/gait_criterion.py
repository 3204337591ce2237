"""Does a 3FBL candidate still walk the FBL's gait? The acceptance test of the fdb_min search (issue 17).

The paper's fdb_min walks 3 % faster than its FBL, "almost no differences can be observed at the HIP joint" and
its ankle curves change in detail only (Dzeladini et al. 2014, section 3.2.4, Figure 7). A search that only asks
"does it walk?" can end in a limp (params/3fbl_fdb_min_limping.toml: one stance 80 % of its cycle). So a
candidate is accepted only if, over the steady part of its trial walk:

1. it is symmetric: the left/right correlation of the mean hip, knee and ankle cycles is >= `symmetric_r`
   (0.95) for every joint (`reflexwalk.gait.symmetry`);
2. it is the FBL's gait: each leg's mean cycle correlates with the FBL reference walk's mean cycle (both legs
   averaged) with r >= `fbl_r` (0.9) for every joint;
3. its steady speed is within `speed_rel` (10 %) of the FBL reference walk's.

The thresholds are issue 17's. The reference walk is the base parameter file with no CPG acting (the FBL).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ...gait.norms import correlation
from ...gait.symmetry import JOINTS, SIDES, left_right_correlation, mean_cycles

#: What a trial walk records for the criterion (10 ms is plenty for cycle-mean joint angles).
CHANNELS = ["body.com.x", "*.ground_force", "*.hip.angle", "*.knee.angle", "*.ankle.angle"]
RECORD_INTERVAL_S = 0.01
MEASURES = tuple(f"lr_r_{j}" for j in JOINTS) + tuple(f"fbl_r_{j}" for j in JOINTS)


@dataclass(frozen=True)
class GaitCriterion:
    """The reference gait (mean cycle per joint, rad, 101 samples) and speed, and issue 17's thresholds."""

    reference_cycles: dict[str, list[float]]
    reference_speed_m_s: float
    symmetric_r: float = 0.95
    fbl_r: float = 0.9
    speed_rel: float = 0.10

    def failures(self, row: Mapping[str, Any]) -> list[str]:
        """Why a trial row is not the FBL's gait (empty list: accepted). Missing measures count as failures."""
        out = []
        for joint in JOINTS:
            lr, fbl = _number(row.get(f"lr_r_{joint}")), _number(row.get(f"fbl_r_{joint}"))
            if not lr >= self.symmetric_r:
                out.append(f"left/right r {joint} {lr:.3f} < {self.symmetric_r}")
            if not fbl >= self.fbl_r:
                out.append(f"r with the FBL {joint} {fbl:.3f} < {self.fbl_r}")
        speed = _number(row.get("steady_speed_m_s"))
        if not abs(speed - self.reference_speed_m_s) <= self.speed_rel * self.reference_speed_m_s:
            out.append(f"speed {speed:.3f} m/s not within {100 * self.speed_rel:g} % of the FBL's "
                       f"{self.reference_speed_m_s:.3f} m/s")
        return out

    def accepts(self, row: Mapping[str, Any]) -> bool:
        return not self.failures(row)


def _number(value: Any) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError):
        return math.nan
    return number


def reference_cycles(trace: Any) -> dict[str, list[float]]:
    """Mean cycle per joint of a (symmetric) reference walk: both legs' mean cycles averaged."""
    cycles = mean_cycles(trace)
    return {j: [float(v) for v in (cycles["left"][j] + cycles["right"][j]) / 2.0] for j in JOINTS}


def gait_measures(trace: Any, reference: Mapping[str, list[float]]) -> dict[str, float]:
    """lr_r_<joint> (left/right cycle correlation) and fbl_r_<joint> (the worse leg's correlation with the
    reference cycle) of a recorded walk."""
    cycles = mean_cycles(trace)
    out = {f"lr_r_{j}": v for j, v in left_right_correlation(cycles).items()}
    for joint in JOINTS:
        ref = np.asarray(reference[joint], dtype=float)
        per_leg = [correlation(cycles[s][joint], ref) if np.all(np.isfinite(cycles[s][joint])) else math.nan
                   for s in SIDES]
        out[f"fbl_r_{joint}"] = min(per_leg) if all(math.isfinite(r) for r in per_leg) else math.nan
    return out


def recorded_walk(scenario_path: Path, params_file: Path, duration_s: float, overrides: Mapping[str, Any],
                  fmu_path: Path | None = None) -> Any:
    """One walk recording the criterion's channels (RunResult)."""
    import dataclasses

    from ...scenario import RecordConfig
    from ..runs import run, scenario_with

    scenario = scenario_with(scenario_path, params_file=params_file, duration_s=duration_s)
    scenario = dataclasses.replace(scenario, record=RecordConfig(interval_s=RECORD_INTERVAL_S, channels=CHANNELS))
    return run(scenario, overrides, record=True, fmu_path=fmu_path)


def evaluate(request: Any, params_file: str, reference: Mapping[str, list[float]]) -> dict[str, Any]:
    """Dask evaluator of the fdb_min search with the criterion: the study summary plus the gait measures."""
    from ..studies import KEEP

    result = recorded_walk(Path(request.scenario), Path(params_file), request.duration_s, request.overrides,
                           request.fmu_path)
    row = {k: result.summary.get(k) for k in KEEP}
    if result.trace is not None and len(result.trace.time) > 1:
        row.update(gait_measures(result.trace, reference))
    return row
