"""reflexwalk.resources in a source checkout: shipped names, path-first resolution, the FMU's place."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from reflexwalk import resources
from reflexwalk.cli import main
from reflexwalk.errors import UserError
from reflexwalk.scenario import load_scenario

REPO = Path(__file__).resolve().parents[2]


def test_checkout_layout() -> None:
    assert resources.checkout_root() == REPO and resources.data_dir() is None
    assert resources.scenarios_dir() == REPO / "scenarios" and resources.params_dir() == REPO / "params"
    assert resources.controller_dir() == REPO / "controller_c"
    assert resources.fmu_build_dir() == REPO / "build" and resources.shipped_fmu() is None


def test_every_shipped_scenario_finds_its_params() -> None:
    for path in sorted(resources.scenarios_dir().glob("*.toml")):
        scenario = load_scenario(path)
        assert scenario.params_file.is_relative_to(resources.params_dir()), (path, scenario.params_file)


def test_name_then_path(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    assert resources.resolve_scenario("walk_slopes") == REPO / "scenarios" / "walk_slopes.toml"
    assert resources.resolve_scenario("walk_slopes.toml") == REPO / "scenarios" / "walk_slopes.toml"
    assert resources.resolve_params("gh2010") == REPO / "params" / "gh2010.toml"
    assert resources.resolve_params("fbl_paper/sol01") == REPO / "params" / "fbl_paper" / "sol01.toml"
    # a file of that name in the current folder wins over the shipped one
    (tmp_path / "walk_slopes.toml").write_text("")
    assert resources.resolve_scenario("walk_slopes.toml") == Path("walk_slopes.toml")
    # a path that does not exist is not looked up by its last component
    with pytest.raises(UserError, match="elsewhere/gh2010: parameter file not found"):
        resources.resolve_params("elsewhere/gh2010")


def test_unknown_name_lists_the_shipped_ones(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", "no_such_scenario", "--out", "unused"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "no_such_scenario: scenario file not found" in err and "walk_flat, walk_slopes" in err


def test_init_copies_the_examples_and_they_run_from_there(tmp_path: Path) -> None:
    assert main(["init", str(tmp_path / "mine")]) == 0
    for folder in ("scenarios", "params"):
        files = [*(REPO / folder).glob("*"), *(REPO / folder).glob("*/*.toml")]  # with families (fbl_paper/)
        for src in (f for f in files if f.is_file()):
            assert (tmp_path / "mine" / folder / src.relative_to(REPO / folder)).read_bytes() == src.read_bytes()
    # the copied scenario finds the copied parameter file, not the checkout's
    copied = load_scenario(tmp_path / "mine" / "scenarios" / "walk_slopes.toml")
    assert copied.params_file == (tmp_path / "mine" / "params" / "gh2010.toml").resolve()
    # a second init into the same folder refuses and leaves the files alone
    assert main(["init", str(tmp_path / "mine")]) == 2


def test_build_hash_names_do_not_depend_on_the_layout(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """An installed wheel hashes the same names (controller_c/..., fmu_build/...) as the checkout."""
    from reflexwalk.fmu_build import build

    names = [name for name, _ in build._input_files()]
    assert "controller_c/CMakeLists.txt" in names and "fmu_build/build.py" in names
    copy = tmp_path / "data" / "controller_c"
    shutil.copytree(REPO / "controller_c", copy)
    monkeypatch.setattr(build, "CONTROLLER_DIR", copy)
    assert [name for name, _ in build._input_files()] == names



def test_a_shipped_family_member_resolves_by_name() -> None:
    """`--params fbl_paper/sol01` names params/fbl_paper/sol01.toml (issue 27's family); paths out of params/ do not."""
    from reflexwalk.resources import params_dir, shipped_file

    family = sorted((params_dir() / "fbl_paper").glob("sol*.toml"))
    assert family, "params/fbl_paper/ ships at least one solution"
    assert shipped_file(params_dir(), f"fbl_paper/{family[0].stem}") == family[0]
    assert shipped_file(params_dir(), f"fbl_paper/{family[0].name}") == family[0]
    assert shipped_file(params_dir(), "../params/gh2010") is None
    assert shipped_file(params_dir(), "fbl_paper/sol99") is None


@pytest.mark.parametrize("given", ["fbl_opt_seed1", "fbl_opt_seed1.toml", "params/fbl_opt_seed1.toml"])
def test_a_moved_parameter_set_says_where_it_went(given: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    """The small-budget sets left params/ (issue 27): their old names get one line with the new place and the
    optimized family to use instead, and every table entry names a file that is there."""
    monkeypatch.chdir(tmp_path)
    with pytest.raises(UserError) as info:
        resources.resolve_params(given)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"{given}: moved to studies/optimize/quick_fbl/fbl_opt_seed1.toml (the small-budget")
    assert "fbl_paper/sol01" in message and "params/fbl_paper/README.md" in message
    assert main(["run", "walk_slopes", "--params", given, "--out", "unused"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "moved to studies/optimize/quick_fbl/fbl_opt_seed1.toml" in err
    assert not (tmp_path / "unused").exists()
    for name, (where, _) in resources.MOVED_PARAMS.items():
        assert (REPO / where).is_file() and not (REPO / "params" / f"{name}.toml").exists(), name
    assert (REPO / "params" / f"{resources.OPTIMIZED_FBL}.toml").is_file()
    assert (REPO / resources.OPTIMIZED_FBL_README).is_file()


def test_a_moved_name_elsewhere_or_on_disk_is_an_ordinary_path(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    with pytest.raises(UserError, match="elsewhere/fbl_opt_seed1: parameter file not found"):
        resources.resolve_params("elsewhere/fbl_opt_seed1")
    (tmp_path / "fbl_opt_seed1.toml").write_text("")  # a file of that name is that file
    assert resources.resolve_params("fbl_opt_seed1.toml") == Path("fbl_opt_seed1.toml")
    moved = REPO / "studies" / "optimize" / "quick_fbl" / "fbl_opt_seed1.toml"
    assert resources.resolve_params(moved) == moved  # and by its new path it runs as before
