"""The speed command: a model's measured speed map (reflexwalk.params.SpeedMap; made by
reflexwalk.cpg.speed.speed_map) and `[[supraspinal]] speed_m_s`."""

from __future__ import annotations

import csv
import subprocess
import sys
from pathlib import Path

import pytest

from reflexwalk.cli import main as cli_main
from reflexwalk.cpg.speed.speed_map import GridCell, from_grid, walking_cells, widest_monotone_path, with_speed_map
from reflexwalk.errors import ParamsError, ScenarioError
from reflexwalk.params import SpeedMap, load_params, load_speed_map
from reflexwalk.scenario import load_scenario

MAP_TOML = """
[speed_map]
source = "test"
speed_m_s = [0.6, 1.0, 1.6]
omega_hz = [0.3, 0.9, 1.5]
mu = [1.0, 1.5, 2.5]
"""


def _grid(path: Path, speeds: dict[tuple[float, float], float | None]) -> Path:
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=["omega", "mu", "fell", "steady_speed_m_s"])
        w.writeheader()
        for (omega, mu), v in speeds.items():
            w.writerow({"omega": omega, "mu": mu, "fell": v is None, "steady_speed_m_s": "" if v is None else v})
    return path


def test_command_interpolates_and_refuses_outside():
    m = SpeedMap((0.6, 1.0, 1.6), (0.3, 0.9, 1.5), (1.0, 1.5, 2.5))
    assert m.command(0.8) == pytest.approx((0.6, 1.25))
    assert m.command(1.6) == pytest.approx((1.5, 2.5))
    with pytest.raises(ValueError, match=r"outside the model's speed map \[0.600, 1.600\]"):
        m.command(1.7)
    with pytest.raises(ValueError, match="strictly rising"):
        SpeedMap((1.0, 0.9), (0.3, 0.4), (1.0, 1.0))


def test_the_widest_rising_path_through_neighbours():
    # 3 x 3 grid; (1, 1) falls. The widest path runs 0.7 -> 0.9 -> 1.2 -> 1.5 around the hole; the isolated
    # 2.0 at (0, 2)... is a neighbour of (1, 2)? No: it sits at (0, 2) next to (0, 1) = 0.9 and (1, 2) = 1.5,
    # so the path can end there: 0.7 -> 0.9 -> 2.0 spans 1.3 m/s.
    cells = [GridCell(0.0, 0.0, 0.7), GridCell(0.0, 1.0, 0.9), GridCell(0.0, 2.0, 2.0),
             GridCell(1.0, 0.0, 1.0), GridCell(1.0, 2.0, 1.5),
             GridCell(2.0, 0.0, 1.2), GridCell(2.0, 1.0, 1.3), GridCell(2.0, 2.0, 1.4)]
    path = widest_monotone_path(cells)
    assert [c.speed for c in path][0] == 0.7 and path[-1].speed == 2.0
    speeds = [c.speed for c in path]
    assert all(b - a >= 0.02 for a, b in zip(speeds, speeds[1:], strict=False))
    for a, b in zip(path, path[1:], strict=False):  # consecutive points touch on the grid
        assert abs(a.omega - b.omega) <= 1.0 and abs(a.mu - b.mu) <= 1.0


def test_cells_closer_than_the_minimum_step_are_not_ordered():
    cells = [GridCell(0.0, 0.0, 1.00), GridCell(1.0, 0.0, 1.01), GridCell(2.0, 0.0, 1.30)]
    assert [c.speed for c in widest_monotone_path(cells)] == [1.00, 1.30] or \
        [c.speed for c in widest_monotone_path(cells)] == [1.01, 1.30]


def test_map_from_a_grid_csv_skips_falls(tmp_path: Path):
    grid = _grid(tmp_path / "grid.csv", {(0.2, 1.0): 0.6, (0.5, 1.0): 0.9, (0.8, 1.0): None, (0.2, 2.0): 1.2})
    assert len(walking_cells(list(csv.DictReader(open(grid))))) == 3
    m = from_grid(grid)
    assert m.speed_m_s == (0.6, 1.2) or m.speed_m_s[0] == 0.6
    assert m.range_m_s[1] == 1.2


def test_params_file_keeps_the_map_out_of_the_fmu_parameters(tmp_path: Path):
    p = tmp_path / "p.toml"
    p.write_text("[reflex]\nG_SOL = 1.2\n" + MAP_TOML)
    assert load_params(p) == {"reflex.G_SOL": 1.2}
    assert load_speed_map(p).range_m_s == (0.6, 1.6)
    q = tmp_path / "q.toml"
    q.write_text("[reflex]\nG_SOL = 1.2\n[speed_map]\nspeed_m_s = [0.6]\nomega_hz = [0.3]\nmu = [1.0]\n")
    with pytest.raises(ParamsError, match=r"q.toml: \[speed_map\]"):
        load_speed_map(q)


def test_with_speed_map_replaces_the_table(tmp_path: Path):
    text = "# header\n[reflex]\nG_SOL = 1.2\n"
    once = with_speed_map(text, SpeedMap((0.5, 1.0), (0.2, 0.9), (1.0, 2.0), "a"))
    twice = with_speed_map(once, SpeedMap((0.7, 1.1), (0.2, 0.9), (1.0, 2.0), "b"))
    assert twice.count("[speed_map]") == 1 and 'source = "b"' in twice and twice.startswith("# header\n")
    p = tmp_path / "p.toml"
    p.write_text(twice)
    assert load_speed_map(p).speed_m_s == (0.7, 1.1)


def _scenario(tmp_path: Path, params_text: str, point: str) -> Path:
    (tmp_path / "p.toml").write_text("[reflex]\nG_SOL = 1.2\n" + params_text)
    s = tmp_path / "s.toml"
    s.write_text(f'duration_s = 1.0\nparams = "p.toml"\n[[supraspinal]]\ntime_s = 0.5\n{point}\n')
    return s


def test_a_speed_command_becomes_omega_and_mu(tmp_path: Path):
    scenario = load_scenario(_scenario(tmp_path, MAP_TOML, "speed_m_s = 1.3"))
    (point,) = scenario.resolved_supraspinal()
    assert (point.frequency, point.amplitude) == pytest.approx((1.2, 2.0))
    assert scenario.supraspinal[0].speed_m_s == 1.3  # the provenance keeps the command as written


@pytest.mark.parametrize(("params_text", "point", "fragment"), [
    ("", "speed_m_s = 1.0", "needs a speed map, and"),
    (MAP_TOML, "speed_m_s = 1.8", "1.8 lies outside the model's speed map [0.600, 1.600] m/s"),
    (MAP_TOML, "speed_m_s = 1.0\nfrequency = 0.9", "either speed_m_s alone or frequency and amplitude"),
    (MAP_TOML, "frequency = 0.9", "expected frequency and amplitude, or speed_m_s"),
])
def test_speed_command_mistakes_are_one_line(tmp_path: Path, params_text: str, point: str, fragment: str,
                                             capsys: pytest.CaptureFixture[str]):
    with pytest.raises(ScenarioError) as info:
        load_scenario(_scenario(tmp_path, params_text, point))
    assert fragment in str(info.value) and "\n" not in str(info.value)
    code = cli_main(["run", str(tmp_path / "s.toml"), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1 and fragment in err
    assert not (tmp_path / "o").exists()


def test_speedmap_command_writes_the_table(tmp_path: Path, capsys: pytest.CaptureFixture[str]):
    grid = _grid(tmp_path / "grid.csv", {(0.2, 1.0): 0.6, (0.5, 1.0): 0.9, (0.8, 1.0): 1.3})
    params = tmp_path / "p.toml"
    params.write_text("# a model\n[reflex]\nG_SOL = 1.2\n")
    proc = subprocess.run([sys.executable, "-m", "reflexwalk.cli", "cpg", "speedmap", "x", "--grid", str(grid),
                           "--params", str(params), "--out", str(params)], capture_output=True, text=True,
                          timeout=120, cwd=tmp_path)  # in place: --out (the default is runs/cpg_speedmap/)
    assert proc.returncode == 0, proc.stderr
    assert load_speed_map(params).speed_m_s == (0.6, 0.9, 1.3)
    assert load_params(params) == {"reflex.G_SOL": 1.2}
    assert cli_main(["cpg", "speedmap", "x", "--grid", str(tmp_path / "none.csv"), "--params", str(params)]) == 2
    assert "none.csv: grid study not found" in capsys.readouterr().err


def test_the_sweep_summary_knows_which_speed_each_hold_asked():
    from reflexwalk.cpg.speed.transition import held_speed_command
    from reflexwalk.scenario import SupraspinalPoint as P

    points = (P(10.0, speed_m_s=0.8), P(18.0, speed_m_s=0.8), P(19.0, speed_m_s=1.2), P(27.0, speed_m_s=1.2),
              P(28.0, 0.9, 1.0))
    assert held_speed_command(points, 0.0, 10.0) == 0.8  # held before the first point
    assert held_speed_command(points, 10.0, 18.0) == 0.8
    assert held_speed_command(points, 18.0, 19.0) is None  # a ramp
    assert held_speed_command(points, 19.0, 27.0) == 1.2
    assert held_speed_command(points, 28.0, 40.0) is None  # omega and mu, no speed asked


@pytest.mark.parametrize("sweep, model", [("speed_sweep", "speed"), ("speed_sweep_direct", "speed_direct")])
def test_the_shipped_sweep_resolves_through_the_shipped_speed_map(sweep: str, model: str):
    """Each shipped sweep asks speeds only inside its model's measured map, from its slowest to its fastest."""
    root = Path(__file__).resolve().parents[2]
    scenario = load_scenario(root / "scenarios" / f"{sweep}.toml")
    speed_map = load_speed_map(root / "params" / f"3fbl_{model}.toml")
    asked = [p.speed_m_s for p in scenario.supraspinal if p.speed_m_s is not None]
    assert min(asked) == speed_map.range_m_s[0] and max(asked) == speed_map.range_m_s[1]
    resolved = scenario.resolved_supraspinal()
    assert all(p.frequency is not None and p.amplitude is not None for p in resolved)
    assert load_params(root / "params" / f"3fbl_{model}.toml")  # the map is not an FMU parameter


@pytest.mark.slow
def test_the_speed_sweep_walks(tmp_path: Path):
    """Issue 17 target: scenarios/speed_sweep.toml walks without falling (about 100 s simulated)."""
    from reflexwalk.cpg.speed.transition import run_transition

    root = Path(__file__).resolve().parents[2]
    assert run_transition(root / "scenarios" / "speed_sweep.toml", tmp_path) == 0


@pytest.mark.parametrize("sweep, model", [("speed_sweep", "speed"), ("speed_sweep_direct", "speed_direct")])
def test_the_shipped_sweep_is_what_the_sweep_writer_makes(tmp_path: Path, sweep: str, model: str):
    """`python -m reflexwalk.cpg.speed.sweep` remakes each shipped sweep's schedule from its model's map."""
    from reflexwalk.cpg.speed.sweep import main

    root = Path(__file__).resolve().parents[2]
    out = tmp_path / "scenarios" / f"{sweep}.toml"
    out.parent.mkdir()
    # the written scenario names its params relative to its own folder: keep the shipped layout
    (tmp_path / "params").symlink_to(root / "params")
    assert main([str(tmp_path / "params" / f"3fbl_{model}.toml"), "--out", str(out)]) == 0
    made, shipped = load_scenario(out), load_scenario(root / "scenarios" / f"{sweep}.toml")
    assert made.supraspinal == shipped.supraspinal and made.duration_s == shipped.duration_s
    assert made.params == shipped.params and made.initial == shipped.initial
    assert main([str(root / "params" / "fbl_humanlike.toml"), "--out", str(out)]) == 2  # no speed map
