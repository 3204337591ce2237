"""Where the heel-strike force spike ("foot slap") of the reference walk comes from (issue 13).

    .venv/bin/python studies/foot_slap/foot_slap.py            # writes foot_slap.md and foot_slap.png here

Walks scenarios/walk_flat.toml with params/gh2010.toml for DURATION_S, once as published and once per
variant below (one factor changed each), and measures every left heel strike after 5 s (the steady window):
the foot's pitch at touchdown, how long the heel alone carries load, the forefoot (ball) speed when it meets
the ground, the largest vertical force in the 120 ms after touchdown and the TA activation meanwhile.
Contact variants change the mechanics' ContactParameters for the study only (the model is not changed).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import reflexwalk.simulation as simulation  # noqa: E402
from reflexwalk.gait.events import detect_events  # noqa: E402
from reflexwalk.gait.metrics import BODY_WEIGHT_N  # noqa: E402
from reflexwalk.mechanics.parameters import ContactParameters  # noqa: E402
from reflexwalk.params import load_params  # noqa: E402
from reflexwalk.scenario import load_scenario  # noqa: E402

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
DURATION_S = 12.0
STEADY_FROM_S = 5.0
WINDOW_S = 0.12  # after touchdown: the heel-only phase and the forefoot contact lie inside
BALL_CONTACT_DEPTH_M = 0.0  # flat ground at y = 0: the ball is in contact once it is at or below it

# (label, FMU parameter overrides, contact-parameter changes)
VARIANTS: list[tuple[str, dict[str, float], dict[str, float]]] = [
    ("GH2010 as published", {}, {}),
    ("contact v_y,max x10 (0.3 m/s): less velocity-amplified ground damping", {},
     {"normal_relaxation_speed": 0.3}),
    ("contact k_y / 2 (softer ground)", {}, {"normal_stiffness": 0.5 * ContactParameters().normal_stiffness}),
    ("TA stance basal 0.1 (was 0.01)", {"basal.stance.TA": 0.1}, {}),
    ("G_TA x2 (2.2): stronger TA length reflex", {"reflex.G_TA": 2.2}, {}),
    ("G_SOL_TA 0 (no SOL->TA inhibition)", {"reflex.G_SOL_TA": 0.0}, {}),
    ("TA swing basal 0.1: TA on before touchdown", {"basal.swing.TA": 0.1}, {}),
    ("TA basal 0.2 in swing and stance: TA on before and after touchdown",
     {"basal.swing.TA": 0.2, "basal.stance.TA": 0.2}, {}),
    # not GH2010: TA driven in the loading response (basal.loading.TA for basal.loading_time after touchdown)
    ("TA loading 0.2 for 0.1 s after touchdown", {"basal.loading.TA": 0.2}, {}),
    ("TA swing basal 0.2 + loading 0.2 for 0.1 s", {"basal.swing.TA": 0.2, "basal.loading.TA": 0.2}, {}),
    ("TA swing basal 0.15 + loading 0.15 for 0.2 s", {"basal.swing.TA": 0.15, "basal.loading.TA": 0.15,
                                                      "basal.loading_time": 0.2}, {}),
    ("TA swing basal 0.2 + loading 0.2 for 0.25 s: TA on from swing through the loading response only",
     {"basal.swing.TA": 0.2, "basal.loading.TA": 0.2, "basal.loading_time": 0.25}, {}),
]


def _walk(overrides: dict[str, float], contact: dict[str, float]) -> Any:
    scenario = load_scenario(REPO / "scenarios" / "walk_flat.toml")
    scenario = dataclasses.replace(scenario, duration_s=DURATION_S,
                                   params=load_params(REPO / "params" / "gh2010.toml"),
                                   contact=dataclasses.replace(ContactParameters(), **contact))  # as [contact] does
    return simulation.simulate(scenario, overrides=overrides)


def heel_strikes(trace: Any) -> dict[str, float]:
    """Means over the steady left heel strikes (see the module docstring)."""
    t = trace.time
    grf = trace["left.ground_force"]
    events = detect_events(t, grf)
    hx, hy, bx, by = (trace[f"left.{p}.{a}"] for p in ("heel", "ball") for a in ("x", "y"))
    ball_vy = np.gradient(by, t)
    rows = []
    for td in events.touchdown[(events.touchdown >= STEADY_FROM_S) & (events.touchdown <= t[-1] - 0.5)]:
        i0 = int(np.searchsorted(t, td))
        i1 = int(np.searchsorted(t, td + WINDOW_S))
        pitch = math.degrees(math.atan2(by[i0] - hy[i0], bx[i0] - hx[i0]))  # toe up positive
        on = np.nonzero(by[i0:i1] <= BALL_CONTACT_DEPTH_M)[0]
        j = i0 + int(on[0]) if on.size else i1
        k = i0 + int(np.argmax(grf[i0:i1]))
        rows.append({
            "foot_pitch_deg": pitch,
            "heel_only_ms": 1e3 * (t[j] - td),
            "heel_only_load_bw": float(np.max(grf[i0:j])) / BODY_WEIGHT_N if j > i0 else 0.0,
            "ball_speed_m_s": float(-np.min(ball_vy[max(i0, j - 3):j + 1])),
            "peak_bw": float(grf[k]) / BODY_WEIGHT_N,
            "peak_after_ms": 1e3 * (t[k] - td),
            "ta_activation": float(np.mean(trace["left.TA.activation"][i0:j + 1])),
            "ankle_at_td_deg": 90.0 - math.degrees(trace["left.ankle.angle"][i0]),
        })
    out = {key: float(np.mean([r[key] for r in rows])) for key in rows[0]} if rows else {}
    out["n"] = len(rows)
    return out


def main() -> int:
    results = []
    traces = []
    for label, overrides, contact in VARIANTS:
        result = _walk(overrides, contact)
        s = result.summary
        m = heel_strikes(result.trace) if not s["fell"] else {"n": 0}
        results.append((label, s, m))
        traces.append(result.trace)
    lines = ["| variant | walks 12 s | steady speed (m/s) | CoT (J/(kg m)) | foot pitch at touchdown (deg, toe up +) | "
             "heel alone (ms) | heel-alone load (BW) | ball speed at contact (m/s) | peak force (BW) | "
             "peak after touchdown (ms) | TA activation, heel alone | ankle at touchdown (deg dorsiflexion) | "
             "strikes |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for label, s, m in results:
        def f(key: str, fmt: str, m: dict[str, Any] = m) -> str:
            v = m.get(key)
            return format(v, fmt) if isinstance(v, float) and math.isfinite(v) else "-"

        walked = f"no, fell at {s['fall_time_s']:.1f} s" if s["fell"] else "yes"
        lines.append(f"| {label} | {walked} | {s['steady_speed_m_s']:.3f} | {s['cot_j_per_kg_m']:.2f} | "
                     f"{f('foot_pitch_deg', '.1f')} | "
                     f"{f('heel_only_ms', '.0f')} | {f('heel_only_load_bw', '.2f')} | {f('ball_speed_m_s', '.2f')} | "
                     f"{f('peak_bw', '.2f')} | {f('peak_after_ms', '.0f')} | {f('ta_activation', '.3f')} | "
                     f"{f('ankle_at_td_deg', '.1f')} | {m['n']} |")
    (HERE / "foot_slap.md").write_text("\n".join(lines) + "\n", encoding="utf-8")

    fig, axes = plt.subplots(4, 1, figsize=(9, 10), sharex=True, constrained_layout=True)
    for (label, s, _m), trace in zip(results, traces, strict=True):
        if s["fell"]:
            continue
        ev = detect_events(trace.time, trace["left.ground_force"])
        td = float(ev.touchdown[ev.touchdown >= 8.0][0])
        sel = (trace.time >= td - 0.05) & (trace.time <= td + 0.2)
        ms = 1e3 * (trace.time[sel] - td)
        pitch = np.degrees(np.arctan2(trace["left.ball.y"] - trace["left.heel.y"],
                                      trace["left.ball.x"] - trace["left.heel.x"]))
        axes[0].plot(ms, trace["left.ground_force"][sel] / BODY_WEIGHT_N, label=label, lw=1.2)
        axes[1].plot(ms, pitch[sel], lw=1.2)
        axes[2].plot(ms, 1e3 * trace["left.ball.y"][sel], lw=1.2)
        axes[3].plot(ms, trace["left.TA.activation"][sel], lw=1.2)
    axes[0].set_ylabel("left vertical GRF (BW)")
    axes[0].legend(fontsize=7)
    axes[1].set_ylabel("foot pitch (deg, toe up +)")
    axes[2].set_ylabel("ball height (mm)")
    axes[2].set_ylim(-15, 80)
    axes[3].set_ylabel("TA activation")
    axes[3].set_xlabel("time after the left touchdown after 8 s (ms)")
    fig.suptitle("Left heel strike, 1 kHz samples: GH2010 as published and one-factor variants")
    fig.savefig(HERE / "foot_slap.png", dpi=80)
    plt.close(fig)
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
