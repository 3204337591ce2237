"""What the master knows about the controller FMU: its variables, read once from modelDescription.xml."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from fmpy import read_model_description


@dataclass(frozen=True)
class Variable:
    name: str
    value_reference: int
    type: str  # "Real", "Integer" or "Boolean"; an FMI Enumeration is "Integer" (it is one on the FMI API)
    causality: str
    start: float | int | bool | None
    min: float | None
    max: float | None
    unit: str | None
    description: str


@dataclass(frozen=True)
class FmuInterface:
    path: Path
    guid: str
    model_identifier: str
    fmi_version: str
    variables: dict[str, Variable]

    def by_causality(self, causality: str) -> list[Variable]:
        return [v for v in self.variables.values() if v.causality == causality]

    @property
    def parameters(self) -> dict[str, Variable]:
        return {v.name: v for v in self.by_causality("parameter")}


def _number(text: str | None, kind: str) -> float | int | bool | None:
    if text is None:
        return None
    if kind == "Boolean":
        return text in ("true", "1")
    if kind == "Integer":
        return int(text)
    return float(text)


@lru_cache(maxsize=8)
def read_interface(fmu_path: Path) -> FmuInterface:
    """Parse the FMU's model description (cached per path; the FMU file is not modified in place)."""
    md = read_model_description(str(fmu_path))
    variables = {}
    for sv in md.modelVariables:
        kind = "Integer" if sv.type == "Enumeration" else sv.type
        low, high = sv.min, sv.max
        if sv.type == "Enumeration" and sv.declaredType is not None and sv.declaredType.items:
            values = [int(item.value) for item in sv.declaredType.items]
            low = min(values) if low is None else low
            high = max(values) if high is None else high
        variables[sv.name] = Variable(
            name=sv.name,
            value_reference=sv.valueReference,
            type=kind,
            causality=sv.causality,
            start=_number(sv.start, kind) if sv.start is not None else None,
            min=float(low) if low is not None else None,
            max=float(high) if high is not None else None,
            unit=sv.unit or (sv.declaredType.unit if sv.declaredType is not None else None),
            description=sv.description or "",
        )
    return FmuInterface(
        path=fmu_path,
        guid=md.guid,
        model_identifier=md.coSimulation.modelIdentifier,
        fmi_version=md.fmiVersion,
        variables=variables,
    )
