"""`reflexwalk view RUN_DIR`: one self-contained HTML page of a run (Plotly, its JavaScript inlined; no network).

Top: walker playback (play/pause, time slider). Below, on one shared time axis with a cursor that follows the
slider: left and right hip, knee and ankle (clinical degrees) against the human norm band laid over each left
stride, ground forces, muscle activations, the channels asked for by name (`--channel`), and one plot whose
channel is chosen in the page from every recorded channel. Then the summary numbers and the provenance.
"""

from __future__ import annotations

import base64
import html
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import plotly.graph_objects as go
from plotly.subplots import make_subplots

from ..errors import UserError
from ..gait.events import detect_events
from ..gait.norms import DEFAULT_NORM, geyer_to_clinical_deg, norm_band
from ..runs.atomic import write_text_atomic
from ..runs.channels import JOINTS, MUSCLES, SIDES
from ..runs.trace_io import Trace
from .geometry import walker_frames
from .palette import MUSCLE_COLOUR, NEUTRAL, NORM_FILL, SIDE_COLOUR
from .plotly_walker import WalkerStyle, add_animation, figure_html
from .run_folder import RunFolder, load_run

PLOT_RATE_HZ = 100.0  # time plots are drawn from the trace resampled to this rate (the trace is 1 kHz)
CHOOSER_RATE_HZ = 50.0  # the in-page channel chooser carries every channel at this rate
CHOOSER_LEVELS = 65535  # each chooser channel as 16-bit steps of its own range (finer than any screen)
WALKER_HEIGHT_PX = 680
PLOTS_DIV = "run-view-plots"  # the time plots' figure; the walker's is "run-view"


def resample(trace: Trace, rate_hz: float) -> np.ndarray:
    return np.arange(float(trace.time[0]), float(trace.time[-1]) + 1e-9, 1.0 / rate_hz)


def norm_band_polygons(trace: Trace, joint: str, side: str = "left",
                       norm: str = DEFAULT_NORM) -> tuple[list[float | None], list[float | None]]:
    """The human norm band (adults, Bovi 2011, by default) laid over each stride of `side`, touchdown to
    touchdown, as polygons."""
    band = norm_band(joint, norm)
    events = detect_events(trace.time, trace[f"{side}.ground_force"])
    xs: list[float | None] = []
    ys: list[float | None] = []
    td = events.touchdown
    for a, b in zip(td[:-1], td[1:], strict=True):
        t = a + (b - a) * band.pct / 100.0
        xs += [*t.tolist(), *t[::-1].tolist(), None]
        ys += [*band.upper.tolist(), *band.lower[::-1].tolist(), None]
    return xs, ys


def _unit(channel: str) -> str:
    tail = channel.rsplit(".", 1)[-1]
    return {"angle": "rad", "angular_velocity": "rad/s", "torque": "N m", "force": "N", "ground_force": "N",
            "ground_force_x": "N", "activation": "-", "stimulation": "-", "fiber_length": "m", "x": "m", "y": "m",
            "vx": "m/s", "vy": "m/s", "power": "W", "energy": "J", "kinetic": "J", "potential": "J",
            "pitch": "rad", "pitch_rate": "rad/s"}.get(tail, "")


def _quantised(values: np.ndarray) -> list[Any]:
    """[lowest, step, base64 of little-endian uint16 steps]: a channel at 2 bytes a sample, for the menu."""
    lo, hi = float(np.min(values)), float(np.max(values))
    step = (hi - lo) / CHOOSER_LEVELS if hi > lo else 0.0
    q = np.zeros(len(values), "<u2") if step == 0.0 else np.round((values - lo) / step).astype("<u2")
    return [lo, step, base64.b64encode(q.tobytes()).decode("ascii")]


def build_figure(run: RunFolder, channels: Sequence[str] = (),
                 fps: float = 20.0) -> tuple[go.Figure, go.Figure, dict[str, Any], dict[str, Any]]:
    """The page's figures (walker, time plots), the walker animation and the chooser's channels
    (see plotly_walker.figure_html)."""
    trace = run.trace
    for name in channels:
        if not trace.has(name):
            close = [n for n in trace.names if name.split(".")[-1] in n][:5]
            raise UserError(f"--channel {name!r}: not recorded in {run.path / 'trace.csv'}"
                            + (f"; similar: {', '.join(close)}" if close else ""))
    if not (1.0 <= fps <= 100.0):
        raise UserError(f"--fps {fps!r}: expected 1..100 walker frames per simulated second")
    t = resample(trace, PLOT_RATE_HZ)
    rows: list[tuple[str, float]] = [(f"{j} (deg, clinical: flexion / dorsiflexion +)", 1.2) for j in JOINTS]
    rows += [("ground forces (N): vertical solid, horizontal dotted", 1.2)]
    rows += [(f"{side} leg: muscle activations (0..1)", 1.0) for side in SIDES]
    rows += [(f"{name} ({_unit(name) or '?'})", 1.0) for name in channels]
    rows += [("chosen channel (menu on the right)", 1.0)]
    heights = [h for _, h in rows]
    fig = make_subplots(rows=len(rows), cols=1, row_heights=[h / sum(heights) for h in heights],
                        vertical_spacing=0.03, subplot_titles=[r for r, _ in rows])
    # all time rows share one x axis
    for r in range(2, len(rows) + 1):
        fig.update_xaxes(matches="x", row=r, col=1)
    fig.update_xaxes(title_text="time (s)", row=len(rows), col=1)

    def curve(values: np.ndarray, **kwargs: Any) -> go.Scatter:
        # x as start and step instead of a repeated time array; float32 y: finer than any screen
        return go.Scatter(x0=float(t[0]), dx=1.0 / PLOT_RATE_HZ, y=np.asarray(values, np.float32), mode="lines",
                          **kwargs)

    def at(name: str) -> np.ndarray:
        return np.interp(t, trace.time, trace[name])

    row = 1
    for joint in JOINTS:
        xs, ys = norm_band_polygons(trace, joint)
        fig.add_trace(go.Scatter(x=_rounded(xs, 3), y=_rounded(ys, 2), fill="toself", mode="none",
                                 fillcolor=NORM_FILL, name="human norm (adults, Bovi 2011), left strides",
                                 legendgroup="norm", showlegend=joint == "hip", hoverinfo="skip"), row=row, col=1)
        for side in SIDES:
            channel = f"{side}.{joint}.angle"
            if trace.has(channel):
                fig.add_trace(curve(geyer_to_clinical_deg(joint, at(channel)),
                                    line=dict(color=SIDE_COLOUR[side], width=1.3), name=f"{side} leg",
                                    legendgroup=side, showlegend=joint == "hip"), row=row, col=1)
        row += 1
    for side in SIDES:
        for channel, dash in ((f"{side}.ground_force", "solid"), (f"{side}.ground_force_x", "dot")):
            if trace.has(channel):
                fig.add_trace(curve(at(channel), name=channel, showlegend=False, legendgroup=side,
                                    line=dict(color=SIDE_COLOUR[side], width=1.2, dash=dash)), row=row, col=1)
    row += 1
    for side in SIDES:
        for muscle in MUSCLES:
            channel = f"{side}.{muscle}.activation"
            if trace.has(channel):
                fig.add_trace(curve(at(channel), name=muscle, legendgroup=muscle, showlegend=side == "left",
                                    line=dict(color=MUSCLE_COLOUR[muscle], width=1.1)), row=row, col=1)
        fig.update_yaxes(range=[0, 1.02], row=row, col=1)
        row += 1
    for name in channels:
        fig.add_trace(curve(at(name), name=name, showlegend=False, line=dict(color=NEUTRAL, width=1.2)),
                      row=row, col=1)
        row += 1
    chooser_t = resample(trace, CHOOSER_RATE_HZ)
    names = list(trace.names)
    default = "body.com.vx" if trace.has("body.com.vx") else names[0]
    chooser_index = len(fig.data)
    fig.add_trace(go.Scatter(x0=float(chooser_t[0]), dx=1.0 / CHOOSER_RATE_HZ,
                             y=np.interp(chooser_t, trace.time, trace[default]).astype(np.float32), mode="lines",
                             name=default, showlegend=False, line=dict(color=NEUTRAL, width=1.2)), row=row, col=1)
    chooser_axis = fig.data[chooser_index].yaxis
    # method "skip": the page script restyles the curve from the chooser's channels (plotly_walker.WALKER_JS)
    buttons = [dict(label=name, method="skip", args=["channel", name]) for name in names]
    menu = dict(buttons=buttons, active=names.index(default), direction="down", showactive=True,
                x=1.0, xanchor="right", y=fig.layout[f"yaxis{chooser_axis[1:]}"].domain[1], yanchor="bottom",
                name="channel")
    chooser = {"div": PLOTS_DIV, "trace": chooser_index,
               "channels": {name: _quantised(np.interp(chooser_t, trace.time, trace[name])) for name in names}}
    fig.update_layout(updatemenus=[menu], height=int(260 * sum(heights)), margin=dict(l=60, r=30, t=40, b=40),
                      template="plotly_white", legend=dict(orientation="h", y=-0.03, yanchor="top"))

    # the walker in a figure of its own: a frame then redraws the walker only (plotly_walker's docstring)
    walker = go.Figure()
    walker.update_layout(height=WALKER_HEIGHT_PX, margin=dict(l=60, r=30, t=30, b=50), template="plotly_white",
                         xaxis=dict(title="x (m)"), yaxis=dict(title="y (m)"), showlegend=False)
    frames = walker_frames(trace, np.arange(float(trace.time[0]), float(trace.time[-1]) + 1e-9, 1.0 / fps))
    cursor_axes = ["x"] + [f"x{r}" for r in range(2, len(rows) + 1)]
    animation = add_animation(walker, [(frames, WalkerStyle(run.title))], run.terrain, fig, cursor_axes,
                              frame_ms=1000.0 / fps)
    return walker, fig, animation, {"chooser": chooser}


def _rounded(values: list[float | None], decimals: int) -> list[float | None]:
    return [None if v is None else round(v, decimals) for v in values]


# key suffix -> unit (longest first), after docs/outputs.md's summary.json table
UNIT_SUFFIXES = (("_j_per_kg_m", "J/(kg m)"), ("_steps_per_min", "steps/min"), ("_rad_s", "rad s"),
                 ("_m_s", "m/s"), ("_deg", "deg"), ("_bw", "body weights"), ("_pct", "% of the cycle"),
                 ("_s", "s"), ("_m", "m"), ("_j", "J"))
LABELS = {
    "gr0": "gait ratio stride / stance (GR0)", "gr1": "gait ratio stance / swing (GR1)",
    "gr2": "gait ratio swing / double support (GR2)", "golden_ratio": "golden ratio (target of GR0-GR2)",
    "cot": "cost of transport", "r": "correlation r with the norm", "rom_ratio": "range of motion / norm's",
    "in_band": "share of the cycle inside the norm band", "realtime_factor": "simulated / wall time",
    "duty_factor": "duty factor (stance / stride)", "knee_overextension": "knee overextension integral",
    "steady_window": "steady window", "touchdowns": "touchdowns", "grf": "ground force, model",
    "grf_norm": "ground force, norm", "human_norm": "human norm", "gait_symmetry": "left/right symmetry",
    "joint_angle_correlation": "joint angles: correlation with the norm", "n_strides": "strides",
    "n_cycles": "cycles", "step_time_si": "step time symmetry index", "step_length_si": "step length symmetry index",
    "left_right_correlation": "left/right correlation", "metabolic_energy": "metabolic energy", "rmse": "RMSE",
    "first_peak_pct": "first peak, at", "second_peak_pct": "second peak, at",
}
DIMENSIONLESS = {"gr0", "gr1", "gr2", "golden_ratio", "r", "rom_ratio", "duty_factor", "stance_fraction",
                 "left_right_correlation", "joint_angle_correlation", "in_band"}
UNIT_OVERRIDES = {"realtime_factor": "x real time", "step_time_si_pct": "%", "step_length_si_pct": "%"}


def _label_unit(key: str) -> tuple[str, str]:
    """'stride_length_m' -> ('stride length', 'm'); the unit comes from the key's suffix."""
    for suffix, unit in UNIT_SUFFIXES:
        if key.endswith(suffix) and len(key) > len(suffix):
            stem = key[: -len(suffix)]
            label = LABELS.get(key) or LABELS.get(stem) or stem.replace("_", " ")
            return label, UNIT_OVERRIDES.get(key, unit)
    return LABELS.get(key, key.replace("_", " ")), UNIT_OVERRIDES.get(key, "-" if key in DIMENSIONLESS else "")


def _format(value: Any) -> str:
    if value is None:
        return "n/a"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.4g}" if abs(value) < 1e5 else f"{value:.0f}"
    return str(value)


def summary_rows(summary: dict[str, Any]) -> list[tuple[str, str, str, str]]:
    """summary.json as (section, quantity, value, unit) rows: nested tables become sections, left/right and
    joint tables one row each, lists of times a count and their range."""
    rows: list[tuple[str, str, str, str]] = []

    def add(section: str, key: str, value: Any) -> None:
        label, unit = _label_unit(key)
        if isinstance(value, dict) and value and all(not isinstance(v, (dict, list)) for v in value.values()):
            if set(value) <= {"left", "right", "hip", "knee", "ankle"}:  # one row: left 0.52, right 0.53
                rows.append((section, label, ", ".join(f"{k} {_format(v)}" for k, v in value.items()), unit))
                return
        if isinstance(value, dict):
            sub = f"{section}: {label}" if section else label
            for k, v in value.items():
                add(sub, k, v)
            return
        if isinstance(value, list):
            if value and all(isinstance(v, (int, float)) for v in value) and len(value) == 2 and key.endswith("_s"):
                rows.append((section, label, f"{_format(value[0])} to {_format(value[1])}", unit))
            elif value and all(isinstance(v, (int, float)) for v in value):  # a list of times
                rows.append((section, label, f"{len(value)}, from {_format(value[0])} to {_format(value[-1])}",
                             unit or "s"))
            else:
                rows.append((section, label, json.dumps(value), unit))
            return
        rows.append((section, label, _format(value), unit))

    for key, value in summary.items():
        add("", key, value)
    # the run's own numbers first, then one block per nested table, in the order the tables come
    first = {}
    for i, row in enumerate(rows):
        first.setdefault(row[0], -1 if not row[0] else i)
    return sorted(rows, key=lambda row: first[row[0]])


def _summary_table(summary: dict[str, Any]) -> str:
    out = ["<table class='summary'><thead><tr><th>quantity</th><th>value</th><th>unit</th></tr></thead><tbody>"]
    section = None
    for sec, label, value, unit in summary_rows(summary):
        if sec != section and sec:
            out.append(f"<tr class='section'><th colspan='3'>{html.escape(sec)}</th></tr>")
        section = sec
        out.append(f"<tr><td>{html.escape(label)}</td><td class='num'>{html.escape(value)}</td>"
                   f"<td>{html.escape(unit)}</td></tr>")
    out.append("</tbody></table>")
    return "".join(out)


PAGE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{title}</title>
<style>body{{font-family:sans-serif;margin:1em 2em;color:#222}}
table.summary{{border-collapse:collapse;font-size:0.95em}}
table.summary td,table.summary th{{padding:2px 14px 2px 0;text-align:left;border-bottom:1px solid #eee}}
table.summary thead th{{border-bottom:2px solid #999}}
table.summary tr.section th{{padding-top:0.8em;color:#555;font-weight:bold;border-bottom:1px solid #ccc}}
table.summary td.num{{text-align:right;font-variant-numeric:tabular-nums}}
pre{{background:#f6f6f6;padding:1em;max-height:30em;overflow:auto}}</style></head>
<body><h1>{title}</h1><p>{subtitle}</p>
{plot}
<h2>Summary</h2>{summary}
<h2>Provenance</h2><details><summary>trace.json (scenario, parameters, FMU, versions)</summary>
<pre>{provenance}</pre></details>
</body></html>
"""


def page(walker: go.Figure, plots: go.Figure, animation: dict[str, Any], extra: dict[str, Any], title: str,
         subtitle: str, summary: dict[str, Any], provenance: dict[str, Any]) -> str:
    """The whole HTML page, plotly.js inlined (the page works offline)."""
    plot = figure_html([("run-view", walker), (PLOTS_DIV, plots)], animation, extra, config={"responsive": True})
    return PAGE.format(title=html.escape(title), subtitle=subtitle, plot=plot, summary=_summary_table(summary),
                       provenance=html.escape(json.dumps(provenance, indent=1, default=str)))


def write_view(run_dir: Path, out: Path, channels: Sequence[str] = (), fps: float = 20.0) -> Path:
    run = load_run(run_dir)
    walker, plots, animation, extra = build_figure(run, channels, fps)
    s = run.summary
    status = (f"fell at {s.get('fall_time_s')} s ({s.get('fall_reason')})" if s.get("fell")
              else f"walked {run.trace.duration:.2f} s")
    subtitle = html.escape(f"{run.path}: {status}. Drag the slider or press play; the grey line marks the walker's "
                           "time on every plot. Zoom a time plot to zoom them all.")
    write_text_atomic(out, page(walker, plots, animation, extra, run.title, subtitle, run.summary, run.provenance))
    return out
