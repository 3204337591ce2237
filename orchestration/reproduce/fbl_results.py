"""The FBL results: Figure 4 (CoT of the optimized solutions), Figure 5 (correlations with human data, muscle
activity) and the section 4 remark on 4 NMF synergies. They walk the committed optimized parameter files
(the paper-procedure family `params/fbl_paper/solNN.toml`, made by `reflexwalk optimize`,
studies/optimize/paper_fbl/README.md) and the GH2010 gains; the optimization itself is not rerun here (hours of
Dask time, see docs/optimize.md)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ..errors import UserError
from ..gait.cycles import CycleView, joint_angle_correlation
from ..gait.norms import DEFAULT_NORM, NORM_LABELS, correlation, emg_on_periods, joint_moment_band
from ..runs.channels import MUSCLES
from ..runs.trace_io import Trace
from .core import PARAMS, Context, Outcome, Row, params_file, save_figure, write_rows_csv
from .figures import annotate_paper, label_axes, mark_paper, paper_label, paper_value, pyplot
from .nmf import nmf, row_correlations
from .walks import recorded_walk

FAMILY = "fbl_paper"  # params/fbl_paper/sol01.toml ...: the family by the paper's procedure (issue 27)
FAMILY_SIZE = 10
GH2010 = "gh2010.toml"
HUMAN_COT = paper_value("fig4.human_cot") / 1.25  # J/(kg m), Weyand et al. 2010 (paper 3.1.1: "within 25 %")


def optimized() -> tuple[str, ...]:
    """The optimized FBL solutions these results walk: the shipped solutions of the paper-procedure family,
    params/fbl_paper/solNN.toml (ordered by CoT as the paper's Figure 4); UserError when none is shipped."""
    family = sorted((PARAMS / FAMILY).glob("sol[0-9][0-9].toml"))
    if not family:
        raise UserError(f"{PARAMS / FAMILY}: no optimized FBL solution (solNN.toml) shipped; "
                        "studies/optimize/paper_fbl/ship.py writes them (studies/optimize/paper_fbl/README.md)")
    return tuple(f"{FAMILY}/{p.name}" for p in family)


def family_note() -> str:
    """Which solutions the results walk, for every FBL result's notes."""
    names = optimized()
    return (f"the optimized solutions are the {len(names)} of {FAMILY_SIZE} of the paper-procedure family finished"
            f" so far (params/fbl_paper/, studies/optimize/paper_fbl/README.md: 12 particles x 40 generations,"
            f" 1/7.5 of the paper's assumed budget)")


def _walk(ctx: Context, name: str) -> tuple[Trace | None, dict[str, Any]]:
    result = recorded_walk(params_file(name), ctx.pick(8.0, 30.0))
    return result.trace, dict(result.summary)


def fig4(ctx: Context) -> Outcome:
    rows = []
    for name in optimized():
        _, s = _walk(ctx, name)
        rows.append({"solution": name, "fell": s.get("fell"), "cot_j_per_kg_m": s.get("cot_j_per_kg_m"),
                     "steady_speed_m_s": s.get("steady_speed_m_s"), "duration_s": s.get("duration_s"),
                     "step_asymmetry": step_asymmetry(s)})
    write_rows_csv(ctx.out / "cot.csv", rows)
    walking = sorted((r for r in rows if not r["fell"] and r["cot_j_per_kg_m"] is not None),
                     key=lambda r: r["cot_j_per_kg_m"])
    cots = [float(r["cot_j_per_kg_m"]) for r in walking]
    save_figure(figure4(walking), ctx.out, "figure4")
    span = [min(cots), max(cots)] if cots else [math.nan, math.nan]
    detail = f"{len(walking)} of {len(rows)} optimized solutions walked {ctx.pick(8, 30)} s"
    asym = [float(r["step_asymmetry"]) for r in walking if math.isfinite(r["step_asymmetry"])]
    return Outcome([Row("fig4.cot_range", span, detail),
                    Row("fig4.human_cot", min(cots) if cots else math.nan, "lowest CoT of the solutions"),
                    Row("fig4.all_stable", bool(rows) and len(walking) == len(rows), detail),
                    Row("fig4.symmetric", max(asym) if asym else math.nan,
                        "|left-to-right step - right-to-left step| / their mean, steady window, worst solution")])


def figure4(walking: Sequence[Mapping[str, Any]]) -> Any:
    """Bars of the walking solutions' CoT (rows: solution, cot_j_per_kg_m) against the paper's range and the human."""
    cots = [float(r["cot_j_per_kg_m"]) for r in walking]
    fig, ax = pyplot().subplots(figsize=(6, 4), constrained_layout=True)
    mark_paper(ax, "fig4.cot_range", label=f"{paper_label('fig4.cot_range')} (10 solutions)")
    mark_paper(ax, "fig4.human_cot", label=f"{paper_label('fig4.human_cot')} (within 25 % of the human)")
    ax.axhline(HUMAN_COT, color="k", ls=":", lw=1, label=f"human ~{HUMAN_COT:g} (Weyand 2010)")
    ax.bar(range(len(cots)), cots, color="tab:blue", label="this project")
    ax.set_xticks(range(len(cots)), [r["solution"].removesuffix(".toml") for r in walking], rotation=20)
    label_axes(ax, "optimized FBL solution (parameter file)", "cost of transport (J/(kg m))",
               "Figure 4: cost of transport of optimized FBL solutions")
    ax.legend(fontsize=8)
    return fig


def step_asymmetry(summary: dict[str, Any]) -> float:
    """|mean left->right step time - mean right->left step time| / their mean, over the steady window's touchdowns."""
    touchdowns = summary.get("touchdowns") or {}
    t0 = (summary.get("steady_window_s") or [0.0])[0]
    events = sorted([(t, "left") for t in touchdowns.get("left", []) if t >= t0]
                    + [(t, "right") for t in touchdowns.get("right", []) if t >= t0])
    steps: dict[str, list[float]] = {"left": [], "right": []}
    for (ta, leg_a), (tb, leg_b) in zip(events[:-1], events[1:], strict=True):
        if leg_a != leg_b:
            steps[leg_a].append(tb - ta)
    if not steps["left"] or not steps["right"]:
        return math.nan
    a, b = float(np.mean(steps["left"])), float(np.mean(steps["right"]))
    return abs(a - b) / ((a + b) / 2)


GOLDEN_RATIO = (1 + math.sqrt(5)) / 2


def golden(ctx: Context) -> Outcome:
    """Section 3.1.2: GR0 = cycle / stance, GR1 = stance / swing, GR2 = swing / double support of the optimized
    solutions (the walk summary's gr0, gr1, gr2)."""
    rows = []
    for name in optimized():
        _, s = _walk(ctx, name)
        if s.get("fell"):
            rows.append({"solution": name, "fell": True})
            continue
        rows.append({"solution": name, "fell": False, **{k: float(s.get(k, math.nan)) for k in ("gr0", "gr1", "gr2")}})
    write_rows_csv(ctx.out / "golden_ratios.csv", rows)
    ok = [r for r in rows if not r["fell"] and all(math.isfinite(r[k]) for k in ("gr0", "gr1", "gr2"))]
    gr = {k: np.array([r[k] for r in ok]) for k in ("gr0", "gr1", "gr2")}
    save_figure(golden_figure(gr), ctx.out, "golden_ratios")
    n = len(ok)
    values = "; ".join(f"{k.upper()} " + ", ".join(f"{v:.3f}" for v in gr[k]) for k in gr)
    detail = f"{n} of {len(rows)} optimized solutions walked: {values}"
    if n:
        farthest = float(gr["gr0"][np.argmax(np.abs(gr["gr0"] - GOLDEN_RATIO))])
        mean = {k: float(v.mean()) for k, v in gr.items()}
    else:
        farthest, mean = math.nan, {k: math.nan for k in gr}
    std = {k: float(np.std(v)) if n > 1 else math.nan for k, v in gr.items()}
    spread = f"standard deviations GR0 {std['gr0']:.3f}, GR1 {std['gr1']:.3f}, GR2 {std['gr2']:.3f}"

    def claim(ok: bool) -> bool | None:
        return bool(ok) if n > 1 else None  # a bias or a spread needs at least two solutions

    return Outcome([
        Row("golden.gr0_sigma", farthest, detail),
        Row("golden.gr1_close", mean["gr1"], "mean over the solutions"),
        Row("golden.gr1_below", claim(mean["gr1"] < GOLDEN_RATIO), f"mean GR1 {mean['gr1']:.3f}"),
        Row("golden.gr1_more_variable", claim(std["gr1"] > std["gr0"]), spread),
        Row("golden.gr2_above", claim(mean["gr2"] > GOLDEN_RATIO), f"mean GR2 {mean['gr2']:.3f}"),
        Row("golden.gr2_more_variable", claim(std["gr2"] > std["gr1"]), spread),
    ], [f"GR0 above the golden ratio means a stance shorter than 62 % of the cycle; the paper's reason for its own"
        f" longer swing (no toes: the leg leaves the ground early) holds for this model's foot too; {family_note()}"])


def golden_figure(gr: Mapping[str, np.ndarray]) -> Any:
    """The solutions' GR0, GR1, GR2 (key -> one value per solution) against the golden ratio."""
    fig, ax = pyplot().subplots(figsize=(6, 4), constrained_layout=True)
    for i, k in enumerate(("gr0", "gr1", "gr2")):
        ax.plot(np.full(len(gr[k]), i) + np.linspace(-0.15, 0.15, len(gr[k])), gr[k], "o", label=k.upper())
    mark_paper(ax, "golden.gr0_sigma", label=f"{paper_label('golden.gr0_sigma')} (golden ratio: GR0, GR1 close to it)")
    ax.set_xticks(range(3), ["GR0 cycle/stance", "GR1 stance/swing", "GR2 swing/double support"])
    label_axes(ax, "gait ratio", "ratio of durations (-)", "Section 3.1.2: gait ratios of the optimized solutions")
    annotate_paper(ax, ["golden.gr1_below", "golden.gr2_above"], loc="lower right")
    ax.legend(fontsize=8, loc="upper left")
    return fig


def torque_correlation(trace: Trace) -> dict[str, float]:
    """Mean left-leg joint torque cycle against the human moment band mean (Schwartz 2008, free speed)."""
    view = CycleView.of(trace, "left")
    out = {}
    for joint in ("hip", "knee", "ankle"):
        cycles = view.normalised(trace, f"left.{joint}.torque") if trace.has(f"left.{joint}.torque") else []
        out[joint] = correlation(cycles.mean(axis=0), joint_moment_band(joint).mean) if len(cycles) else math.nan
    return out


def emg_agreement(trace: Trace) -> dict[str, float]:
    """Per muscle: share of its mean left-leg activation cycle that falls inside the human EMG on-periods."""
    view = CycleView.of(trace, "left")
    pct = np.linspace(0.0, 100.0, 101)
    out = {}
    for muscle, periods in emg_on_periods().items():
        cycles = view.normalised(trace, f"left.{muscle}.activation")
        if not len(cycles):
            out[muscle] = math.nan
            continue
        mean = cycles.mean(axis=0)
        on = np.zeros_like(pct, dtype=bool)
        for a, b in periods:
            on |= (pct >= a) & (pct <= b)
        out[muscle] = float(mean[on].sum() / max(mean.sum(), 1e-12))
    return out


def fig5(ctx: Context) -> Outcome:
    rows = []
    for name in (GH2010, *optimized()):
        trace, s = _walk(ctx, name)
        if trace is None or s.get("fell"):
            rows.append({"solution": name, "fell": True})
            continue
        row: dict[str, Any] = {"solution": name, "fell": False, "steady_speed_m_s": s.get("steady_speed_m_s")}
        row.update({f"angle_r_{j}": v for j, v in joint_angle_correlation(trace).items()})
        row.update({f"torque_r_{j}": v for j, v in torque_correlation(trace).items()})
        row.update({f"emg_share_{m}": v for m, v in emg_agreement(trace).items()})
        row["cot_j_per_kg_m"] = s.get("cot_j_per_kg_m")
        row["hip_rom_deg"] = hip_range_of_motion(trace)
        rows.append(row)
    write_rows_csv(ctx.out / "correlations.csv", rows)
    ok = [r for r in rows if not r["fell"]]
    save_figure(figure5(ok), ctx.out, "figure5")
    gh = next((r for r in ok if r["solution"] == GH2010), {})
    opt = [r for r in ok if r["solution"] != GH2010]
    torque_order = [r["torque_r_ankle"] > max(r["torque_r_hip"], r["torque_r_knee"]) for r in opt]
    ankle = [np.mean([r[f"emg_share_{m}"] for m in ("SOL", "GAS", "TA")]) for r in opt]
    prox = [np.mean([r[f"emg_share_{m}"] for m in ("GLU", "VAS", "HAM")]) for r in opt]
    muscles_claim = bool(opt) and bool(sum(a > p for a, p in zip(ankle, prox, strict=True)) > len(opt) / 2)
    hf_higher = sum(r["emg_share_HF"] > p for r, p in zip(opt, prox, strict=True))
    ankle_low = sum(r["angle_r_ankle"] < min(r["angle_r_hip"], r["angle_r_knee"]) for r in opt)
    speeds = [float(r["steady_speed_m_s"]) for r in opt if r.get("steady_speed_m_s") is not None]
    by_cot = sorted((r for r in opt if r.get("cot_j_per_kg_m") is not None), key=lambda r: r["cot_j_per_kg_m"])
    rom_claim = bool(by_cot[-1]["hip_rom_deg"] < by_cot[0]["hip_rom_deg"]) if len(by_cot) > 1 else None
    rom_detail = ("hip range of motion, mean left cycle: "
                  f"cheapest {by_cot[0]['solution']} {by_cot[0]['hip_rom_deg']:.1f} deg, "
                  f"costliest {by_cot[-1]['solution']} {by_cot[-1]['hip_rom_deg']:.1f} deg" if len(by_cot) > 1
                  else "fewer than 2 walking solutions")
    return Outcome([
        Row("fig5.hip_angle_r", gh.get("angle_r_hip"), f"GH2010 gains, mean left cycle vs {NORM_LABELS[DEFAULT_NORM]}"),
        Row("fig5.knee_angle_r", gh.get("angle_r_knee"), "as above"),
        Row("fig5.ankle_angle_r", gh.get("angle_r_ankle"), "as above"),
        Row("fig5.gh2010_speed", gh.get("steady_speed_m_s"), "steady speed of the GH2010 walk"),
        Row("fig5.ankle_torque_highest", bool(opt) and bool(sum(torque_order) > len(opt) / 2),
            f"ankle torque r above hip and knee in {sum(torque_order)} of {len(opt)} optimized solutions"),
        Row("fig5.ankle_muscles_match", muscles_claim,
            "share of activation inside human EMG-on periods, SOL/GAS/TA mean vs GLU/VAS/HAM mean, "
            f"higher in {sum(a > p for a, p in zip(ankle, prox, strict=True))} of {len(opt)} solutions"),
        Row("fig5.opt_speed", float(np.mean(speeds)) if speeds else math.nan,
            "steady speeds " + ", ".join(f"{v:.2f}" for v in speeds) + " m/s"),
        Row("fig5.hf_muscle_match", bool(opt) and bool(hf_higher > len(opt) / 2),
            f"HF share above the GLU/VAS/HAM mean in {hf_higher} of {len(opt)} solutions (HF's human on-periods here"
            " are the iliopsoas'; the paper's Figure 5E compares HF with the adductor longus, caption (i))"),
        Row("fig5.ankle_angle_lowest", bool(opt) and bool(ankle_low > len(opt) / 2),
            f"ankle angle r below hip and knee in {ankle_low} of {len(opt)} optimized solutions"),
        Row("fig5.hip_rom_costliest_smaller", rom_claim, rom_detail),
    ], ["the GH2010 rows differ from the paper's port of the same gains: its contact model differs, as the paper"
        f" says of its own (section 2.3); {family_note()}"])


FIG5_ANGLE_KEYS = {"hip": "fig5.hip_angle_r", "knee": "fig5.knee_angle_r", "ankle": "fig5.ankle_angle_r"}


def figure5(ok: Sequence[Mapping[str, Any]]) -> Any:
    """Joint angle and torque correlations with human data per walking parameter set (rows: solution,
    angle_r_<joint>, torque_r_<joint>, emg_share_<muscle>), and the first set's activation inside human EMG-on."""
    fig, axes = pyplot().subplots(1, 3, figsize=(13, 4.2), constrained_layout=True)
    labels = [r["solution"].removesuffix(".toml") for r in ok]
    width = 0.27
    panels = ((axes[0], "angle_r_", "A", "joint angle"), (axes[1], "torque_r_", "C", "joint torque"))
    for ax, prefix, panel, what in panels:
        for i, joint in enumerate(("hip", "knee", "ankle")):
            ax.bar(np.arange(len(ok)) + width * (i - 1), [r[prefix + joint] for r in ok], width, label=joint)
        ax.set_xticks(range(len(ok)), labels, rotation=25, fontsize=7)
        values = [float(r[prefix + j]) for r in ok for j in ("hip", "knee", "ankle")]
        ax.set_ylim(min([-0.25, *(v - 0.1 for v in values if math.isfinite(v))]), 1.05)
        label_axes(ax, "parameter set", f"{what} correlation r with human data (-)",
                   f"Figure 5{panel}: {what} r vs human")
    # the paper's angle correlations are of the GH2010 gains: short lines over that set's bars
    at = labels.index(GH2010.removesuffix(".toml")) if GH2010.removesuffix(".toml") in labels else 0
    centres = [at + width * (i - 1) for i in range(3)]
    axes[0].hlines([paper_value(FIG5_ANGLE_KEYS[j]) for j in ("hip", "knee", "ankle")],
                   [c - width / 2 for c in centres], [c + width / 2 for c in centres], colors="k", lw=2.5,
                   label="paper, GH2010 gains: " + ", ".join(f"{j} {paper_value(k):g}"
                                                            for j, k in FIG5_ANGLE_KEYS.items()))
    axes[0].legend(fontsize=7, loc="lower left")
    annotate_paper(axes[1], ["fig5.ankle_torque_highest"], loc="lower right")
    axes[1].legend(fontsize=7, loc="lower left")
    if ok:
        axes[2].bar(MUSCLES, [ok[0][f"emg_share_{m}"] for m in MUSCLES], label=labels[0])
    axes[2].set_ylim(0, 1.15)
    label_axes(axes[2], "muscle (left leg)", "share of activation inside human EMG-on periods (-)",
               f"Figure 5E: activation in human EMG-on ({labels[0] if labels else '-'})")
    annotate_paper(axes[2], ["fig5.ankle_muscles_match", "fig5.hf_muscle_match"])
    return fig


def hip_range_of_motion(trace: Trace) -> float:
    """Range (deg) of the mean left hip angle cycle."""
    cycles = CycleView.of(trace, "left").normalised(trace, "left.hip.angle")
    return float(np.degrees(np.ptp(cycles.mean(axis=0)))) if len(cycles) else math.nan


def feedback_matrix(trace: Trace, leg: str = "left") -> tuple[list[str], np.ndarray]:
    """The mean gait cycle (101 points, touchdown to touchdown of `leg`, steady window) of the gated activity |X_in|
    of every feedback pathway of that leg (rows, each scaled to max 1; pathways silent over the cycle dropped)."""
    from reflexwalk.fmu_build.variables import INTERNEURONS

    from ..gait.events import normalise_cycles

    view = CycleView.of(trace, leg)
    state = trace[f"{leg}.limb_state"].round()
    gates = {"stance": state >= 1, "swing": state == 0, "cycle": np.ones_like(state, bool), "stance end": state == 2}
    names, rows = [], []
    if view.n == 0:
        return names, np.zeros((0, 101))
    for _enum, suffix, effect, _law in INTERNEURONS:
        channel = f"{leg}.interneuron.{suffix}"
        if not trace.has(channel):
            continue
        gate = "stance end" if "stance end" in effect else effect.split()[1].rstrip(",")
        mean = normalise_cycles(trace.time, np.abs(trace[channel]) * gates[gate], view.bounds, 101).mean(axis=0)
        if mean.max() > 0:
            names.append(channel)
            rows.append(mean / mean.max())
    return names, np.array(rows)


def synergies(ctx: Context) -> Outcome:
    ks = range(1, 7)
    table = []
    worst_at_4: list[float] = []
    mean_at_4: list[float] = []
    overall_at_4: list[float] = []
    mn_at_4: list[float] = []
    for name in optimized():
        trace, s = _walk(ctx, name)
        if trace is None or s.get("fell"):
            continue
        mn = motoneuron_matrix(trace)
        f_mn = nmf(mn, 4, iterations=ctx.pick(400, 2000), restarts=ctx.pick(2, 5))
        mn_at_4.append(float(np.nanmean(row_correlations(mn, f_mn.reconstruct()))))
        names, v = feedback_matrix(trace)
        for k in ks:
            f = nmf(v, k, iterations=ctx.pick(400, 2000), restarts=ctx.pick(2, 5))
            r = row_correlations(v, f.reconstruct())
            table.append({"solution": name, "k": k, "n_pathways": len(names), "min_r": float(np.nanmin(r)),
                          "mean_r": float(np.nanmean(r)), "worst_pathway": names[int(np.nanargmin(r))],
                          "overall_r": float(np.corrcoef(v.ravel(), f.reconstruct().ravel())[0, 1]),
                          "residual": f.residual})
            if k == 4:
                overall_at_4.append(table[-1]["overall_r"])
                mean_at_4.append(float(np.nanmean(r)))
                worst_at_4.append(float(np.nanmin(r)))
    write_rows_csv(ctx.out / "nmf.csv", table)
    save_figure(synergies_figure(table), ctx.out, "synergies")
    return Outcome([Row("nmf.four_synergies", min(mean_at_4) if mean_at_4 else math.nan,
                        f"{len(mean_at_4)} optimized solutions, left leg, mean gait cycle of each gated |X_in| "
                        f"(rows scaled to max 1); lowest over the solutions of the mean r; the worst single pathway "
                        f"reaches r = {min(worst_at_4):.3f}; all pathways together (flattened) r = "
                        f"{min(overall_at_4):.3f} to {max(overall_at_4):.3f}" if mean_at_4 else "no walk"),
                    Row("nmf.four_synergies_motoneurons", min(mn_at_4) if mn_at_4 else math.nan,
                        f"{len(mn_at_4)} optimized solutions, left leg, mean gait cycle of the 7 muscle stimulations "
                        "(rows scaled to max 1); lowest over the solutions of the mean r" if mn_at_4 else "no walk")],
                   [f"the feedback pathways are rebuilt less well than the 7 motoneurons: sparse pathways (gated to a"
                    f" short phase) are the worst rebuilt; {family_note()}"])


def synergies_figure(table: Sequence[Mapping[str, Any]]) -> Any:
    """Mean and worst pathway correlation against the number of synergies (rows: solution, k, mean_r, min_r)."""
    fig, ax = pyplot().subplots(figsize=(6, 4), constrained_layout=True)
    for name in dict.fromkeys(r["solution"] for r in table):
        mine = [r for r in table if r["solution"] == name]
        ax.plot([r["k"] for r in mine], [r["mean_r"] for r in mine], "o-", label=f"{name} (mean)")
        ax.plot([r["k"] for r in mine], [r["min_r"] for r in mine], "x--", alpha=0.6, label=f"{name} (worst)")
    mark_paper(ax, "nmf.four_synergies", label=f"{paper_label('nmf.four_synergies')} with 4 synergies")
    label_axes(ax, "number of synergies k (-)", "correlation r, rebuilt vs original pathway (-)",
               "Section 4: feedback pathways from k NMF synergies")
    ax.legend(fontsize=6)
    return fig


def motoneuron_matrix(trace: Trace, leg: str = "left") -> np.ndarray:
    """The mean gait cycle (101 points) of every muscle's stimulation (the motoneuron output), rows scaled to max 1."""
    view = CycleView.of(trace, leg)
    rows = []
    for muscle in MUSCLES:
        cycles = view.normalised(trace, f"{leg}.{muscle}.stimulation")
        if len(cycles):
            mean = np.clip(cycles.mean(axis=0), 0.0, None)
            if mean.max() > 0:
                rows.append(mean / mean.max())
    return np.array(rows) if rows else np.zeros((0, 101))
