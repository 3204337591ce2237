"""Passive check (paper section 3.2.1): CPGs computed but not acting; each predictor against its feedback.

All CPG pathways get an oscillator with alpha = 1, so eq. 9 leaves the FBL untouched (bitwise) while the
FMU still outputs the predictors `<leg>.cpg.<name>`. Each is correlated (Pearson) with its interneuron
`<leg>.interneuron.<name>` over the steady part of the walk, both legs. The paper's criterion, >= 0.98,
applies to the 9 muscle-sensor pathways; the two others are reported too.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..runs.trace_io import Trace
from .pathways import LEGS, PATHWAYS

THRESHOLD = 0.98


@dataclass(frozen=True)
class PassiveResult:
    correlation: dict[str, float]  # "<leg>.<name>" -> r
    worst_muscle_pathway: tuple[str, float]

    @property
    def passed(self) -> bool:
        return self.worst_muscle_pathway[1] >= THRESHOLD


def correlations(trace: Trace, t_from: float = 5.0) -> PassiveResult:
    keep = trace.time >= t_from
    r: dict[str, float] = {}
    for leg in LEGS:
        for p in PATHWAYS:
            a = trace[f"{leg}.cpg.{p.name}"][keep]
            b = trace[f"{leg}.interneuron.{p.name}"][keep]
            r[f"{leg}.{p.name}"] = float(np.corrcoef(a, b)[0, 1]) if np.std(a) > 0 and np.std(b) > 0 else float("nan")
    muscle = {k: v for k, v in r.items() if k.split(".", 1)[1] in {p.name for p in PATHWAYS if p.muscle_sensor}}
    worst = min(muscle.items(), key=lambda kv: kv[1] if np.isfinite(kv[1]) else -np.inf)
    return PassiveResult(correlation=r, worst_muscle_pathway=worst)


def format_result(result: PassiveResult, extra: Mapping[str, str] | None = None) -> str:
    lines = [f"passive check (section 3.2.1): predictor vs feedback correlation, threshold {THRESHOLD}"]
    for key, value in result.correlation.items():
        lines.append(f"  {key:40s} {value:.4f}")
    name, value = result.worst_muscle_pathway
    lines.append(f"worst muscle-sensor pathway: {name} r = {value:.4f} -> {'PASS' if result.passed else 'FAIL'}")
    for k, v in (extra or {}).items():
        lines.append(f"{k}: {v}")
    return "\n".join(lines)
