"""The 3FBL results: Table 3 and the passive check, Table 4, Figures 6, 7 and 8, the speed transition.

Each fronts a `reflexwalk cpg ...` study (docs/cpg.md) and uses its cells, evaluator and analysis; `--quick`
walks fewer cells for less time (the CPGs engage at 5 s, so a quick walk is 7 to 8 s: 2 to 3 s of 3FBL).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ..cpg.passive import correlations
from ..cpg.pathways import PATHWAYS
from ..cpg.speed.transition import WINDOW_S, speed_over_time
from ..cpg.studies import STUDY_DURATION_S, grid_cells, sensitivity, sweep_cells
from ..gait.cycles import CycleView
from ..gait.norms import DEFAULT_NORM, NORM_LABELS, correlation, geyer_to_clinical_deg, norm_band
from ..params import load_params
from ..resources import project_dir, scenarios_dir
from ..runs.channels import JOINTS
from ..scenario import load_scenario
from .core import Context, Outcome, Row, paper_values, params_file, read_rows_csv, save_figure, write_rows_csv
from .figures import annotate_paper, label_axes, mark_paper, paper_label, paper_value, pyplot
from .walks import recorded_walk, walk_cells

QUICK_S = 8.0
STUDIES = project_dir() / "studies"
ANKLE_PATHWAYS = ("SOL_from_SOL_force", "TA_from_SOL_force", "TA_from_TA_length", "GAS_from_GAS_force")
GRID_MODELS = ("hipA", "hipB", "biArt", "ankle")
N_FEEDBACKS = 15  # paper Table 1 (docs/cpg.md, "Feedback activity")
BASE_NOTE = ("why rows differ: every 3FBL model here is built on the hand-tuned GH2010 gains, not on the paper's"
             " optimized, slope-robust FBL solution; the rebuild on that base waits for the family of"
             " studies/optimize/paper_fbl/README.md (issue 27 items 1 and 3)")


def _number(x: Any) -> float:
    """A CSV or summary value as a float (NaN for a missing one)."""
    return math.nan if x is None or x == "" else float(x)


def _walked(r: Mapping[str, Any]) -> bool:
    return r.get("fell") is False and r.get("steady_speed_m_s") is not None


def feedback_activity_of(params: Mapping[str, Any]) -> dict[str, float]:
    """Paper 2.6, sum(alpha)/N from a parameter file's cpg.* values (a pathway without CPG has alpha 1)."""
    def alpha(name: str) -> float:
        return float(params.get(f"cpg.{name}.alpha", 1.0)) if int(params.get(f"cpg.{name}.type", 0)) else 1.0

    muscle = [alpha(p.name) for p in PATHWAYS if p.muscle_sensor]
    others = [alpha(p.name) for p in PATHWAYS if not p.muscle_sensor]
    rest = N_FEEDBACKS - len(muscle) - len(others)
    return {"muscle": 100 * sum(muscle) / len(muscle), "all": 100 * (sum(muscle) + sum(others) + rest) / N_FEEDBACKS}


CPG_TYPES = {1: "osc", 2: "cst"}
TABLE3_MODELS = ("ankle", "biArt", "hipA", "hipB", "fdb_min")


def table3_mismatches(params: Mapping[str, Any], column: Mapping[str, Sequence[Any]], tol: float = 0.05) -> list[str]:
    """The muscle-sensor pathways whose CPG type or 1 - alpha differ from a Table 3 column (pathway -> [type,
    1 - alpha]; a pathway not named, or named with 1 - alpha = 0, has no CPG share)."""
    out = []
    for pathway in (p.name for p in PATHWAYS if p.muscle_sensor):
        kind = CPG_TYPES.get(int(params.get(f"cpg.{pathway}.type", 0)), "none")
        share = 1.0 - float(params.get(f"cpg.{pathway}.alpha", 1.0)) if kind != "none" else 0.0
        want_kind, want_share = column.get(pathway, ("none", 0.0))
        if want_share <= tol and share <= tol:
            continue  # no CPG share in both (Table 3's "Osc 0.0" is pure feedback)
        if kind != want_kind or abs(share - float(want_share)) > tol:
            out.append(f"{pathway} {kind} {share:.2g} (paper {want_kind} {float(want_share):.2g})")
    return out


def table3(ctx: Context) -> Outcome:
    activity = []
    for model in ("ankle", "biArt", "hipA", "hipB", "fdb_min", "fdb_min_sol_first", "fdb_min_table3"):
        a = feedback_activity_of(load_params(params_file(f"3fbl_{model}.toml")))
        activity.append({"model": model, "muscle_pct": round(a["muscle"], 2), "all_pct": round(a["all"], 2)})
    write_rows_csv(ctx.out / "feedback_activity.csv", activity)
    result = recorded_walk(params_file("3fbl_passive.toml"), ctx.pick(QUICK_S, 20.0))
    if result.trace is None or result.fell:
        worst, corr = math.nan, {}
    else:
        check = correlations(result.trace)
        worst, corr = check.worst_muscle_pathway[1], check.correlation
    write_rows_csv(ctx.out / "passive.csv", [{"pathway": k, "r": v} for k, v in corr.items()])
    save_figure(passive_figure(corr, activity), ctx.out, "passive")
    fdb = next(a for a in activity if a["model"] == "fdb_min")
    maps = []
    for model in TABLE3_MODELS:
        wrong = table3_mismatches(load_params(params_file(f"3fbl_{model}.toml")),
                                  paper_values()[f"table3.map_{model}"]["column"])
        maps.append(Row(f"table3.map_{model}", not wrong, f"params/3fbl_{model}.toml: " + (
            "every entry as in Table 3" if not wrong else "differs on " + "; ".join(wrong)
            + (" (the fdb_min procedure on the GH2010 base found another map: docs/cpg.md, studies/cpg_fdb_min_osc;"
               " the paper's column is params/3fbl_fdb_min_table3.toml)" if model == "fdb_min" else ""))))
    return Outcome([
        Row("table3.passive_min_r", worst, f"worst of the 18 muscle-sensor predictors, {ctx.pick(QUICK_S, 20):g} s walk"
            " of 3fbl_passive.toml, from 5 s on"),
        Row("table3.fdb_min_muscle_activity", fdb["muscle_pct"],
            "params/3fbl_fdb_min.toml (`reflexwalk cpg fdbmin --kinds osc_first`)"),
        Row("table3.fdb_min_all_activity", fdb["all_pct"], "as above, N = 15"),
        *maps,
    ], [BASE_NOTE])


def passive_figure(corr: Mapping[str, float], activity: Sequence[Mapping[str, Any]]) -> Any:
    """Left: the passive CPG predictors' correlation with their feedback (pathway -> r). Right: the feedback
    activity of each 3FBL model (rows: model, muscle_pct, all_pct), the paper's fdb_min marked."""
    fig, (ax, bx) = pyplot().subplots(1, 2, figsize=(12, 4.5), constrained_layout=True, width_ratios=(3, 2))
    ax.barh(list(corr), list(corr.values()), label="this project (passive CPGs)")
    mark_paper(ax, "table3.passive_min_r", axis="x", label=f"{paper_label('table3.passive_min_r')} (lowest r)")
    ax.set_xlim(min([0.9, *[v for v in corr.values() if np.isfinite(v)]]), 1.0)
    ax.tick_params(axis="y", labelsize=6)
    label_axes(ax, "correlation r, CPG predictor vs its feedback (-)", "predictor (pathway, sensor)",
               "Section 3.2.1 passive check")
    ax.legend(fontsize=7, loc="lower left")
    models = [a["model"] for a in activity]
    x = np.arange(len(models))
    bx.bar(x - 0.2, [a["muscle_pct"] for a in activity], 0.4, label="9 muscle-sensor pathways")
    bx.bar(x + 0.2, [a["all_pct"] for a in activity], 0.4, label=f"all {N_FEEDBACKS} feedbacks")
    at = models.index("fdb_min") if "fdb_min" in models else 0
    keys = ("table3.fdb_min_muscle_activity", "table3.fdb_min_all_activity")
    bx.hlines([paper_value(k) for k in keys], [at - 0.4, at], [at, at + 0.4], colors="k", lw=2.5,
              label="paper, 3FBL_fdb_min: " + ", ".join(f"{paper_value(k):g} %" for k in keys))
    bx.set_xticks(x, models, rotation=25, fontsize=7)
    label_axes(bx, "3FBL model (params/3fbl_*.toml)", "feedback activity (%)", "Section 2.6: feedback activity")
    bx.legend(fontsize=7, loc="lower left")
    return fig


def table4(ctx: Context) -> Outcome:
    pathways = ctx.pick(["HF_from_HAM_length", "SOL_from_SOL_force", "GAS_from_GAS_force"],
                        [p.name for p in PATHWAYS if p.muscle_sensor])
    cells = sweep_cells(["osc"], steps=ctx.pick(3, 11), pathways=pathways)
    rows = walk_cells(ctx, cells, params_file("3fbl_passive.toml"), ctx.pick(QUICK_S, STUDY_DURATION_S),
                      study_csv=STUDIES / "cpg_replacement" / "replacement.csv")
    write_rows_csv(ctx.out / "replacement.csv", rows)
    table = sensitivity(rows)
    write_rows_csv(ctx.out / "sensitivity.csv", table)
    save_figure(table4_figure(table), ctx.out, "table4")
    sen = {r["pathway"]: float(r["fdb_sen"]) for r in table}
    ankle = [sen[p] for p in ANKLE_PATHWAYS if p in sen]
    step = 1 / (ctx.pick(3, 11) - 1)
    return Outcome([
        Row("table4.hf_from_ham_sensitive", sen.get("HF_from_HAM_length"), f"beta steps of {step:g}"),
        Row("table4.ankle_replaceable", max(ankle) if ankle else math.nan,
            f"largest FDB_sen of {', '.join(p for p in ANKLE_PATHWAYS if p in sen)}"),
        Row("table4.gait2_sensitive_count", float(sum(v > 0 for v in sen.values())) if sen else math.nan,
            f"of the {len(sen)} swept pathways, on the GH2010 gait (studies/cpg_replacement/README.md: every pathway"
            " is replaceable there; the paper's gait 2 is an optimized slope-robust solution,"
            " studies/optimize/paper_fbl/README.md)"),
    ], [BASE_NOTE])


def table4_figure(table: Sequence[Mapping[str, Any]]) -> Any:
    """FDB_sen of each swept pathway (rows: pathway, fdb_sen), the paper's range for HF <- HAM length marked."""
    fig, ax = pyplot().subplots(figsize=(7.5, 4), constrained_layout=True)
    names = [r["pathway"] for r in table]
    ax.barh(names, [float(r["fdb_sen"]) for r in table], label="this project (GH2010 gait)")
    low, high = paper_value("table4.hf_from_ham_sensitive")
    label = f"{paper_label('table4.hf_from_ham_sensitive')} (HF <- HAM length, 5 of 7 gaits)"
    if "HF_from_HAM_length" in names:
        at = names.index("HF_from_HAM_length")
        ax.fill_betweenx([at - 0.4, at + 0.4], low, high, color="0.6", alpha=0.5, label=label)
    else:
        mark_paper(ax, "table4.hf_from_ham_sensitive", axis="x", label=label)
    ax.set_xlim(0, 1)
    ax.tick_params(axis="y", labelsize=7)
    label_axes(ax, "FDB_sen (-): first beta whose walk falls; 0 = fully replaceable", "pathway (muscle <- sensor)",
               "Table 4: feedback sensitivity, osc predictors")
    annotate_paper(ax, ["table4.ankle_replaceable"], loc="lower right")
    ax.legend(fontsize=7, loc="upper right")
    return fig


def slope(x: Sequence[float], y: Sequence[float]) -> float:
    """Least-squares slope dy/dx (NaN with fewer than two distinct x)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    if len(x) < 2 or np.ptp(x) == 0:
        return math.nan
    return float(np.polyfit(x, y, 1)[0])


def fig6(ctx: Context) -> Outcome:
    pathways = ctx.pick(["SOL_from_SOL_force", "HF_from_HF_length"], [p.name for p in PATHWAYS if p.muscle_sensor])
    cells = sweep_cells(["cst", "osc"], steps=ctx.pick(3, 11), pathways=pathways)
    rows = walk_cells(ctx, cells, params_file("3fbl_passive.toml"), ctx.pick(QUICK_S, STUDY_DURATION_S),
                      study_csv=STUDIES / "cpg_alpha" / "alpha.csv")
    write_rows_csv(ctx.out / "alpha.csv", rows)

    def trend(kind: str, name: str, key: str) -> float:
        mine = [r for r in rows if r["kind"] == kind and r["pathway"] == name and _walked(r)]
        return slope([float(r["beta"]) for r in mine], [float(r[key]) for r in mine])

    def linearity(kind: str, name: str, key: str) -> float:
        mine = [r for r in rows if r["kind"] == kind and r["pathway"] == name and _walked(r)]
        return r_squared([float(r["beta"]) for r in mine], [float(r[key]) for r in mine])

    def fallen_share(kind: str) -> float:
        mine = [r for r in rows if r["kind"] == kind]
        return sum(r.get("fell") is True for r in mine) / len(mine) if mine else math.nan

    def speed_range(kind: str) -> float:
        spans = []
        for name in pathways:
            v = [float(r["steady_speed_m_s"]) for r in rows
                 if r["kind"] == kind and r["pathway"] == name and _walked(r)]
            if len(v) > 1:
                spans.append(max(v) - min(v))
        return float(np.mean(spans)) if spans else math.nan

    save_figure(figure6(rows, pathways), ctx.out, "figure6")
    cst, osc = speed_range("cst"), speed_range("osc")
    return Outcome([
        Row("fig6.sol_cst_speed", trend("cst", "SOL_from_SOL_force", "steady_speed_m_s"), "walking cells only"),
        Row("fig6.sol_cst_stride", trend("cst", "SOL_from_SOL_force", "stride_length_m"), "walking cells only"),
        Row("fig6.hf_cst_speed", trend("cst", "HF_from_HF_length", "steady_speed_m_s"), "walking cells only"),
        Row("fig6.cst_stronger_than_osc", bool(cst > osc) if np.isfinite(cst) and np.isfinite(osc) else None,
            f"mean speed span per pathway: cst {cst:.3f} m/s, osc {osc:.3f} m/s"),
        Row("fig6.sol_cst_speed_linear", linearity("cst", "SOL_from_SOL_force", "steady_speed_m_s"),
            "R^2 of a straight line, walking cells only"),
        Row("fig6.sol_cst_stride_linear", linearity("cst", "SOL_from_SOL_force", "stride_length_m"),
            "R^2 of a straight line, walking cells only"),
        Row("fig6.hf_cst_stride_flat", abs(trend("cst", "HF_from_HF_length", "stride_length_m")),
            "|slope|, walking cells only (SOL <- SOL force: "
            f"{trend('cst', 'SOL_from_SOL_force', 'stride_length_m'):+.3f})"),
        Row("fig6.cst_falls_more", bool(fallen_share("cst") > fallen_share("osc"))
            if np.isfinite(fallen_share("cst")) and np.isfinite(fallen_share("osc")) else None,
            f"fallen cells: cst {fallen_share('cst'):.0%}, osc {fallen_share('osc'):.0%} of the sweeps"
            + (" (on the GH2010 gait no osc or cst cell falls: studies/cpg_alpha/README.md)"
               if fallen_share("cst") == 0 else "")),
    ], ["the sweeps run on params/3fbl_passive.toml, the GH2010 gait with passive CPGs (studies/cpg_alpha/README.md);"
        " SOL's speed drops most at the first cst step, so a line fits its stride better than its speed; " + BASE_NOTE])


FIG6_NOTES = {("cst", "steady_speed_m_s"): ["fig6.sol_cst_speed", "fig6.hf_cst_speed"],
              ("cst", "stride_length_m"): ["fig6.sol_cst_stride", "fig6.hf_cst_stride_flat"],
              ("osc", "steady_speed_m_s"): ["fig6.cst_stronger_than_osc"],
              ("osc", "stride_length_m"): ["fig6.cst_falls_more"]}


def figure6(rows: Sequence[Mapping[str, Any]], pathways: Sequence[str]) -> Any:
    """Speed and stride length of the walking cells against the CPG share (rows: kind, pathway, beta, fell,
    steady_speed_m_s, stride_length_m), cst predictors left, osc right; the paper's trends in a box."""
    fig, axes = pyplot().subplots(2, 2, figsize=(11, 7), constrained_layout=True, sharex=True)
    for col, kind in enumerate(("cst", "osc")):
        for name in pathways:
            mine = [r for r in rows if r["kind"] == kind and r["pathway"] == name and _walked(r)]
            for row, key in enumerate(("steady_speed_m_s", "stride_length_m")):
                axes[row][col].plot([float(r["beta"]) for r in mine], [_number(r.get(key)) for r in mine], "o-",
                                    ms=3, label=name)
        for row, (key, what) in enumerate((("steady_speed_m_s", "steady speed (m/s)"),
                                           ("stride_length_m", "stride length (m)"))):
            ax = axes[row][col]
            label_axes(ax, "CPG share 1 - alpha (-)", what,
                       f"Figure 6A: IN_cpg^{kind} predictors" if row == 0 else None)
            ax.xaxis.set_tick_params(labelbottom=True)
            annotate_paper(ax, FIG6_NOTES[(kind, key)], loc="lower left")
            if pathways:
                ax.legend(fontsize=6, loc="upper right")
    return fig


def r_squared(x: Sequence[float], y: Sequence[float]) -> float:
    """Coefficient of determination of a least-squares line (NaN with fewer than three points or constant y)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    if len(x) < 3 or np.ptp(x) == 0 or np.ptp(y) == 0:
        return math.nan
    fit = np.polyval(np.polyfit(x, y, 1), x)
    return float(1 - np.sum((y - fit) ** 2) / np.sum((y - y.mean()) ** 2))


def _mean_cycle(trace: Any, joint: str) -> np.ndarray:
    cycles = CycleView.of(trace, "left").normalised(trace, f"left.{joint}.angle")
    return geyer_to_clinical_deg(joint, cycles.mean(axis=0)) if len(cycles) else np.full(101, np.nan)


def _mean_cycle_of(trace: Any, channel: str) -> np.ndarray:
    cycles = CycleView.of(trace, "left").normalised(trace, channel)
    return cycles.mean(axis=0) if len(cycles) else np.full(101, np.nan)


def knee_swing_peak(trace: Any) -> float:
    """% of the cycle where the mean left knee flexion (clinical) peaks, looked for after 40 % (swing)."""
    knee = _mean_cycle(trace, "knee")
    return float(40 + np.nanargmax(knee[40:])) if np.isfinite(knee).any() else math.nan


def fig7(ctx: Context) -> Outcome:
    duration = ctx.pick(QUICK_S, 60.0)
    fdb = recorded_walk(params_file("3fbl_fdb_min.toml"), duration)
    fbl = recorded_walk(params_file("gh2010.toml"), duration)
    rows = [{"model": m, "fell": r.fell, "steady_speed_m_s": r.summary.get("steady_speed_m_s"),
             "cot_j_per_kg_m": r.summary.get("cot_j_per_kg_m"), "duration_s": r.summary.get("duration_s")}
            for m, r in (("3FBL_fdb_min", fdb), ("FBL (GH2010)", fbl))]
    write_rows_csv(ctx.out / "fdb_min_vs_fbl.csv", rows)
    ok = not fdb.fell and not fbl.fell and fdb.trace is not None and fbl.trace is not None
    cycles = {m: {j: _mean_cycle(r.trace, j) for j in JOINTS} for m, r in (("FBL (GH2010)", fbl), ("3FBL_fdb_min", fdb))
              if ok}
    save_figure(figure7(cycles, {r["model"]: r["steady_speed_m_s"] for r in rows}), ctx.out, "figure7")
    hip_r = correlation(cycles["3FBL_fdb_min"]["hip"], cycles["FBL (GH2010)"]["hip"]) if ok else math.nan
    v_fdb, v_fbl = rows[0]["steady_speed_m_s"], rows[1]["steady_speed_m_s"]
    change = 100 * (v_fdb / v_fbl - 1) if ok and v_fdb and v_fbl else math.nan
    muscle_r = {m: correlation(_mean_cycle_of(fdb.trace, f"left.{m}.activation"),
                               _mean_cycle_of(fbl.trace, f"left.{m}.activation")) if ok else math.nan
                for m in ("SOL", "GAS", "TA")}
    ankle_r = {q: correlation(_mean_cycle_of(fdb.trace, f"left.ankle.{q}"),
                              _mean_cycle_of(fbl.trace, f"left.ankle.{q}")) if ok else math.nan
               for q in ("angle", "torque")}
    duty = (fdb.summary.get("duty_factor"), fbl.summary.get("duty_factor"))
    peaks = (knee_swing_peak(fdb.trace), knee_swing_peak(fbl.trace)) if ok else (math.nan, math.nan)
    return Outcome([
        Row("fig7.fdb_min_speed", v_fdb if not fdb.fell else math.nan, f"{duration:g} s walk, steady speed"),
        Row("fig7.fdb_min_speed_change", change, f"FBL here is GH2010 at {v_fbl} m/s" if v_fbl else "FBL fell"),
        Row("fig7.fdb_min_hip_unchanged", hip_r, "mean left hip cycles, fdb_min vs FBL"),
        Row("fig7.ankle_muscles_differ", max(muscle_r.values()) if ok else math.nan,
            "mean left activation cycles, fdb_min vs FBL: "
            + ", ".join(f"{m} r = {v:.3f}" for m, v in muscle_r.items())),
        Row("fig7.ankle_shape_kept", min(ankle_r.values()) if ok else math.nan,
            "mean left ankle cycles, fdb_min vs FBL: " + ", ".join(f"{q} r = {v:.3f}" for q, v in ankle_r.items())),
        Row("fig7.longer_stance", bool(duty[0] > duty[1]) if ok and None not in duty else None,
            f"duty factor fdb_min {duty[0]:.3f}, FBL {duty[1]:.3f}" if ok and None not in duty else "a walk fell"),
        Row("fig7.knee_peak_later", bool(peaks[0] > peaks[1]) if ok else None,
            f"knee flexion peak at {peaks[0]:.0f} % (fdb_min) and {peaks[1]:.0f} % (FBL) of the cycle (1 % bins)"),
    ], ["FBL here is GH2010, and this fdb_min's map is not Table 3's (row table3.map_fdb_min): it keeps osc"
        " predictors on TA and GAS where the paper's used cst (an osc predictor keeps its feedback's shape, so the"
        " ankle muscles keep their pattern); " + BASE_NOTE])


FIG7_NOTES = {"hip": ["fig7.fdb_min_hip_unchanged"], "knee": ["fig7.knee_peak_later"],
              "ankle": ["fig7.ankle_shape_kept"]}


def figure7(cycles: Mapping[str, Mapping[str, np.ndarray]], speeds: Mapping[str, float | None]) -> Any:
    """Mean left joint angle cycles (model -> joint -> 101 points, clinical deg) over the human norm, and each
    model's steady speed (model -> m/s, None if it fell) against the paper's fdb_min speed."""
    fig, axes = pyplot().subplots(1, 4, figsize=(15, 3.8), constrained_layout=True, width_ratios=(3, 3, 3, 2))
    pct = np.linspace(0.0, 100.0, 101)
    for ax, joint in zip(axes[:3], JOINTS, strict=True):
        band = norm_band(joint)
        ax.fill_between(band.pct, band.lower, band.upper, color="0.88", label=f"human: {NORM_LABELS[DEFAULT_NORM]}")
        for model, curves in cycles.items():
            ax.plot(pct, curves[joint], label=model)
        label_axes(ax, "gait cycle (%)", f"{joint} angle (deg, clinical: flexion +)", f"Figure 7: {joint} angle")
        annotate_paper(ax, FIG7_NOTES[joint], loc="title")
        ax.legend(fontsize=6, loc="upper left" if joint == "knee" else "lower left")
    bx = axes[3]
    names = list(speeds)
    bx.bar(range(len(names)), [v if v is not None else math.nan for v in speeds.values()], color="tab:blue",
           label="this project")
    mark_paper(bx, "fig7.fdb_min_speed", label=f"{paper_label('fig7.fdb_min_speed')} m/s (3FBL_fdb_min)")
    bx.set_xticks(range(len(names)), names, fontsize=7)
    label_axes(bx, "model", "steady speed (m/s)", "Section 3.3.1: speed")
    bx.legend(fontsize=6, loc="lower right")
    return fig


def fig8(ctx: Context) -> Outcome:
    n, duration = ctx.pick(3, 11), ctx.pick(7.0, 30.0)
    trends: dict[str, dict[str, float]] = {}
    all_rows = []
    grids = {}
    for model in GRID_MODELS:
        rows = walk_cells(ctx, grid_cells(n), params_file(f"3fbl_{model}.toml"), duration,
                          checkpoint=f"grid_{model}.csv", study_csv=STUDIES / f"cpg_grid_{model}" / "grid.csv")
        ok = [r for r in rows if _walked(r)]
        all_rows += [{"model": model, **r} for r in rows]
        speed = plane_fit(ok, "steady_speed_m_s")
        stride = plane_fit(ok, "stride_length_m")
        lengths = [float(r["stride_length_m"]) for r in ok if r.get("stride_length_m") is not None]
        speeds = [float(r["steady_speed_m_s"]) for r in ok]
        trends[model] = {"omega": speed[0], "mu": speed[1], "stable": len(ok), "stride_mu": stride[1],
                         "stride_span": float(np.ptp(lengths) / np.mean(lengths)) if len(lengths) > 1 else math.nan,
                         "stride_per_speed": slope(speeds, [float(r["stride_length_m"]) for r in ok]),
                         "stride_time_per_speed": slope(speeds, [float(r["stride_time_s"]) for r in ok])}
        grids[model] = rows
    save_figure(figure8(grids), ctx.out, "figure8")
    write_rows_csv(ctx.out / "grids.csv", all_rows)
    write_rows_csv(ctx.out / "trends.csv", [{"model": m, **t} for m, t in trends.items()])
    fdb_rows = walk_cells(ctx, grid_cells(n), params_file("3fbl_fdb_min.toml"), duration,
                          checkpoint="grid_fdb_min.csv", study_csv=STUDIES / "cpg_grid_fdb_min" / "grid.csv")
    write_rows_csv(ctx.out / "grid_fdb_min.csv", fdb_rows)
    fdb_stable = sum(_walked(r) for r in fdb_rows)
    stable = {m: t["stable"] for m, t in trends.items()}
    detail = f"{n} x {n} cells of {duration:g} s; slope of a plane fit speed ~ omega + mu over the walking cells"
    others = ("hipB", "biArt", "ankle")
    counts = "walking cells: " + ", ".join(f"{m} {v}/{n * n}" for m, v in stable.items())
    rising = [m for m, t in trends.items() if t["omega"] > paper_values()["fig8.hipA_speed_with_omega"]["tolerance"]]
    omega_text = "speed slopes in omega (m/s per Hz): " + ", ".join(f"{m} {t['omega']:+.3f}" for m, t in trends.items())
    step = {m: t["stride_time_per_speed"] for m, t in trends.items()}
    return Outcome([
        Row("fig8.hipA_speed_with_omega", trends["hipA"]["omega"], detail),
        Row("fig8.hipB_speed_with_mu", trends["hipB"]["mu"], detail),
        Row("fig8.biArt_speed_with_mu", trends["biArt"]["mu"], detail),
        Row("fig8.ankle_speed_with_omega", trends["ankle"]["omega"], detail),
        Row("fig8.hipA_most_restricted", stable["hipA"] < min(v for m, v in stable.items() if m != "hipA"), counts),
        Row("fig8.others_stable_large", min(stable[m] for m in others) / (n * n), counts),
        Row("fig8.only_hipA_speeds_up_with_omega", rising == ["hipA"],
            omega_text + f"; rising: {', '.join(rising) or 'none'}"),
        Row("fig8.hipB_flat_in_omega", abs(trends["hipB"]["omega"]), detail),
        Row("fig8.hipA_strongest_omega", bool(abs(trends["hipA"]["omega"]) > max(abs(trends["hipB"]["omega"]),
                                                                              abs(trends["biArt"]["omega"])))
            if all(np.isfinite(trends[m]["omega"]) for m in ("hipA", "hipB", "biArt")) else None, omega_text),
        Row("fig8.biArt_stride_with_mu", trends["biArt"]["stride_mu"],
            f"{n} x {n} cells of {duration:g} s; slope of a plane fit stride length ~ omega + mu over the walking"
            " cells"),
        Row("fig8.hipA_stride_small", trends["hipA"]["stride_span"], "(max - min) / mean of the walking cells"),
        Row("fig8.hipB_stride_small", trends["hipB"]["stride_span"], "(max - min) / mean of the walking cells"),
        Row("fig8.ankle_stride_with_speed", trends["ankle"]["stride_per_speed"],
            f"least-squares slope of stride length on speed over the {stable['ankle']} walking cells"),
        Row("fig8.step_duration_falls", all(v < 0 for v in step.values()) if all(np.isfinite(list(step.values())))
            else None, "slope of stride time on speed (s per m/s): "
            + ", ".join(f"{m} {v:+.3f}" for m, v in step.items())),
        Row("fig8.fdb_min_hard_to_modulate", fdb_stable < min(stable.values()),
            f"fdb_min {fdb_stable}/{n * n} walking cells; " + counts),
    ], [BASE_NOTE])


FIG8_NOTES = {"hipA": ["fig8.hipA_speed_with_omega", "fig8.hipA_stride_small"],
              "hipB": ["fig8.hipB_speed_with_mu", "fig8.hipB_flat_in_omega"],
              "biArt": ["fig8.biArt_speed_with_mu", "fig8.biArt_stride_with_mu"],
              "ankle": ["fig8.ankle_speed_with_omega", "fig8.ankle_stride_with_speed"]}


def _cell_edges(centres: Sequence[float]) -> tuple[float, float]:
    """The outer edges of evenly spaced cells around their centres (half a step beyond the first and last)."""
    half = (centres[-1] - centres[0]) / (len(centres) - 1) / 2 if len(centres) > 1 else 0.5
    return centres[0] - half, centres[-1] + half


def figure8(grids: Mapping[str, Sequence[Mapping[str, Any]]]) -> Any:
    """The steady speed over the omega x mu cells of each model (model -> rows: omega, mu, fell,
    steady_speed_m_s; blank where the walker fell), with the paper's trends of that model in a box."""
    fig, axes = pyplot().subplots(1, len(grids), figsize=(4.2 * len(grids), 4), constrained_layout=True,
                                  squeeze=False)
    for ax, (model, rows) in zip(axes[0], grids.items(), strict=True):
        omegas = sorted({float(r["omega"]) for r in rows})
        mus = sorted({float(r["mu"]) for r in rows})
        grid = np.full((len(mus), len(omegas)), np.nan)
        for r in rows:
            if _walked(r):
                grid[mus.index(float(r["mu"])), omegas.index(float(r["omega"]))] = float(r["steady_speed_m_s"])
        im = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis",
                       extent=(*_cell_edges(omegas), *_cell_edges(mus)) if omegas else None)
        label_axes(ax, "omega, CPG frequency (Hz)", "mu, CPG amplitude (-)",
                   f"Figure 8: 3FBL_{model} speed (blank: fell)")
        fig.colorbar(im, ax=ax).set_label("steady speed (m/s)")
        annotate_paper(ax, FIG8_NOTES.get(model, []), loc="title")
    return fig


def plane_fit(rows: Sequence[Mapping[str, Any]], key: str) -> tuple[float, float]:
    """(d key / d omega, d key / d mu) of a least-squares plane over the rows (NaN when the cells span no plane)."""
    ok = [r for r in rows if r.get(key) is not None]
    omega = [float(r["omega"]) for r in ok]
    mu = [float(r["mu"]) for r in ok]
    if len(ok) < 3 or np.ptp(omega) == 0 or np.ptp(mu) == 0:
        return math.nan, math.nan
    design = np.column_stack([np.ones(len(ok)), omega, mu])
    coef = np.linalg.lstsq(design, np.array([float(r[key]) for r in ok]), rcond=None)[0]
    return float(coef[1]), float(coef[2])


def transition(ctx: Context) -> Outcome:
    scenario = load_scenario(scenarios_dir() / "speed_transition.toml")
    if ctx.quick:  # the same schedule, compressed: nominal -> 0.3 Hz -> nominal in 20 s
        points = scenario.supraspinal
        times = (7.0, 9.0, 13.0, 15.0)
        scenario = dataclasses.replace(scenario, duration_s=20.0, supraspinal=tuple(
            dataclasses.replace(p, time_s=t) for p, t in zip(points, times, strict=True)))
    from ..cpg.runs import run

    result = run(scenario)
    plateaus = []
    t = v = np.zeros(0)
    if result.trace is not None and len(result.trace.time) > 10:
        t, v = speed_over_time(result.trace.time, result.trace["body.com.x"])
        bounds = [0.0] + [p.time_s for p in scenario.supraspinal if p.time_s > 0] + [scenario.duration_s]
        for a, b in zip(bounds[:-1], bounds[1:], strict=True):
            sel = (t >= max(a + WINDOW_S, 5.0 + WINDOW_S)) & (t <= b - WINDOW_S / 2)
            if sel.any():
                plateaus.append({"from_s": a, "to_s": b, "mean_speed_m_s": float(v[sel].mean())})
    write_rows_csv(ctx.out / "plateaus.csv", plateaus)
    write_rows_csv(ctx.out / "speed.csv", [{"time_s": round(float(a), 4), "speed_m_s": float(b)}
                                           for a, b in zip(t, v, strict=True)][::10])
    title = (f"speed transition ({scenario.name}{', quick schedule' if ctx.quick else ''})"
             + (f": fell at {result.summary.get('fall_time_s')} s" if result.fell else ""))
    save_figure(transition_figure(t, v, plateaus, title), ctx.out, "transition")
    speeds = [p["mean_speed_m_s"] for p in plateaus]
    ok = speeds and not result.fell
    detail = (f"{len(speeds)} plateaus of {scenario.duration_s:g} s 3FBL_hipA walk" if ok
              else f"fell: {result.stop_reason}")
    return Outcome([
        Row("transition.speed_range", [min(speeds), max(speeds)] if ok else [math.nan, math.nan], detail),
        Row("transition.span", max(speeds) - min(speeds) if ok else math.nan, detail),
        Row("transition.stable", not result.fell,
            f"{scenario.name}, {scenario.duration_s:g} s" + (f": fell at {result.summary.get('fall_time_s')} s"
                                                             if result.fell else ": walked to the end")),
    ])


def transition_figure(t: np.ndarray, v: np.ndarray, plateaus: Sequence[Mapping[str, float]], title: str) -> Any:
    """The walker's speed over time (WINDOW_S window) and its plateau means against the paper's speed range."""
    fig, ax = pyplot().subplots(figsize=(8, 3.5), constrained_layout=True)
    mark_paper(ax, "transition.speed_range", label=f"{paper_label('transition.speed_range')} m/s")
    ax.plot(t, v, label="this project")
    if plateaus:
        ax.hlines([p["mean_speed_m_s"] for p in plateaus], [p["from_s"] for p in plateaus],
                  [p["to_s"] for p in plateaus], colors="tab:orange", lw=2, label="plateau means")
    label_axes(ax, "time (s)", f"speed (m/s, {WINDOW_S:g} s window)", title)
    ax.legend(fontsize=8, loc="lower right")
    return fig


FBL_PUSH_SCENARIO = scenarios_dir() / "walk_flat.toml"
FDB_MIN_PUSH_SCENARIO = STUDIES / "robustness_fdb_min" / "walk_flat_fdb_min.toml"
PAPER_PUSH_S = 0.25  # section 3.3.1


def largest_push_recovered(rows: Sequence[Mapping[str, Any]]) -> float:
    """Largest push force F (N) such that every push of the sweep with |force| <= F, forward and backward, was
    survived (0 when the smallest push already fells the walker)."""
    pushes = sorted(((abs(float(r["value"])), r["fell"] in (True, "True")) for r in rows
                     if r["study"] == "push"), key=lambda p: p[0])
    best = 0.0
    for force in sorted({f for f, _ in pushes}):
        if any(fell for f, fell in pushes if f == force):
            break
        best = force
    return best


def _push_rows(ctx: Context, scenario: Any, committed: Any) -> list[dict[str, Any]]:
    from .. import robustness

    if ctx.studies:
        ctx.notes.append(f"numbers read from the committed study {committed.relative_to(project_dir())} (not rerun):"
                         " `reflexwalk robustness` push sweep, 20 s walks")
        return [dict(r) for r in read_rows_csv(committed)]
    forces = ctx.pick((-50.0, -25.0, 25.0, 50.0), robustness.PUSH_FORCES_N)
    cases = [robustness.Case("push", f) for f in forces]
    rows = [row for _, row in robustness.run_cases(cases, scenario, workers=ctx.workers,
                                                   duration=ctx.pick(10.0, 20.0))]
    return sorted(rows, key=lambda r: float(r["value"]))


PUSH_KEYS = {"FBL (GH2010)": "pushes.fbl", "3FBL_fdb_min": "pushes.fdb_min"}


def pushes_figure(table: Sequence[Mapping[str, Any]], push_s: float) -> Any:
    """Each push of the sweep (rows: model, value = force in N, fell) survived or not, and the paper's largest
    recovered push of each model at the same impulse (its 0.25 s force x 0.25 / push_s), both directions."""
    fig, ax = pyplot().subplots(figsize=(7.5, 3.5), constrained_layout=True)
    models = list(dict.fromkeys(r["model"] for r in table)) or list(PUSH_KEYS)
    for fell, colour, label in ((False, "tab:green", "recovered"), (True, "tab:red", "fell")):
        mine = [(float(r["value"]), models.index(r["model"])) for r in table if (r["fell"] in (True, "True")) == fell]
        ax.scatter([f for f, _ in mine], [i for _, i in mine], c=colour, s=40, label=label)
    scale = PAPER_PUSH_S / push_s
    at = [(i, paper_value(PUSH_KEYS[m]) * scale) for i, m in enumerate(models) if m in PUSH_KEYS]
    ax.vlines([f * sign for _, f in at for sign in (-1, 1)], [i - 0.3 for i, _ in at for _ in (0, 1)],
              [i + 0.3 for i, _ in at for _ in (0, 1)], colors="k", lw=2,
              label=f"paper: largest push recovered ({', '.join(f'{paper_value(k):g} N' for k in PUSH_KEYS.values())}"
                    f" for {PAPER_PUSH_S:g} s, same impulse)")
    ax.set_yticks(range(len(models)), models)
    ax.set_ylim(-0.6, len(models) + 0.2)  # room for the legend above the rows
    label_axes(ax, f"push force (N, {push_s:g} s on the trunk; - backward, + forward)", "model",
               "Section 3.3.1: push recovery, FBL against 3FBL_fdb_min")
    ax.legend(fontsize=7, loc="upper left")
    return fig


def pushes(ctx: Context) -> Outcome:
    """Section 3.3.1: the largest 0.25 s push the FBL and 3FBL_fdb_min recover from. The project's sweep
    (`reflexwalk robustness`) pushes the trunk for 0.2 s from t = 8 s; a force is compared with the paper's at
    equal impulse (x 0.2 / 0.25)."""
    from .. import robustness

    scale = robustness.PUSH_DURATION_S / PAPER_PUSH_S
    found = {}
    table = []
    for model, scenario, committed in (
            ("FBL (GH2010)", FBL_PUSH_SCENARIO, STUDIES / "robustness" / "robustness.csv"),
            ("3FBL_fdb_min", FDB_MIN_PUSH_SCENARIO, STUDIES / "robustness_fdb_min" / "result" / "robustness.csv")):
        rows = _push_rows(ctx, scenario, committed)
        table += [{"model": model, **{k: r.get(k) for k in ("study", "value", "fell", "fall_time_s")}}
                  for r in rows if r["study"] == "push"]
        found[model] = largest_push_recovered(rows)
    write_rows_csv(ctx.out / "pushes.csv", table)
    save_figure(pushes_figure(table, robustness.PUSH_DURATION_S), ctx.out, "pushes")
    sweep = f"{robustness.PUSH_DURATION_S:g} s pushes"
    return Outcome([
        Row("pushes.fbl", found["FBL (GH2010)"] * scale,
            f"{found['FBL (GH2010)']:g} N of {sweep} in both directions, x {scale:g} for equal impulse"),
        Row("pushes.fdb_min", found["3FBL_fdb_min"] * scale,
            f"{found['3FBL_fdb_min']:g} N of {sweep} in both directions, x {scale:g} for equal impulse (the fdb_min"
            " of the osc-first search on the GH2010 base survives only the -25 N push; its robust variant and why:"
            " docs/cpg.md, studies/robustness_fdb_min_robust)"),
    ], [BASE_NOTE])
