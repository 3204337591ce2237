"""`reflexwalk reproduce NAME --quick` end to end, for the cheap results (single walks) in the default suite and
for every result under `-m slow`; the Dask checkpoint resumes without walking a cell twice."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from reflexwalk.cli import main as cli_main
from reflexwalk.cpg.studies import sweep_cells
from reflexwalk.reproduce import walks
from reflexwalk.reproduce.core import Context, params_file
from reflexwalk.reproduce.registry import RESULTS

DEFAULT_SUITE = ("table3", "fig7")  # one walk or two each: the default suite stays small


def _check_result_folder(out: Path, name: str) -> None:
    text = (out / "RESULT.md").read_text(encoding="utf-8")
    assert "| quantity | paper | source | this project | verdict | tolerance (why) |" in text
    assert "quick" in text
    status = json.loads((out / "status.json").read_text(encoding="utf-8"))
    assert status["name"] == name and status["quick"] is True and status["rows"]
    for row in status["rows"]:
        assert row["verdict"].startswith(("matches", "differs")), row  # every row computed
    assert list(out.glob("*.png")) and list(out.glob("*.svg")) and list(out.glob("*.csv"))


@pytest.mark.parametrize("name", DEFAULT_SUITE)
def test_quick_result(tmp_path: Path, name: str) -> None:
    assert cli_main(["reproduce", name, "--quick", "--out", str(tmp_path / name)]) == 0
    _check_result_folder(tmp_path / name, name)


@pytest.mark.slow
def test_quick_all_writes_the_whole_table(tmp_path: Path) -> None:
    assert cli_main(["reproduce", "all", "--quick", "--out", str(tmp_path)]) == 0
    for r in RESULTS:
        _check_result_folder(tmp_path / r.name, r.name)
    table = (tmp_path / "reproduction.md").read_text(encoding="utf-8")
    assert table.count("| QUICK |") == len(RESULTS)


def test_list_and_bad_name(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli_main(["reproduce", "--list"]) == 0
    listed = capsys.readouterr().out
    assert all(r.name in listed for r in RESULTS)
    assert cli_main(["reproduce", "fig99", "--quick"]) == 2
    assert "not a reproducible result" in capsys.readouterr().err


def test_cells_checkpoint_resumes(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    ctx = Context(tmp_path, quick=True)
    cells = sweep_cells(["osc"], steps=2, pathways=["SOL_from_SOL_force"])
    first = walks.walk_cells(ctx, cells[:1], params_file("3fbl_passive.toml"), 0.3)
    assert (tmp_path / "cells.csv").exists() and first[0]["fell"] is False

    walked = []
    real_run = walks.run

    def counting_run(*args: object, **kwargs: object) -> object:
        walked.append(args)
        return real_run(*args, **kwargs)

    monkeypatch.setattr(walks, "run", counting_run)
    rows = walks.walk_cells(ctx, cells, params_file("3fbl_passive.toml"), 0.3)
    assert len(walked) == 1  # only the new cell; the first came from cells.csv
    assert [r["beta"] for r in rows] == [0.0, 1.0]
    assert rows[0]["distance_m"] == pytest.approx(first[0]["distance_m"])


def test_from_studies_reads_the_committed_grids_and_says_so(tmp_path: Path) -> None:
    assert cli_main(["reproduce", "fig8", "--from-studies", "--out", str(tmp_path)]) == 0
    status = json.loads((tmp_path / "status.json").read_text(encoding="utf-8"))
    assert status["mode"] == "committed" and status["quick"] is False
    study_notes = [n for n in status["notes"] if "not rerun" in n]
    assert len(study_notes) == 5 and all("commit" in n for n in study_notes)  # 4 grids and fdb_min's
    assert any("studies/optimize/paper_fbl/README.md" in n for n in status["notes"])  # why rows differ
    assert "committed study" in (tmp_path / "RESULT.md").read_text(encoding="utf-8")
    grids = (tmp_path / "grids.csv").read_text(encoding="utf-8").splitlines()
    assert len(grids) == 1 + 4 * 121  # the full 11 x 11 grids of the four models
    assert cli_main(["reproduce", "fig7", "--from-studies", "--out", str(tmp_path / "x")]) == 2


def test_pushes_from_studies_reads_both_sweeps(tmp_path: Path) -> None:
    assert cli_main(["reproduce", "pushes", "--from-studies", "--out", str(tmp_path)]) == 0
    status = json.loads((tmp_path / "status.json").read_text(encoding="utf-8"))
    assert status["mode"] == "committed" and [r["key"] for r in status["rows"]] == ["pushes.fbl", "pushes.fdb_min"]
    assert sum("not rerun" in n for n in status["notes"]) == 2
    pushes = (tmp_path / "pushes.csv").read_text(encoding="utf-8").splitlines()
    assert len(pushes) == 1 + 2 * 12  # the 12 forces of each sweep
