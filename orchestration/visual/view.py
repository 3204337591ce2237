"""`reflexwalk view RUN_DIR`: one self-contained HTML page of a run (Plotly, its JavaScript inlined; no network).

Top: walker playback (play/pause, time slider). Below, on one shared time axis with a cursor that follows the
slider: left and right hip, knee and ankle (clinical degrees) against the human norm band laid over each left
stride, ground forces, muscle activations, the channels asked for by name (`--channel`), and one plot whose
channel is chosen in the page from every recorded channel. Then the summary numbers and the provenance.
"""

from __future__ import annotations

import html
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import plotly.graph_objects as go
import plotly.io as pio
from plotly.subplots import make_subplots

from ..errors import UserError
from ..gait.events import detect_events
from ..gait.norms import DEFAULT_NORM, geyer_to_clinical_deg, norm_band
from ..runs.atomic import write_text_atomic
from ..runs.channels import JOINTS, MUSCLES, SIDES
from ..runs.trace_io import Trace
from .geometry import walker_frames
from .plotly_walker import WalkerStyle, add_animation
from .run_folder import RunFolder, load_run

PLOT_RATE_HZ = 100.0  # time plots are drawn from the trace resampled to this rate (the trace is 1 kHz)
CHOOSER_RATE_HZ = 50.0  # the in-page channel chooser carries every channel at this rate
SIDE_COLOUR = {"left": "#1f77b4", "right": "#d62728"}
MUSCLE_COLOUR = dict(zip(MUSCLES, ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2"),
                         strict=True))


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


def build_figure(run: RunFolder, channels: Sequence[str] = (), fps: float = 20.0) -> go.Figure:
    trace = run.trace
    for name in channels:
        if not trace.has(name):
            close = [n for n in trace.names if name.split(".")[-1] in n][:5]
            raise UserError(f"--channel {name!r}: not recorded in {run.path / 'trace.csv'}"
                            + (f"; similar: {', '.join(close)}" if close else ""))
    if not (1.0 <= fps <= 100.0):
        raise UserError(f"--fps {fps!r}: expected 1..100 walker frames per simulated second")
    t = resample(trace, PLOT_RATE_HZ)
    rows: list[tuple[str, float]] = [("walker", 2.6)]
    rows += [(f"{j} (deg, clinical: flexion / dorsiflexion +)", 1.2) for j in JOINTS]
    rows += [("ground forces (N)", 1.2)]
    rows += [(f"{side} activations", 1.0) for side in SIDES]
    rows += [(f"{name} ({_unit(name) or '?'})", 1.0) for name in channels]
    rows += [("chosen channel (menu on the right)", 1.0)]
    heights = [h for _, h in rows]
    fig = make_subplots(rows=len(rows), cols=1, row_heights=[h / sum(heights) for h in heights],
                        vertical_spacing=0.025, subplot_titles=[r for r, _ in rows])
    # all time rows share the x axis of row 2
    for r in range(3, len(rows) + 1):
        fig.update_xaxes(matches="x2", row=r, col=1)
    fig.update_xaxes(title_text="time (s)", row=len(rows), col=1)
    fig.update_xaxes(title_text="x (m)", row=1, col=1)
    fig.update_yaxes(title_text="y (m)", row=1, col=1)

    def at(name: str) -> np.ndarray:
        return np.interp(t, trace.time, trace[name])

    row = 2
    for joint in JOINTS:
        xs, ys = norm_band_polygons(trace, joint)
        fig.add_trace(go.Scatter(x=xs, y=ys, fill="toself", mode="none", fillcolor="rgba(0,0,0,0.13)",
                                 name="human norm (adults, Bovi 2011), left strides", legendgroup="norm",
                                 showlegend=joint == "hip", hoverinfo="skip"), row=row, col=1)
        for side in SIDES:
            channel = f"{side}.{joint}.angle"
            if trace.has(channel):
                fig.add_trace(go.Scatter(x=t, y=geyer_to_clinical_deg(joint, at(channel)), mode="lines",
                                         line=dict(color=SIDE_COLOUR[side], width=1.3), name=f"{side} leg",
                                         legendgroup=side, showlegend=joint == "hip"), row=row, col=1)
        row += 1
    for side in SIDES:
        for channel, dash in ((f"{side}.ground_force", "solid"), (f"{side}.ground_force_x", "dot")):
            if trace.has(channel):
                fig.add_trace(go.Scatter(x=t, y=at(channel), mode="lines", name=channel, showlegend=False,
                                         line=dict(color=SIDE_COLOUR[side], width=1.2, dash=dash)), row=row, col=1)
    row += 1
    for side in SIDES:
        for muscle in MUSCLES:
            channel = f"{side}.{muscle}.activation"
            if trace.has(channel):
                fig.add_trace(go.Scatter(x=t, y=at(channel), mode="lines", name=muscle, legendgroup=muscle,
                                         showlegend=side == "left", line=dict(color=MUSCLE_COLOUR[muscle], width=1.1)),
                              row=row, col=1)
        fig.update_yaxes(range=[0, 1.02], row=row, col=1)
        row += 1
    for name in channels:
        fig.add_trace(go.Scatter(x=t, y=at(name), mode="lines", name=name, showlegend=False,
                                 line=dict(color="#444", width=1.2)), row=row, col=1)
        row += 1
    chooser_t = resample(trace, CHOOSER_RATE_HZ)
    names = list(trace.names)
    default = "body.com.vx" if trace.has("body.com.vx") else names[0]
    chooser_index = len(fig.data)
    fig.add_trace(go.Scatter(x=chooser_t, y=np.interp(chooser_t, trace.time, trace[default]), mode="lines",
                             name=default, showlegend=False, line=dict(color="#444", width=1.2)), row=row, col=1)
    chooser_axis = fig.data[chooser_index].yaxis
    buttons = [dict(label=name, method="restyle",
                    args=[{"y": [np.interp(chooser_t, trace.time, trace[name]).round(6)], "name": [name]},
                          [chooser_index]]) for name in names]
    menu = dict(buttons=buttons, active=names.index(default), direction="down", showactive=True,
                x=1.0, xanchor="right", y=fig.layout[f"yaxis{chooser_axis[1:]}"].domain[1], yanchor="bottom",
                name="channel")

    frames = walker_frames(trace, np.arange(float(trace.time[0]), float(trace.time[-1]) + 1e-9, 1.0 / fps))
    cursor_axes = [f"x{r}" for r in range(2, len(rows) + 1)]
    height = int(260 * sum(heights))
    add_animation(fig, [(frames, WalkerStyle(run.title))], run.terrain, cursor_axes, frame_ms=1000.0 / fps,
                  plot_height_px=height - 130)
    fig.update_layout(updatemenus=[*fig.layout.updatemenus, menu])
    fig.update_layout(height=height, margin=dict(l=60, r=30, t=90, b=40), template="plotly_white",
                      legend=dict(orientation="h", y=-0.02, yanchor="top"), title=dict(text=run.title, x=0.5))
    return fig


def _summary_table(summary: dict[str, Any]) -> str:
    rows = []
    for key, value in summary.items():
        if isinstance(value, dict):
            value = ", ".join(f"{k} {v:.3f}" if isinstance(v, float) else f"{k} {v}" for k, v in value.items())
        elif isinstance(value, float):
            value = f"{value:.4g}"
        rows.append(f"<tr><th>{html.escape(str(key))}</th><td>{html.escape(str(value))}</td></tr>")
    return "<table class='summary'>" + "".join(rows) + "</table>"


PAGE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{title}</title>
<style>body{{font-family:sans-serif;margin:1em 2em}} table.summary{{border-collapse:collapse}}
table.summary th{{text-align:left;padding:2px 12px 2px 0;font-weight:normal;color:#555}}
pre{{background:#f6f6f6;padding:1em;max-height:30em;overflow:auto}}</style></head>
<body><h1>{title}</h1><p>{subtitle}</p>
{plot}
<h2>Summary</h2>{summary}
<h2>Provenance</h2><details><summary>trace.json (scenario, parameters, FMU, versions)</summary>
<pre>{provenance}</pre></details>
</body></html>
"""


def page(fig: go.Figure, title: str, subtitle: str, summary: dict[str, Any], provenance: dict[str, Any]) -> str:
    """The whole HTML page, plotly.js inlined (the page works offline)."""
    plot = pio.to_html(fig, include_plotlyjs=True, full_html=False, div_id="run-view", auto_play=False,
                       config={"responsive": True, "displaylogo": False})
    return PAGE.format(title=html.escape(title), subtitle=subtitle, plot=plot, summary=_summary_table(summary),
                       provenance=html.escape(json.dumps(provenance, indent=1, default=str)))


def write_view(run_dir: Path, out: Path, channels: Sequence[str] = (), fps: float = 20.0) -> Path:
    run = load_run(run_dir)
    fig = build_figure(run, channels, fps)
    s = run.summary
    status = (f"fell at {s.get('fall_time_s')} s ({s.get('fall_reason')})" if s.get("fell")
              else f"walked {run.trace.duration:.2f} s")
    subtitle = html.escape(f"{run.path}: {status}. Drag the slider or press play; the red line marks the walker's "
                           "time on every plot. Zoom a time plot to zoom them all.")
    write_text_atomic(out, page(fig, run.title, subtitle, run.summary, run.provenance))
    return out
