"""Where the metabolic energy of a walk goes: per muscle, per leg and per heat term (Bhargava et al. 2004 as
coded in controller_c/src/energy.c, docs/model.md 5), and why the cost of transport (CoT) stays near 3 J/(kg m).

    .venv/bin/python studies/fbl_energy/energy_breakdown.py params/gh2010.toml studies/fbl_energy/seed01.toml \\
        --labels GH2010 seed01 --duration 60

Walks scenarios/walk_flat.toml with each parameter file for --duration s (one walk process at a time) and, over
the steady window (from --skip s, 5 s by default, to the end), computes CoT = E / (m d) with m = 80 kg
(reflexwalk.gait.metrics.BODY_MASS_KG) and d the distance of the centre of mass in the window.

Two ways to split the recorded metabolic power `<leg>.<M>.metabolic_power` [W] of each muscle:

* from the trace: activation and maintenance heat recomputed from the recorded stimulation and fibre length with
  the muscle's mass, slow-twitch fraction and l_opt, exactly as energy.c computes them (constants read from the
  FMU's model description, so nothing is retyped); the remainder of the recorded power is the shortening heat
  0.25 F_SE v_short plus the positive work A F_max f_l f_v v_short, split in the ratio of their estimates from
  the finite difference of the fibre length (approximate: the trace is sampled every 1 ms, the muscle is
  integrated every 50 us);
* exactly, by re-scoring: the FMU's `metabolic.*` parameters change only the accounting, never the gait, so
  the same walk is repeated with heat rates set to 0 and the terms follow from differences of the recorded
  powers; two more re-scorings scale the tissue density by each rho in use (the mass without the division by
  rho). --no-rescore skips these five walks per gait. The joint angles and the centre of mass of the
  re-scored walks are compared with the first walk bit for bit.

Derived from the same walk: the CoT with the muscle masses without the division by rho, with libnmm's energy
convention (shortening heat and work charged while lengthening, see muscle_terms), and the activation and
maintenance heat at the basal drive alone and at the stimulation floor 0.01. One more walk sets every open
basal.* parameter of studies/optimize/paper_fbl.toml to its lower bound (this one changes the gait).

Sign convention: v_CE < 0 is shortening (model.md 3.3); every heat rate and the work term are >= 0.

Outputs in --out: breakdown.csv (one row per gait, leg and muscle), summary.csv (one row per gait),
results.md (the tables of the README) and breakdown.png.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from reflexwalk.fmu_interface import read_interface  # noqa: E402
from reflexwalk.gait.metrics import BODY_MASS_KG  # noqa: E402
from reflexwalk.resources import default_fmu_path  # noqa: E402
from reflexwalk.runs.trace_io import Trace  # noqa: E402
from reflexwalk.scenario import EXCHANGE_STEP_S, RecordConfig, load_with_options  # noqa: E402
from reflexwalk.simulation import simulate  # noqa: E402

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
SCENARIO = REPO / "scenarios" / "walk_flat.toml"
OPTIMIZATION = REPO / "studies" / "optimize" / "paper_fbl.toml"  # the basal.* ranges of the paper procedure
MUSCLES = ("GLU", "HF", "HAM", "VAS", "GAS", "SOL", "TA")
LEGS = ("left", "right")
TERMS = ("activation", "maintenance", "shortening", "work")
JOINTS = ("hip", "knee", "ankle")  # the C pair table's order (geometry.c rw_pair_anatomy): first pair = rho
HUMAN_COT = 2.1  # J/(kg m), net, Weyand et al. 2010 as cited by the paper (section 3.1.1)
TARGET_COT = 1.25 * HUMAN_COT  # 2.625: "less than 25 % higher" (the fig4 row)
STIM_MIN = 0.01  # controller_c/src/rw_config.h RW_STIM_MIN (model.md 3.1 stimulation bounds [0.01, 1])
SW, ST, STEND = 0, 1, 2  # limb_state values (docs/outputs.md)
ANGLE_CHANNELS = [f"{leg}.{j}.angle" for leg in LEGS for j in JOINTS]


# --- constants, read from where the project keeps them ----------------------------------------------------
@dataclass(frozen=True)
class Muscle:
    name: str
    F_max: float  # [N]
    l_opt: float  # [m]
    v_max: float  # [l_opt/s]
    f_st: float  # slow-twitch fraction [1]
    rho: float  # geometry factor of the muscle's first joint pair [1]
    mass: float  # [kg], energy.c rw_muscle_mass: density l_opt F_max / (sigma rho)

    @property
    def mass_without_rho(self) -> float:
        return self.mass * self.rho


@dataclass(frozen=True)
class Constants:
    muscles: dict[str, Muscle]
    a_slow: float  # activation heat [W/kg]
    a_fast: float
    m_slow: float  # maintenance heat [W/kg]
    m_fast: float
    shortening: float  # [1]
    density: float  # [kg/m3]
    sigma: float  # specific tension [Pa]
    w: float  # force-length width [l_opt]
    c: float  # force-length factor at +-w
    N: float  # eccentric force enhancement
    K: float  # force-velocity curvature
    basal_stance: dict[str, float]
    basal_swing: dict[str, float]


def constants(params: Mapping[str, Any], fmu_path: Path | None = None) -> Constants:
    """The energy and muscle constants of a run: the FMU's start values (modelDescription.xml, generated from
    fmu_build/variables.py) with the parameter file's values on top."""
    interface = read_interface(fmu_path or default_fmu_path())
    start = {name: v.start for name, v in interface.parameters.items()}

    def value(name: str) -> float:
        return float(params.get(name, start[name]))

    density, sigma = value("metabolic.tissue_density"), value("metabolic.specific_tension")
    muscles = {}
    for m in MUSCLES:
        rho = next(value(f"muscle.{m}.{j}.rho") for j in JOINTS if f"muscle.{m}.{j}.rho" in start)
        F_max, l_opt = value(f"muscle.{m}.F_max"), value(f"muscle.{m}.l_opt")
        muscles[m] = Muscle(m, F_max, l_opt, value(f"muscle.{m}.v_max"), value(f"muscle.{m}.slow_twitch_fraction"),
                            rho, density * l_opt * F_max / (sigma * rho))
    return Constants(
        muscles=muscles,
        a_slow=value("metabolic.activation_heat_slow"), a_fast=value("metabolic.activation_heat_fast"),
        m_slow=value("metabolic.maintenance_heat_slow"), m_fast=value("metabolic.maintenance_heat_fast"),
        shortening=value("metabolic.shortening_heat"), density=density, sigma=sigma,
        w=value("muscle.w"), c=value("muscle.c"), N=value("muscle.N"), K=value("muscle.K"),
        basal_stance={m: value(f"basal.stance.{m}") for m in MUSCLES},
        basal_swing={m: value(f"basal.swing.{m}") for m in MUSCLES},
    )


def basal_lower_bounds(path: Path = OPTIMIZATION) -> dict[str, float]:
    """Lower bounds of the optimization's basal.* ranges (the basal.swing values are not open: they keep the
    start file's 0.01, which is also the stimulation clamp)."""
    import tomllib

    ranges = tomllib.loads(path.read_text())["parameters"]
    return {name: float(lo_hi[0]) for name, lo_hi in ranges.items() if name.startswith("basal.")}


# --- the heat rates of energy.c -------------------------------------------------------------------------
def heat_rates(mus: Muscle, k: Constants, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Activation heat rate [W] and maintenance heat rate before g(l) [W] at stimulation u (energy.c
    rw_energy_drive)."""
    slow = mus.f_st * np.sin(0.5 * math.pi * u)
    fast = (1.0 - mus.f_st) * (1.0 - np.cos(0.5 * math.pi * u))
    return mus.mass * (k.a_slow * slow + k.a_fast * fast), mus.mass * (k.m_slow * slow + k.m_fast * fast)


def length_factor(l_norm: np.ndarray) -> np.ndarray:
    """g(l) of the maintenance heat: 0.5, l, -2 l + 3, 0 (energy.c rw_maintenance_length_factor)."""
    return np.select([l_norm < 0.0, l_norm <= 0.5, l_norm <= 1.0, l_norm <= 1.5],
                     [0.0, 0.5, l_norm, -2.0 * l_norm + 3.0], 0.0)


def force_length(k: Constants, l_norm: np.ndarray) -> np.ndarray:
    return np.exp(math.log(k.c) * np.abs((l_norm - 1.0) / k.w) ** 3)


# --- one walk ---------------------------------------------------------------------------------------------
def walk(params_file: Path, duration_s: float, overrides: Mapping[str, float] | None = None,
         channels: Sequence[str] | None = None, allow_fall: bool = False) -> tuple[Trace, dict[str, Any]]:
    """scenarios/walk_flat.toml with `params_file` for `duration_s`: the in-memory trace (full precision) and
    the run's summary (reflexwalk.gait.metrics; its CoT is over the whole run, start-up included)."""
    scenario = load_with_options(SCENARIO, duration_s=duration_s, params=params_file)
    if channels is not None:
        scenario = dataclasses.replace(scenario, record=RecordConfig(channels=list(channels)))
    result = simulate(scenario, overrides=dict(overrides or {}))
    if (result.fell and not allow_fall) or (result.stop_reason is not None and not result.fell):
        raise RuntimeError(f"{params_file}: the walk did not finish: {result.stop_reason}")
    assert result.trace is not None
    return result.trace, result.summary


@dataclass
class MuscleTerms:
    """Per-row powers [W] of one muscle of one leg (row i = the exchange step (t_{i-1}, t_i]; row 0 is zero)."""

    recorded: np.ndarray
    activation: np.ndarray  # recomputed from stimulation
    maintenance: np.ndarray  # recomputed from stimulation and fibre length
    remainder: np.ndarray  # recorded - activation - maintenance = shortening heat + work
    shortening_fd: np.ndarray  # 0.25 F_SE v_short from the finite difference of the fibre length
    work_fd: np.ndarray  # A F_max f_l f_v v_short, likewise
    fibre_power: np.ndarray  # -F_SE v_CE: > 0 shortening (positive fibre work), < 0 lengthening
    libnmm_extra: np.ndarray  # what libnmm's Muscle.cc charges instead of shortening heat + work (lengthening)
    basal_own: np.ndarray  # activation + maintenance at the gait's basal drive alone
    basal_floor: np.ndarray  # activation + maintenance at the stimulation floor (0.01) alone
    lengthening: np.ndarray  # bool: inside a lengthening phase, u_{i-2} = u_{i-1} = u_i = u_{i+1}


def muscle_terms(trace: Trace, leg: str, mus: Muscle, k: Constants) -> MuscleTerms:
    """Split the recorded power of one muscle (see the module docstring).

    Activation and maintenance heat are energy.c's formulas at the recorded stimulation u_i, with g(l) at the
    mean of the fibre lengths at the ends of the step. This is exact only where both 0.5 ms neural steps of the
    1 ms exchange step had the same stimulation (the trace holds the second one's) and g(l) is linear over the
    step; the study measures the deviation against the exact re-scored split (README, Checks)."""
    h = EXCHANGE_STEP_S
    p = f"{leg}.{mus.name}"
    power = trace[f"{p}.metabolic_power"]
    u, a, lce, force = (trace[f"{p}.{c}"] for c in ("stimulation", "activation", "fiber_length", "force"))
    l0, a0, f0 = (np.concatenate([x[:1], x[:-1]]) for x in (lce, a, force))  # values at t_{i-1}
    dl = lce - l0
    l_mid = 0.5 * (l0 + lce) / mus.l_opt
    g_mid = length_factor(l_mid)
    activation, maintenance_rate = heat_rates(mus, k, u)
    maintenance = maintenance_rate * g_mid
    activation[0] = maintenance[0] = 0.0
    recorded = power.copy()
    recorded[0] = 0.0
    remainder = recorded - activation - maintenance

    v = dl / h  # [m/s], < 0 shortening
    v_short = np.maximum(-v, 0.0)
    v_len = np.maximum(v, 0.0)
    f_mid, a_mid = 0.5 * (f0 + force), 0.5 * (a0 + a)
    v_norm = np.minimum(v / (mus.v_max * mus.l_opt), 0.0)
    f_v = (1.0 + v_norm) / (1.0 - k.K * v_norm)
    f_l = force_length(k, l_mid)
    shortening_fd = k.shortening * f_mid * v_short
    work_fd = np.maximum(a_mid * mus.F_max * f_l * f_v, 0.0) * v_short
    # libnmm Muscle::updateEnergyConsumption (public mirror NickKok/libnmm, commit 03c813a): libnmm's v_CE is
    # > 0 for shortening (l_CE -= v_CE dt), but the terms are charged for -v_CE > 0, i.e. while lengthening,
    # with F_MF = A F_max f_l f_v(v_CE) and f_v(v_CE) = N + (N - 1)(v_max + v_CE)/(7.56 K v_CE - v_max) for
    # v_CE < 0, with v_max in l_opt/s and v_CE in m/s (a unit mix, kept as coded).
    f_v_lib = k.N - (k.N - 1.0) * (mus.v_max - v_len) / (mus.v_max + 7.56 * k.K * v_len)
    libnmm_extra = (k.shortening * f_mid + a_mid * mus.F_max * f_l * f_v_lib) * v_len
    fibre_power = -f_mid * v

    state = trace[f"{leg}.limb_state"]
    u_own = np.where(state == SW, k.basal_swing[mus.name], k.basal_stance[mus.name])
    u_own = np.clip(u_own, STIM_MIN, 1.0)
    a_b, m_b = heat_rates(mus, k, u_own)
    basal_own = a_b + m_b * g_mid
    a_f, m_f = heat_rates(mus, k, np.full_like(u, STIM_MIN))
    basal_floor = a_f + m_f * g_mid
    for x in (shortening_fd, work_fd, libnmm_extra, fibre_power, basal_own, basal_floor):
        x[0] = 0.0

    # steps inside a lengthening phase (this and the neighbouring steps lengthen) with the stimulation unchanged
    # for two recorded steps before and one after: no shortening term, and both neural steps had the same u
    lengthening = np.zeros(len(u), dtype=bool)
    if len(u) > 4:
        same_u = (u[:-3] == u[2:-1]) & (u[1:-2] == u[2:-1]) & (u[3:] == u[2:-1])
        lengthening[2:-1] = (dl[2:-1] > 0) & (dl[1:-2] > 0) & (dl[3:] > 0) & same_u
    return MuscleTerms(recorded, activation, maintenance, remainder, shortening_fd, work_fd, fibre_power,
                       libnmm_extra, basal_own, basal_floor, lengthening)


# --- one gait: the breakdown over the steady window ---------------------------------------------------------
RESCORE_RUNS: dict[str, dict[str, float]] = {
    # the terms follow from differences: S = P - P_noS, A = P_AW - P_W, M = P_noS - P_AW, W = P_W
    "noS": {"metabolic.shortening_heat": 0.0},
    "AW": {"metabolic.shortening_heat": 0.0, "metabolic.maintenance_heat_slow": 0.0,
           "metabolic.maintenance_heat_fast": 0.0},
    "W": {"metabolic.shortening_heat": 0.0, "metabolic.maintenance_heat_slow": 0.0,
          "metabolic.maintenance_heat_fast": 0.0, "metabolic.activation_heat_slow": 0.0,
          "metabolic.activation_heat_fast": 0.0},
}
RESCORE_CHANNELS = ["*.metabolic_power", "*.angle", "body.com.x", "metabolic.energy"]


@dataclass
class Gait:
    label: str
    params_file: Path
    k: Constants
    window_s: tuple[float, float]
    distance_m: float
    energy_recorded_j: float  # integral of the 14 recorded powers over the window
    energy_channel_j: float  # metabolic.energy(T) - metabolic.energy(t0)
    rows: list[dict[str, Any]]  # one per (leg, muscle), plus leg "both" and muscle "all"
    checks: dict[str, float]
    exact: bool  # the re-scoring walks were run
    bitwise_same_gait: bool | None
    whole_run_cot: float  # the run summary's CoT (0 s to the end, start-up included)
    at_lower_bounds: str  # the same gait with every open basal.* at its range's lower bound: what happened

    @property
    def speed(self) -> float:
        return self.distance_m / (self.window_s[1] - self.window_s[0])

    def row(self, leg: str = "both", muscle: str = "all") -> dict[str, Any]:
        return next(r for r in self.rows if r["leg"] == leg and r["muscle"] == muscle)


def analyse(label: str, params_file: Path, duration_s: float, skip_s: float, rescore: bool = True) -> Gait:
    """Walk, split, and (if `rescore`) re-score the same walk to get the exact terms; and walk once more with
    every open basal.* parameter at its range's lower bound (this one changes the gait)."""
    from reflexwalk.params import load_params

    params = load_params(params_file)
    k = constants(params)
    trace, run_summary = walk(params_file, duration_s)
    t = trace.time
    h = EXCHANGE_STEP_S
    win = t > skip_s + 1e-9  # rows i whose step (t_{i-1}, t_i] lies in the window
    i0 = int(np.argmax(win)) - 1  # the row at t0
    com = trace["body.com.x"]
    distance = float(com[-1] - com[i0])
    energy_channel = float(trace["metabolic.energy"][-1] - trace["metabolic.energy"][i0])

    exact_terms: dict[tuple[str, str], dict[str, float]] = {}
    bitwise: bool | None = None
    if rescore:
        overrides = dict(RESCORE_RUNS)
        # Bhargava's mass without the division by rho, walked: the tissue density times each rho in use
        for rho in sorted({mus.rho for mus in k.muscles.values()}):
            overrides[f"rho{rho:g}"] = {"metabolic.tissue_density": k.density * rho}
        runs = {name: walk(params_file, duration_s, overrides=o, channels=RESCORE_CHANNELS)[0]
                for name, o in overrides.items()}
        bitwise = all(np.array_equal(trace[c], r[c]) for r in runs.values() for c in ANGLE_CHANNELS + ["body.com.x"])
        for leg in LEGS:
            for m in MUSCLES:
                name = f"{leg}.{m}.metabolic_power"
                e = {key: float(np.sum(r[name][win]) * h) for key, r in runs.items()}
                total = float(np.sum(trace[name][win]) * h)
                exact_terms[(leg, m)] = {"activation": e["AW"] - e["W"], "maintenance": e["noS"] - e["AW"],
                                         "shortening": total - e["noS"], "work": e["W"],
                                         "mass_without_rho_walked": e[f"rho{k.muscles[m].rho:g}"]}

    rows: list[dict[str, Any]] = []
    len_err: list[float] = []
    len_rel: list[float] = []
    sum_err = 0.0
    for leg in LEGS:
        for m in MUSCLES:
            mus = k.muscles[m]
            mt = muscle_terms(trace, leg, mus, k)
            e = {name: float(np.sum(getattr(mt, name)[win]) * h) for name in (
                "recorded", "activation", "maintenance", "remainder", "shortening_fd", "work_fd", "basal_own",
                "basal_floor", "libnmm_extra")}
            fp = mt.fibre_power[win]
            e["fibre_positive"] = float(np.sum(np.maximum(fp, 0.0)) * h)
            e["fibre_negative"] = float(np.sum(np.minimum(fp, 0.0)) * h)
            e["stance"] = float(np.sum(mt.recorded[win & (trace[f"{leg}.limb_state"] != SW)]) * h)
            fd = e["shortening_fd"] + e["work_fd"]
            share = e["shortening_fd"] / fd if fd > 0 else 0.0
            e["shortening"], e["work"] = e["remainder"] * share, e["remainder"] * (1.0 - share)
            sum_err = max(sum_err, float(np.max(np.abs(mt.activation + mt.maintenance + mt.remainder
                                                       - mt.recorded))))
            sel = mt.lengthening & win
            if np.any(sel):
                am = mt.activation[sel] + mt.maintenance[sel]
                len_err.append(float(np.max(np.abs(mt.recorded[sel] - am))))
                len_rel.append(float(np.max(np.abs(mt.recorded[sel] - am) / am)))
            row = {"leg": leg, "muscle": m, "mass_kg": mus.mass, "mass_without_rho_kg": mus.mass_without_rho,
                   "rho": mus.rho, "mean_stimulation": float(np.mean(trace[f"{leg}.{m}.stimulation"][win])),
                   **{f"E_{key}_J": val for key, val in e.items()}}
            if (leg, m) in exact_terms:
                row.update({f"E_{key}_exact_J": val for key, val in exact_terms[(leg, m)].items()})
            rows.append(row)
    energy_recorded = sum(r["E_recorded_J"] for r in rows)

    def combine(selected: list[dict[str, Any]], leg: str, muscle: str) -> dict[str, Any]:
        out: dict[str, Any] = {"leg": leg, "muscle": muscle}
        for key in selected[0]:
            if key.startswith("E_") or key in ("mass_kg", "mass_without_rho_kg"):
                out[key] = sum(r[key] for r in selected)
        return out

    for m in MUSCLES:
        rows.append(combine([r for r in rows if r["muscle"] == m and r["leg"] in LEGS], "both", m))
    for leg in (*LEGS, "both"):
        rows.append(combine([r for r in rows if r["leg"] == leg and r["muscle"] in MUSCLES], leg, "all"))

    per = 1.0 / (BODY_MASS_KG * distance)
    for r in rows:
        for key in [key for key in r if key.startswith("E_")]:
            r["cot_" + key[2:-2]] = r[key] * per
        r["mean_power_W"] = r["E_recorded_J"] / (t[-1] - t[i0])
    both = next(r for r in rows if r["leg"] == "both" and r["muscle"] == "all")
    checks = {
        "sum_check_max_abs_W": sum_err,
        "energy_channel_minus_integral_J": energy_channel - energy_recorded,
        "remainder_minus_fd_estimate_cot": both["cot_remainder"] - both["cot_shortening_fd"] - both["cot_work_fd"],
        "remainder_over_fd_estimate": both["E_remainder_J"] / (both["E_shortening_fd_J"] + both["E_work_fd_J"]),
        "lengthening_rows_max_abs_W": max(len_err) if len_err else math.nan,
        "lengthening_rows_max_rel": max(len_rel) if len_rel else math.nan,
    }
    if exact_terms:
        for term in TERMS:
            checks[f"{term}_trace_minus_exact_cot"] = both[f"cot_{term}"] - both[f"cot_{term}_exact"]
    return Gait(label, params_file, k, (float(t[i0]), float(t[-1])), distance, energy_recorded, energy_channel,
                rows, checks, bool(exact_terms), bitwise, float(run_summary["cot_j_per_kg_m"]),
                lower_bounds_walk(params_file, duration_s, skip_s))


def lower_bounds_walk(params_file: Path, duration_s: float, skip_s: float) -> str:
    """Can the gait have the basal floor? Walk with every open basal.* at the lower bound of its range."""
    trace, summary = walk(params_file, duration_s, overrides=basal_lower_bounds(),
                          channels=["body.com.x", "metabolic.energy"], allow_fall=True)
    if summary["fell"]:
        return f"fell at {summary['fall_time_s']:.2f} s"
    i0 = int(np.argmax(trace.time > skip_s + 1e-9)) - 1
    d = float(trace["body.com.x"][-1] - trace["body.com.x"][i0])
    e = float(trace["metabolic.energy"][-1] - trace["metabolic.energy"][i0])
    return f"walks: CoT {e / (BODY_MASS_KG * d):.3f} J/(kg m) at {d / (trace.time[-1] - trace.time[i0]):.3f} m/s"


# --- derived quantities: mass convention, libnmm convention, the floor, the gap --------------------------
def derived(g: Gait) -> dict[str, Any]:
    both = g.row()
    ex = "_exact" if g.exact else ""
    term_cot = {term: both[f"cot_{term}{ex}"] for term in TERMS}
    cot = both["cot_recorded"]
    # mass without the division by rho: activation and maintenance scale with the mass, the rest does not
    no_rho = cot - sum((1.0 - g.k.muscles[m].rho) * (g.row("both", m)[f"cot_activation{ex}"]
                                                     + g.row("both", m)[f"cot_maintenance{ex}"]) for m in MUSCLES)
    am = term_cot["activation"] + term_cot["maintenance"]
    libnmm = am + both["cot_libnmm_extra"]
    libnmm_no_rho = no_rho - term_cot["shortening"] - term_cot["work"] + both["cot_libnmm_extra"]
    gap = cot - TARGET_COT
    return {
        "gait": g.label, "params": str(g.params_file.relative_to(REPO) if g.params_file.is_absolute()
                                       and g.params_file.is_relative_to(REPO) else g.params_file),
        "window_s": f"{g.window_s[0]:g}-{g.window_s[1]:g}", "distance_m": g.distance_m,
        "steady_speed_m_s": g.speed, "mean_power_W": both["mean_power_W"], "cot": cot,
        "cot_whole_run": g.whole_run_cot,
        **{f"cot_{term}": v for term, v in term_cot.items()},
        "cot_positive_fibre_work": both["cot_fibre_positive"], "cot_negative_fibre_work": both["cot_fibre_negative"],
        "cot_mass_without_rho": no_rho,
        "cot_mass_without_rho_walked": both.get("cot_mass_without_rho_walked_exact", math.nan),
        "cot_libnmm_convention": libnmm,
        "cot_libnmm_convention_mass_without_rho": libnmm_no_rho,
        "cot_basal_own": both["cot_basal_own"], "cot_basal_floor": both["cot_basal_floor"],
        "basal_range_lower_bounds": ",".join(sorted({f"{v:g}" for v in basal_lower_bounds().values()})),
        "walk_with_basal_at_lower_bounds": g.at_lower_bounds,
        "gap_to_2625": gap, "bitwise_same_gait": g.bitwise_same_gait, **g.checks,
    }


# --- outputs ------------------------------------------------------------------------------------------------
def write_csv(path: Path, rows: list[dict[str, Any]]) -> None:
    keys: list[str] = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    with path.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=keys)
        writer.writeheader()
        for r in rows:
            writer.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})


COLOURS = {"GLU": "#1f77b4", "HF": "#ff7f0e", "HAM": "#2ca02c", "VAS": "#d62728", "GAS": "#9467bd",
           "SOL": "#8c564b", "TA": "#e377c2"}
HATCHES = {"activation": "", "maintenance": "//", "shortening": "..", "work": "xx"}


def figure(gaits: list[Gait], summaries: list[dict[str, Any]], path: Path) -> None:
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(14, 6.5), gridspec_kw={"width_ratios": [1.2, 1.5]})
    for x, g in enumerate(gaits):
        bottom = 0.0
        ex = "_exact" if g.exact else ""
        for m in MUSCLES:
            r = g.row("both", m)
            for term in TERMS:
                val = r[f"cot_{term}{ex}"]
                ax.bar(x, val, 0.6, bottom=bottom, color=COLOURS[m], hatch=HATCHES[term], edgecolor="white",
                       linewidth=0.5)
                bottom += val
        ax.text(x, bottom + 0.03, f"{bottom:.2f}", ha="center", va="bottom", fontsize=9)
    for y, text in ((TARGET_COT, "1.25 x human = 2.625"), (HUMAN_COT, "human net ~2.1")):
        ax.axhline(y, color="k", lw=0.8, ls="--")
        ax.text(len(gaits) - 0.4, y + 0.02, text, ha="left", va="bottom", fontsize=8)
    ax.set_xlim(-0.5, len(gaits) + 0.9)
    ax.set_xticks(range(len(gaits)), [f"{g.label}\n{g.speed:.2f} m/s" for g in gaits])
    ax.set_ylabel("CoT over the steady window [J/(kg m)]")
    ax.set_title("where the energy goes: muscles (colour) x terms (hatch), both legs", fontsize=10)
    handles = [plt.Rectangle((0, 0), 1, 1, color=COLOURS[m]) for m in MUSCLES]
    handles += [plt.Rectangle((0, 0), 1, 1, facecolor="grey", hatch=HATCHES[t], edgecolor="white")
                for t in TERMS]
    labels = list(MUSCLES) + ["activation heat", "maintenance heat", "shortening heat", "positive work"]
    ax.legend(handles, labels, fontsize=8, loc="lower right", handleheight=1.6)
    variants = [("as modelled", "cot"), ("mass\nwithout /rho", "cot_mass_without_rho"),
                ("libnmm's\nlengthening\nconvention", "cot_libnmm_convention"),
                ("both", "cot_libnmm_convention_mass_without_rho"),
                ("A + M at the\nbasal drive", "cot_basal_own"), ("A + M at the\nfloor u = 0.01", "cot_basal_floor")]
    width = 0.8 / len(gaits)
    for j, (g, s) in enumerate(zip(gaits, summaries, strict=True)):
        vals = [s[key] for _, key in variants]
        xs = np.arange(len(variants)) + (j - (len(gaits) - 1) / 2) * width
        bx.bar(xs, vals, width, label=g.label)
        for xv, v in zip(xs, vals, strict=True):
            bx.text(xv, v + 0.02, f"{v:.2f}", ha="center", va="bottom", fontsize=7)
    bx.axhline(TARGET_COT, color="k", lw=0.8, ls="--")
    bx.set_xticks(range(len(variants)), [v[0] for v in variants], fontsize=8)
    bx.set_ylabel("CoT [J/(kg m)]")
    bx.set_title("the same walks re-scored (gait unchanged) and the activation + maintenance floors", fontsize=10)
    bx.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def fmt(v: float, digits: int = 3) -> str:
    return f"{v:.{digits}f}"


def results_markdown(gaits: list[Gait], summaries: list[dict[str, Any]]) -> str:
    out = ["## Per muscle and heat term (both legs), J/(kg m)", "",
           "The four term columns are the exact split of the re-scored walks (where they were run); the split from "
           "the trace alone follows each table. Left and right: all terms of that leg's muscle. 'in stance': the "
           "share of the muscle's energy spent while its leg is in ST or STend.", ""]
    for g in gaits:
        ex = "_exact" if g.exact else ""
        out += [f"### {g.label} (`{g.params_file.name}`), steady speed {g.speed:.3f} m/s, "
                f"window {g.window_s[0]:g}-{g.window_s[1]:g} s", "",
                "| muscle | mass [kg] | mean u (left) | activation | maintenance | shortening | positive work | total "
                "| share | in stance | left | right | mean power [W] |", "|---" * 13 + "|"]
        total = g.row()["cot_recorded"]
        for m in (*MUSCLES, "all"):
            r = g.row("both", m)
            cells = [fmt(r[f"cot_{t}{ex}"]) for t in TERMS]
            u_mean = fmt(g.row("left", m)["mean_stimulation"]) if m != "all" else ""
            out.append(f"| {m} | {fmt(r['mass_kg'], 2)} | {u_mean} | " + " | ".join(cells)
                       + f" | {fmt(r['cot_recorded'])} | {100 * r['cot_recorded'] / total:.1f} % | "
                       f"{100 * r['E_stance_J'] / r['E_recorded_J']:.0f} % | "
                       f"{fmt(g.row('left', m)['cot_recorded'])} | {fmt(g.row('right', m)['cot_recorded'])} | "
                       f"{r['mean_power_W']:.1f} |")
        out.append("")
        out += ["Trace-based split (stimulation and fibre length; the remainder split by the finite-difference "
                "estimates) against the exact re-scored split, both legs:", "",
                "| term | from the trace | exact (re-scored) |", "|---|---|---|"]
        both = g.row()
        for t in TERMS:
            exact = fmt(both[f"cot_{t}_exact"]) if g.exact else "-"
            out.append(f"| {t} | {fmt(both[f'cot_{t}'])} | {exact} |")
        out.append("")
    out += ["## Accounting variants and floors (J/(kg m))", "",
            "| gait | CoT | whole run | mass without /rho (walked) | libnmm lengthening convention | both | "
            "positive fibre work | negative fibre work | A + M at the gait's basal drive | A + M at the floor 0.01 | "
            "gap to 2.625 |", "|---" * 11 + "|"]
    for s in summaries:
        out.append(f"| {s['gait']} | {fmt(s['cot'])} | {fmt(s['cot_whole_run'])} | {fmt(s['cot_mass_without_rho'])} "
                   f"({fmt(s['cot_mass_without_rho_walked'])}) | "
                   f"{fmt(s['cot_libnmm_convention'])} | {fmt(s['cot_libnmm_convention_mass_without_rho'])} | "
                   f"{fmt(s['cot_positive_fibre_work'])} | {fmt(s['cot_negative_fibre_work'])} | "
                   f"{fmt(s['cot_basal_own'])} | {fmt(s['cot_basal_floor'])} | {fmt(s['gap_to_2625'])} |")
    out += ["", "The same gaits with every open basal.* (basal.stance.*) at its range's lower bound 0.01 "
            "(studies/optimize/paper_fbl.toml), walked (this changes the gait): "
            + "; ".join(f"{s['gait']} {s['walk_with_basal_at_lower_bounds']}" for s in summaries) + "."]
    out += ["", "## What would have to fall to reach 2.625 J/(kg m)", "",
            "Per part: its contribution [J/(kg m)] and by how much it alone would have to fall to close the gap "
            "(over 100 %: impossible by that part alone). The gait is held fixed; see the README for why that is "
            "only a bound.", ""]
    for g, s in zip(gaits, summaries, strict=True):
        ex = "_exact" if g.exact else ""
        gap = s["gap_to_2625"]
        both = g.row()
        out += [f"### {g.label}: CoT {fmt(s['cot'])}, gap {fmt(gap)}", "",
                "| part | contribution | fall needed |", "|---|---|---|"]
        parts = [(f"{t} (all muscles)", both[f"cot_{t}{ex}"]) for t in TERMS]
        parts += [("activation + maintenance (all muscles)",
                   both[f"cot_activation{ex}"] + both[f"cot_maintenance{ex}"]),
                  ("activation + maintenance above the floor u = 0.01",
                   both[f"cot_activation{ex}"] + both[f"cot_maintenance{ex}"] - s["cot_basal_floor"]),
                  ("basal drive's activation + maintenance above the floor (the basal.* ranges' reach)",
                   s["cot_basal_own"] - s["cot_basal_floor"])]
        parts += [(f"{m} (all terms)", g.row("both", m)["cot_recorded"]) for m in MUSCLES]
        for name, val in parts:
            need = f"{100 * gap / val:.0f} %" if val > 0 else "-"
            out.append(f"| {name} | {fmt(val)} | {need} |")
        out.append("")
    k = gaits[0].k
    out += ["## Muscle masses (one leg)", "",
            "| muscle | F_max [N] | l_opt [m] | rho | slow-twitch | mass as modelled [kg] | mass without /rho [kg] |",
            "|---|---|---|---|---|---|---|"]
    for m in MUSCLES:
        mus = k.muscles[m]
        out.append(f"| {m} | {mus.F_max:g} | {mus.l_opt:g} | {mus.rho:g} | {mus.f_st:g} | {fmt(mus.mass, 2)} | "
                   f"{fmt(mus.mass_without_rho, 2)} |")
    total = sum(mus.mass for mus in k.muscles.values())
    total_no = sum(mus.mass_without_rho for mus in k.muscles.values())
    out += [f"| all | | | | | {fmt(total, 2)} | {fmt(total_no, 2)} |", ""]
    out += ["", "## Checks", "", "| gait | " + " | ".join(k for k in gaits[0].checks) + " | same gait bit for bit |",
            "|---|" + "---|" * (len(gaits[0].checks) + 1)]
    for g in gaits:
        out.append(f"| {g.label} | " + " | ".join(f"{v:.3g}" for v in g.checks.values())
                   + f" | {g.bitwise_same_gait} |")
    return "\n".join(out) + "\n"


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("params", nargs="+", type=Path, help="parameter files (TOML), one gait each")
    parser.add_argument("--labels", nargs="*", help="a label per parameter file (default: the file stem)")
    parser.add_argument("--duration", type=float, default=60.0, help="simulated seconds per walk (default 60)")
    parser.add_argument("--skip", type=float, default=5.0, help="start of the steady window [s] (default 5)")
    parser.add_argument("--out", type=Path, default=HERE, help="output folder (default: this study's)")
    parser.add_argument("--no-rescore", action="store_true",
                        help="skip the three re-scoring walks per gait (no exact split, no bit-for-bit check)")
    args = parser.parse_args(argv)
    labels = args.labels or [p.stem for p in args.params]
    if len(labels) != len(args.params):
        parser.error("--labels: give one label per parameter file")
    args.out.mkdir(parents=True, exist_ok=True)
    gaits = []
    for label, p in zip(labels, args.params, strict=True):
        print(f"{label}: walking {p} for {args.duration:g} s", flush=True)
        gaits.append(analyse(label, p.resolve(), args.duration, args.skip, rescore=not args.no_rescore))
    summaries = [derived(g) for g in gaits]
    write_csv(args.out / "breakdown.csv", [{"gait": g.label, **r} for g in gaits for r in g.rows])
    write_csv(args.out / "summary.csv", summaries)
    (args.out / "results.md").write_text(results_markdown(gaits, summaries))
    figure(gaits, summaries, args.out / "breakdown.png")
    for s in summaries:
        print(f"{s['gait']}: CoT {s['cot']:.3f} J/(kg m) at {s['steady_speed_m_s']:.3f} m/s; "
              + ", ".join(f"{t} {s[f'cot_{t}']:.3f}" for t in TERMS)
              + f"; mass without /rho {s['cot_mass_without_rho']:.3f}; libnmm {s['cot_libnmm_convention']:.3f}; "
              f"basal {s['cot_basal_own']:.3f}, floor {s['cot_basal_floor']:.3f}; same gait {s['bitwise_same_gait']}")
    print(f"wrote {args.out}/breakdown.csv, summary.csv, results.md, breakdown.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
