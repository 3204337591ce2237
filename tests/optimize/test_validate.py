"""validate.py's helpers (issue 13): seed lists, terrain-major jobs, survival rates, refused seeds."""

from __future__ import annotations

from pathlib import Path

import pytest

from reflexwalk.optimize import validate


def test_seed_ranges_and_lists() -> None:
    assert validate.parse_seeds("1001-1003") == (1001, 1002, 1003)
    assert validate.parse_seeds("11, 12,1001-1002") == (11, 12, 1001, 1002)
    assert validate.FRESH_SEEDS == tuple(range(1001, 1021))
    for bad in ("a", "5-3", "1-"):
        with pytest.raises(Exception, match="--seeds"):
            validate.parse_seeds(bad)


def test_jobs_run_terrain_by_terrain(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(validate, "default_fmu_path", lambda: Path("x.fmu"))
    jobs = validate.jobs_for([Path("a.toml"), Path("b.toml")], (7, 8), 60.0, flat=False)
    assert [(Path(j[0]).name, j[2]) for j in jobs] == [("a.toml", 7), ("b.toml", 7), ("a.toml", 8), ("b.toml", 8)]


def test_survival_counts_full_walks_and_lists_falls() -> None:
    rows = [{"params_file": "p/a.toml", "terrain": "flat", "terrain_seed": None, "fell": False},
            {"params_file": "p/a.toml", "terrain": "slopes seed 1001", "terrain_seed": 1001, "fell": False},
            {"params_file": "p/a.toml", "terrain": "slopes seed 1002", "terrain_seed": 1002, "fell": True,
             "fall_time_s": 23.4},
            {"params_file": "p/b.toml", "terrain": "slopes seed 1001", "terrain_seed": 1001, "fell": False}]
    s = validate.survival(rows)
    assert s["a.toml"]["walked"] == 1 and s["a.toml"]["n"] == 2  # the flat walk is not a slope terrain
    text = validate.survival_markdown(rows, 60.0)
    assert "| `a.toml` | walked 1 of 2 | 1002 at 23.4 s |" in text
    assert "| `b.toml` | walked 1 of 1 | none |" in text


def test_selection_seeds_are_refused(capsys: pytest.CaptureFixture, tmp_path: Path) -> None:
    f = tmp_path / "p.toml"
    f.write_text("", encoding="utf-8")
    with pytest.raises(SystemExit) as exit_info:
        validate.main([str(f), "--seeds", "100-102"])
    assert exit_info.value.code == 2
    assert "selection" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exit_info:
        validate.main([str(tmp_path / "missing.toml")])
    assert exit_info.value.code == 2
