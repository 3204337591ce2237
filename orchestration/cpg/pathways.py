"""The CPG pathways of the FMU, their gates and synchronisation events (paper section 2.5.2.2).

Names are the interneuron names of the FMU (`left.interneuron.<name>`); the table is the FMU's own
(`reflexwalk.fmu_build.variables`), so nothing is listed twice.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from reflexwalk.fmu_build.variables import CPG_KNOTS, CPG_PATHWAYS, INTERNEURONS

Gate = Literal["stance", "swing", "cycle", "stance_end"]
SyncEvent = Literal["touchdown", "takeoff"]
LEGS = ("left", "right")
TYPE_CODE = {"none": 0, "osc": 1, "cst": 2}


@dataclass(frozen=True)
class CpgPathway:
    name: str  # interneuron name, e.g. "SOL_from_SOL_force"
    gate: Gate
    muscle_sensor: bool  # one of the 9 muscle-sensor pathways of Table 3

    @property
    def sync(self) -> SyncEvent:
        """Swing pathways are synchronised at take-off, all others at touchdown."""
        return "takeoff" if self.gate == "swing" else "touchdown"


def _gate_of(effect: str) -> Gate:
    # the effect strings of variables.INTERNEURONS read e.g. "+SOL stance, long" or "-VAS stance end, short"
    phase = effect.split(",")[0].split(" ", 1)[1]
    return {"stance": "stance", "swing": "swing", "cycle": "cycle", "stance end": "stance_end"}[phase]


_EFFECT = {suffix: effect for _, suffix, effect, _ in INTERNEURONS}
PATHWAYS: tuple[CpgPathway, ...] = tuple(
    CpgPathway(name, _gate_of(_EFFECT[name]), i < 9) for i, (_, name) in enumerate(CPG_PATHWAYS)
)
BY_NAME = {p.name: p for p in PATHWAYS}
KNOTS = CPG_KNOTS


def pathway(name: str) -> CpgPathway:
    try:
        return BY_NAME[name]
    except KeyError:
        raise ValueError(f"{name!r} is not a CPG pathway; expected one of {', '.join(BY_NAME)}") from None


def shape_key(name: str, k: int) -> str:
    return f"cpg.{name}.shape.k{k:02d}"
