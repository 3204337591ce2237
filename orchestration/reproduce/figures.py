"""Drawing helpers shared by the result figures: the paper's values marked on an axes, read from paper_values.toml.

Every figure of `reflexwalk reproduce` labels both axes with their units ("(-)" where a quantity has none), has a
legend where more than one thing is drawn, and marks the paper's value where the result has one: a line or a band
labelled "paper: ..." for a number or a range, a text box (gid "paper") for a trend or a claim
(tests/reproduce/test_figure_labels.py checks each figure function on made-up rows).
"""

from __future__ import annotations

import textwrap
from collections.abc import Sequence
from typing import Any

from .core import paper_text, paper_values

PAPER_COLOUR = "0.3"
PAPER_BAND = "0.85"


def pyplot() -> Any:
    """matplotlib.pyplot on the Agg backend (no display needed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def paper_value(key: str) -> Any:
    """The `value` of a paper_values.toml entry ('fig4.cot_range' -> [2.2, 3.5])."""
    return paper_values()[key]["value"]


def paper_label(key: str) -> str:
    """'paper: 2.2 to 3.5' for a legend entry."""
    return f"paper: {paper_text(paper_values()[key])}"


def paper_note(key: str) -> str:
    """The paper's trend or claim in a few words, for a text box: the entry's `note` (its `quantity` where it has
    none) with its value, e.g. 'speed with omega: increases', 'hip r, fdb_min vs FBL >= 0.95'."""
    entry = paper_values()[key]
    text = entry.get("note") or entry["quantity"]
    if entry["kind"] == "claim":
        return text
    if entry["kind"] == "sign":
        return f"{text}: {paper_text(entry)}"
    return f"{text} {paper_text(entry)}"


def mark_paper(ax: Any, key: str, *, axis: str = "y", label: str | None = None) -> Any:
    """A line (value, min, max) or a shaded band (range) at the paper's value across the axes, labelled 'paper'.

    axis="y" draws a horizontal line or band (the value is on the y axis), axis="x" a vertical one."""
    entry = paper_values()[key]
    text = label or paper_label(key)
    if not text.startswith("paper"):
        text = f"paper: {text}"
    if entry["kind"] == "range":
        low, high = entry["value"]
        span = ax.axhspan if axis == "y" else ax.axvspan
        return span(low, high, color=PAPER_BAND, zorder=0, label=text)
    if entry["kind"] not in ("value", "min", "max"):
        raise ValueError(f"{key}: a {entry['kind']} has no value to draw a line at; use annotate_paper")
    line = ax.axhline if axis == "y" else ax.axvline
    return line(float(entry["value"]), color=PAPER_COLOUR, ls="--", lw=1.2, label=text)


def annotate_paper(ax: Any, keys: Sequence[str], *, loc: str = "upper left", title: str = "paper") -> Any:
    """A small text box with the paper's trend or claim of each key (no number to draw a line at); loc="title"
    adds them under the axes' title instead (for a panel the data fill)."""
    if loc == "title":
        notes = textwrap.fill(f"{title}: " + "; ".join(paper_note(k) for k in keys), 60)
        ax.set_title(f"{ax.get_title()}\n{notes}" if ax.get_title() else notes, fontsize=8)
        ax.title.set_gid("paper")
        return ax.title
    x, ha = (0.02, "left") if "left" in loc else (0.5, "center") if "center" in loc else (0.98, "right")
    y, va = (0.97, "top") if "upper" in loc else (0.03, "bottom")
    text = f"{title}:\n" + "\n".join(textwrap.fill(paper_note(k), 48) for k in keys)
    return ax.text(x, y, text, transform=ax.transAxes, ha=ha, va=va, fontsize=6.5, color=PAPER_COLOUR,
                   gid="paper", bbox={"boxstyle": "round", "facecolor": "white", "alpha": 0.8, "lw": 0.5})


def label_axes(ax: Any, xlabel: str, ylabel: str, title: str | None = None) -> None:
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title is not None:
        ax.set_title(title, fontsize=9)
