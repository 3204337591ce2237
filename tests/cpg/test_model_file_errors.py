"""A bad value in a model's parameter file read on behalf of a cpg study is one line, exit 2, naming that file
(issue 28 item 11): never the study CONFIG or the scenario, never a traceback, and before any walk."""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

import pytest

from reflexwalk.cli import main as reflexwalk_main
from reflexwalk.cpg import studies
from reflexwalk.cpg.fdb_min import fdb_min_result, fdb_min_search
from reflexwalk.cpg.speed import speed_model

REPO = Path(__file__).resolve().parents[2]

#: One bad value each: a gain out of its range, an unknown key, a broken [speed_map] table, a file that is not TOML.
DEFECTS = {
    "gain out of range": ("\nG_GAS = 1.1\n", "\nG_GAS = 11.0\n", "reflex.G_GAS = 11.0"),
    "unknown key": ("\n[reflex]\n", "\n[reflex]\nG_NOPE = 1.0\n", "'reflex.G_NOPE' is not a parameter"),
    "broken speed map": (None, "\n[speed_map]\nspeed_m_s = [1.0]\nomega_hz = [0.5]\nmu = [1.0]\n", "[speed_map]"),
    "not TOML": (None, "\nG_GAS = = 1\n", "not valid TOML"),
}
#: A fixed (not optimized) value of an optimization's start file: a CPG type outside 0..2.
BAD_TYPE = ("\ntype = 1\n", "\ntype = 7\n", "= 7")


def bad_copy(source: Path, target: Path, defect: tuple[str | None, str, str]) -> Path:
    old, new, _ = defect
    text = source.read_text(encoding="utf-8")
    if old is None:
        text = text.split("\n[speed_map]\n")[0] + new  # appended (a file's own map is replaced)
    else:
        assert old in text
        text = text.replace(old, new, 1)
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(text, encoding="utf-8")
    return target


def one_line_naming(err: str, path: Path, expected: str) -> None:
    assert err.count("\n") == 1, err
    assert f"{path}:" in err or f"{path} (" in err, err  # the file that holds the bad value ...
    assert expected in err, err
    assert "Traceback" not in err


def _no_walk(*_: Any, **__: Any) -> Any:
    raise AssertionError("a walk started: the model file must be checked before")


@pytest.fixture(params=list(DEFECTS))
def defect(request: pytest.FixtureRequest) -> tuple[str | None, str, str]:
    return DEFECTS[request.param]


def test_grid_names_the_models_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                    capsys: pytest.CaptureFixture[str], defect: Any) -> None:
    shipped = tmp_path / "params"
    copy = bad_copy(REPO / "params" / "3fbl_hipB.toml", shipped / "3fbl_hipB.toml", defect)
    monkeypatch.setattr(studies, "params_dir", lambda: shipped)
    monkeypatch.setattr(studies, "run_cells", _no_walk)
    assert reflexwalk_main(["cpg", "grid", "hipB", "--out", str(tmp_path / "grid")]) == 2
    one_line_naming(capsys.readouterr().err, copy, defect[2])
    assert not (tmp_path / "grid").exists()


@pytest.mark.parametrize("study", ["alpha", "replacement"])
def test_sweeps_name_their_params_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                       capsys: pytest.CaptureFixture[str], defect: Any, study: str) -> None:
    copy = bad_copy(REPO / "params" / "3fbl_passive.toml", tmp_path / "mine.toml", defect)
    monkeypatch.setattr(studies, "run_cells", _no_walk)
    assert reflexwalk_main(["cpg", study, "--params", str(copy), "--out", str(tmp_path / "out")]) == 2
    one_line_naming(capsys.readouterr().err, copy, defect[2])
    assert not (tmp_path / "out").exists()


def test_speedmap_names_its_params_file(tmp_path: Path, capsys: pytest.CaptureFixture[str], defect: Any) -> None:
    copy = bad_copy(REPO / "params" / "3fbl_hipB_SOLcst.toml", tmp_path / "mine.toml", defect)
    out = tmp_path / "out.toml"
    assert reflexwalk_main(["cpg", "speedmap", "hipB_SOLcst", "--params", str(copy), "--out", str(out)]) == 2
    one_line_naming(capsys.readouterr().err, copy, defect[2])
    assert not out.exists()


def test_speedmap_keeps_a_table_after_the_speed_map(tmp_path: Path) -> None:
    """A [speed_map] that is not the file's last table: the tables after it stay (they were dropped silently)."""
    from reflexwalk.params import load_params, load_speed_map

    text = (REPO / "params" / "3fbl_hipB_SOLcst.toml").read_text(encoding="utf-8")
    head, tail = text.split("\n[reflex]\n")
    copy = tmp_path / "mine.toml"
    copy.write_text(head + "\n[speed_map]\nspeed_m_s = [1.0, 1.1]\nomega_hz = [0.5, 0.6]\nmu = [1.0, 1.1]\n"
                    "\n[reflex]\n" + tail, encoding="utf-8")
    out = tmp_path / "out.toml"
    assert reflexwalk_main(["cpg", "speedmap", "hipB_SOLcst", "--params", str(copy), "--out", str(out)]) == 0
    assert load_params(out) == load_params(copy)
    assert load_speed_map(out) is not None and load_speed_map(out).speed_m_s != (1.0, 1.1)


def test_fdbmin_names_its_base_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                    capsys: pytest.CaptureFixture[str], defect: Any) -> None:
    copy = bad_copy(REPO / "params" / "3fbl_passive.toml", tmp_path / "base.toml", defect)
    monkeypatch.setattr(studies, "run_cells", _no_walk)
    monkeypatch.setattr(fdb_min_search, "reference_criterion", _no_walk)
    trials = tmp_path / "trials"
    for gait in ("--keep-gait", "--no-keep-gait"):
        assert reflexwalk_main(["cpg", "fdbmin", "--base", str(copy), "--trials", str(trials), gait]) == 2
        one_line_naming(capsys.readouterr().err, copy, defect[2])
    assert not trials.exists()  # not even its provenance.json


def test_transition_names_the_scenarios_model_file(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                   defect: Any) -> None:
    copy = bad_copy(REPO / "params" / "3fbl_hipA.toml", tmp_path / "model.toml", defect)
    scenario = tmp_path / "transition.toml"
    scenario.write_text((REPO / "scenarios" / "speed_transition.toml").read_text(encoding="utf-8")
                        .replace('params = "../params/3fbl_hipA.toml"', f'params = "{copy}"'), encoding="utf-8")
    assert reflexwalk_main(["cpg", "transition", "--scenario", str(scenario), "--duration", "1",
                            "--out", str(tmp_path / "out")]) == 2
    one_line_naming(capsys.readouterr().err, copy, defect[2])
    assert not (tmp_path / "out").exists()


def test_passive_names_its_params_file(tmp_path: Path, capsys: pytest.CaptureFixture[str], defect: Any) -> None:
    copy = bad_copy(REPO / "params" / "3fbl_passive.toml", tmp_path / "mine.toml", defect)
    assert reflexwalk_main(["cpg", "passive", "--params", str(copy), "--duration", "1"]) == 2
    one_line_naming(capsys.readouterr().err, copy, defect[2])


def _config_copy(tmp_path: Path, study: str, config: str, **files: Path) -> tuple[Path, Path]:
    """A copy of a committed study's CONFIG, its paths absolute (`files`: start or reference_params replaced), and a
    run folder holding the committed history."""
    text = (REPO / "studies" / study / config).read_text(encoding="utf-8")
    text = text.replace('start = "studies/', f'start = "{REPO}/studies/')
    text = text.replace('scenario = "scenarios/', f'scenario = "{REPO}/scenarios/')
    if "start" in files:
        text = text.replace(f'start = "{REPO}/studies/{study}/start.toml"', f'start = "{files["start"]}"')
    if "reference" in files:
        text = text.replace('reference_params = "params/3fbl_passive.toml"',
                            f'reference_params = "{files["reference"]}"')
    copy = tmp_path / "cfg" / config
    copy.parent.mkdir()
    copy.write_text(text, encoding="utf-8")
    (tmp_path / "run").mkdir()
    for name in ("history.jsonl", "checkpoint.json"):
        shutil.copyfile(REPO / "studies" / study / name, tmp_path / "run" / name)
    return copy, tmp_path / "run"


@pytest.mark.parametrize("defect_name", ["gain out of range", "unknown key", "broken speed map", "not TOML"])
def test_fdb_min_result_names_its_reference_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                 capsys: pytest.CaptureFixture[str], defect_name: str) -> None:
    reference = bad_copy(REPO / "params" / "3fbl_passive.toml", tmp_path / "fbl.toml", DEFECTS[defect_name])
    config, run = _config_copy(tmp_path, "cpg_fdb_min_opt", "fdb_min.toml", reference=reference)
    monkeypatch.setattr(fdb_min_result, "check_walk", _no_walk)
    assert fdb_min_result.main([str(config), str(run), "--out", str(tmp_path / "out" / "best.toml")]) == 2
    one_line_naming(capsys.readouterr().err, reference, DEFECTS[defect_name][2])
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("defect", [BAD_TYPE, DEFECTS["unknown key"], DEFECTS["broken speed map"]],
                         ids=["type out of range", "unknown key", "broken speed map"])
@pytest.mark.parametrize("command", ["fdb_min_result", "speed_model"])
def test_shipping_commands_name_the_start_file(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                               capsys: pytest.CaptureFixture[str], defect: Any,
                                               command: str) -> None:
    study, name = (("cpg_fdb_min_opt", "fdb_min.toml") if command == "fdb_min_result" else
                   ("cpg_speed_coopt", "modulability.toml"))
    start = bad_copy(REPO / "studies" / study / "start.toml", tmp_path / "start.toml", defect)
    config, run = _config_copy(tmp_path, study, name, start=start)
    monkeypatch.setattr(fdb_min_result, "check_walk", _no_walk)
    main = fdb_min_result.main if command == "fdb_min_result" else speed_model.main
    assert main([str(config), str(run), "--out", str(tmp_path / "out" / "best.toml")]) == 2
    one_line_naming(capsys.readouterr().err, start, defect[2])
    assert not (tmp_path / "out").exists()
