"""validate.py's helpers (issue 13): seed lists, terrain-major jobs, survival rates, refused seeds."""

from __future__ import annotations

from pathlib import Path

import pytest

from reflexwalk.optimize.selection import seeds, validate


def test_seed_ranges_and_lists() -> None:
    assert validate.parse_seeds("1001-1003") == (1001, 1002, 1003)
    assert validate.parse_seeds("11, 12,1001-1002") == (11, 12, 1001, 1002)
    assert seeds.FRESH_SEEDS == tuple(range(1001, 1021))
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


def test_figures_table_row_and_norm_row() -> None:
    from reflexwalk.optimize.figures.gait_figures import to_markdown

    joint = {"r": 0.95, "rmse_deg": 5.0, "rom_ratio": 1.25, "mean_offset_deg": 3.0, "in_band": 0.8}
    grf = {"first_peak_bw": 1.0, "second_peak_bw": 1.1, "trough_bw": 0.7, "impact_bw": 3.3, "stance_pct": 59.5}
    summary = {"steady_speed_m_s": 1.4, "cot_j_per_kg_m": 3.0, "fell": False, "human_cost": 2.5,
               "human": {"trunk_pitch_sd_deg": 1.2},
               "human_norm": {"label": "adults", "hip": joint, "knee": joint, "ankle": joint, "grf": grf,
                              "grf_norm": {"first_peak_bw": 1.05, "second_peak_bw": 1.14, "trough_bw": 0.8,
                                           "stance_pct": 64.0}}}
    text = to_markdown([("a.toml", summary)], {"a.toml": {"walked": 17, "n": 20, "falls": []}}, 20.0)
    assert "Against the adults:" in text
    row = next(line for line in text.splitlines() if line.startswith("| `a.toml`"))
    assert "0.950 / 0.950 / 0.950" in row and "+3.0 / +3.0 / +3.0" in row and "| 3.30 | 59.5 |" in row
    assert row.endswith("| 1.20 | 2.50 | walked 17 of 20 |")
    assert "| adult norm |" in text and "1.05 / 1.14 / 0.80" in text


def test_the_jsonl_folder_is_made_before_the_first_walk(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A --jsonl in a folder that does not exist yet gets its folder at the start (before, the first finished walk
    failed to append and was lost)."""
    monkeypatch.setattr(validate, "default_fmu_path", lambda: Path("x.fmu"))
    walked: list = []
    monkeypatch.setattr(validate, "_one", lambda job: walked.append(job) or {
        "params_file": job[0], "terrain": "flat", "terrain_seed": None, "fell": False})
    out = tmp_path / "new" / "deeper" / "v.jsonl"
    validate.validate([Path("a.toml")], 60.0, 1, seeds=(), flat=True, jsonl=out)
    assert len(walked) == 1 and len(validate.read_jsonl(out)) == 1
