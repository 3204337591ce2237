"""Every figure of `reflexwalk reproduce` (issue 29, "Pictures"): both axes labelled, a legend where more than one
thing is drawn (each of them named in it), a colour bar labelled, and the paper's value marked ("paper" artist).

The figure functions take the rows a result computed; here they get small made-up rows, so no walk is needed."""

from __future__ import annotations

import inspect
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from reflexwalk.reproduce import cpg_results, fbl_results
from reflexwalk.reproduce.core import save_figure
from reflexwalk.runs.channels import MUSCLES

SOLUTIONS = ("gh2010.toml", *fbl_results.optimized())


def _fbl_rows() -> list[dict[str, Any]]:
    rng = np.random.default_rng(0)
    rows = []
    for name in SOLUTIONS:
        row: dict[str, Any] = {"solution": name, "fell": False, "cot_j_per_kg_m": 3.0 + rng.random()}
        row |= {f"{q}_r_{j}": rng.uniform(0.3, 1.0) for q in ("angle", "torque") for j in ("hip", "knee", "ankle")}
        row |= {f"emg_share_{m}": rng.random() for m in MUSCLES}
        rows.append(row)
    return rows


def _sweep_rows(pathways: list[str]) -> list[dict[str, Any]]:
    return [{"kind": kind, "pathway": p, "beta": beta, "fell": beta == 1.0 and kind == "cst",
             "steady_speed_m_s": 1.3 - 0.2 * beta, "stride_length_m": 1.4 - 0.1 * beta}
            for kind in ("cst", "osc") for p in pathways for beta in (0.0, 0.5, 1.0)]


def _grid_rows() -> list[dict[str, Any]]:
    return [{"omega": w, "mu": m, "fell": w > 1.0 and m > 1.0, "steady_speed_m_s": 1.0 + 0.1 * w - 0.05 * m}
            for w in (0.8, 0.9, 1.0, 1.1) for m in (0.8, 1.0, 1.2)]


def _cycle() -> dict[str, np.ndarray]:
    pct = np.linspace(0, 2 * np.pi, 101)
    return {j: 20 * np.sin(pct + k) for k, j in enumerate(("hip", "knee", "ankle"))}


FIGURES: dict[str, Callable[[], Any]] = {
    "figure4": lambda: fbl_results.figure4(_fbl_rows()[1:]),
    "golden_ratios": lambda: fbl_results.golden_figure(
        {k: np.array([1.7, 1.75, 1.8]) * f for k, f in (("gr0", 1.0), ("gr1", 0.8), ("gr2", 1.3))}),
    "figure5": lambda: fbl_results.figure5(_fbl_rows()),
    "synergies": lambda: fbl_results.synergies_figure(
        [{"solution": s, "k": k, "mean_r": 0.5 + 0.08 * k, "min_r": 0.1 * k} for s in SOLUTIONS[1:3]
         for k in range(1, 7)]),
    "passive": lambda: cpg_results.passive_figure(
        {"SOL_from_SOL_force": 0.99, "HF_from_HF_length": 0.985},
        [{"model": m, "muscle_pct": 40.0, "all_pct": 50.0} for m in ("ankle", "hipA", "fdb_min")]),
    "table4": lambda: cpg_results.table4_figure(
        [{"pathway": "HF_from_HAM_length", "fdb_sen": 0.0}, {"pathway": "SOL_from_SOL_force", "fdb_sen": 0.5}]),
    "figure6": lambda: cpg_results.figure6(_sweep_rows(["SOL_from_SOL_force", "HF_from_HF_length"]),
                                           ["SOL_from_SOL_force", "HF_from_HF_length"]),
    "figure7": lambda: cpg_results.figure7({"FBL (GH2010)": _cycle(), "3FBL_fdb_min": _cycle()},
                                           {"3FBL_fdb_min": 1.2, "FBL (GH2010)": 1.4}),
    "figure8": lambda: cpg_results.figure8({m: _grid_rows() for m in cpg_results.GRID_MODELS}),
    "transition": lambda: cpg_results.transition_figure(
        np.linspace(5, 20, 50), np.linspace(1.0, 1.3, 50),
        [{"from_s": 0.0, "to_s": 7.0, "mean_speed_m_s": 1.2}, {"from_s": 7.0, "to_s": 20.0, "mean_speed_m_s": 1.0}],
        "speed transition"),
    "pushes": lambda: cpg_results.pushes_figure(
        [{"model": m, "value": f, "fell": abs(f) > 25} for m in ("FBL (GH2010)", "3FBL_fdb_min")
         for f in (-50.0, -25.0, 25.0, 50.0)], 0.2),
}


def _is_colorbar(ax: Any) -> bool:
    return hasattr(ax, "_colorbar")


def _drawn(ax: Any) -> list[Any]:
    """The data-carrying artists of an axes: lines, collections, bar groups and patches outside a bar group."""
    in_bars = {id(p) for c in ax.containers for p in c}
    return [*ax.lines, *ax.collections, *ax.containers, *(p for p in ax.patches if id(p) not in in_bars)]


def _paper_artists(ax: Any) -> list[Any]:
    """Lines and bands labelled 'paper: ...', text boxes of the paper's trends (gid 'paper')."""
    return [a for a in ax.get_children() if str(a.get_label()).startswith("paper") or a.get_gid() == "paper"]


def test_every_figure_of_reproduce_has_a_drawing_function_here() -> None:
    """The figure stems the results save are the ones tested below (a new figure needs its entry here)."""
    saved = set()
    for module in (fbl_results, cpg_results):
        saved |= set(re.findall(r'save_figure\(.*, ctx\.out, "(\w+)"\)', inspect.getsource(module)))
    assert saved == set(FIGURES), saved ^ set(FIGURES)


@pytest.mark.parametrize("name", sorted(FIGURES))
def test_figure_has_labels_units_legend_and_the_paper(name: str, tmp_path: Path) -> None:
    fig = FIGURES[name]()
    try:
        plots = [ax for ax in fig.axes if not _is_colorbar(ax)]
        assert plots
        for ax in fig.axes:
            if _is_colorbar(ax):
                assert ax.get_ylabel().strip() or ax.get_xlabel().strip(), f"{name}: colour bar without a label"
                continue
            where = f"{name}, axes {ax.get_title()!r}"
            assert ax.get_xlabel().strip(), f"{where}: no x label"
            assert ax.get_ylabel().strip(), f"{where}: no y label"
            assert _paper_artists(ax), f"{where}: the paper's value is not marked"
            drawn = _drawn(ax)
            if len(drawn) > 1:
                assert ax.get_legend() is not None, f"{where}: {len(drawn)} things drawn, no legend"
                unnamed = [a for a in drawn if str(a.get_label()).startswith("_")]
                assert not unnamed, f"{where}: drawn without a legend entry: {unnamed}"
        save_figure(fig, tmp_path, name)  # it renders
    finally:
        import matplotlib.pyplot as plt

        plt.close(fig)
    assert (tmp_path / f"{name}.png").stat().st_size > 0


def test_paper_marks_come_from_paper_values() -> None:
    """The marked numbers are the registry's: the Figure 4 band spans fig4.cot_range."""
    from reflexwalk.reproduce.core import paper_values

    fig = FIGURES["figure4"]()
    ax = fig.axes[0]
    band = next(a for a in _paper_artists(ax) if "2.2 to 3.5" in a.get_label())
    low, high = paper_values()["fig4.cot_range"]["value"]
    assert band.get_y() == pytest.approx(low) and band.get_y() + band.get_height() == pytest.approx(high)
    import matplotlib.pyplot as plt

    plt.close(fig)
