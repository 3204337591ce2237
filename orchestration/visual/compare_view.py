"""`reflexwalk compare --report DIR`: DIR/interactive.html, the two runs overlaid in one self-contained page.

The walkers of BASE (grey, translucent) and NEW (with its muscles) play together under one time slider; below,
every compared signal over time, failing signals first (at most `MAX_SIGNALS`), then the gait-cycle bands,
failing channels first. The static report (index.html and its PNGs) is unchanged; it links this page.
"""

from __future__ import annotations

import html
from pathlib import Path
from typing import Any

import numpy as np
import plotly.graph_objects as go
from plotly.subplots import make_subplots

from ..compare.command import Comparison, summary_lines
from ..runs.atomic import write_text_atomic
from .geometry import missing_channels, walker_frames
from .palette import COMPARE_COLOUR
from .plotly_walker import WalkerStyle, add_animation, figure_html

MAX_SIGNALS = 40  # time plots in the page; failing ones first, so a long list loses only passing ones
PLOT_RATE_HZ = 100.0
WALKER_FPS = 20.0
WALKER_HEIGHT_PX = 700
COLOURS = COMPARE_COLOUR


def _ordered_signals(result: Comparison) -> list[str]:
    return sorted(result.signals, key=lambda n: (result.signals[n].valid, n))[:MAX_SIGNALS]


def build_compare_figure(result: Comparison) -> tuple[go.Figure | None, go.Figure | None, dict[str, Any] | None]:
    """The page's figures, walkers and plots, and the walker animation (no walkers and no animation without
    the pose channels in both traces; no plots without signals)."""
    base, new = result.base, result.new
    signals = _ordered_signals(result)
    channels = [] if result.gait is None else sorted(result.gait.channels,
                                                     key=lambda n: (result.gait.channels[n].passed, n))
    has_walker = not missing_channels(base) and not missing_channels(new)
    titles = [f"{n}: {'valid' if result.signals[n].valid else f'{result.signals[n].n_errors} errors'}"
               for n in signals]
    titles += [f"{n} over the gait cycle: {'inside' if result.gait.channels[n].passed else 'OUTSIDE'} the band"
               for n in channels]
    heights = [1.0] * (len(signals) + len(channels))
    fig = make_subplots(rows=max(len(titles), 1), cols=1, vertical_spacing=min(0.3 / max(len(titles), 1), 0.04),
                        subplot_titles=titles or None)
    first_time_row = 1
    t_end = min(float(base.time[-1]), float(new.time[-1]))
    t = np.arange(max(float(base.time[0]), float(new.time[0])), t_end + 1e-9, 1.0 / PLOT_RATE_HZ)
    row = first_time_row
    for name in signals:
        for label, trace in (("BASE", base), ("NEW", new)):
            fig.add_trace(go.Scatter(x0=float(t[0]), dx=1.0 / PLOT_RATE_HZ, mode="lines", name=label,
                                     y=np.interp(t, trace.time, trace[name]).astype(np.float32),
                                     legendgroup=label, showlegend=row == first_time_row,
                                     line=dict(color=COLOURS[label], width=1.2)), row=row, col=1)
        if row > first_time_row:
            fig.update_xaxes(matches=f"x{first_time_row}", row=row, col=1)
        row += 1
    for name in channels:
        c = result.gait.channels[name]  # type: ignore[union-attr]
        pct = np.linspace(0, 100, c.base_mean.size)
        for label, mean, sd in (("BASE", c.base_mean, c.base_sd), ("NEW", c.new_mean, c.new_sd)):
            fig.add_trace(go.Scatter(x=np.r_[pct, pct[::-1]], y=np.r_[mean + sd, (mean - sd)[::-1]], fill="toself",
                                     mode="none", fillcolor=COLOURS[label], opacity=0.25, showlegend=False,
                                     hoverinfo="skip"), row=row, col=1)
            fig.add_trace(go.Scatter(x=pct, y=mean, mode="lines", line=dict(color=COLOURS[label]), name=label,
                                     legendgroup=label, showlegend=False), row=row, col=1)
        fig.update_xaxes(title_text="% gait cycle", row=row, col=1)
        row += 1
    height = int(230 * sum(heights)) + 150
    fig.update_layout(height=height, template="plotly_white", margin=dict(t=60, b=80),
                      legend=dict(orientation="h", x=0.0, y=1.0, yanchor="bottom", xanchor="left"))
    plots = fig if titles else None
    walker, animation = None, None
    if has_walker:
        times = np.arange(t[0], t_end + 1e-9, 1.0 / WALKER_FPS)
        # BASE first, so NEW is drawn over it in its own colours; the camera follows NEW
        walkers = [(walker_frames(base, times), WalkerStyle("BASE", hat="#8c8c8c", left="#8c8c8c", right="#b3b3b3",
                                                             opacity=0.55, muscles=False)),
                   (walker_frames(new, times), WalkerStyle("NEW"))]
        cursor_axes = ["x"] + [f"x{r}" for r in range(2, len(signals) + 1)] if signals else []
        walker = go.Figure()
        walker.update_layout(height=WALKER_HEIGHT_PX, template="plotly_white", margin=dict(t=60, b=50),
                             title=dict(text="BASE vs NEW: BASE grey, NEW with its muscles", x=0.5),
                             xaxis=dict(title="x (m)"), yaxis=dict(title="y (m)"), showlegend=False)
        animation = add_animation(walker, walkers, None, plots, cursor_axes, frame_ms=1000.0 / WALKER_FPS,
                                  follow=1)
    return walker, plots, animation


def write_compare_view(result: Comparison, directory: Path) -> Path:
    """Write directory/interactive.html and return its path."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    walker, plots, animation = build_compare_figure(result)
    figures = [fig for fig in (walker, plots) if fig is not None]
    plot = "" if not figures else figure_html(
        [(f"compare-view{'-plots' if i else ''}", fig) for i, fig in enumerate(figures)], animation)
    verdict = "PASSED" if result.passed else "DIFFERENCES FOUND"
    omitted = len(result.signals) - len(_ordered_signals(result))
    page = (f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>reflexwalk compare</title></head>"
            f"<body style='font-family:sans-serif'><h1>{verdict}</h1>"
            f"<p>BASE: {html.escape(result.base.source)}<br>NEW: {html.escape(result.new.source)}</p>"
            f"<pre>{html.escape(chr(10).join(summary_lines(result)))}</pre>"
            + (f"<p>{omitted} passing signals are not plotted here (see index.html).</p>" if omitted else "")
            + plot + "</body></html>\n")
    out = directory / "interactive.html"
    write_text_atomic(out, page)
    return out
