"""Study plumbing: grid cells, the `reproduce` command recomputes a cell, sensitivity table, CLI parser."""

from __future__ import annotations

import argparse
import json
import shlex
from pathlib import Path

import pytest

from reflexwalk.cli import main as reflexwalk_main
from reflexwalk.cpg import cli as cpg_cli
from reflexwalk.cpg.studies import evaluate, grid_cells, reproduce_command, sensitivity
from reflexwalk.optimize.evaluation import EvaluationRequest

ROOT = Path(__file__).resolve().parents[2]


def test_grid_is_the_papers_11_by_11() -> None:
    cells = grid_cells()
    omegas = sorted({c.label["omega"] for c in cells})
    mus = sorted({c.label["mu"] for c in cells})
    assert len(cells) == 121 and omegas[0] == 0.2 and omegas[-1] == 2.5 and mus[0] == 0.1 and mus[-1] == 4.0
    assert cells[0].overrides == {"supraspinal.frequency_start": 0.2, "supraspinal.amplitude_start": 0.1}


def test_reproduce_command_recomputes_the_cell(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    params = ROOT / "params" / "3fbl_hipB.toml"
    overrides = {"supraspinal.frequency_start": 1.4, "supraspinal.amplitude_start": 2.0, "cpg.engage_time": 1.0}
    request = EvaluationRequest(overrides=overrides, unit_point=(), terrain_seed=0, duration_s=4.0,
                                scenario=ROOT / "scenarios" / "walk_flat.toml")
    cell = evaluate(request, params_file=str(params))
    command = reproduce_command(params, 4.0, overrides)
    argv = shlex.split(command)
    assert argv[:2] == ["reflexwalk", "run"] and "--out" not in argv
    monkeypatch.chdir(ROOT)
    assert reflexwalk_main([*argv[1:], "--out", str(tmp_path / "run")]) == 0
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["fell"] == cell["fell"]
    assert summary["distance_m"] == cell["distance_m"]  # deterministic: the same walk, bitwise


def test_sensitivity_is_the_first_falling_beta() -> None:
    rows = [{"pathway": "a", "beta": b / 10, "fell": b >= 7} for b in range(11)]
    rows += [{"pathway": "b", "beta": b / 10, "fell": False} for b in range(11)]
    table = {r["pathway"]: r["fdb_sen"] for r in sensitivity(rows)}
    assert table == {"a": 0.7, "b": 0.0}


def test_cli_parser_knows_the_commands() -> None:
    p = argparse.ArgumentParser()
    cpg_cli.configure_parser(p)
    for argv in (["models"], ["passive"], ["grid", "hipA"], ["replacement"], ["alpha"], ["transition"], ["fdbmin"]):
        assert p.parse_args(argv).cpg_command == argv[0]
    with pytest.raises(SystemExit):
        p.parse_args(["grid", "no_such_model"])


def test_a_small_grid_on_the_dask_pool(tmp_path: Path) -> None:
    from reflexwalk.cpg.studies import GRID_COLUMNS, grid_heat_maps, run_cells, write_csv

    cells = grid_cells(2)  # corners of the paper's grid, 2 s walks (the CPGs engage at 5 s: FBL gait)
    rows = run_cells(cells, ROOT / "params" / "3fbl_hipB.toml", 2.0, workers=2)
    assert [(r["omega"], r["mu"]) for r in rows] == [(0.2, 0.1), (0.2, 4.0), (2.5, 0.1), (2.5, 4.0)]
    assert all(r["error"] == "" and r["fell"] is False for r in rows)
    assert len({r["distance_m"] for r in rows}) == 1  # omega and mu do not act before the CPGs engage
    write_csv(tmp_path / "grid.csv", rows, GRID_COLUMNS)
    grid_heat_maps(rows, tmp_path / "heat_maps.png", "test")
    header = (tmp_path / "grid.csv").read_text().splitlines()[0].split(",")
    assert {"omega", "mu", "fell", "steady_speed_m_s", "stride_length_m", "reproduce"} <= set(header)


@pytest.mark.slow
def test_full_grid_of_one_model(tmp_path: Path) -> None:
    """The full 11 x 11 grid of 3FBL_hipB, 30 s walks (about 8 min on 2 cores): the committed grid.csv."""
    import csv

    assert cpg_cli.main(["grid", "hipB", "--duration", "30", "--out", str(tmp_path)]) == 0
    got = list(csv.DictReader(open(tmp_path / "grid.csv", encoding="utf-8")))
    committed = list(csv.DictReader(open(ROOT / "studies" / "cpg_grid_hipB" / "grid.csv", encoding="utf-8")))
    assert [(r["omega"], r["mu"], r["fell"], r["steady_speed_m_s"]) for r in got] == \
        [(r["omega"], r["mu"], r["fell"], r["steady_speed_m_s"]) for r in committed]
