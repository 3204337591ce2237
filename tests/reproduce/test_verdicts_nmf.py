"""The pieces of `reflexwalk reproduce` that decide a verdict: the paper's table, the judge, the NMF."""

from __future__ import annotations

import math

import numpy as np
import pytest

from reflexwalk.reproduce.core import Row, judge, paper_values
from reflexwalk.reproduce.nmf import nmf, row_correlations
from reflexwalk.reproduce.registry import RESULTS


def test_every_paper_value_has_source_tolerance_and_reason() -> None:
    values = paper_values()
    assert len(values) >= 40
    for key, v in values.items():
        assert {"source", "quantity", "kind", "value", "tolerance", "why"} <= set(v), key
        assert v["kind"] in {"range", "value", "min", "max", "sign", "claim"}, key
        assert v["why"].strip() and v["source"].strip(), key
    # every result of the issue is registered: Fig. 4-8, Tables 3 and 4, the transition, the NMF remark
    # (and, for issue 27 item 4, the golden ratios of section 3.1.2 and the pushes of section 3.3.1)
    assert [r.name for r in RESULTS] == ["fig4", "golden", "fig5", "table3", "table4", "fig6", "fig7", "pushes",
                                         "fig8", "transition", "synergies"]
    groups = {k.split(".")[0] for k in values}
    assert groups == {r.name if r.name != "synergies" else "nmf" for r in RESULTS}


@pytest.mark.parametrize(("paper", "project", "verdict"), [
    ({"kind": "value", "value": 1.35, "tolerance": 0.15}, 1.45, "matches"),
    ({"kind": "value", "value": 1.35, "tolerance": 0.15}, 0.93, "differs by -0.42 (tolerance 0.15)"),
    ({"kind": "range", "value": [2.2, 3.5], "tolerance": 0.3}, [2.0, 3.6], "matches"),
    ({"kind": "range", "value": [2.2, 3.5], "tolerance": 0.3}, [2.0, 4.3], "differs by 0.5 beyond the range +- 0.3"),
    ({"kind": "min", "value": 0.98, "tolerance": 0.0}, 0.979, "differs: 0.001 below (tolerance 0)"),
    ({"kind": "max", "value": 0.0, "tolerance": 0.0}, 0.0, "matches"),
    ({"kind": "sign", "value": -1, "tolerance": 0.05}, -0.3, "matches"),
    ({"kind": "sign", "value": -1, "tolerance": 0.05}, 0.3, "differs: opposite trend"),
    ({"kind": "sign", "value": 1, "tolerance": 0.05}, 0.01, "differs: flat (|slope| 0.01 <= 0.05)"),
    ({"kind": "claim", "value": True, "tolerance": 0.0}, False, "differs (claim not reproduced)"),
    ({"kind": "value", "value": 1.0, "tolerance": 0.1}, math.nan, "not computed"),
])
def test_judge(paper: dict, project: object, verdict: str) -> None:
    assert judge(paper, project) == verdict


def test_row_reads_the_paper_table() -> None:
    row = Row("fig7.fdb_min_speed", 0.931)
    assert row.paper_text() == "1.35" and row.project_text() == "0.931"
    assert row.verdict.startswith("differs by -0.419")


def test_nmf_recovers_a_rank_3_matrix() -> None:
    rng = np.random.default_rng(1)
    t = np.linspace(0, 1, 300)
    h = np.array([np.sin(np.pi * t) ** 2, np.exp(-((t - 0.7) / 0.1) ** 2), (t > 0.3) * (t < 0.5)])
    w = rng.uniform(0, 1, (12, 3))
    v = w @ h
    f = nmf(v, 3, iterations=3000, restarts=3)
    assert f.residual < 0.02
    assert np.nanmin(row_correlations(v, f.reconstruct())) > 0.99
    assert np.all(f.weights >= 0) and np.all(f.synergies >= 0)
    # fewer synergies than the rank cannot rebuild every row
    assert nmf(v, 1, iterations=500).residual > 0.1
    # deterministic
    np.testing.assert_array_equal(nmf(v, 2, iterations=200).weights, nmf(v, 2, iterations=200).weights)


def test_nmf_refuses_negative_input() -> None:
    with pytest.raises(ValueError, match="non-negative"):
        nmf(-np.ones((3, 4)), 2)
