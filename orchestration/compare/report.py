"""HTML report of a comparison: per signal the tube plot, per channel the overlaid cycle bands (PNG)."""

from __future__ import annotations

import html
import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
import numpy as np  # noqa: E402

from reflexwalk.compare.command import Comparison  # noqa: E402
from reflexwalk.compare.tube import tube_bounds  # noqa: E402
from reflexwalk.runs.atomic import write_text_atomic  # noqa: E402

PLOT_SIZE_IN = (9.0, 3.2)
PLOT_DPI = 80


def _file_name(prefix: str, name: str) -> str:
    return f"{prefix}_{re.sub(r'[^A-Za-z0-9_.-]+', '_', name)}.png"


def _tube_plot(ax: plt.Axes, result: Comparison, name: str) -> None:
    base, new = result.base, result.new
    r = result.signals[name]
    t_new = new.time[new.time <= base.time[-1]]
    lower, upper = tube_bounds(base.time, base[name], r.size, t_new)
    ax.fill_between(t_new, lower, upper, color="tab:blue", alpha=0.25, linewidth=0, label="tube")
    ax.plot(base.time, base[name], color="tab:blue", linewidth=0.8, label="BASE")
    ax.plot(new.time, new[name], color="tab:orange", linewidth=0.8, label="NEW")
    if r.n_errors:
        y_err = np.interp(r.error_times, new.time, new[name])
        ax.plot(r.error_times, y_err, "x", color="tab:red", markersize=3, label="outside the tube")
    ax.set_xlabel("time (s)")
    ax.set_title(f"{name}: {'valid' if r.valid else f'{r.n_errors} errors, largest {r.max_error:.3g}'}")
    ax.legend(loc="upper right", fontsize="small")


def _cycle_plot(ax: plt.Axes, result: Comparison, name: str) -> None:
    c = result.gait.channels[name]  # type: ignore[union-attr]
    pct = np.linspace(0, 100, c.base_mean.size)
    ax.fill_between(pct, c.base_mean - c.base_sd, c.base_mean + c.base_sd, color="tab:blue", alpha=0.25,
                    linewidth=0, label="BASE mean +- SD")
    ax.fill_between(pct, c.base_mean - c.band, c.base_mean + c.band, color="tab:blue", alpha=0.08,
                    linewidth=0, label="pass band")
    ax.plot(pct, c.base_mean, color="tab:blue", label="BASE mean")
    ax.fill_between(pct, c.new_mean - c.new_sd, c.new_mean + c.new_sd, color="tab:orange", alpha=0.25,
                    linewidth=0, label="NEW mean +- SD")
    ax.plot(pct, c.new_mean, color="tab:orange", label="NEW mean")
    ax.set_xlabel(f"% of {c.side} gait cycle")
    ax.set_title(f"{name}: RMSE {c.rmse:.3g}, max difference {c.max_difference:.3g}, "
                 f"{'inside the band' if c.passed else f'{c.n_outside_band} points outside the band'}")
    ax.legend(loc="upper right", fontsize="small")


def write_report(result: Comparison, directory: Path) -> Path:
    """Write index.html and one PNG per signal and per cycle channel into directory; returns index.html."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=PLOT_SIZE_IN, dpi=PLOT_DPI)
    rows = []
    try:
        for name in sorted(result.signals, key=lambda n: (result.signals[n].valid, n)):
            ax.clear()
            _tube_plot(ax, result, name)
            fig.tight_layout()
            png = _file_name("tube", name)
            fig.savefig(directory / png)
            r = result.signals[name]
            rows.append(f"<tr class='{'ok' if r.valid else 'bad'}'><td>{html.escape(name)}</td>"
                        f"<td>{'valid' if r.valid else 'invalid'}</td><td>{r.n_errors}</td>"
                        f"<td>{r.max_error:.4g}</td><td><img src='{png}'></td></tr>")
        cycle_rows = []
        if result.gait is not None:
            for name, c in result.gait.channels.items():
                ax.clear()
                _cycle_plot(ax, result, name)
                fig.tight_layout()
                png = _file_name("cycle", name)
                fig.savefig(directory / png)
                corr = "n/a" if c.correlation is None else f"{c.correlation:.4f}"
                cycle_rows.append(f"<tr class='{'ok' if c.passed else 'bad'}'><td>{html.escape(name)}</td>"
                                  f"<td>{c.rmse:.4g}</td><td>{c.max_difference:.4g}</td><td>{corr}</td>"
                                  f"<td>{c.n_outside_band}</td><td><img src='{png}'></td></tr>")
    finally:
        plt.close(fig)
    from reflexwalk.compare.command import summary_lines  # the same words as on the terminal

    parts = [
        "<!DOCTYPE html><html><head><meta charset='utf-8'><title>reflexwalk compare</title><style>"
        "body{font-family:sans-serif} table{border-collapse:collapse} td,th{border:1px solid #ccc;"
        "padding:2px 6px} tr.bad td:first-child{color:#b00;font-weight:bold}</style></head><body>",
        f"<h1>{'PASSED' if result.passed else 'DIFFERENCES FOUND'}</h1>",
        f"<p>BASE: {html.escape(result.base.source)}<br>NEW: {html.escape(result.new.source)}</p>",
        "<pre>" + html.escape("\n".join(summary_lines(result))) + "</pre>",
        f"<h2>Tube comparison (csv-compare, tolerance {result.tolerance})</h2>",
        "<table><tr><th>signal</th><th>verdict</th><th>errors</th><th>largest error</th><th>plot</th></tr>",
        *rows, "</table>",
    ]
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
