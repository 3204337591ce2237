"""CONFIG validation: every mistake is one line naming file, key, value and what is allowed; exit 2."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from optimize_helpers import write_config

from reflexwalk.optimize.cli import main
from reflexwalk.optimize.config import OptimizeConfigError, load_config

REPO = Path(__file__).resolve().parents[2]


def test_valid_config_resolves_paths_and_defaults(tmp_path: Path) -> None:
    config = load_config(write_config(tmp_path))
    assert [p.name for p in config.parameters] == ["p.a", "p.b", "p.c"]
    assert config.start == tmp_path / "start.toml"  # no pyproject.toml above tmp_path: relative to the CONFIG
    assert config.fitness.target_speed_m_s == 1.3 and config.fitness.speed_tolerance_m_s == 0.07
    assert config.budget == 4 * 3


@pytest.mark.parametrize(("extra", "top", "expected"), [
    ("", {"populaton": 4}, "unknown key 'populaton'"),
    ("", {"population": 1}, "key 'population' = 1; expected an integer in [2, 10000]"),
    ("", {"population": 4.5}, "key 'population' = 4.5; expected an integer"),
    ("", {"algorithm": "ga"}, "key 'algorithm' = 'ga'; expected one of 'pso', 'cmaes'"),
    ("", {"duration_s": 0.0}, "key 'duration_s' = 0.0; expected a number > 0"),
    ("", {"timeout_s": "long"}, "key 'timeout_s' = 'long'; expected a finite number"),
    ("", {"new_terrains_each_generation": 1}, "key 'new_terrains_each_generation' = 1; expected true or false"),
    ("[fitness]\nspeed_tolerance = 0.1\n", {}, "unknown key 'fitness.speed_tolerance'"),
    ("[pso]\nconstriction = 1.5\n", {}, "key 'pso.constriction' = 1.5; expected a number in (0, 1]"),
    ("[pso]\ntransform = 'tan'\n", {}, "key 'pso.transform' = 'tan'; expected one of 'identity', 'arctan'"),
    ("[cmaes]\nsigma0 = -1\n", {}, "key 'cmaes.sigma0' = -1"),
], ids=lambda v: str(v)[:30])
def test_mistakes_are_named(tmp_path: Path, extra: str, top: dict, expected: str) -> None:
    path = write_config(tmp_path, extra=extra, **top)
    with pytest.raises(OptimizeConfigError) as info:
        load_config(path)
    message = str(info.value)
    assert message.startswith(str(path)) and expected in message and "\n" not in message


def test_parameter_ranges_are_checked(tmp_path: Path) -> None:
    path = write_config(tmp_path)
    path.write_text(path.read_text().replace('"p.c" = [0.0, 2.0]', '"p.c" = [2.0, 1.0]'))
    with pytest.raises(OptimizeConfigError, match=r"key 'parameters.p.c' = \[2.0, 1.0\]; expected \[min, max\] "
                                                 r"with min < max"):
        load_config(path)
    path.write_text(path.read_text().replace('"p.c" = [2.0, 1.0]', '"p.c" = 1.0'))
    with pytest.raises(OptimizeConfigError, match="two finite numbers"):
        load_config(path)


def test_cli_prints_one_line_and_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = write_config(tmp_path, population=0)
    assert main([str(path), "--out", str(tmp_path / "run")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "population" in err and "Traceback" not in err
    assert not (tmp_path / "run").exists()


def test_resume_without_a_run_exits_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main([str(write_config(tmp_path)), "--out", str(tmp_path / "none"), "--resume"]) == 2
    assert "no checkpoint to resume from" in capsys.readouterr().err


def test_paper_study_has_the_25_open_parameters() -> None:
    config = load_config(REPO / "studies/optimize/paper_fbl.toml")
    assert len(config.parameters) == 25
    assert len({p.name for p in config.parameters}) == 25
    assert config.algorithm == "pso" and config.terrains == 5
    assert (config.pso.phi_personal, config.pso.inertia) == (pytest.approx(0.729 * 2.05), 0.729)
    cmaes = load_config(REPO / "studies/optimize/paper_fbl_cmaes.toml")
    assert cmaes.algorithm == "cmaes" and cmaes.parameters == config.parameters  # the default list


def test_evaluator_and_its_options_are_checked_before_the_run(tmp_path: Path,
                                                              capsys: pytest.CaptureFixture[str]) -> None:
    path = write_config(tmp_path, options="work_iteration = 5")  # typo of work_iterations
    assert main([str(path), "--out", str(tmp_path / "run")]) == 2
    err = capsys.readouterr().err
    assert "key 'evaluator.options'" in err and "work_iteration" in err and err.count("\n") == 1
    path.write_text(path.read_text().replace("reflexwalk.optimize.synthetic:evaluate", "reflexwalk.nowhere:f"))
    assert main([str(path), "--out", str(tmp_path / "run")]) == 2
    assert "key 'evaluator.function' = 'reflexwalk.nowhere:f'; cannot import it" in capsys.readouterr().err
    assert not (tmp_path / "run").exists()


def test_open_parameters_are_checked_against_the_fmu(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import reflexwalk.fmu_interface as fmu_interface
    from reflexwalk.fmu_interface import FmuInterface, Variable
    from reflexwalk.optimize.simulation_evaluator import check_open_parameters

    def real(name: str, low: float, high: float) -> Variable:
        return Variable(name, 0, "Real", "parameter", 0.5, low, high, None, "")

    fake = FmuInterface(tmp_path / "x.fmu", "guid", "m", "2.0",
                        {"p.a": real("p.a", 0.0, 1.0), "p.b": real("p.b", 0.0, 1.0), "p.C": real("p.C", 0, 2)})
    monkeypatch.setattr(fmu_interface, "read_interface", lambda path: fake)
    config = load_config(write_config(tmp_path))
    with pytest.raises(OptimizeConfigError, match=r"'parameters.p.c': not a parameter of the controller FMU "
                                                 r"\(did you mean 'p.C'\?\)"):
        check_open_parameters(tmp_path / "x.fmu", config.parameters, config.source)
    fake.variables["p.c"] = real("p.c", 0.0, 1.5)
    with pytest.raises(OptimizeConfigError, match=r"'parameters.p.c' = \[0, 2\]; the FMU declares a Real in "
                                                 r"\[0, 1.5\]"):
        check_open_parameters(tmp_path / "x.fmu", config.parameters, config.source)
    fake.variables["p.c"] = real("p.c", 0.0, 2.0)
    check_open_parameters(tmp_path / "x.fmu", config.parameters, config.source)  # all inside: no error


def test_the_digest_follows_the_start_files_values_not_the_checkouts_location(tmp_path: Path) -> None:
    """A run resumes in any clone: the digest reads the start (and scenario) file's values, not its path."""
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    here, there = load_config(write_config(tmp_path / "a")), load_config(write_config(tmp_path / "b"))
    assert here.start != there.start and here.digest() == there.digest()
    start = tmp_path / "b" / "start.toml"
    start.write_text("# a comment changes nothing\n" + start.read_text(encoding="utf-8"), encoding="utf-8")
    assert load_config(tmp_path / "b" / "config.toml").digest() == here.digest()
    start.write_text(start.read_text(encoding="utf-8").replace("a = 0.5", "a = 0.6"), encoding="utf-8")
    assert load_config(tmp_path / "b" / "config.toml").digest() != here.digest()


def test_every_committed_run_can_be_resumed_from_this_checkout() -> None:
    """The committed checkpoints were written for their CONFIG as it stands (a changed CONFIG is a new run)."""
    root = Path(__file__).resolve().parents[2]
    checkpoints = sorted((root / "studies").rglob("checkpoint.json"))
    assert checkpoints
    for checkpoint in checkpoints:
        data = json.loads(checkpoint.read_text(encoding="utf-8"))
        config = load_config(root / data["config"])
        assert data["config_digest"] == config.digest(), f"{checkpoint}: written for another {data['config']}"
