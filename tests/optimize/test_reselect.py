"""Final selection of an optimization's candidate on fresh terrains (reflexwalk.optimize.selection.reselect)."""

from __future__ import annotations

from pathlib import Path

from reflexwalk.optimize.config import load_config
from reflexwalk.optimize.selection.reselect import selection_walk, top_candidates
from reflexwalk.optimize.selection.seeds import SELECTION_SEEDS, VALIDATION_SEEDS
from reflexwalk.optimize.simulation_evaluator import evaluate

REPO = Path(__file__).resolve().parents[2]


def _record(generation: int, index: int, stage: int, value: float | None, point: tuple[float, ...]) -> dict:
    return {"generation": generation, "index": index, "stage": stage, "value": value, "unit_point": list(point)}


def test_top_candidates_rank_by_stage_then_value_and_skip_repeated_points() -> None:
    history = [
        _record(0, 0, 2, -0.3, (0.5,)),
        _record(0, 1, 4, -3.5, (0.1,)),
        _record(1, 0, 4, -3.2, (0.2,)),
        _record(1, 1, 4, -3.2, (0.2,)),  # the same point again (e.g. a PSO particle that did not move)
        _record(1, 2, 0, None, (0.9,)),  # a failed evaluation: value stored as null
        _record(2, 0, 2, -0.1, (0.3,)),
    ]
    got = [(c.generation, c.index) for c in top_candidates(history, 4)]
    assert got == [(1, 0), (0, 1), (2, 0), (0, 0)]
    assert [(c.generation, c.index) for c in top_candidates(history, 10)][-1] == (1, 2)
    assert len(top_candidates(history, 10)) == 5


def test_selection_terrains_are_not_the_validation_terrains() -> None:
    assert not set(SELECTION_SEEDS) & set(VALIDATION_SEEDS)


def test_the_selection_walks_with_the_configs_evaluator_options() -> None:
    """Without the options the human stage's measures are missing and every stage-5 value is -inf (issue 13)."""
    config = load_config(REPO / "studies" / "optimize" / "humanlike_ta.toml")
    walk = selection_walk(config)
    assert walk.func is evaluate and walk.keywords == {"human_measures": True}
    assert selection_walk(load_config(REPO / "studies" / "optimize" / "quick_fbl.toml")).keywords == {}
