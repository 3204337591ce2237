"""A tiny optimization with the real walking simulation (opt-in: `pytest -m slow`; needs the built FMU)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from reflexwalk.optimize.config import load_config
from reflexwalk.optimize.run import optimize

REPO = Path(__file__).resolve().parents[2]


@pytest.mark.slow
def test_tiny_real_optimization(tmp_path: Path) -> None:
    pytest.importorskip("reflexwalk.simulation")
    from reflexwalk.params import load_params
    from reflexwalk.simulation import default_fmu_path

    if not Path(default_fmu_path()).is_file():
        pytest.skip("controller FMU not built (reflexwalk build)")
    config_path = tmp_path / "real.toml"
    config_path.write_text(
        f'population = 4\ngenerations = 2\nseed = 1\nstart = "{REPO / "params/gh2010.toml"}"\n'
        f'scenario = "{REPO / "scenarios/walk_slopes.toml"}"\nduration_s = 5.0\nterrains = 2\ntimeout_s = 300.0\n')
    config = load_config(config_path)
    assert len(config.parameters) == 25  # the default list of studies/optimize/paper_fbl.toml
    result = optimize(config, tmp_path / "run", n_workers=2)

    records = [json.loads(line) for line in (tmp_path / "run" / "history.jsonl").read_text().splitlines()]
    assert len(records) == 8
    assert all(t["error"] is None for r in records for t in r["terrains"])  # every simulation ran
    assert all(r["stage"] >= 1 for r in records)
    assert result.best.stage >= 1
    best = load_params(tmp_path / "run" / "best.toml")
    assert all(best[p.name] == pytest.approx(result.best_parameters[p.name]) for p in config.parameters)
