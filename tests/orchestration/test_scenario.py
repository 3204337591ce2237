"""Scenario files are refused before anything runs when a key, type or value is wrong."""

from pathlib import Path

import pytest

from reflexwalk.errors import ParamsError, ScenarioError
from reflexwalk.scenario import load_scenario

REPO = Path(__file__).resolve().parents[2]
GOOD = """
name = "t"
duration_s = 2.0
seed = 3
params = "p.toml"
[terrain]
kind = "flat"
[initial]
forward_speed_mps = 1.2
[[push]]
force_n = 40.0
start_s = 1.0
duration_s = 0.1
[record]
interval_s = 0.002
channels = ["left.*", "body.com.x"]
[overrides]
"reflex.G_SOL" = 1.25
"""


def _write(tmp_path: Path, text: str) -> Path:
    (tmp_path / "p.toml").write_text("[reflex]\nG_SOL = 1.2\nG_GAS = 1.1\n")
    path = tmp_path / "s.toml"
    path.write_text(text)
    return path


def test_good_scenario_loads(tmp_path: Path) -> None:
    sc = load_scenario(_write(tmp_path, GOOD))
    assert sc.duration_s == 2.0 and sc.n_steps == 2000 and sc.seed == 3
    assert sc.params == {"reflex.G_SOL": 1.25, "reflex.G_GAS": 1.1}  # override wins over the file
    assert sc.pushes[0].force_n == 40.0
    assert sc.initial.forward_speed_mps == 1.2
    assert sc.record.every_n_steps == 2


@pytest.mark.parametrize(
    ("old", "new", "fragment"),
    [
        ('seed = 3', 'seed = 3\ncolour = "red"', "unknown key 'colour'"),
        ('duration_s = 2.0', 'duration_s = "long"', "duration_s = 'long'; expected float"),
        ('duration_s = 2.0', 'duration_s = -1.0', "duration_s = -1.0; expected a number in (0, 3600]"),
        ('duration_s = 2.0', 'duration_s = 2.0005', "whole number of 1 ms steps"),
        ('kind = "flat"', 'kind = "lava"', "[terrain]"),
        ('kind = "flat"', 'kind = "flat"\nseed = 4', "set by the top-level key 'seed'"),
        ('forward_speed_mps = 1.2', 'forward_speed_mps = "fast"', "[initial] forward_speed_mps: expected a number"),
        ('force_n = 40.0', 'force_n = 40.0\nangle = 3.0', "[[push]] #1: unknown key 'angle'"),
        ('interval_s = 0.002', 'interval_s = 0.0015', "whole number of 1 ms steps"),
        ('params = "p.toml"', 'params = "missing.toml"', "parameter file not found"),
    ],
)
def test_bad_scenarios_are_refused_with_file_and_key(tmp_path: Path, old: str, new: str, fragment: str) -> None:
    assert old in GOOD
    path = _write(tmp_path, GOOD.replace(old, new, 1))
    with pytest.raises((ScenarioError, ParamsError)) as info:
        load_scenario(path)
    message = str(info.value)
    assert "s.toml" in message or "missing.toml" in message
    assert fragment in message


def test_shipped_scenarios_load() -> None:
    for name in ("walk_flat", "walk_slopes", "push"):
        sc = load_scenario(REPO / "scenarios" / f"{name}.toml")
        assert sc.name == name and sc.duration_s >= 20.0
    assert load_scenario(REPO / "scenarios" / "walk_slopes.toml").terrain.kind == "random"


def test_params_may_name_a_shipped_set_unless_a_file_beside_the_scenario_has_that_name(tmp_path: Path) -> None:
    from reflexwalk.resources import params_dir

    scenario = tmp_path / "s.toml"
    scenario.write_text('duration_s = 1.0\nparams = "gh2010"\n')
    assert load_scenario(scenario).params_file == (params_dir() / "gh2010.toml").resolve()
    (tmp_path / "gh2010").write_text("[reflex]\nG_SOL = 1.0\n")  # a local file wins
    assert load_scenario(scenario).params_file == (tmp_path / "gh2010").resolve()
    scenario.write_text('duration_s = 1.0\nparams = "fbl_paper/sol01"\n')  # a family member, by name
    assert load_scenario(scenario).params_file == (params_dir() / "fbl_paper" / "sol01.toml").resolve()
    (tmp_path / "fbl_paper").mkdir()
    (tmp_path / "fbl_paper" / "sol01").write_text("[reflex]\nG_SOL = 1.0\n")  # a local file wins here too
    assert load_scenario(scenario).params_file == (tmp_path / "fbl_paper" / "sol01").resolve()
    scenario.write_text('duration_s = 1.0\nparams = "sub/gh2010.toml"\n')  # a path is only a path
    with pytest.raises(ParamsError, match="sub/gh2010.toml"):
        load_scenario(scenario)


def test_a_moved_parameter_set_named_in_a_scenario_says_where_it_went(tmp_path: Path) -> None:
    scenario = tmp_path / "s.toml"
    scenario.write_text('duration_s = 1.0\nparams = "fbl_opt_seed1"\n')
    with pytest.raises(ScenarioError, match="fbl_opt_seed1.*moved to studies/optimize/quick_fbl/fbl_opt_seed1.toml"
                       ".*fbl_paper/sol01"):
        load_scenario(scenario)
    (tmp_path / "fbl_opt_seed1.toml").write_text("[reflex]\nG_SOL = 1.0\n")  # a file of that name beside it wins
    scenario.write_text('duration_s = 1.0\nparams = "fbl_opt_seed1.toml"\n')
    assert load_scenario(scenario).params_file == (tmp_path / "fbl_opt_seed1.toml").resolve()


def test_the_contact_table_sets_the_ground_law_and_is_checked(tmp_path: Path) -> None:
    import dataclasses

    from reflexwalk.mechanics import ContactParameters
    from reflexwalk.simulation import simulate

    params = REPO / "params" / "gh2010.toml"
    plain = tmp_path / "plain.toml"
    plain.write_text(f'duration_s = 0.3\nparams = "{params}"\n')
    soft = tmp_path / "soft.toml"
    soft.write_text(f'duration_s = 0.3\nparams = "{params}"\n[contact]\nnormal_relaxation_speed = 0.3\n')
    default, changed = load_scenario(plain), load_scenario(soft)
    assert default.contact == ContactParameters()  # GH2010's ground unless a study changes it
    assert changed.contact == dataclasses.replace(ContactParameters(), normal_relaxation_speed=0.3)
    assert changed.to_provenance()["contact"]["normal_relaxation_speed"] == 0.3
    # it reaches the body: the same walk on the changed ground loads the feet differently
    force = [simulate(s).trace["left.ground_force"] for s in (default, changed)]
    assert force[0][0] == force[1][0] and (force[0] != force[1]).any()
    for table, fragment in (("colour = 1", "unknown key 'colour'"), ("mu_slide = 0.95", "mu_slide"),
                            ("normal_stiffness = -1.0", "normal_stiffness")):
        soft.write_text(f'duration_s = 0.3\nparams = "{params}"\n[contact]\n{table}\n')
        with pytest.raises(ScenarioError, match=fragment) as info:
            load_scenario(soft)
        assert "[contact]" in str(info.value)


@pytest.mark.parametrize(
    ("terrain", "fragment"),
    [
        # issue 28 item 10: each was accepted and silently ignored
        ('kind = "flat"\nslope_percent = 5.0', "[terrain]: slope_percent is not used by kind = 'flat'"),
        ('slope_percent = 5.0', "[terrain]: slope_percent is not used by kind = 'flat'"),  # flat by default
        ('kind = "slope"\nmax_slope_percent = 5.0', "max_slope_percent is not used by kind = 'slope'"),
        ('kind = "random"\nslope_percent = 3.0', "slope_percent is not used by kind = 'random'"),
        ('kind = "random"\nstep_height_m = 0.1', "step_height_m is not used by kind = 'random'"),
        ('kind = "step"\nramp_length_m = [1.0, 2.0]', "ramp_length_m is not used by kind = 'step'"),
        ('kind = "step"\nflat_start_m = 1.0', "flat_start_m is not used by kind = 'step'"),
    ],
)
def test_terrain_fields_the_kind_does_not_use_are_refused(tmp_path: Path, terrain: str, fragment: str) -> None:
    path = _write(tmp_path, GOOD.replace('kind = "flat"', terrain, 1))
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert "s.toml" in str(info.value) and fragment in str(info.value)
    assert "uses only" in str(info.value)


@pytest.mark.parametrize("terrain", ['kind = "slope"\nslope_percent = 5.0',
                                     'kind = "random"\nmax_slope_percent = 4.0\nramp_length_m = [1.0, 2.0]',
                                     'kind = "step"\nstep_height_m = -0.05\nstep_x_m = 3.0'])
def test_terrain_fields_of_the_kind_are_accepted(tmp_path: Path, terrain: str) -> None:
    assert load_scenario(_write(tmp_path, GOOD.replace('kind = "flat"', terrain, 1))).terrain.kind in terrain


def test_an_unknown_terrain_key_is_called_unknown(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match=r"\[terrain\].*unknown key 'colour'"):
        load_scenario(_write(tmp_path, GOOD.replace('kind = "flat"', 'kind = "random"\ncolour = 1', 1)))


def test_no_shipped_or_study_scenario_sets_an_unused_terrain_field() -> None:
    import tomllib

    from reflexwalk.mechanics.terrain import unused_terrain_fields

    for path in sorted([*REPO.glob("scenarios/*.toml"), *REPO.glob("studies/**/*.toml")]):
        table = tomllib.loads(path.read_text(encoding="utf-8")).get("terrain")
        if isinstance(table, dict):
            assert unused_terrain_fields(table.get("kind", "flat"), table) == [], path
