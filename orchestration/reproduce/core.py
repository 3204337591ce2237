"""The pieces every reproduced result shares: the paper's values, a row with its verdict, the run context, walks.

A verdict compares one project value with one paper value by the row's `kind` and `tolerance`
(paper_values.toml says what each kind means and why each tolerance).
"""

from __future__ import annotations

import csv
import math
import tomllib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

from ..errors import UserError
from ..resources import params_dir, scenarios_dir

PAPER_VALUES = Path(__file__).resolve().parent / "paper_values.toml"
PARAMS = params_dir()
WALK = scenarios_dir() / "walk_flat.toml"


EXPLANATIONS = Path(__file__).resolve().parent / "explanations.toml"
EXPLANATION_KINDS = ("simulator", "missing detail", "disagreement", "model choice", "budget")


@lru_cache(maxsize=1)
def explanations() -> dict[str, dict[str, str]]:
    """'fig4.human_cot' -> {study, kind, reason}: why that row differs (explanations.toml)."""
    with open(EXPLANATIONS, "rb") as fh:
        return tomllib.load(fh)


@lru_cache(maxsize=1)
def paper_values() -> dict[str, dict[str, Any]]:
    """'fig4.cot_range' -> its table in paper_values.toml."""
    with open(PAPER_VALUES, "rb") as fh:
        data = tomllib.load(fh)
    return {f"{group}.{key}": value for group, rows in data.items() for key, value in rows.items()}


@dataclass
class Row:
    key: str  # the paper_values.toml entry
    project: Any  # the project's value (number, [low, high], slope or bool)
    detail: str = ""  # how the project value was obtained
    paper: dict[str, Any] = field(init=False)
    verdict: str = field(init=False)

    def __post_init__(self) -> None:
        self.paper = paper_values()[self.key]
        self.verdict = judge(self.paper, self.project)

    def paper_text(self) -> str:
        return paper_text(self.paper)

    def project_text(self) -> str:
        p = self.project
        if isinstance(p, str):  # read back from a status.json, already formatted
            return p
        if p is None or (isinstance(p, float) and not math.isfinite(p)):
            return "n/a"
        if isinstance(p, bool):
            return "yes" if p else "no"
        if isinstance(p, (list, tuple)):
            return f"{p[0]:.3g} to {p[1]:.3g}"
        if self.paper["kind"] == "sign":
            return f"slope {p:+.3g}"
        return f"{p:.3g}"


def paper_text(paper: Mapping[str, Any]) -> str:
    """A paper value as the tables show it: '2.2 to 3.5', '>= 0.98', 'decreases', 'yes'."""
    v, kind = paper["value"], paper["kind"]
    if kind == "range":
        return f"{v[0]:g} to {v[1]:g}"
    if kind == "sign":
        return "increases" if v > 0 else "decreases"
    if kind == "claim":
        return "yes"
    return {"min": ">= ", "max": "<= "}.get(kind, "") + f"{v:g}"


def _finite(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def judge(paper: Mapping[str, Any], project: Any) -> str:
    """'matches' or 'differs (by how much)'; 'not computed' when the project has no value."""
    kind, v, tol = paper["kind"], paper["value"], float(paper["tolerance"])
    if kind == "claim":
        if not isinstance(project, bool):
            return "not computed"
        return "matches" if project == v else "differs (claim not reproduced)"
    if kind == "range":
        if isinstance(project, (list, tuple)):
            if not all(_finite(x) for x in project):
                return "not computed"
            low, high = project
            off = max(v[0] - tol - low, high - v[1] - tol, 0.0)
        elif _finite(project):
            off = max(v[0] - tol - project, project - v[1] - tol, 0.0)
        else:
            return "not computed"
        return "matches" if off == 0.0 else f"differs by {off:.3g} beyond the range +- {tol:g}"
    if not _finite(project):
        return "not computed"
    if kind == "value":
        d = project - v
        return "matches" if abs(d) <= tol else f"differs by {d:+.3g} (tolerance {tol:g})"
    if kind == "min":
        return "matches" if project >= v - tol else f"differs: {v - project:.3g} below (tolerance {tol:g})"
    if kind == "max":
        return "matches" if project <= v + tol else f"differs: {project - v:.3g} above (tolerance {tol:g})"
    if kind == "sign":
        if abs(project) <= tol:
            return f"differs: flat (|slope| {abs(project):.3g} <= {tol:g})"
        return "matches" if math.copysign(1, project) == math.copysign(1, v) else "differs: opposite trend"
    raise ValueError(f"{PAPER_VALUES}: unknown kind {kind!r}")


@dataclass(frozen=True)
class Context:
    out: Path
    quick: bool
    scheduler: str | None = None
    workers: int = 1
    studies: bool = False  # read the committed study CSVs (studies/cpg_*) instead of walking the cells
    notes: list[str] = field(default_factory=list)  # provenance lines gathered while running

    @property
    def mode(self) -> str:
        return "committed" if self.studies else "quick" if self.quick else "full"

    def pick(self, quick: Any, full: Any) -> Any:
        return quick if self.quick else full


@dataclass
class Outcome:
    rows: list[Row]
    notes: list[str] = field(default_factory=list)


@dataclass(frozen=True)
class Result:
    name: str
    title: str
    source: str  # figure / table of the paper
    command: str  # the study command this result fronts
    run: Callable[[Context], Outcome]
    heavy: bool = False  # full run goes to the Dask pool


def write_rows_csv(path: Path, rows: Sequence[Mapping[str, Any]]) -> None:
    """CSV of dict rows (columns: union of keys in first-seen order)."""
    from ..runs.atomic import write_text_atomic

    columns: list[str] = []
    for r in rows:
        columns += [k for k in r if k not in columns]
    import io

    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=columns, extrasaction="ignore", lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: "" if r.get(k) is None else r.get(k) for k in columns})
    write_text_atomic(path, buf.getvalue())


def read_rows_csv(path: Path) -> list[dict[str, str]]:
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def params_file(name: str) -> Path:
    path = PARAMS / name
    if not path.is_file():
        raise UserError(f"{path}: parameter file missing (regenerate it: docs/cpg.md, docs/optimize.md)")
    return path


def save_figure(fig: Any, out: Path, stem: str) -> None:
    """PNG and SVG of a matplotlib figure, which is then closed."""
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    fig.savefig(out / f"{stem}.png", dpi=110)
    fig.savefig(out / f"{stem}.svg")
    plt.close(fig)
