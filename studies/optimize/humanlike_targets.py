"""Which of issue 13's targets any evaluated FBL gait met, alone and in pairs: the human-like optimizations'
histories read against the targets (issue 13).

    .venv/bin/python studies/optimize/humanlike_targets.py            # writes humanlike_targets.md and .png here
    .venv/bin/python studies/optimize/humanlike_targets.py HISTORY... --out-stem PATH

Every candidate of every history counts if it walked all its terrains and carries the human measures (the
evaluator option `human_measures = true`). Its value for a target is the worst over its terrains: the lowest
r, the largest peak force, the largest CoT, the hip range-of-motion ratio farthest from 1, the stance share
farthest outside 60-64 %. The measures are those of the optimizer's human stage (`gait.human_measures`, docs/
optimize.md): the steady window after 5 s of each evaluation, the left leg's mean cycle against the adult
bands (Bovi 2011), the largest 1 kHz vertical-force sample of either foot.
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from reflexwalk.optimize.config import FitnessConfig  # noqa: E402

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
DEFAULT_HISTORIES = [HERE / name / "history.jsonl" for name in (
    "humanlike_fbl", "humanlike_ta", "humanlike_loading", "humanlike_probes/impact", "humanlike_probes/band",
    "humanlike_probes/shape")]
FORCE_TICKS_BW = (1, 1.5, 2, 3, 5, 10, 20)
STANCE = FitnessConfig()  # its stance_min_pct / stance_max_pct defaults are the 60-64 %


@dataclass(frozen=True)
class Target:
    name: str
    measure: str  # key of Candidate.values
    limit: str  # as the table writes it
    met: Callable[[float], bool]
    higher_is_better: bool


# issue 13's targets for params/fbl_humanlike.toml
TARGETS = [
    Target("r hip", "r_hip", ">= 0.95", lambda v: v >= 0.95, True),
    Target("r knee", "r_knee", ">= 0.95", lambda v: v >= 0.95, True),
    Target("r ankle", "r_ankle", ">= 0.95", lambda v: v >= 0.95, True),
    Target("hip range of motion", "hip_rom_off", "within 25 % of the band's (off by)", lambda v: v <= 0.25, False),
    Target("peak vertical force", "peak_grf_bw", "<= 1.5 BW", lambda v: v <= 1.5, False),
    Target("stance", "stance_pct_out", "60-64 % (outside by)", lambda v: v <= 0.0, False),
    Target("CoT", "cot", "<= 3.0 J/(kg m)", lambda v: v <= 3.0, False),
]


@dataclass(frozen=True)
class Candidate:
    study: str
    generation: int
    index: int
    values: dict[str, float]


def read_candidates(path: Path) -> tuple[int, list[Candidate]]:
    """(number of records, the candidates that walked every terrain with human measures) of one history."""
    probe = path.parent.parent.name == "humanlike_probes"
    study = f"probe {path.parent.name}" if probe else path.parent.name
    records = 0
    out = []
    with path.open() as f:
        for line in f:
            record = json.loads(line)
            records += 1
            summaries = [t.get("summary") for t in record.get("terrains") or []]
            if not summaries or any(s is None or s["fell"] or "human" not in s for s in summaries):
                continue
            humans = [s["human"] for s in summaries]
            if any(not math.isfinite(h.get("peak_grf_bw", math.nan)) for h in humans):
                continue
            values = {f"r_{j}": min(h["r"][j] for h in humans) for j in ("hip", "knee", "ankle")}
            values["hip_rom_off"] = max(abs(h["hip_rom_ratio"] - 1.0) for h in humans)
            values["peak_grf_bw"] = max(h["peak_grf_bw"] for h in humans)
            values["stance_pct_out"] = max(max(STANCE.stance_min_pct - h["stance_pct"],
                                               h["stance_pct"] - STANCE.stance_max_pct, 0.0) for h in humans)
            values["cot"] = max(s["cot_j_per_kg_m"] for s in summaries)
            values["speed"] = min(s["steady_speed_m_s"] or 0.0 for s in summaries)
            out.append(Candidate(study, record["generation"], record["index"], values))
    return records, out


def count_and_best(target: Target, candidates: list[Candidate]) -> str:
    """'k (best v)': how many candidates met the target and the best value among them all."""
    if not candidates:
        return "-"
    values = [c.values[target.measure] for c in candidates]
    best = max(values) if target.higher_is_better else min(values)
    text = f"{best * 100:.0f} %" if target.measure == "hip_rom_off" else f"{best:.3g}"
    return f"{sum(target.met(v) for v in values)} (best {text})"


def met(target: Target, candidate: Candidate) -> bool:
    return target.met(candidate.values[target.measure])


def report(histories: list[Path]) -> tuple[str, list[Candidate]]:
    lines = ["# Issue 13's targets against every evaluated human-like FBL gait",
             "",
             "Written by `studies/optimize/humanlike_targets.py`; the histories, the walking candidates (every terrain",
             "walked, human measures present) and per target how many met it and the best value (worst over each",
             "candidate's terrains).",
             "",
             "| history | candidates | walking | " + " | ".join(f"{t.name} {t.limit}" for t in TARGETS) + " |",
             "|---" * (3 + len(TARGETS)) + "|"]
    everyone: list[Candidate] = []
    for path in histories:
        records, candidates = read_candidates(path)
        everyone += candidates
        cells = [count_and_best(t, candidates) for t in TARGETS]
        shown = path.relative_to(REPO) if path.is_relative_to(REPO) else path
        lines.append(f"| {shown} | {records} | {len(candidates)} | " + " | ".join(cells) + " |")
    cells = [count_and_best(t, everyone) for t in TARGETS]
    lines.append(f"| all | | {len(everyone)} | " + " | ".join(cells) + " |")
    lines += ["", "Pairs of targets met by the same candidate (all histories):", "",
              "| | " + " | ".join(t.name for t in TARGETS) + " |", "|---" * (1 + len(TARGETS)) + "|"]
    for a in TARGETS:
        row = [str(sum(met(a, c) and met(b, c) for c in everyone)) for b in TARGETS]
        lines.append(f"| {a.name} | " + " | ".join(row) + " |")
    met_counts = [sum(met(t, c) for t in TARGETS) for c in everyone]
    most = max(met_counts) if met_counts else 0
    lines += ["", f"The most targets any one candidate met: {most} of {len(TARGETS)} "
              f"({met_counts.count(most)} candidates)."]
    return "\n".join(lines) + "\n", everyone


def figure(candidates: list[Candidate], path: Path) -> None:
    studies = sorted({c.study for c in candidates})
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), constrained_layout=True)
    for study, marker in zip(studies, "osD^v<>", strict=False):
        group = [c for c in candidates if c.study == study]
        for ax, (x, y) in zip(axes, (("peak_grf_bw", "r_ankle"), ("peak_grf_bw", "cot")), strict=True):
            ax.scatter([c.values[x] for c in group], [c.values[y] for c in group], s=12, marker=marker,
                       alpha=0.6, label=study)
    for ax, (ylabel, limit) in zip(axes, (("ankle r (adult band, worst terrain)", 0.95),
                                          ("CoT (J/(kg m), worst terrain)", 3.0)), strict=True):
        ax.axvline(1.5, color="k", lw=0.8, ls="--")
        ax.axhline(limit, color="k", lw=0.8, ls="--")
        ax.set_xlabel("largest vertical ground force in steady walking (BW, worst terrain)")
        ax.set_ylabel(ylabel)
        ax.set_xscale("log")
        ax.set_xticks(FORCE_TICKS_BW, [f"{t:g}" for t in FORCE_TICKS_BW])
        ax.minorticks_off()
    axes[0].set_title("target region: upper left (<= 1.5 BW, r >= 0.95)")
    axes[1].set_title("target region: lower left (<= 1.5 BW, CoT <= 3.0)")
    axes[0].legend(fontsize=8)
    fig.suptitle("Issue 13: every walking candidate of the human-like optimizations and probes")
    tmp = path.with_suffix(".tmp.png")
    fig.savefig(tmp, dpi=120)
    plt.close(fig)
    tmp.replace(path)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("histories", nargs="*", type=Path, default=DEFAULT_HISTORIES)
    parser.add_argument("--out-stem", type=Path, default=HERE / "humanlike_targets")
    args = parser.parse_args()
    missing = [str(p) for p in args.histories if not p.is_file()]
    if missing:
        parser.error(f"no history file: {', '.join(missing)}")
    text, candidates = report([p.resolve() for p in args.histories])
    md = args.out_stem.with_suffix(".md")
    tmp = md.with_suffix(".tmp")
    tmp.write_text(text)
    tmp.replace(md)
    figure(candidates, args.out_stem.with_suffix(".png"))
    print(text)


if __name__ == "__main__":
    main()
