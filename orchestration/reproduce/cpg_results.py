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
from ..gait.norms import correlation, geyer_to_clinical_deg
from ..params import load_params
from ..resources import project_dir, scenarios_dir
from ..runs.channels import JOINTS
from ..scenario import load_scenario
from .core import Context, Outcome, Row, params_file, save_figure, write_rows_csv
from .walks import recorded_walk, walk_cells

QUICK_S = 8.0
STUDIES = project_dir() / "studies"
ANKLE_PATHWAYS = ("SOL_from_SOL_force", "TA_from_SOL_force", "TA_from_TA_length", "GAS_from_GAS_force")
GRID_MODELS = ("hipA", "hipB", "biArt", "ankle")
N_FEEDBACKS = 15  # paper Table 1 (docs/cpg.md, "Feedback activity")


def _plt() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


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
    plt = _plt()
    fig, ax = plt.subplots(figsize=(9, 4), constrained_layout=True)
    ax.barh(list(corr), list(corr.values()))
    ax.axvline(0.98, color="k", ls=":", label="paper: lowest r 0.98")
    ax.set_xlim(min([0.9, *[v for v in corr.values() if np.isfinite(v)]]), 1.0)
    ax.tick_params(axis="y", labelsize=6)
    ax.set_title("Section 3.2.1 passive check: CPG predictor vs feedback (r)")
    ax.legend()
    save_figure(fig, ctx.out, "passive")
    plt.close(fig)
    fdb = next(a for a in activity if a["model"] == "fdb_min")
    return Outcome([
        Row("table3.passive_min_r", worst, f"worst of the 18 muscle-sensor predictors, {ctx.pick(QUICK_S, 20):g} s walk"
            " of 3fbl_passive.toml, from 5 s on"),
        Row("table3.fdb_min_muscle_activity", fdb["muscle_pct"],
            "params/3fbl_fdb_min.toml (`reflexwalk cpg fdbmin --kinds osc_first`)"),
        Row("table3.fdb_min_all_activity", fdb["all_pct"], "as above, N = 15"),
    ])


def table4(ctx: Context) -> Outcome:
    pathways = ctx.pick(["HF_from_HAM_length", "SOL_from_SOL_force", "GAS_from_GAS_force"],
                        [p.name for p in PATHWAYS if p.muscle_sensor])
    cells = sweep_cells(["osc"], steps=ctx.pick(3, 11), pathways=pathways)
    rows = walk_cells(ctx, cells, params_file("3fbl_passive.toml"), ctx.pick(QUICK_S, STUDY_DURATION_S),
                      study_csv=STUDIES / "cpg_replacement" / "replacement.csv")
    write_rows_csv(ctx.out / "replacement.csv", rows)
    table = sensitivity(rows)
    write_rows_csv(ctx.out / "sensitivity.csv", table)
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 4), constrained_layout=True)
    ax.barh([r["pathway"] for r in table], [r["fdb_sen"] for r in table])
    ax.set_xlim(0, 1)
    ax.set_xlabel("FDB_sen (first beta whose walk falls; 0 = fully replaceable)")
    ax.set_title("Table 4: feedback sensitivity, osc predictors")
    save_figure(fig, ctx.out, "table4")
    plt.close(fig)
    sen = {r["pathway"]: float(r["fdb_sen"]) for r in table}
    ankle = [sen[p] for p in ANKLE_PATHWAYS if p in sen]
    step = 1 / (ctx.pick(3, 11) - 1)
    return Outcome([
        Row("table4.hf_from_ham_sensitive", sen.get("HF_from_HAM_length"), f"beta steps of {step:g}"),
        Row("table4.ankle_replaceable", max(ankle) if ankle else math.nan,
            f"largest FDB_sen of {', '.join(p for p in ANKLE_PATHWAYS if p in sen)}"),
    ])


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

    def speed_range(kind: str) -> float:
        spans = []
        for name in pathways:
            v = [float(r["steady_speed_m_s"]) for r in rows
                 if r["kind"] == kind and r["pathway"] == name and _walked(r)]
            if len(v) > 1:
                spans.append(max(v) - min(v))
        return float(np.mean(spans)) if spans else math.nan

    plt = _plt()
    fig, axes = plt.subplots(2, 2, figsize=(10, 6), constrained_layout=True, sharex=True)
    for col, kind in enumerate(("cst", "osc")):
        for name in pathways:
            mine = [r for r in rows if r["kind"] == kind and r["pathway"] == name and _walked(r)]
            for row, key in enumerate(("steady_speed_m_s", "stride_length_m")):
                axes[row][col].plot([r["beta"] for r in mine], [r[key] for r in mine], "o-", ms=3, label=name)
        axes[0][col].set_title(f"Figure 6A: IN_cpg^{kind} share (1 - alpha)")
        axes[0][col].set_ylabel("speed (m/s)")
        axes[1][col].set_ylabel("stride length (m)")
        axes[1][col].set_xlabel("CPG share 1 - alpha")
    axes[0][0].legend(fontsize=6)
    save_figure(fig, ctx.out, "figure6")
    plt.close(fig)
    cst, osc = speed_range("cst"), speed_range("osc")
    return Outcome([
        Row("fig6.sol_cst_speed", trend("cst", "SOL_from_SOL_force", "steady_speed_m_s"), "walking cells only"),
        Row("fig6.sol_cst_stride", trend("cst", "SOL_from_SOL_force", "stride_length_m"), "walking cells only"),
        Row("fig6.hf_cst_speed", trend("cst", "HF_from_HF_length", "steady_speed_m_s"), "walking cells only"),
        Row("fig6.cst_stronger_than_osc", bool(cst > osc) if np.isfinite(cst) and np.isfinite(osc) else None,
            f"mean speed span per pathway: cst {cst:.3f} m/s, osc {osc:.3f} m/s"),
    ])


def _mean_cycle(trace: Any, joint: str) -> np.ndarray:
    cycles = CycleView.of(trace, "left").normalised(trace, f"left.{joint}.angle")
    return geyer_to_clinical_deg(joint, cycles.mean(axis=0)) if len(cycles) else np.full(101, np.nan)


def fig7(ctx: Context) -> Outcome:
    duration = ctx.pick(QUICK_S, 60.0)
    fdb = recorded_walk(params_file("3fbl_fdb_min.toml"), duration)
    fbl = recorded_walk(params_file("gh2010.toml"), duration)
    rows = [{"model": m, "fell": r.fell, "steady_speed_m_s": r.summary.get("steady_speed_m_s"),
             "cot_j_per_kg_m": r.summary.get("cot_j_per_kg_m"), "duration_s": r.summary.get("duration_s")}
            for m, r in (("3FBL_fdb_min", fdb), ("FBL (GH2010)", fbl))]
    write_rows_csv(ctx.out / "fdb_min_vs_fbl.csv", rows)
    ok = not fdb.fell and not fbl.fell and fdb.trace is not None and fbl.trace is not None
    plt = _plt()
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.6), constrained_layout=True)
    hip_r = math.nan
    if ok:
        for ax, joint in zip(axes, JOINTS, strict=True):
            a, b = _mean_cycle(fdb.trace, joint), _mean_cycle(fbl.trace, joint)
            ax.plot(b, label="FBL (GH2010)")
            ax.plot(a, label="3FBL_fdb_min")
            ax.set_title(f"Figure 7: {joint} angle (deg, clinical)")
            ax.set_xlabel("gait cycle (%)")
            if joint == "hip":
                hip_r = correlation(a, b)
        axes[0].legend(fontsize=7)
    save_figure(fig, ctx.out, "figure7")
    plt.close(fig)
    v_fdb, v_fbl = rows[0]["steady_speed_m_s"], rows[1]["steady_speed_m_s"]
    change = 100 * (v_fdb / v_fbl - 1) if ok and v_fdb and v_fbl else math.nan
    return Outcome([
        Row("fig7.fdb_min_speed", v_fdb if not fdb.fell else math.nan, f"{duration:g} s walk, steady speed"),
        Row("fig7.fdb_min_speed_change", change, f"FBL here is GH2010 at {v_fbl} m/s" if v_fbl else "FBL fell"),
        Row("fig7.fdb_min_hip_unchanged", hip_r, "mean left hip cycles, fdb_min vs FBL"),
    ])


def fig8(ctx: Context) -> Outcome:
    n, duration = ctx.pick(3, 11), ctx.pick(7.0, 30.0)
    trends: dict[str, dict[str, float]] = {}
    all_rows = []
    plt = _plt()
    fig, axes = plt.subplots(1, len(GRID_MODELS), figsize=(4 * len(GRID_MODELS), 3.6), constrained_layout=True)
    for ax, model in zip(axes, GRID_MODELS, strict=True):
        rows = walk_cells(ctx, grid_cells(n), params_file(f"3fbl_{model}.toml"), duration,
                          checkpoint=f"grid_{model}.csv", study_csv=STUDIES / f"cpg_grid_{model}" / "grid.csv")
        ok = [r for r in rows if _walked(r)]
        all_rows += [{"model": model, **r} for r in rows]
        if len(ok) >= 3 and np.ptp([float(r["omega"]) for r in ok]) > 0 and np.ptp([float(r["mu"]) for r in ok]) > 0:
            design = np.column_stack([np.ones(len(ok)), [float(r["omega"]) for r in ok], [float(r["mu"]) for r in ok]])
            coef = np.linalg.lstsq(design, np.array([float(r["steady_speed_m_s"]) for r in ok]), rcond=None)[0]
            trends[model] = {"omega": float(coef[1]), "mu": float(coef[2]), "stable": len(ok)}
        else:
            trends[model] = {"omega": math.nan, "mu": math.nan, "stable": len(ok)}
        omegas = sorted({float(r["omega"]) for r in rows})
        mus = sorted({float(r["mu"]) for r in rows})
        grid = np.full((len(mus), len(omegas)), np.nan)
        for r in ok:
            grid[mus.index(float(r["mu"])), omegas.index(float(r["omega"]))] = float(r["steady_speed_m_s"])
        im = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis",
                       extent=(omegas[0], omegas[-1], mus[0], mus[-1]))
        ax.set_title(f"Figure 8: 3FBL_{model} speed (blank: fell)", fontsize=9)
        ax.set_xlabel("omega (Hz)")
        ax.set_ylabel("mu")
        fig.colorbar(im, ax=ax)
    save_figure(fig, ctx.out, "figure8")
    plt.close(fig)
    write_rows_csv(ctx.out / "grids.csv", all_rows)
    write_rows_csv(ctx.out / "trends.csv", [{"model": m, **t} for m, t in trends.items()])
    stable = {m: t["stable"] for m, t in trends.items()}
    detail = f"{n} x {n} cells of {duration:g} s; slope of a plane fit speed ~ omega + mu over the walking cells"
    return Outcome([
        Row("fig8.hipA_speed_with_omega", trends["hipA"]["omega"], detail),
        Row("fig8.hipB_speed_with_mu", trends["hipB"]["mu"], detail),
        Row("fig8.biArt_speed_with_mu", trends["biArt"]["mu"], detail),
        Row("fig8.ankle_speed_with_omega", trends["ankle"]["omega"], detail),
        Row("fig8.hipA_most_restricted", stable["hipA"] < min(v for m, v in stable.items() if m != "hipA"),
            "walking cells: " + ", ".join(f"{m} {v}/{n * n}" for m, v in stable.items())),
    ])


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
    plt = _plt()
    fig, ax = plt.subplots(figsize=(8, 3.5), constrained_layout=True)
    ax.plot(t, v, label="this project")
    ax.axhspan(0.75, 1.35, color="0.88", label="paper: 0.75 to 1.35 m/s")
    ax.set_xlabel("time (s)")
    ax.set_ylabel(f"speed (m/s, {WINDOW_S:g} s window)")
    ax.set_title(f"speed transition ({scenario.name}{', quick schedule' if ctx.quick else ''})"
                 + (f": fell at {result.summary.get('fall_time_s')} s" if result.fell else ""))
    ax.legend(fontsize=8)
    save_figure(fig, ctx.out, "transition")
    plt.close(fig)
    speeds = [p["mean_speed_m_s"] for p in plateaus]
    ok = speeds and not result.fell
    detail = (f"{len(speeds)} plateaus of {scenario.duration_s:g} s 3FBL_hipA walk" if ok
              else f"fell: {result.stop_reason}")
    return Outcome([
        Row("transition.speed_range", [min(speeds), max(speeds)] if ok else [math.nan, math.nan], detail),
        Row("transition.span", max(speeds) - min(speeds) if ok else math.nan, detail),
    ])
