"""studies/optimize/humanlike_targets.py (issue 13): a candidate's value for a target is the worst over its
terrains, and only candidates that walked every terrain with human measures count."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

from reflexwalk.optimize.config import load_config

REPO = Path(__file__).resolve().parents[2]


def load_script():
    spec = importlib.util.spec_from_file_location("humanlike_targets", REPO / "studies/optimize/humanlike_targets.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclasses look their module up while they are built
    spec.loader.exec_module(module)
    return module


def terrain(r_ankle: float, peak: float, cot: float, stance: float, fell: bool = False) -> dict:
    human = {"r": {"hip": 0.96, "knee": 0.97, "ankle": r_ankle}, "hip_rom_ratio": 1.3, "peak_grf_bw": peak,
             "stance_pct": stance}
    return {"summary": {"fell": fell, "cot_j_per_kg_m": cot, "steady_speed_m_s": 1.3, "human": human}}


def test_worst_terrain_counts_and_fallen_candidates_are_left_out(tmp_path: Path) -> None:
    targets = load_script()
    records = [
        {"generation": 1, "index": 0, "terrains": [terrain(0.97, 1.4, 2.9, 61.0), terrain(0.90, 1.6, 3.1, 65.0)]},
        {"generation": 1, "index": 1, "terrains": [terrain(0.99, 1.2, 2.8, 62.0), terrain(0.99, 1.2, 2.8, 62.0,
                                                                                             fell=True)]},
        {"generation": 1, "index": 2, "terrains": [terrain(0.96, 1.3, 2.9, 63.0)]},
    ]
    history = tmp_path / "run" / "history.jsonl"
    history.parent.mkdir()
    history.write_text("".join(json.dumps(r) + "\n" for r in records))
    n, candidates = targets.read_candidates(history)
    assert n == 3 and [c.index for c in candidates] == [0, 2]
    worst = candidates[0].values
    assert (worst["r_ankle"], worst["peak_grf_bw"], worst["cot"], worst["stance_pct_out"]) == (0.90, 1.6, 3.1, 1.0)
    by_name = {t.name: t for t in targets.TARGETS}
    assert [targets.met(by_name["r ankle"], c) for c in candidates] == [False, True]
    assert [targets.met(by_name["peak vertical force"], c) for c in candidates] == [False, True]
    assert [targets.met(by_name["hip range of motion"], c) for c in candidates] == [False, False]  # 30 % off
    text, everyone = targets.report([history])
    assert len(everyone) == 2 and "| all | | 2 |" in text


def test_the_probe_configs_are_valid() -> None:
    for name in ("impact", "band", "shape", "gentle"):
        config = load_config(REPO / f"studies/optimize/humanlike_probes/{name}.toml")
        assert config.fitness.humanlike and config.terrains == 1
