"""The other commands that write a folder replace it whole too: robustness, the cpg studies, the golden update."""

from __future__ import annotations

import argparse
from pathlib import Path

import pytest
from test_run_folder import snapshot, strays

import reflexwalk.golden as golden
import reflexwalk.robustness as robustness
from reflexwalk.cpg import studies
from reflexwalk.errors import UserError
from reflexwalk.runs.trace_io import Trace


def _grid_args(out: Path) -> argparse.Namespace:
    return argparse.Namespace(cpg_command="grid", model="hipA", out=str(out), n=2, duration=1.0, scheduler=None,
                              workers=1, replot=False)


def _old_study(tmp_path: Path) -> Path:
    out = tmp_path / "grid"
    out.mkdir()
    for name in studies.STUDY_FILES["grid"]:
        (out / name).write_text(f"old {name}")
    return out


def test_a_failing_cpg_study_leaves_its_folder(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    out = _old_study(tmp_path)
    before = snapshot(out)
    monkeypatch.setattr(studies, "run_cells", lambda *a, **k: [{"omega": 1.0, "mu": 1.0, "fell": False}])

    def broken_plot(*args: object) -> None:
        raise RuntimeError("plotting failed")

    monkeypatch.setattr(studies, "grid_heat_maps", broken_plot)
    with pytest.raises(RuntimeError):
        studies.run_study(_grid_args(out))
    assert snapshot(out) == before and strays(tmp_path) == []  # before: provenance.json and grid.csv were new


def test_a_cpg_study_replaces_its_folder_whole(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    out = _old_study(tmp_path)
    monkeypatch.setattr(studies, "run_cells", lambda *a, **k: [{"omega": 1.0, "mu": 1.0, "fell": False}])
    monkeypatch.setattr(studies, "grid_heat_maps", lambda rows, png, title: png.write_bytes(b"new png"))
    monkeypatch.setattr(studies, "_print_range", lambda rows: None)
    assert studies.run_study(_grid_args(out)) == 0
    files = snapshot(out)
    assert sorted(files) == sorted(studies.STUDY_FILES["grid"])
    assert not any(v.startswith(b"old") for v in files.values())


def test_study_folders_holding_other_files_are_refused_before_the_study(tmp_path: Path,
                                                                         monkeypatch: pytest.MonkeyPatch) -> None:
    out = _old_study(tmp_path)
    (out / "thesis.tex").write_text("mine")

    def never(*args: object, **kwargs: object) -> None:
        raise AssertionError("the study must not start")

    monkeypatch.setattr(studies, "run_cells", never)
    monkeypatch.setattr(robustness, "run_study", never)
    with pytest.raises(UserError, match="thesis.tex"):
        studies.run_study(_grid_args(out))
    args = argparse.Namespace(out=str(out), scenario=golden.REPO / "scenarios" / "walk_flat.toml", workers=1,
                              duration=1.0)
    with pytest.raises(UserError, match="'grid.csv', which this command does not write"):
        robustness.run(args)  # a cpg study's folder is not a robustness folder either
    args.out, args.duration = str(tmp_path / "new"), 1e-320
    with pytest.raises(UserError, match="--duration 1e-320"):
        robustness.run(args)


def test_the_golden_update_writes_all_goldens_or_none(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    goldens = tmp_path / "golden"
    goldens.mkdir()
    for case in golden.CASES:
        (goldens / case.path.name).write_text("old golden")
    (goldens / "push_short.toml").write_text("kept")
    monkeypatch.setattr(golden, "GOLDEN_DIR", goldens)
    before = snapshot(goldens)
    calls = []

    def fresh(case: golden.GoldenCase) -> Trace:
        calls.append(case.name)
        if len(calls) == len(golden.CASES):
            raise KeyboardInterrupt  # Ctrl-C during the last simulation
        return Trace(time=[0.0, 0.002], names=["a"], values=[[1.0], [2.0]])

    monkeypatch.setattr(golden, "fresh_trace", fresh)
    with pytest.raises(KeyboardInterrupt):
        golden.main(["--update"])
    assert snapshot(goldens) == before  # before: the first goldens were already overwritten
    calls.clear()
    monkeypatch.setattr(golden, "fresh_trace", lambda case: Trace(time=[0.0, 0.002], names=["a"],
                                                                  values=[[1.0], [2.0]]))
    assert golden.main(["--update"]) == 0
    files = snapshot(goldens)
    assert files["push_short.toml"] == b"kept" and all(files[c.path.name].startswith(b'"time"') for c in golden.CASES)
    assert strays(tmp_path) == []
