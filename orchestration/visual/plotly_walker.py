"""The walker as Plotly traces and animation frames (shared by `reflexwalk view` and `compare --report`).

One frame per sample time: the segment lines, the muscle lines coloured by activation, the ground-force arrows,
the time stamp, the walker axis range (the camera follows the hip) and a vertical time cursor on every time plot.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import plotly.graph_objects as go
from plotly.colors import sample_colorscale

from reflexwalk.mechanics import Terrain

from ..runs.channels import SEGMENTS
from .geometry import FORCE_SCALE_M_PER_N, WalkerFrames

HALF_WIDTH_M = 1.6
BELOW_HIP_M, ABOVE_HIP_M = 1.2, 0.95
COLORSCALE = "Plasma"
CURSOR_COLOUR = "rgba(200,0,0,0.7)"


@dataclass(frozen=True)
class WalkerStyle:
    name: str
    near: str = "#2b2b2b"  # left leg and HAT
    far: str = "#a8a8a8"  # right leg
    opacity: float = 1.0
    muscles: bool = True


def _lines(ends: np.ndarray) -> tuple[list[float | None], list[float | None]]:
    """Segments (m, 2, 2) -> one polyline with None breaks."""
    xs: list[float | None] = []
    ys: list[float | None] = []
    for a, b in ends:
        xs += [float(a[0]), float(b[0]), None]
        ys += [float(a[1]), float(b[1]), None]
    return xs, ys


def _groups() -> dict[str, list[int]]:
    return {"HAT": [0], "left": [i for i, s in enumerate(SEGMENTS) if s.startswith("left")],
            "right": [i for i, s in enumerate(SEGMENTS) if s.startswith("right")]}


def walker_data(f: WalkerFrames, k: int, style: WalkerStyle, axes: tuple[str, str]) -> list[go.Scatter]:
    """The traces of frame k (always the same number and order, so frames can replace them)."""
    xa, ya = axes
    traces: list[go.Scatter] = []
    widths = {"HAT": 9, "left": 6, "right": 6}
    colours = {"HAT": style.near, "left": style.near, "right": style.far}
    for group, idx in _groups().items():
        xs, ys = _lines(f.segments[k, idx])
        traces.append(go.Scatter(x=xs, y=ys, mode="lines", line=dict(color=colours[group], width=widths[group]),
                                 opacity=style.opacity, name=f"{style.name} {group}", showlegend=False,
                                 hoverinfo="skip", xaxis=xa, yaxis=ya))
    if style.muscles:
        for name, ends in f.muscles.items():
            a = float(f.activation[name][k])
            traces.append(go.Scatter(x=ends[k, :, 0], y=ends[k, :, 1], mode="lines",
                                     line=dict(color=sample_colorscale(COLORSCALE, [a])[0], width=4),
                                     name=f"{name} a={a:.2f}", showlegend=False, hoverinfo="name",
                                     xaxis=xa, yaxis=ya))
    for side in f.force:
        o = f.force_origin[side][k]
        tip = o + FORCE_SCALE_M_PER_N * f.force[side][k]
        traces.append(go.Scatter(x=[o[0], tip[0]], y=[o[1], tip[1]], mode="lines+markers",
                                 line=dict(color="green", width=3), opacity=style.opacity,
                                 marker=dict(symbol=["circle", "arrow"], size=[4, 12], angleref="previous"),
                                 name=f"{style.name} {side} ground force", showlegend=False, hoverinfo="skip",
                                 xaxis=xa, yaxis=ya))
    return traces


def camera(f: WalkerFrames, k: int, terrain: Terrain | None) -> tuple[list[float], list[float]]:
    cx, cy = (float(v) for v in f.hip[k])
    ground = float(terrain.height(cx)) if terrain is not None else 0.0
    y0 = min(cy - BELOW_HIP_M, ground - 0.15)
    return [cx - HALF_WIDTH_M, cx + HALF_WIDTH_M], [y0, y0 + BELOW_HIP_M + ABOVE_HIP_M]


def ground_trace(f: WalkerFrames, terrain: Terrain | None, axes: tuple[str, str]) -> go.Scatter:
    x0 = float(np.min(f.segments[..., 0])) - 3.0
    x1 = float(np.max(f.segments[..., 0])) + 3.0
    gx = np.linspace(x0, x1, max(200, int((x1 - x0) * 20)))
    gy = terrain.height(gx) if terrain is not None else np.zeros_like(gx)
    return go.Scatter(x=gx, y=gy, mode="lines", line=dict(color="#555", width=2), fill="tozeroy",
                      fillcolor="rgba(0,0,0,0.08)", name="terrain", showlegend=False, hoverinfo="skip",
                      xaxis=axes[0], yaxis=axes[1])


def colourbar_trace(axes: tuple[str, str]) -> go.Scatter:
    """An invisible marker trace that only carries the activation colour bar."""
    return go.Scatter(x=[None], y=[None], mode="markers", xaxis=axes[0], yaxis=axes[1], showlegend=False,
                      marker=dict(colorscale=COLORSCALE, cmin=0, cmax=1, color=[0],
                                  colorbar=dict(title="activation", len=0.3, y=1.0, yanchor="top", thickness=12)),
                      hoverinfo="skip")


def add_animation(fig: go.Figure, walkers: Sequence[tuple[WalkerFrames, WalkerStyle]], terrain: Terrain | None,
                  cursor_axes: Sequence[str], axes: tuple[str, str] = ("x", "y"), frame_ms: float = 50.0,
                  plot_height_px: float = 1000.0) -> None:
    """Add the walker traces, frames, play/pause buttons and the time slider to `fig`.

    The first walker's frames set the times; `cursor_axes` are the x axes ("x2", ...) of the time plots, each
    getting a vertical cursor (a layout shape over that axis' domain) that follows the slider. The controls sit
    30 px above the plot area (`plot_height_px`: the figure height less its top and bottom margins).
    """
    y_controls = 1.0 + 30.0 / plot_height_px
    main = walkers[0][0]
    fig.add_trace(ground_trace(main, terrain, axes))
    fig.add_trace(colourbar_trace(axes))
    first = len(fig.data)
    for f, style in walkers:
        for tr in walker_data(f, 0, style, axes):
            fig.add_trace(tr)
    n_walker = len(fig.data) - first
    stamp_index = len(fig.data)
    xr, yr = camera(main, 0, terrain)
    fig.add_trace(_stamp(main.time[0], xr, yr, axes))
    indices = [*range(first, first + n_walker), stamp_index]

    def shapes(t: float) -> list[dict[str, Any]]:
        return [dict(type="line", xref=xa, yref=f"y{xa[1:]} domain", x0=t, x1=t, y0=0, y1=1,
                     line=dict(color=CURSOR_COLOUR, width=1.5)) for xa in cursor_axes]

    xname, yname = _layout_name(axes[0]), _layout_name(axes[1])
    frames = []
    for k, t in enumerate(main.time):
        data: list[go.Scatter] = []
        for f, style in walkers:
            kk = min(int(np.searchsorted(f.time, t)), len(f.time) - 1)
            data += walker_data(f, kk, style, axes)
        xr, yr = camera(main, k, terrain)
        data.append(_stamp(t, xr, yr, axes))
        frames.append(go.Frame(name=f"{t:.3f}", data=data, traces=indices,
                               layout={xname: {"range": xr}, yname: {"range": yr}, "shapes": shapes(float(t))}))
    fig.frames = frames
    fig.update_layout({xname: {"range": camera(main, 0, terrain)[0]}, yname: {"range": camera(main, 0, terrain)[1]},
                       "shapes": shapes(float(main.time[0]))})
    fig.update_layout({yname: {"scaleanchor": axes[0][0] + axes[0][1:], "scaleratio": 1}})
    animate = {"mode": "immediate", "frame": {"duration": 0, "redraw": True}, "transition": {"duration": 0}}
    play = {"frame": {"duration": frame_ms, "redraw": True}, "transition": {"duration": 0}, "fromcurrent": True,
            "mode": "immediate"}
    fig.update_layout(
        updatemenus=[dict(type="buttons", direction="left", x=0.0, y=y_controls, xanchor="left", yanchor="bottom",
                          showactive=False, buttons=[
                              dict(label="play", method="animate", args=[None, play]),
                              dict(label="pause", method="animate", args=[[None], animate]),
                          ])],
        sliders=[dict(active=0, x=0.12, y=y_controls, len=0.86, xanchor="left", yanchor="bottom", pad=dict(t=0, b=0),
                      currentvalue=dict(prefix="t = ", suffix=" s", font=dict(size=13)),
                      font=dict(color="rgba(0,0,0,0)", size=1), ticklen=0, tickwidth=0,
                      steps=[dict(method="animate", label=fr.name, args=[[fr.name], animate]) for fr in frames])],
    )


def _layout_name(axis: str) -> str:
    """'x' -> 'xaxis', 'y3' -> 'yaxis3'."""
    return f"{axis[0]}axis{axis[1:]}"


def _stamp(t: float, xr: list[float], yr: list[float], axes: tuple[str, str]) -> go.Scatter:
    return go.Scatter(x=[xr[0] + 0.05], y=[yr[1] - 0.1], mode="text", text=[f"t = {t:6.2f} s"],
                      textposition="bottom right", textfont=dict(size=14, family="monospace"), showlegend=False,
                      hoverinfo="skip", xaxis=axes[0], yaxis=axes[1])
