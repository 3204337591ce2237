"""The one-page report of a run (`report.png`): kinematics against a human norm, ground forces, muscle
activations over the gait cycle, a stick-figure strip of two strides, and speed over time."""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure

from reflexwalk.mechanics import BodyParameters, Terrain
from reflexwalk.mechanics.kinematics import BodyLayout, stick_figure

from ..gait import symmetry
from ..gait.cycles import CycleView, human_norm_scores
from ..gait.metrics import BODY_WEIGHT_N
from ..gait.norms import (
    DEFAULT_NORM,
    NORM_LABELS,
    emg_on_periods,
    geyer_to_clinical_deg,
    norm_band,
)
from .atomic import write_bytes_atomic
from .channels import MUSCLES, SEGMENTS
from .trace_io import Trace

PCT = np.linspace(0.0, 100.0, 101)
SIDE_STYLE = {"left": dict(color="tab:blue", ls="-"), "right": dict(color="tab:red", ls="--")}


def _band(ax: Any, cycles: np.ndarray, transform: Any, side: str) -> None:
    if len(cycles) == 0:
        return
    values = transform(cycles)
    mean, sd = values.mean(axis=0), values.std(axis=0)
    style = SIDE_STYLE[side]
    ax.plot(PCT, mean, label=f"{side} (n={len(cycles)})", **style)
    ax.fill_between(PCT, mean - sd, mean + sd, color=style["color"], alpha=0.15, lw=0)


def _stick_figures(ax: Any, trace: Trace, views: dict[str, CycleView], terrain: Terrain | None) -> None:
    """Poses every 80 ms over the last two left strides (or the last 2 s), at their true positions."""
    layout = BodyLayout.from_parameters(BodyParameters())
    left = views["left"]
    if left.n >= 2:
        t0, t1 = left.bounds[-2, 0], left.bounds[-1, 1]
    else:
        t1 = float(trace.time[-1])
        t0 = max(0.0, t1 - 2.0)
    times = np.arange(t0, t1 + 1e-9, 0.08)
    poses = np.stack([[np.interp(times, trace.time, trace[f"pose.{seg}.{a}"]) for a in ("x", "y", "angle")]
                      for seg in SEGMENTS])  # (7, 3, n)
    cmap = matplotlib.colormaps["viridis"]
    # one collection per leg width instead of a line per segment and pose (190 artists drew in 0.15 s)
    thin = np.array([segment.startswith("right") for segment in SEGMENTS])
    figures = [stick_figure(layout, poses[:, :, k]) for k in range(len(times))]  # each (7, 2 ends, xy)
    colours = [cmap(k / max(1, len(times) - 1)) for k in range(len(times))]
    for selected, width in ((thin, 0.9), (~thin, 1.8)):
        ax.add_collection(LineCollection([ends[b] for ends in figures for b in np.flatnonzero(selected)],
                                         colors=[c for c in colours for _ in range(int(selected.sum()))],
                                         linewidths=width, alpha=0.85))
    ax.autoscale_view()
    x0, x1 = ax.get_xlim()
    ground_x = np.linspace(x0, x1, 400)
    ground_y = terrain.height(ground_x) if terrain is not None else np.zeros_like(ground_x)
    ax.plot(ground_x, ground_y, color="0.3", lw=1.0)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"Stick figures every 80 ms (thick: left leg), t = {t0:.2f} to {t1:.2f} s (colour: time)")


def _fmt(value: Any, fmt: str) -> str:
    return format(value, fmt) if isinstance(value, (int, float)) and value == value else "n/a"


def _joint_text(score: dict[str, Any]) -> str:
    return (f"r {_fmt(score.get('r'), '.2f')}, RMSE {_fmt(score.get('rmse_deg'), '.1f')} deg\n"
            f"ROM ratio {_fmt(score.get('rom_ratio'), '.2f')}, "
            f"offset {_fmt(score.get('mean_offset_deg'), '+.1f')} deg\n"
            f"in band {_fmt(100 * score['in_band'] if 'in_band' in score else None, '.0f')} %")


def _grf_text(grf: dict[str, Any], ref: dict[str, Any] | None) -> str:
    def pair(key: str, fmt: str) -> str:
        return _fmt(grf.get(key), fmt) + (f" ({_fmt(ref.get(key), fmt)})" if ref else "")

    return (f"humps {pair('first_peak_bw', '.2f')} / {pair('second_peak_bw', '.2f')}, "
            f"trough {pair('trough_bw', '.2f')}\nimpact (largest 1 ms sample) {_fmt(grf.get('impact_bw'), '.2f')} BW\n"
            f"stance {pair('stance_pct', '.1f')} %" + ("\n(norm in brackets)" if ref else ""))


def _annotate(ax: Any, text: str) -> None:
    ax.text(0.02, 0.02, text, transform=ax.transAxes, fontsize=7, va="bottom", ha="left",
            bbox=dict(boxstyle="round", fc="white", ec="0.7", alpha=0.85))


def render_report(trace: Trace, summary: dict[str, Any], title: str, terrain: Terrain | None = None,
                  norm: str = DEFAULT_NORM) -> bytes:
    """Draw the report and return it as PNG bytes; `terrain` draws the ground under the stick figures,
    `norm` is the human reference (adults by default; `schwartz2008` for children)."""
    views = {side: CycleView.of(trace, side) for side in ("left", "right")}
    scores = summary.get("human_norm")
    if not isinstance(scores, dict) or scores.get("norm") != norm:
        scores = human_norm_scores(trace, norm)
    # fixed margins instead of constrained_layout, which measured every text of the 20 panels several times
    # (0.65 of the report's 1.65 s)
    # a Figure of its own rather than pyplot's: no global state, and pyplot's import is a tenth of a `run`'s start-up
    fig = Figure(figsize=(16, 15), layout="none")
    FigureCanvasAgg(fig)
    grid = fig.add_gridspec(5, 4, height_ratios=[1, 1, 1, 1.1, 0.9], left=0.045, right=0.99, top=0.9, bottom=0.04,
                            hspace=0.45, wspace=0.2)
    fig.suptitle(title + _headline(summary), fontsize=12)

    for i, joint in enumerate(("hip", "knee", "ankle")):
        ax = fig.add_subplot(grid[0, i])
        band = norm_band(joint, norm)
        ax.fill_between(PCT, band.lower, band.upper, color="0.8", label=f"human norm: {NORM_LABELS[norm]}")
        for side, view in views.items():
            _band(ax, view.normalised(trace, f"{side}.{joint}.angle"),
                  lambda c, j=joint: geyer_to_clinical_deg(j, c), side)
        label = {"hip": "hip flexion", "knee": "knee flexion", "ankle": "ankle dorsiflexion"}[joint]
        ax.set_title(f"{label} (deg)")
        ax.set_xlabel("gait cycle (%)")
        if i == 0:
            ax.legend(fontsize=7, loc="upper center")
        _annotate(ax, _joint_text(scores.get(joint) or {}))

    ax = fig.add_subplot(grid[0, 3])
    try:
        grf_band = norm_band("grf", norm)
    except KeyError:
        grf_band = None
    else:
        ax.fill_between(PCT, grf_band.lower, grf_band.upper, color="0.8", label=NORM_LABELS[norm])
    for side, view in views.items():
        _band(ax, view.normalised(trace, f"{side}.ground_force"), lambda c: c / BODY_WEIGHT_N, side)
    ax.set_title("vertical ground force (body weights)")
    ax.set_xlabel("gait cycle (%)")
    if isinstance(scores.get("grf"), dict):
        ax.text(0.98, 0.98, _grf_text(scores["grf"], scores.get("grf_norm")), transform=ax.transAxes,
                fontsize=7, va="top", ha="right", bbox=dict(boxstyle="round", fc="white", ec="0.7", alpha=0.85))

    emg = emg_on_periods()
    for m, muscle in enumerate(MUSCLES):
        ax = fig.add_subplot(grid[1 + m // 4, m % 4])
        for start, end in emg[muscle]:
            ax.axvspan(start, end, color="0.85", lw=0)
        for side, view in views.items():
            channel = f"{side}.{muscle}.activation"
            if trace.has(channel):
                _band(ax, view.normalised(trace, channel), lambda c: c, side)
        ax.set_ylim(0.0, 1.0)
        ax.set_title(f"{muscle} activation (grey: human EMG on)", fontsize=9)
        ax.set_xlabel("gait cycle (%)")

    ax = fig.add_subplot(grid[2, 3])
    for side in ("left", "right"):
        if trace.has(f"{side}.ground_force_x"):
            _band(ax, views[side].normalised(trace, f"{side}.ground_force_x"), lambda c: c / BODY_WEIGHT_N, side)
    ax.set_title("horizontal ground force (body weights)")
    ax.set_xlabel("gait cycle (%)")

    ax = fig.add_subplot(grid[3, :])
    _stick_figures(ax, trace, views, terrain)

    ax = fig.add_subplot(grid[4, :])
    vx = trace["body.com.vx"]
    ax.plot(trace.time, vx, color="0.6", lw=0.7, label="centre of mass")
    window = max(1, int(round(1.0 / np.median(np.diff(trace.time)))))
    if len(vx) > window:
        ax.plot(trace.time[window - 1:], np.convolve(vx, np.ones(window) / window, mode="valid"),
                color="k", lw=1.5, label="1 s moving average")
    for side, view in views.items():
        ax.vlines(view.events.touchdown, 0, 1, transform=ax.get_xaxis_transform(), color=SIDE_STYLE[side]["color"],
                  lw=0.3, alpha=0.4)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("forward speed (m/s)")
    ax.legend(fontsize=8, loc="lower right")

    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=80)
    return buffer.getvalue()


def _headline(summary: dict[str, Any]) -> str:
    def f(key: str, fmt: str) -> str:
        value = summary.get(key)
        return format(value, fmt) if isinstance(value, (int, float)) and value == value else "n/a"

    status = summary.get("fall_reason") or summary.get("stop_reason") or "no fall"
    return (f"\n{f('duration_s', '.1f')} s, {status}; steady speed {f('steady_speed_m_s', '.2f')} m/s, "
            f"stride {f('stride_length_m', '.2f')} m / {f('stride_time_s', '.2f')} s, "
            f"CoT {f('cot_j_per_kg_m', '.2f')} J/(kg m)" + _symmetry_text(summary))


def _symmetry_text(summary: dict[str, Any]) -> str:
    """Left/right symmetry (reflexwalk.gait.symmetry) for the headline; empty when the summary has none."""
    sym = summary.get("gait_symmetry") or {}
    if not sym:
        return ""
    return f"\nleft/right {symmetry.describe(sym)}"


def write_report(path: Path, trace: Trace, summary: dict[str, Any], title: str,
                 terrain: Terrain | None = None, norm: str = DEFAULT_NORM) -> None:
    write_bytes_atomic(path, render_report(trace, summary, title, terrain, norm))
