"""The rows of issue 27 item 4: the registry holds at least 40 rows of the paper's checkable claims, each row's
paper value and tolerance are well-formed, and the verdict of each new kind of row works on crafted values (no
walking here: the row functions' pure parts are fed made-up study rows)."""

from __future__ import annotations

import inspect
import math
import re

import pytest

from reflexwalk.reproduce import cpg_results, fbl_results
from reflexwalk.reproduce.core import Row, judge, paper_values
from reflexwalk.reproduce.registry import RESULTS

NEW_ROWS = (
    "fig4.all_stable", "fig4.symmetric",
    "golden.gr0_sigma", "golden.gr1_close", "golden.gr1_below", "golden.gr1_more_variable", "golden.gr2_above",
    "golden.gr2_more_variable",
    "fig5.opt_speed", "fig5.hf_muscle_match", "fig5.ankle_angle_lowest", "fig5.hip_rom_costliest_smaller",
    "table3.map_ankle", "table3.map_biArt", "table3.map_hipA", "table3.map_hipB", "table3.map_fdb_min",
    "table4.gait2_sensitive_count",
    "fig6.sol_cst_speed_linear", "fig6.sol_cst_stride_linear", "fig6.hf_cst_stride_flat", "fig6.cst_falls_more",
    "fig7.ankle_muscles_differ", "fig7.ankle_shape_kept", "fig7.longer_stance", "fig7.knee_peak_later",
    "pushes.fbl", "pushes.fdb_min",
    "fig8.others_stable_large", "fig8.only_hipA_speeds_up_with_omega", "fig8.hipB_flat_in_omega",
    "fig8.hipA_strongest_omega", "fig8.biArt_stride_with_mu", "fig8.hipA_stride_small", "fig8.hipB_stride_small",
    "fig8.ankle_stride_with_speed", "fig8.step_duration_falls", "fig8.fdb_min_hard_to_modulate",
    "transition.stable", "nmf.four_synergies_motoneurons",
)


def _row_keys_in_source() -> list[str]:
    """Every paper_values key a result function builds a Row from (literal keys and the Table 3 f-string)."""
    keys = []
    for module in (fbl_results, cpg_results):
        source = inspect.getsource(module)
        keys += re.findall(r'Row\("([a-z0-9]+\.[A-Za-z0-9_]+)"', source)
    keys += [f"table3.map_{m}" for m in cpg_results.TABLE3_MODELS]
    return keys


def test_the_registry_reports_at_least_40_rows_and_every_new_one() -> None:
    values = paper_values()
    assert len(values) >= 40
    assert set(NEW_ROWS) <= set(values)
    built = _row_keys_in_source()
    assert sorted(built) == sorted(set(built)), "a paper value is reported by two rows"
    assert set(built) == set(values), set(built) ^ set(values)  # every row is computed, none is orphaned
    groups = {k.split(".")[0] for k in values}
    assert groups == {"nmf" if r.name == "synergies" else r.name for r in RESULTS}


@pytest.mark.parametrize("key", NEW_ROWS)
def test_each_new_row_is_well_formed(key: str) -> None:
    v = paper_values()[key]
    assert v["source"].strip() and v["quantity"].strip() and len(v["why"].strip()) > 15, key
    tol = v["tolerance"]
    assert isinstance(tol, (int, float)) and not isinstance(tol, bool) and math.isfinite(tol) and tol >= 0, key
    if v["kind"] == "claim":
        assert v["value"] is True and tol == 0, key
    elif v["kind"] == "sign":
        assert v["value"] in (1, -1), key
    elif v["kind"] == "range":
        assert len(v["value"]) == 2 and v["value"][0] <= v["value"][1], key
    else:
        assert v["kind"] in ("value", "min", "max") and isinstance(v["value"], (int, float)), key
        assert not isinstance(v["value"], bool), key


@pytest.mark.parametrize(("key", "project", "verdict"), [
    ("golden.gr0_sigma", 1.70, "matches"),
    ("golden.gr0_sigma", 1.80, "differs by +0.182 (tolerance 0.1)"),
    ("golden.gr1_below", True, "matches"),
    ("golden.gr2_more_variable", False, "differs (claim not reproduced)"),
    ("fig4.symmetric", 0.051, "differs: 0.001 above (tolerance 0)"),
    ("pushes.fbl", 40.0, "matches"),
    ("pushes.fdb_min", 0.0, "differs by -28 (tolerance 20)"),
    ("fig8.biArt_stride_with_mu", -0.005, "differs: flat (|slope| 0.005 <= 0.01)"),
    ("fig8.ankle_stride_with_speed", 2.0, "matches"),
    ("fig6.sol_cst_speed_linear", 0.95, "matches"),
    ("fig8.hipA_stride_small", 0.04, "matches"),
    ("table4.gait2_sensitive_count", 1.0, "matches"),
    ("transition.stable", None, "not computed"),
])
def test_a_new_row_judges_a_crafted_value(key: str, project: object, verdict: str) -> None:
    assert Row(key, project).verdict == verdict == judge(paper_values()[key], project)


def test_table3_columns_match_exactly_and_report_each_difference() -> None:
    column = paper_values()["table3.map_fdb_min"]["column"]
    as_paper = {"cpg.TA_from_SOL_force.type": 2, "cpg.TA_from_SOL_force.alpha": 0.1,
                "cpg.TA_from_TA_length.type": 2, "cpg.TA_from_TA_length.alpha": 0.1,
                "cpg.GAS_from_GAS_force.type": 2, "cpg.GAS_from_GAS_force.alpha": 0.1,
                "cpg.HAM_from_HAM_force.type": 1, "cpg.HAM_from_HAM_force.alpha": 0.0,
                "cpg.HF_from_HF_length.type": 1, "cpg.HF_from_HF_length.alpha": 0.0,
                "cpg.GLU_from_GLU_force.type": 1, "cpg.GLU_from_GLU_force.alpha": 0.0,
                "cpg.HF_from_HAM_length.type": 1, "cpg.HF_from_HAM_length.alpha": 1.0}  # "Osc 0.0": no CPG share
    assert cpg_results.table3_mismatches(as_paper, column) == []
    assert cpg_results.table3_mismatches({k: v for k, v in as_paper.items() if "HF_from_HAM" not in k}, column) == []
    wrong = {**as_paper, "cpg.GAS_from_GAS_force.type": 1, "cpg.SOL_from_SOL_force.type": 1,
             "cpg.SOL_from_SOL_force.alpha": 0.5}
    assert [w.split()[0] for w in cpg_results.table3_mismatches(wrong, column)] == ["SOL_from_SOL_force",
                                                                                   "GAS_from_GAS_force"]
    hipA = paper_values()["table3.map_hipA"]["column"]
    assert cpg_results.table3_mismatches({f"cpg.{p}.type": 1 for p in hipA} | {f"cpg.{p}.alpha": 0.52 for p in hipA},
                                         hipA) == []


def test_largest_push_recovered_needs_both_directions() -> None:
    def rows(outcomes: dict[float, bool]) -> list[dict[str, object]]:
        return [{"study": "push", "value": f, "fell": fell} for f, fell in outcomes.items()] + [
            {"study": "initial_speed", "value": 1.0, "fell": True}]

    assert cpg_results.largest_push_recovered(rows({-50: False, -25: False, 25: False, 50: False, 75: True})) == 50
    assert cpg_results.largest_push_recovered(rows({-25: False, 25: True, 50: True})) == 0
    assert cpg_results.largest_push_recovered(rows({-50: "True", -25: "False", 25: "False", 50: "False"})) == 25


def test_step_asymmetry_and_fits_on_crafted_data() -> None:
    even = {"touchdowns": {"left": [10.0, 11.0, 12.0], "right": [10.5, 11.5, 12.5]}, "steady_window_s": [9.0, 13.0]}
    assert fbl_results.step_asymmetry(even) == pytest.approx(0.0)
    limp = {"touchdowns": {"left": [10.0, 11.0, 12.0], "right": [10.6, 11.6, 12.6]}, "steady_window_s": [9.0, 13.0]}
    assert fbl_results.step_asymmetry(limp) == pytest.approx(0.2 / 0.5)
    assert math.isnan(fbl_results.step_asymmetry({"touchdowns": {"left": [1.0], "right": []}}))
    assert cpg_results.r_squared([0, 1, 2, 3], [1, 3, 5, 7]) == pytest.approx(1.0)
    assert math.isnan(cpg_results.r_squared([0, 1], [1, 2]))
    cells = [{"omega": o, "mu": m, "v": 1 + 0.2 * o - 0.1 * m} for o in (0.5, 1.0, 1.5) for m in (0.5, 1.0, 2.0)]
    assert cpg_results.plane_fit(cells, "v") == pytest.approx((0.2, -0.1))
    assert all(math.isnan(x) for x in cpg_results.plane_fit(cells[:2], "v"))
