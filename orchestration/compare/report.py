"""HTML report of a comparison: per signal the tube plot, per channel the overlaid cycle bands (PNG).

Speed (issue 26: two 20 s runs, 191 signals, 382 PNGs): one figure per kind of plot is drawn once as a
background and blitted (`_Plot`), the layout is fixed instead of recomputed (tight_layout measured the text of
every plot), the per-signal text is drawn with PIL, the time plots draw each line through the extreme samples
of every pixel column (`envelope`) rather than all 20,000 samples, which gives the same picture, and a helper
process draws every other PNG when there is a second core (`_draw_in_parallel`).
"""

from __future__ import annotations

import html
import os
import pickle
import re
import subprocess
import sys
import threading
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
import numpy as np  # noqa: E402
from matplotlib import font_manager  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.markers import TICKLEFT  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402
from PIL import Image, ImageDraw, ImageFont  # noqa: E402  (matplotlib's own PNG writer)

from reflexwalk.compare.command import Comparison  # noqa: E402
from reflexwalk.compare.tube import tube_bounds  # noqa: E402
from reflexwalk.runs.atomic import write_text_atomic  # noqa: E402

PLOT_SIZE_IN = (9.0, 3.2)
PLOT_DPI = 80
# fixed margins (fractions of the figure) that leave room for the tick labels, axis label and title
MARGINS = dict(left=0.085, right=0.985, bottom=0.25, top=0.9)  # the legend is in the bottom row
FILLS = (("tab:blue", 0.25), ("tab:blue", 0.08), ("tab:orange", 0.25))  # cycle plot: BASE SD, band, NEW SD
TEXT_RGB = (0, 0, 0)
PARALLEL_MIN_PLOTS = 60  # fewer plots are drawn faster than a helper process starts
PNG_COMPRESSION = 1  # zlib level: 1 is several times faster than PIL's default 6 for files about 1.3x larger
ENVELOPE_BINS = 1500  # time plots: about two bins per pixel column of the 720-pixel-wide figure


def _file_name(prefix: str, name: str) -> str:
    return f"{prefix}_{re.sub(r'[^A-Za-z0-9_.-]+', '_', name)}.png"


def _bin_edges(n: int, n_bins: int) -> np.ndarray:
    return np.linspace(0, n, n_bins + 1).astype(np.int64)


def envelope(t: np.ndarray, y: np.ndarray, n_bins: int = ENVELOPE_BINS) -> tuple[np.ndarray, np.ndarray]:
    """The samples a line needs at this resolution: first, last, and the lowest and highest of each of
    n_bins consecutive groups, in time order (the line between them covers the same pixels as the full one)."""
    n = y.size
    if n <= 4 * n_bins:
        return t, y
    edges = _bin_edges(n, n_bins)
    starts, ends = edges[:-1], edges[1:]
    width = int(np.max(ends - starts))
    # every bin as a row of `width` samples (its own last sample repeated to fill a shorter row)
    rows = np.minimum(starts[:, None] + np.arange(width)[None, :], ends[:, None] - 1)
    groups = y[rows]
    picks = np.concatenate([[0, n - 1], rows[np.arange(n_bins), np.argmin(groups, axis=1)],
                            rows[np.arange(n_bins), np.argmax(groups, axis=1)]])
    keep = np.unique(picks)
    return t[keep], y[keep]


def band_envelope(t: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                  n_bins: int = ENVELOPE_BINS) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A band (lower, upper) over t reduced to n_bins steps: per group the lowest lower and highest upper,
    drawn over the group's time span, so the filled area never shrinks."""
    n = t.size
    if n <= 4 * n_bins:
        return t, lower, upper
    edges = _bin_edges(n, n_bins)
    starts = edges[:-1]
    lo = np.minimum.reduceat(lower, starts)
    hi = np.maximum.reduceat(upper, starts)
    # each group drawn flat from its first to its last time: two points per group
    tt = np.column_stack([t[starts], t[edges[1:] - 1]]).ravel()
    return tt, np.repeat(lo, 2), np.repeat(hi, 2)


class _Plot:
    """One figure drawn once with everything that is the same for every signal (frame, time axis, axis
    label, legend), kept as a background image; per signal only the data, the value axis and the title are
    drawn on a copy of that background (blitting), and the pixels are written as PNG.

    The per-signal text (title, value tick labels, offset) is drawn with PIL in matplotlib's own font and
    sizes: matplotlib lays out and rasterises every glyph of every Text on every draw, which was more than half
    of a plot's time (issue 26)."""

    def __init__(self, handles: list, x_range: tuple[float, float], xlabel: str) -> None:
        self.fig, self.ax = plt.subplots(figsize=PLOT_SIZE_IN, dpi=PLOT_DPI)
        self.fig.subplots_adjust(**MARGINS)
        ax = self.ax
        lo, hi = x_range
        pad = ax.margins()[0] * (hi - lo)  # as autoscale would
        ax.set_xlim(lo - pad, hi + pad)
        ax.set_xlabel(xlabel)
        self.fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize="small", frameon=False)
        self.title = ax.set_title("")
        ax.yaxis.set_visible(False)
        self.fig.canvas.draw()
        self.background = self.fig.canvas.copy_from_bbox(self.fig.bbox)
        px = PLOT_DPI / 72.0  # pixels per point
        font = font_manager.findfont(font_manager.FontProperties())
        self.title_font = ImageFont.truetype(font, round(_points(plt.rcParams["axes.titlesize"]) * px))
        self.tick_font = ImageFont.truetype(font, round(_points(plt.rcParams["ytick.labelsize"]) * px))
        self.title_pad = plt.rcParams["axes.titlepad"] * px
        self.tick_pad = (plt.rcParams["ytick.major.size"] + plt.rcParams["ytick.major.pad"]) * px
        # the value axis' tick marks, drawn as markers on the left edge
        self.ticks = Line2D([], [], linestyle="none", marker=TICKLEFT, color=plt.rcParams["ytick.color"],
                            markersize=plt.rcParams["ytick.major.size"],
                            markeredgewidth=plt.rcParams["ytick.major.width"], clip_on=False)
        ax.add_line(self.ticks)

    def _set_ylim(self, lo: float, hi: float) -> None:
        lo, hi = self.ax.yaxis.get_major_locator().nonsingular(lo, hi)
        pad = self.ax.margins()[1] * (hi - lo)
        self.ax.set_ylim(lo - pad, hi + pad)

    def render(self, artists: list, y_range: tuple[float, float], title: str, path: Path,
               extra_text: list | None = None) -> None:
        ax = self.ax
        self._set_ylim(*y_range)
        y0, y1 = ax.get_ylim()
        locs = [v for v in ax.yaxis.get_major_locator().tick_values(y0, y1) if y0 <= v <= y1]
        labels = ax.yaxis.get_major_formatter().format_ticks(locs)
        offset = ax.yaxis.get_major_formatter().get_offset()
        x_left = ax.get_xlim()[0]
        self.ticks.set_data([x_left] * len(locs), locs)
        self.fig.canvas.restore_region(self.background)
        for artist in [*artists, self.ticks, *ax.spines.values(), *(extra_text or [])]:
            ax.draw_artist(artist)
        image = Image.fromarray(np.asarray(self.fig.canvas.buffer_rgba())[..., :3])
        draw = ImageDraw.Draw(image)
        height = image.height
        box = ax.bbox  # display pixels, origin at the bottom left; PIL's is at the top left
        for loc, label in zip(locs, labels, strict=True):
            y = height - ax.transData.transform((x_left, loc))[1]
            draw.text((box.x0 - self.tick_pad, y), label, font=self.tick_font, fill=TEXT_RGB, anchor="rm")
        if offset:
            draw.text((box.x0, height - box.y1 - 2), offset, font=self.tick_font, fill=TEXT_RGB, anchor="ld")
        draw.text(((box.x0 + box.x1) / 2, height - box.y1 - self.title_pad), title, font=self.title_font,
                  fill=TEXT_RGB, anchor="ms")
        image.save(path, compress_level=PNG_COMPRESSION)

    def band(self, colour: str, alpha: float) -> PolyCollection:
        """A filled band whose outline each signal replaces (`_set_band`)."""
        band = PolyCollection([], facecolor=colour, alpha=alpha, linewidth=0, zorder=1)
        self.ax.add_collection(band, autolim=False)
        return band

    def close(self) -> None:
        plt.close(self.fig)


def _points(size: float | str) -> float:
    """A matplotlib font size ("large", 10.0, ...) in points."""
    return font_manager.FontProperties(size=size).get_size_in_points()


def _set_band(band: PolyCollection, x: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> None:
    """The band between lower and upper over x as one polygon (what fill_between draws)."""
    band.set_verts([np.concatenate([np.column_stack([x, lower]), np.column_stack([x[::-1], upper[::-1]])])])


class _TubeFigure:
    """The time plot of one signal: BASE, its tube, NEW and the samples outside the tubes."""

    def __init__(self, result: Comparison) -> None:
        base, new = result.base, result.new
        self.base_line = Line2D([], [], color="tab:blue", linewidth=0.8, label="BASE")
        self.new_line = Line2D([], [], color="tab:orange", linewidth=0.8, label="NEW")
        self.errors = Line2D([], [], linestyle="none", marker="x", color="tab:red", markersize=3,
                             label="NEW outside BASE's tube")
        self.reverse = Line2D([], [], linestyle="none", marker="+", color="tab:purple", markersize=4,
                              label="BASE outside NEW's tube")
        tube = Patch(color="tab:blue", alpha=0.25, linewidth=0, label="tube")
        handles = [tube, self.base_line, self.new_line, self.errors, self.reverse]
        x_range = (min(base.time[0], new.time[0]), max(base.time[-1], new.time[-1]))
        self.plot = _Plot(handles, (float(x_range[0]), float(x_range[1])), "time (s)")
        for line in (self.base_line, self.new_line, self.errors, self.reverse):
            self.plot.ax.add_line(line)
        self.band = self.plot.band("tab:blue", 0.25)

    def draw(self, result: Comparison, name: str, path: Path) -> None:
        base, new = result.base, result.new
        r = result.signals[name]
        t_new = new.time[new.time <= base.time[-1]]
        lower, upper = tube_bounds(base.time, base[name], r.size, t_new)
        tb, lo, hi = band_envelope(t_new, lower, upper)
        _set_band(self.band, tb, lo, hi)
        self.base_line.set_data(*envelope(base.time, base[name]))
        self.new_line.set_data(*envelope(new.time, new[name]))
        self.errors.set_data(*self._pixels(r.error_times, np.interp(r.error_times, new.time, new[name])))
        rev_times = r.reverse.error_times if r.reverse is not None else np.empty(0)
        self.reverse.set_data(*self._pixels(rev_times, np.interp(rev_times, base.time, base[name])))
        y_lo = min(float(np.min(base[name])), float(np.min(new[name])), float(np.min(lo)))
        y_hi = max(float(np.max(base[name])), float(np.max(new[name])), float(np.max(hi)))
        self.plot.render([self.band, self.base_line, self.new_line, self.errors, self.reverse], (y_lo, y_hi),
                         f"{name}: {_tube_verdict(result, name)}", path)

    def _pixels(self, t: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Markers thinned to one per pixel column and value bin (thousands of crosses on the same pixels
        cost time and show nothing more); the y bins are 1/300 of the marked values' range."""
        if t.size <= 2 * ENVELOPE_BINS:
            return t, y
        lo, hi = self.plot.ax.get_xlim()
        column = np.floor((t - lo) / (hi - lo) * ENVELOPE_BINS)
        span = float(np.ptp(y)) or 1.0
        row = np.floor((y - float(np.min(y))) / span * 300)
        _, keep = np.unique(column * 1000 + row, return_index=True)
        keep.sort()
        return t[keep], y[keep]

    def close(self) -> None:
        self.plot.close()


class _CycleFigure:
    """The cycle plot of one channel: BASE mean +- SD, the pass band, NEW mean +- SD."""

    def __init__(self) -> None:
        self.base_line = Line2D([], [], color="tab:blue", label="BASE mean")
        self.new_line = Line2D([], [], color="tab:orange", label="NEW mean")
        handles = [Patch(color="tab:blue", alpha=0.25, linewidth=0, label="BASE mean +- SD"),
                   Patch(color="tab:blue", alpha=0.08, linewidth=0, label="pass band"), self.base_line,
                   Patch(color="tab:orange", alpha=0.25, linewidth=0, label="NEW mean +- SD"), self.new_line]
        self.plot = _Plot(handles, (0.0, 100.0), "")
        for line in (self.base_line, self.new_line):
            self.plot.ax.add_line(line)
        self.fills = [self.plot.band(colour, alpha) for colour, alpha in FILLS]

    def draw(self, result: Comparison, name: str, path: Path) -> None:
        c = result.gait.channels[name]  # type: ignore[union-attr]
        ax = self.plot.ax
        pct = np.linspace(0, 100, c.base_mean.size)
        bands = [(c.base_mean - c.base_sd, c.base_mean + c.base_sd), (c.base_mean - c.band, c.base_mean + c.band),
                 (c.new_mean - c.new_sd, c.new_mean + c.new_sd)]
        for fill, (lo, hi) in zip(self.fills, bands, strict=True):
            _set_band(fill, pct, lo, hi)
        self.base_line.set_data(pct, c.base_mean)
        self.new_line.set_data(pct, c.new_mean)
        y_lo = min(float(np.min(lo)) for lo, _ in bands)
        y_hi = max(float(np.max(hi)) for _, hi in bands)
        ax.xaxis.label.set_text(f"% of {c.side} gait cycle")
        title = (f"{name}: RMSE {c.rmse:.3g}, max difference {c.max_difference:.3g}, "
                 f"{'inside the band' if c.passed else f'{c.n_outside_band} points outside the band'}")
        self.plot.render([*self.fills, self.base_line, self.new_line], (y_lo, y_hi), title, path,
                         extra_text=[ax.xaxis.label])

    def close(self) -> None:
        self.plot.close()


def _tube_verdict(result: Comparison, name: str) -> str:
    r = result.signals[name]
    if r.valid:
        return "valid"
    parts = [f"{r.n_errors} errors, largest {r.max_error:.3g}"]
    if r.reverse is not None and not r.reverse.valid:
        parts.append(f"BASE outside NEW's tube: {r.reverse.n_errors}, largest {r.reverse.max_error:.3g}")
    return "; ".join(parts)


def _draw_plots(result: Comparison, jobs: list[tuple[str, str]], directory: Path) -> None:
    """The PNG of every ("tube" | "cycle", name) job, each kind on its own re-used figure."""
    figures: dict[str, _TubeFigure | _CycleFigure] = {}
    try:
        for kind, name in jobs:
            if kind not in figures:
                figures[kind] = _TubeFigure(result) if kind == "tube" else _CycleFigure()
            figures[kind].draw(result, name, directory / _file_name(kind, name))
    finally:
        for figure in figures.values():
            figure.close()


def _draw_in_parallel(result: Comparison, jobs: list[tuple[str, str]], directory: Path) -> None:
    """The PNGs here and, for many plots on a machine with a second core, every other one in a helper process
    (drawing is CPU-bound Python; the helper costs about a second to start and to receive the traces).

    The helper is a plain `python -c` child fed by pickle on its standard input, not multiprocessing, whose
    spawn would re-run the caller's main module."""
    if (os.cpu_count() or 1) < 2 or len(jobs) < PARALLEL_MIN_PLOTS or not sys.executable:
        _draw_plots(result, jobs, directory)
        return
    try:
        helper = subprocess.Popen([sys.executable, "-c", "from reflexwalk.compare.report import _helper; _helper()"],
                                  stdin=subprocess.PIPE, stderr=subprocess.PIPE)
    except OSError:  # no second process to be had: all of them here
        _draw_plots(result, jobs, directory)
        return
    payload = pickle.dumps((result, jobs[1::2], directory), protocol=pickle.HIGHEST_PROTOCOL)
    feeder = threading.Thread(target=_feed, args=(helper, payload), daemon=True)  # so drawing starts at once
    feeder.start()
    try:
        _draw_plots(result, jobs[0::2], directory)
    finally:
        feeder.join()
        error = helper.stderr.read().decode("utf-8", "replace").strip()  # type: ignore[union-attr]
        helper.wait()
    if helper.returncode != 0:
        last = error.splitlines()[-1] if error else f"exit status {helper.returncode}"
        raise RuntimeError(f"the helper process that draws half of the PNGs failed: {last}")


def _feed(helper: subprocess.Popen, payload: bytes) -> None:
    try:
        helper.stdin.write(payload)  # type: ignore[union-attr]
        helper.stdin.close()  # type: ignore[union-attr]
    except BrokenPipeError:  # the helper died; its exit status says so
        pass


def _helper() -> None:
    """Entry point of the helper process: draw the jobs it is sent."""
    result, jobs, directory = pickle.load(sys.stdin.buffer)
    _draw_plots(result, jobs, directory)


def write_report(result: Comparison, directory: Path) -> Path:
    """Write index.html and one PNG per signal and per cycle channel into directory; returns index.html."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    signals = sorted(result.signals, key=lambda n: (result.signals[n].valid, n))
    channels = list(result.gait.channels) if result.gait is not None else []
    _draw_in_parallel(result, [("tube", n) for n in signals] + [("cycle", n) for n in channels], directory)
    rows = []
    for name in signals:
        png = _file_name("tube", name)
        r = result.signals[name]
        rev = r.reverse
        rows.append(f"<tr class='{'ok' if r.valid else 'bad'}'><td>{html.escape(name)}</td>"
                    f"<td>{'valid' if r.valid else 'invalid'}</td><td>{r.n_errors}</td>"
                    f"<td>{r.max_error:.4g}</td><td>{rev.n_errors if rev is not None else 'n/a'}</td>"
                    f"<td>{f'{rev.max_error:.4g}' if rev is not None else 'n/a'}</td>"
                    f"<td><img src='{png}'></td></tr>")
    cycle_rows = []
    for name in channels:
        c = result.gait.channels[name]  # type: ignore[union-attr]
        png = _file_name("cycle", name)
        corr = "n/a" if c.correlation is None else f"{c.correlation:.4f}"
        cycle_rows.append(f"<tr class='{'ok' if c.passed else 'bad'}'><td>{html.escape(name)}</td>"
                          f"<td>{c.rmse:.4g}</td><td>{c.max_difference:.4g}</td><td>{corr}</td>"
                          f"<td>{c.n_outside_band}</td><td><img src='{png}'></td></tr>")
    from reflexwalk.compare.command import summary_lines  # the same words as on the terminal

    parts = [
        "<!DOCTYPE html><html><head><meta charset='utf-8'><title>reflexwalk compare</title><style>"
        "body{font-family:sans-serif} table{border-collapse:collapse} td,th{border:1px solid #ccc;"
        "padding:2px 6px} tr.bad td:first-child{color:#b00;font-weight:bold}</style></head><body>",
        f"<h1>{'PASSED' if result.passed else 'DIFFERENCES FOUND'}</h1>",
        f"<p>BASE: {html.escape(result.base.source)}<br>NEW: {html.escape(result.new.source)}</p>",
        "<pre>" + html.escape("\n".join(summary_lines(result))) + "</pre>",
        f"<h2>Tube comparison (csv-compare, tolerance {result.tolerance})</h2>",
        "<table><tr><th>signal</th><th>verdict</th><th>errors (NEW outside BASE's tube)</th><th>largest error</th>"
        "<th>errors (BASE outside NEW's tube)</th><th>largest error</th><th>plot</th></tr>",
        *rows, "</table>",
    ]
    one_sided = [(n, "NEW") for n in result.missing_in_new] + [(n, "BASE") for n in result.missing_in_base]
    if one_sided:
        parts += ["<h2>Signals on one side only (differences)</h2>", "<table><tr><th>signal</th><th>missing in</th>"
                  "</tr>", *[f"<tr class='bad'><td>{html.escape(n)}</td><td>{side}</td></tr>" for n, side in one_sided],
                  "</table>"]
    if result.gait is not None:
        parts += ["<h2>Gait cycles</h2>",
                  "<table><tr><th>channel</th><th>RMSE</th><th>max difference</th><th>correlation</th>"
                  "<th>points outside band</th><th>plot</th></tr>", *cycle_rows, "</table>"]
    from reflexwalk.visual.compare_view import write_compare_view  # issue 14: the interactive page

    interactive = write_compare_view(result, directory)
    parts.insert(3, f"<p><a href='{interactive.name}'>interactive page</a>: both walkers and every signal, "
                    "overlaid, failing signals first</p>")
    parts.append("</body></html>\n")
    index = directory / "index.html"
    write_text_atomic(index, "\n".join(parts))
    return index
