"""The walker as Plotly traces, animated in the page (shared by `reflexwalk view` and `compare --report`).

The page holds the body's local points once and, per frame, only the 7 segment poses, the 14 activations and
the 2 ground forces; a small script (WALKER_JS) turns a frame into the walker's lines, the camera range and the
time stamp, applied with one `Plotly.update` of the walker's own figure, and moves a vertical time cursor on
every time plot (one relayout of the plots' figure). Plotly's own frames would repeat every line, colour and
layout of every frame (10 MB for a 20 s run) and take Python tens of seconds to validate. The walker has a
figure of its own because Plotly recomputes and redraws every trace of a figure when one trace or axis range
changes: in one figure with the 2000-point time plots a frame took about a second to draw.

plotly.js is inlined gzip-compressed (1.5 MB instead of 4.8 MB) and unpacked by the browser's
DecompressionStream (Chromium 80, Firefox 113, Safari 16.4 and later), so the page still works offline.
"""

from __future__ import annotations

import base64
import functools
import gzip
import json
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import plotly.graph_objects as go
import plotly.io as pio
from plotly.offline import get_plotlyjs

from reflexwalk.mechanics import Terrain

from ..runs.channels import SEGMENTS
from .geometry import FORCE_SCALE_M_PER_N, WalkerFrames, body_points
from .palette import (
    ACTIVATION_SCALE,
    CURSOR_COLOUR,
    FORCE_COLOUR,
    HAT_COLOUR,
    SIDE_COLOUR,
    TERRAIN_LINE,
    activation_lut,
)

HALF_WIDTH_M = 1.6
BELOW_HIP_M, ABOVE_HIP_M = 1.2, 0.95
LUT_SIZE = 101  # activation colours in steps of 0.01
GROUPS = {"HAT": [0], "left": [i for i, s in enumerate(SEGMENTS) if s.startswith("left")],
          "right": [i for i, s in enumerate(SEGMENTS) if s.startswith("right")]}


@dataclass(frozen=True)
class WalkerStyle:
    name: str
    hat: str = HAT_COLOUR
    left: str = SIDE_COLOUR["left"]
    right: str = SIDE_COLOUR["right"]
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


def walker_data(f: WalkerFrames, k: int, style: WalkerStyle, axes: tuple[str, str]) -> list[go.Scatter]:
    """The traces of frame k, in the order the page script updates them: HAT, left, right, muscles, forces."""
    xa, ya = axes
    traces: list[go.Scatter] = []
    lut = activation_lut(LUT_SIZE)
    for group, idx in GROUPS.items():
        xs, ys = _lines(f.segments[k, idx])
        traces.append(go.Scatter(x=xs, y=ys, mode="lines", line=dict(color=getattr(style, group.lower()),
                                                                     width=9 if group == "HAT" else 6),
                                 opacity=style.opacity, name=f"{style.name} {group}", showlegend=False,
                                 hoverinfo="skip", xaxis=xa, yaxis=ya))
    if style.muscles:
        for name, ends in f.muscles.items():
            a = float(f.activation[name][k])
            traces.append(go.Scatter(x=ends[k, :, 0], y=ends[k, :, 1], mode="lines",
                                     line=dict(color=lut[round(a * (LUT_SIZE - 1))], width=4),
                                     name=name, showlegend=False, hoverinfo="name", xaxis=xa, yaxis=ya))
    for side in f.force:
        o = f.force_origin[side][k]
        tip = o + FORCE_SCALE_M_PER_N * f.force[side][k]
        traces.append(go.Scatter(x=[o[0], tip[0]], y=[o[1], tip[1]], mode="lines+markers",
                                 line=dict(color=FORCE_COLOUR, width=2.5), opacity=style.opacity,
                                 marker=dict(symbol=["circle", "arrow"], size=[4, 11], angleref="previous"),
                                 name=f"{style.name} {side} ground force", showlegend=False, hoverinfo="skip",
                                 xaxis=xa, yaxis=ya))
    return traces


def camera(f: WalkerFrames, terrain: Terrain | None) -> tuple[np.ndarray, np.ndarray]:
    """(n,) left and bottom edges of the walker's view: it follows the hip, the ground under it in sight."""
    cx, cy = f.hip[:, 0], f.hip[:, 1]
    ground = terrain.height(cx) if terrain is not None else np.zeros_like(cx)
    return cx - HALF_WIDTH_M, np.minimum(cy - BELOW_HIP_M, ground - 0.15)


def ground_trace(f: WalkerFrames, terrain: Terrain | None, axes: tuple[str, str]) -> go.Scatter:
    x0 = float(np.min(f.segments[..., 0])) - 3.0
    x1 = float(np.max(f.segments[..., 0])) + 3.0
    gx = np.linspace(x0, x1, max(200, int((x1 - x0) * 20)))
    gy = terrain.height(gx) if terrain is not None else np.zeros_like(gx)
    return go.Scatter(x=gx.astype(np.float32), y=gy.astype(np.float32), mode="lines",
                      line=dict(color=TERRAIN_LINE, width=2), fill="tozeroy", fillcolor="rgba(0,0,0,0.08)",
                      name="terrain", showlegend=False, hoverinfo="skip", xaxis=axes[0], yaxis=axes[1])


def colourbar_trace(axes: tuple[str, str]) -> go.Scatter:
    """An invisible marker trace that only carries the activation colour bar."""
    return go.Scatter(x=[None], y=[None], mode="markers", xaxis=axes[0], yaxis=axes[1], showlegend=False,
                      marker=dict(colorscale=[[a, c] for a, c in ACTIVATION_SCALE], cmin=0, cmax=1, color=[0],
                                  colorbar=dict(title="activation", len=0.3, y=1.0, yanchor="top", thickness=12)),
                      hoverinfo="skip")


def _round(values: np.ndarray, decimals: int) -> list[Any]:
    """A flat list of numbers with no more digits than the screen can show (compact JSON)."""
    return [int(v) if decimals == 0 else float(v) for v in np.round(np.asarray(values, float).ravel(), decimals)]


def frame_payload(f: WalkerFrames, style: WalkerStyle, traces: list[int]) -> dict[str, Any]:
    """One walker's frames for the page script: poses (0.1 mm, 0.1 mrad), activations (LUT index), forces (N)."""
    out: dict[str, Any] = {"traces": traces, "muscles": style.muscles, "pose": _round(f.poses, 4),
                           "force": _round(np.stack([f.force[s] for s in f.force], axis=1), 0)}
    if style.muscles:
        act = np.stack([f.activation[n] for n in f.muscles], axis=1)
        out["activation"] = _round(act * (LUT_SIZE - 1), 0)
    return out


def cursor_shapes(t: float, cursor_axes: Sequence[str]) -> list[dict[str, Any]]:
    """A vertical line at time t over the whole height of each time plot (x axes "x", "x2", ...)."""
    return [dict(type="line", xref=xa, yref=f"y{xa[1:]} domain", x0=t, x1=t, y0=0, y1=1,
                 line=dict(color=CURSOR_COLOUR, width=1.5)) for xa in cursor_axes]


def add_animation(fig: go.Figure, walkers: Sequence[tuple[WalkerFrames, WalkerStyle]], terrain: Terrain | None,
                  plots: go.Figure | None, cursor_axes: Sequence[str], axes: tuple[str, str] = ("x", "y"),
                  frame_ms: float = 50.0, follow: int = 0) -> dict[str, Any]:
    """Add the walker traces (at the first frame) to the walker's figure `fig`; return the animation for
    `figure_html`, whose script puts play / pause buttons and a time slider above the walker.

    Walkers are drawn in order (later ones on top); all share the frame times, and the camera follows walker
    `follow`. `cursor_axes` are the x axes ("x", "x2", ...) of the time plots in the figure `plots`, each
    getting a vertical cursor (a layout shape over that axis' domain) that follows the slider. The controls are
    HTML, not Plotly's: Plotly redraws its slider (a tick and label per frame) with every frame, which was most
    of a frame's cost.
    """
    main = walkers[follow][0]
    fig.add_trace(ground_trace(main, terrain, axes))
    fig.add_trace(colourbar_trace(axes))
    payload_walkers = []
    for f, style in walkers:
        if len(f.time) != len(main.time):
            raise ValueError("the walkers of one animation need the same frame times")
        first = len(fig.data)
        fig.add_traces(walker_data(f, 0, style, axes))
        payload_walkers.append(frame_payload(f, style, list(range(first, len(fig.data)))))
    stamp_index = len(fig.data)
    x0, y0 = camera(main, terrain)
    width, height = 2 * HALF_WIDTH_M, BELOW_HIP_M + ABOVE_HIP_M
    fig.add_trace(go.Scatter(x=[x0[0] + 0.05], y=[y0[0] + height - 0.1], mode="text",
                             text=[f"t = {main.time[0]:6.2f} s"], textposition="bottom right",
                             textfont=dict(size=14, family="monospace"), showlegend=False, hoverinfo="skip",
                             xaxis=axes[0], yaxis=axes[1]))
    t0 = float(main.time[0])
    xname, yname = _layout_name(axes[0]), _layout_name(axes[1])
    fig.update_layout({xname: {"range": [x0[0], x0[0] + width]}, yname: {"range": [y0[0], y0[0] + height]}})
    if plots is not None:
        plots.update_layout(shapes=cursor_shapes(t0, cursor_axes))
    fig.update_layout({yname: {"scaleanchor": axes[0], "scaleratio": 1}})
    points = body_points()
    return {
        "time": _round(main.time, 3), "frame_ms": frame_ms, "axes": [xname, yname], "stamp": stamp_index,
        "camera": {"x0": _round(x0, 3), "y0": _round(y0, 3), "width": width, "height": height},
        "cursor_axes": list(cursor_axes), "cursor_colour": CURSOR_COLOUR,
        "points": {
            "groups": [[[b, *p[1]] for b in idx for p in points.segments[b]] for idx in GROUPS.values()],
            "muscles": [[[e[0], *e[1]] for e in ends] for ends in points.muscles.values()],
            "force_origin": [[p[0], *p[1]] for p in points.force_origin.values()],
        },
        "force_scale": FORCE_SCALE_M_PER_N, "lut": activation_lut(LUT_SIZE), "walkers": payload_walkers,
    }


def _layout_name(axis: str) -> str:
    """'x' -> 'xaxis', 'y3' -> 'yaxis3'."""
    return f"{axis[0]}axis{axis[1:]}"


@functools.lru_cache(maxsize=1)
def plotly_js_gzip_base64() -> str:
    """The plotly.js that plotly.py ships, gzip-compressed (fixed mtime: the same page for the same run)."""
    return base64.b64encode(gzip.compress(get_plotlyjs().encode(), 6, mtime=0)).decode("ascii")


def data_script(element_id: str, text: str, kind: str = "application/json") -> str:
    """Text in a non-executed <script> element ('</' escaped, so it cannot end the element early)."""
    text = text.replace("</", "<\\/")
    return f'<script type="{kind}" id="{element_id}">{text}</script>'


def json_script(element_id: str, value: Any) -> str:
    return data_script(element_id, json.dumps(value, separators=(",", ":"), allow_nan=False))


def figure_html(figures: Sequence[tuple[str, go.Figure]], animation: dict[str, Any] | None = None,
                extra: dict[str, Any] | None = None, config: dict[str, Any] | None = None) -> str:
    """Figures (div id, figure) as an HTML fragment: plotly.js (compressed), each figure, the animation (of the
    first figure, its cursors on the second), the extra data (the channel chooser) and the script."""
    config = {"displaylogo": False, **(config or {})}
    ids = [div_id for div_id, _ in figures]
    main = ids[0]
    out = [data_script("plotly-js-gz", plotly_js_gzip_base64(), kind="text/plain")]
    for div_id, fig in figures:
        out.append(f'<div id="{div_id}"><p class="loading">loading the plots (plotly.js, unpacked by the browser)'
                   " ...</p></div>")
        out.append(data_script(f"{div_id}-figure", pio.to_json(fig, validate=False, pretty=False)))
    out += [json_script(f"{main}-config", config), json_script(f"{main}-animation", animation),
            json_script(f"{main}-extra", extra or {}),
            f"<script>{WALKER_JS}\nreflexwalkShow({json.dumps(ids)});</script>"]
    return "\n".join(out)


# the page script: unpack plotly.js, draw the figure, animate the walker(s), serve the channel menu
WALKER_JS = r"""
async function reflexwalkLoadPlotly() {
  if (window.Plotly) return;
  if (typeof DecompressionStream === "undefined")
    throw new Error("this browser cannot unpack the page (no DecompressionStream): use one from 2023 or later");
  const packed = document.getElementById("plotly-js-gz").textContent;
  const bytes = Uint8Array.from(atob(packed), c => c.charCodeAt(0));
  const source = await new Response(new Blob([bytes]).stream().pipeThrough(new DecompressionStream("gzip"))).text();
  const script = document.createElement("script");
  script.textContent = source;
  document.head.appendChild(script);
}

function reflexwalkJSON(id) { return JSON.parse(document.getElementById(id).textContent); }

async function reflexwalkShow(divIds) {
  const divs = divIds.map(id => document.getElementById(id));
  try {
    await reflexwalkLoadPlotly();
  } catch (err) {
    divs[0].textContent = String(err);
    throw err;
  }
  const main = divIds[0];
  const anim = reflexwalkJSON(main + "-animation");
  const extra = reflexwalkJSON(main + "-extra");
  const config = reflexwalkJSON(main + "-config");
  for (const gd of divs) {
    const fig = reflexwalkJSON(gd.id + "-figure");
    gd.textContent = "";
    await Plotly.newPlot(gd, fig.data, fig.layout, config);
  }
  if (extra.chooser) reflexwalkChooser(document.getElementById(extra.chooser.div), extra.chooser);
  if (anim) reflexwalkAnimate(divs[0], divs[1] || null, anim);
}

function reflexwalkAnimate(gd, plots, anim) {
  const n = anim.time.length, P = anim.points, cam = anim.camera;
  let current = 0, playing = false, busy = false, wanted = null;

  function frame(k) {
    const xs = [], ys = [], colours = [], texts = [], traces = [];
    for (const w of anim.walkers) {
      const pose = w.pose, base = 21 * k;
      const at = (b, lx, ly) => {
        const x = pose[base + 3 * b], y = pose[base + 3 * b + 1], a = pose[base + 3 * b + 2];
        const c = Math.cos(a), s = Math.sin(a);
        return [x + c * lx - s * ly, y + s * lx + c * ly];
      };
      let t = 0;
      for (const group of P.groups) {  // HAT, left, right: end pairs with breaks
        const gx = [], gy = [];
        for (let i = 0; i < group.length; i += 2) {
          const p = at(...group[i]), q = at(...group[i + 1]);
          gx.push(p[0], q[0], null); gy.push(p[1], q[1], null);
        }
        xs.push(gx); ys.push(gy); colours.push(gd.data[w.traces[t]].line.color); texts.push(null);
        traces.push(w.traces[t++]);
      }
      if (w.muscles) {
        P.muscles.forEach((ends, m) => {
          const p = at(...ends[0]), q = at(...ends[1]);
          xs.push([p[0], q[0]]); ys.push([p[1], q[1]]);
          colours.push(anim.lut[w.activation[14 * k + m]]); texts.push(null);
          traces.push(w.traces[t++]);
        });
      }
      P.force_origin.forEach((origin, side) => {
        const o = at(...origin), fx = w.force[4 * k + 2 * side], fy = w.force[4 * k + 2 * side + 1];
        xs.push([o[0], o[0] + anim.force_scale * fx]); ys.push([o[1], o[1] + anim.force_scale * fy]);
        colours.push(gd.data[w.traces[t]].line.color); texts.push(null);
        traces.push(w.traces[t++]);
      });
    }
    const x0 = cam.x0[k], y0 = cam.y0[k], time = anim.time[k];
    xs.push([x0 + 0.05]); ys.push([y0 + cam.height - 0.1]); colours.push(null);
    texts.push(["t = " + time.toFixed(2).padStart(6) + " s"]); traces.push(anim.stamp);
    const layout = {};
    layout[anim.axes[0] + ".range"] = [x0, x0 + cam.width];
    layout[anim.axes[1] + ".range"] = [y0, y0 + cam.height];
    // the whole shapes array at once: Plotly only redraws the shapes (per-shape keys redraw every plot)
    const shapes = anim.cursor_axes.map(xa => ({type: "line", xref: xa, yref: "y" + xa.slice(1) + " domain",
      x0: time, x1: time, y0: 0, y1: 1, line: {color: anim.cursor_colour, width: 1.5}}));
    return [{x: xs, y: ys, "line.color": colours, text: texts}, layout, traces, shapes];
  }

  // the controls: play, pause, a slider over the frames and the time
  const bar = document.createElement("div");
  bar.id = gd.id + "-controls";
  bar.style.cssText = "display:flex;gap:0.6em;align-items:center;margin:0.4em 0;font-family:sans-serif";
  bar.innerHTML = '<button type="button">play</button><button type="button">pause</button>'
    + '<input type="range" min="0" step="1" value="0" style="flex:1" aria-label="time">'
    + '<span style="font-family:monospace;min-width:9em"></span>';
  gd.parentNode.insertBefore(bar, gd);
  const [playButton, pauseButton] = bar.querySelectorAll("button");
  const slider = bar.querySelector("input"), label = bar.querySelector("span");
  slider.max = String(n - 1);
  label.textContent = "t = " + anim.time[0].toFixed(3) + " s";

  async function show(k, moveSlider) {
    const [data, layout, traces, shapes] = frame(k);
    if (moveSlider) slider.value = String(k);
    label.textContent = "t = " + anim.time[k].toFixed(3) + " s";
    current = k;
    await Promise.all([Plotly.update(gd, data, layout, traces),
                       plots && shapes.length ? Plotly.relayout(plots, {shapes: shapes}) : null]);
  }

  // slider drags come faster than frames draw: draw the newest wanted frame, drop the ones in between
  async function request(k) {
    wanted = k;
    if (busy) return;
    busy = true;
    try {
      while (wanted !== null) {
        const next = wanted;
        wanted = null;
        await show(next, false);
      }
    } finally {
      busy = false;
    }
  }

  async function play() {
    if (playing) return;
    playing = true;
    if (current >= n - 1) current = -1;
    while (playing && current < n - 1) {
      const start = performance.now();
      await show(current + 1, true);
      // always through the event loop, so clicks (pause) and painting get their turn between frames
      const rest = anim.frame_ms - (performance.now() - start);
      await new Promise(r => setTimeout(r, Math.max(rest, 0)));
    }
    playing = false;
  }

  slider.addEventListener("input", () => { playing = false; request(Number(slider.value)); });
  playButton.addEventListener("click", play);
  pauseButton.addEventListener("click", () => { playing = false; });
}

function reflexwalkChooser(gd, chooser) {
  gd.on("plotly_buttonclicked", e => {
    const args = e.button.args || [];
    if (args[0] !== "channel") return;
    const [lo, step, packed] = chooser.channels[args[1]];
    const bytes = Uint8Array.from(atob(packed), c => c.charCodeAt(0));
    const q = new Uint16Array(bytes.buffer);
    const y = Array.from(q, v => lo + step * v);
    Plotly.restyle(gd, {y: [y], name: [args[1]]}, [chooser.trace]);
  });
}
"""
