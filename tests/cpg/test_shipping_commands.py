"""The commands that ship an optimization's best design (`fdb_min_result`, `speed_model`) write under runs/ (or
their --out) and never into a committed study folder or params/ unless given --update-committed (issue 29)."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path
from typing import Any

import pytest

from reflexwalk.cpg.fdb_min import fdb_min_result
from reflexwalk.cpg.speed import speed_model

REPO = Path(__file__).resolve().parents[2]


def _study_copy(tmp_path: Path, study: str, config: str) -> tuple[Path, Path]:
    """A copy of a committed study's CONFIG (its paths made absolute) and a run folder holding its history."""
    text = (REPO / "studies" / study / config).read_text(encoding="utf-8")
    text = text.replace('start = "studies/', f'start = "{REPO}/studies/')
    text = text.replace('scenario = "scenarios/', f'scenario = "{REPO}/scenarios/')
    (tmp_path / "cfg").mkdir()
    (tmp_path / "run").mkdir()
    copy = tmp_path / "cfg" / config
    copy.write_text(text, encoding="utf-8")
    for name in ("history.jsonl", "checkpoint.json"):
        shutil.copyfile(REPO / "studies" / study / name, tmp_path / "run" / name)
    return copy, tmp_path / "run"


def _fake_check(config: Any, values: dict[str, Any], record: dict[str, Any]) -> dict[str, Any]:
    measures = {**{f"{k}_{j}": 1.0 for k in ("lr_r", "fbl_r") for j in ("hip", "knee", "ankle")},
                "feedback_all": 0.8, "feedback_muscle": 0.7, "reference_speed_m_s": 1.4}
    return {"objective_stage": record["stage"], "objective_value": record["value"], "objective_measures": measures,
            "fell": False, "steady_speed_m_s": 1.3, "cot_j_per_kg_m": 3.0}


def _no_walk(*_: Any, **__: Any) -> dict[str, Any]:
    raise AssertionError("the check walk started: the refusal must come before any work")


def _dirty(paths: list[str]) -> str:
    done = subprocess.run(["git", "-C", str(REPO), "status", "--porcelain", "--", *paths], capture_output=True,
                          text=True, check=True)
    return done.stdout


def test_fdb_min_result_writes_the_history_next_to_its_out_not_next_to_the_config(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    config, run = _study_copy(tmp_path, "cpg_fdb_min_opt", "fdb_min.toml")
    best = fdb_min_result.best_design(config, run)
    monkeypatch.setattr(fdb_min_result, "check_walk", lambda c, v: _fake_check(c, v, best.record))
    out = tmp_path / "out" / "best.toml"
    assert fdb_min_result.main([str(config), str(run), "--out", str(out)]) == 0
    assert out.is_file()
    assert (out.parent / "history.jsonl").read_bytes() == (run / "history.jsonl").read_bytes()
    assert (out.parent / "checkpoint.json").is_file()
    assert sorted(p.name for p in config.parent.iterdir()) == ["fdb_min.toml"]  # nothing beside the CONFIG


def test_fdb_min_result_defaults_to_runs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    config, run = _study_copy(tmp_path, "cpg_fdb_min_opt", "fdb_min.toml")
    best = fdb_min_result.best_design(config, run)
    monkeypatch.setattr(fdb_min_result, "check_walk", lambda c, v: _fake_check(c, v, best.record))
    monkeypatch.chdir(tmp_path)
    assert fdb_min_result.main([str(config), str(run)]) == 0
    written = sorted(p.relative_to(tmp_path).as_posix() for p in (tmp_path / "runs").rglob("*") if p.is_file())
    assert written == [f"runs/fdb_min_result/{n}" for n in ("best.toml", "checkpoint.json", "history.jsonl")]
    assert sorted(p.name for p in config.parent.iterdir()) == ["fdb_min.toml"]


def test_fdb_min_result_on_the_committed_config_refuses_its_study_folder(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    _, run = _study_copy(tmp_path, "cpg_fdb_min_opt", "fdb_min.toml")
    monkeypatch.setattr(fdb_min_result, "check_walk", _no_walk)
    committed = REPO / "studies" / "cpg_fdb_min_opt"
    before = _dirty(["studies/cpg_fdb_min_opt"])
    for out in (committed / "best.toml", committed / "elsewhere.toml"):  # the file itself; the history beside it
        assert fdb_min_result.main([str(committed / "fdb_min.toml"), str(run), "--out", str(out)]) == 2
        message = capsys.readouterr().err
        assert message.count("\n") == 1 and "--update-committed" in message and "studies/cpg_fdb_min_opt/" in message
    assert _dirty(["studies/cpg_fdb_min_opt"]) == before
    assert not (committed / "elsewhere.toml").exists()


def test_speed_model_writes_under_out_and_defaults_to_runs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    config, run = _study_copy(tmp_path, "cpg_speed_coopt", "modulability.toml")
    monkeypatch.chdir(tmp_path)
    assert speed_model.main([str(config), str(run)]) == 0
    written = sorted(p.relative_to(tmp_path).as_posix() for p in (tmp_path / "runs").rglob("*") if p.is_file())
    assert written == [f"runs/speed_model/{n}" for n in ("3fbl_speed.toml", "checkpoint.json", "history.jsonl",
                                                          "path.csv")]
    out = tmp_path / "mine" / "3fbl_mine.toml"
    assert speed_model.main([str(config), str(run), "--out", str(out)]) == 0
    assert sorted(p.name for p in out.parent.iterdir()) == ["3fbl_mine.toml", "checkpoint.json", "history.jsonl",
                                                            "path.csv"]
    assert sorted(p.name for p in config.parent.iterdir()) == ["modulability.toml"]


def test_speed_model_refuses_committed_files_without_update_committed(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    _, run = _study_copy(tmp_path, "cpg_speed_coopt", "modulability.toml")
    monkeypatch.setattr(speed_model, "best_design", _no_walk)
    committed = REPO / "studies" / "cpg_speed_coopt" / "modulability.toml"
    paths = ["params/3fbl_speed.toml", "studies/cpg_speed_coopt"]
    before = _dirty(paths)
    for extra in (["--out", str(REPO / "params" / "3fbl_speed.toml")],
                  ["--out", str(tmp_path / "x.toml"), "--path", str(REPO / "studies/cpg_speed_coopt/path.csv")],
                  ["--out", str(tmp_path / "x.toml"),
                   "--history", str(REPO / "studies/cpg_speed_coopt/history.jsonl")]):
        assert speed_model.main([str(committed), str(run), *extra]) == 2
        message = capsys.readouterr().err
        assert message.count("\n") == 1 and "--update-committed" in message
    assert _dirty(paths) == before


def test_with_update_committed_the_history_goes_to_the_configs_folder(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The maintainers' form: the study's record (history, checkpoint, path) beside its CONFIG, as before."""
    config, run = _study_copy(tmp_path, "cpg_fdb_min_opt", "fdb_min.toml")
    best = fdb_min_result.best_design(config, run)
    monkeypatch.setattr(fdb_min_result, "check_walk", lambda c, v: _fake_check(c, v, best.record))
    assert fdb_min_result.main([str(config), str(run), "--update-committed"]) == 0
    assert sorted(p.name for p in config.parent.iterdir()) == ["best.toml", "checkpoint.json", "fdb_min.toml",
                                                               "history.jsonl"]
    assert "history: history.jsonl next to the CONFIG" in (config.parent / "best.toml").read_text()
    (tmp_path / "speed").mkdir()
    config, run = _study_copy(tmp_path / "speed", "cpg_speed_coopt", "modulability.toml")
    out = tmp_path / "speed" / "3fbl_speed.toml"
    assert speed_model.main([str(config), str(run), "--out", str(out), "--update-committed"]) == 0
    assert sorted(p.name for p in config.parent.iterdir()) == ["checkpoint.json", "history.jsonl",
                                                               "modulability.toml", "path.csv"]
    assert out.is_file()
