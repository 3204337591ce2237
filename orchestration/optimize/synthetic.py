"""A synthetic evaluator with the shape of a walking summary, for tests and benchmarks.

The "gait" is a smooth function of the candidate's normalised coordinates u (EvaluationRequest.unit_point):
its quality falls with the distance r = rms(u - optimum). Far from the optimum the walker falls early; closer,
it walks the whole run; the first coordinate sets the speed, the second the knee overextension, and r the
cost of transport. The terrain seed perturbs the result a little, so the worst terrain matters. Options: a
fixed amount of CPU work per evaluation (benchmarks) and, to exercise the failure paths, raising, hanging or
killing the worker process, each when the first coordinate lies in a given interval.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from .evaluation import EvaluationRequest

FALL_RADIUS = 0.3  # r beyond which the synthetic walker falls before the end of the run
TARGET_SPEED_M_S = 1.3  # speed at the optimum


def _in(u0: float, interval: Sequence[float] | None) -> bool:
    return interval is not None and interval[0] <= u0 <= interval[1]


def burn_cpu(iterations: int) -> float:
    """A fixed amount of CPU-bound work (a stand-in for a simulation): `iterations` steps of a small NumPy
    recurrence, ~4 us each on one idle core of this machine. Fixed work, not fixed time, so that contention shows."""
    x = np.linspace(0.0, 1.0, 256)
    for _ in range(iterations):
        x = np.sin(x) * 0.999 + 0.001
    return float(x[0])


def evaluate(request: EvaluationRequest, *, optimum: float = 0.7, work_iterations: int = 0,
             raise_when_u0_in: Sequence[float] | None = None, hang_when_u0_in: Sequence[float] | None = None,
             crash_when_u0_in: Sequence[float] | None = None) -> Mapping[str, Any]:
    u = np.asarray(request.unit_point, dtype=float)
    u0 = float(u[0])
    if _in(u0, raise_when_u0_in):
        raise RuntimeError(f"synthetic failure for u0 = {u0:.3f}")
    if _in(u0, hang_when_u0_in):
        time.sleep(3600.0)
    if _in(u0, crash_when_u0_in):
        os._exit(13)
    if work_iterations > 0:
        burn_cpu(work_iterations)

    terrain = (request.terrain_seed % 1000) / 1000.0  # in [0, 1): how hard this terrain is
    r = float(np.sqrt(np.mean((u - optimum) ** 2))) + 0.02 * terrain
    speed = TARGET_SPEED_M_S + 2.0 * (u0 - optimum) - 0.05 * terrain
    duration = request.duration_s
    fell = r > FALL_RADIUS
    walk_time = duration * min(1.0, FALL_RADIUS / r) ** 2 if fell else duration
    knee = 5.0 * max(0.0, float(u[1]) - optimum) if len(u) > 1 else 0.0
    distance = max(speed, 0.0) * walk_time
    return {
        "fell": fell,
        "fall_time_s": walk_time if fell else math.nan,
        "distance_m": distance,
        "steady_speed_m_s": speed,
        "mean_speed_m_s": distance / duration,
        "metabolic_energy_j": (2.0 + 10.0 * r**2) * 80.0 * distance,
        "cot_j_per_kg_m": 2.0 + 10.0 * r**2,
        "knee_overextension_rad_s": knee,
        "duration_s": duration,
    }
