"""The fdb_min procedure (paper 2.6): greedy distal-to-proximal, lowest alpha that walks, on a synthetic walker."""

from __future__ import annotations

from typing import Any

import pytest

from reflexwalk.cpg.fdb_min.fdb_min_search import BETAS, KIND_RULES, ORDER, ORDERS, greedy_search, walks
from reflexwalk.cpg.models import N_FEEDBACKS, CpgSetting
from reflexwalk.cpg.pathways import PATHWAYS, TYPE_CODE

# Synthetic walker: it falls once the summed CPG share exceeds a budget, and a pathway-specific share limit
# applies on top (SOL at most 0.4, HF <- HF length never). These are the known answers the greedy must find.
LIMIT = {"SOL_from_SOL_force": 0.4, "HF_from_HF_length": 0.0}
BUDGET = 5.0


def _share(overrides: dict[str, Any], name: str) -> float:
    return 0.0 if overrides[f"cpg.{name}.type"] == 0 else round(1.0 - overrides[f"cpg.{name}.alpha"], 6)


def fake_walk(calls: list[int]):
    def walk(cells: list[Any]) -> list[dict[str, Any]]:
        calls.append(len(cells))
        rows = []
        for c in cells:
            shares = {p.name: _share(c.overrides, p.name) for p in PATHWAYS}
            ok = sum(shares.values()) <= BUDGET + 1e-9 and all(shares[n] <= lim + 1e-9 for n, lim in LIMIT.items())
            rows.append({**c.label, "fell": not ok, "error": "", "steady_speed_m_s": 1.2 if ok else 0.3})
        return rows

    return walk


@pytest.mark.parametrize("batch", [1, 2, 3, 10])
def test_greedy_takes_the_lowest_alpha_that_walks_whatever_the_batch(batch: int) -> None:
    calls: list[int] = []
    result = greedy_search(fake_walk(calls), batch)
    got = {name: s.beta for name, s in result.settings.items()}
    # SOL limited to 0.4; then full shares while the budget lasts (0.4 + 4 x 1.0 = 4.4), the next one gets the
    # 0.6 that is left; every later pathway finds no walking share and stays pure feedback.
    assert got == {"SOL_from_SOL_force": 0.4, "TA_from_SOL_force": 1.0, "TA_from_TA_length": 1.0,
                   "GAS_from_GAS_force": 1.0, "VAS_from_VAS_force": 1.0, "VAS_from_contralateral_load": 0.6}
    assert max(calls) <= batch
    kinds = {name: s.kind for name, s in result.settings.items()}
    assert kinds == {name: kind for name, kind in ORDER if name in kinds}
    # activity: 9 muscle pathways with alphas 0.6, 0, 0, 0, 0 and four at 1 -> 4.6 / 9
    assert result.activity["muscle"] == pytest.approx(4.6 / 9)
    assert result.activity["all"] == pytest.approx((4.6 + 0.4 + 1.0 + (N_FEEDBACKS - 11)) / N_FEEDBACKS)


def test_trials_are_walked_from_full_share_down_and_stop_at_the_first_walk() -> None:
    result = greedy_search(fake_walk([]), 1)
    sol = [(r["pass"], r["beta"]) for r in result.trials if r["pathway"] == "SOL_from_SOL_force"]
    # pass 1 stops at the first walking share; pass 2 tries only the shares above it (none walks: budget);
    # the fine pass 3 tries 0.05 more, fails, and (nothing else changing) ends the search
    assert sol == [(1, b) for b in BETAS[:7]] + [(2, b) for b in BETAS[:6]] + [(3, 0.45)]
    hf = [r["beta"] for r in result.trials if r["pathway"] == "HF_from_HF_length" and r["pass"] == 1]
    assert hf == list(BETAS)  # none walks: all ten tried
    assert max(r["pass"] for r in result.trials) == 3  # pass 2 changed nothing: one fine pass follows


def test_a_trial_walks_only_without_fall_error_and_at_walking_speed() -> None:
    assert walks({"fell": False, "error": "", "steady_speed_m_s": 1.0}, 0.5)
    assert not walks({"fell": True, "error": "", "steady_speed_m_s": 1.0}, 0.5)
    assert not walks({"fell": False, "error": "timeout", "steady_speed_m_s": 1.0}, 0.5)
    assert not walks({"fell": False, "error": "", "steady_speed_m_s": 0.4}, 0.5)
    assert not walks({"fell": False, "error": "", "steady_speed_m_s": None}, 0.5)


def test_every_pathway_is_in_each_order_once_with_a_known_kind() -> None:
    for order in ORDERS.values():
        assert sorted(n for n, _ in order) == sorted(p.name for p in PATHWAYS)
        assert {k for _, k in order} <= set(TYPE_CODE)
        assert dict(order) == dict(ORDER)  # the orders differ in sequence only, not in kinds


def test_a_later_pass_replaces_what_became_replaceable() -> None:
    """GAS walks under a CPG only once HF <- HF length is replaced (a later pathway): pass 2 must find it."""

    def walk(cells: list[Any]) -> list[dict[str, Any]]:
        rows = []
        for c in cells:
            gas, hf = _share(c.overrides, "GAS_from_GAS_force"), _share(c.overrides, "HF_from_HF_length")
            ok = gas == 0.0 or hf >= 0.5
            rows.append({**c.label, "fell": not ok, "error": "", "steady_speed_m_s": 1.0})
        return rows

    result = greedy_search(walk, 2)
    assert result.settings["GAS_from_GAS_force"].beta == 1.0
    assert {r["pass"] for r in result.trials if r["pathway"] == "GAS_from_GAS_force" and r["walks"]} == {2}
    # pass 2 replaces GAS; then every share is 1.0 and neither pass 3 nor a fine pass has anything to try
    assert max(r["pass"] for r in result.trials) == 2
    assert all(s.beta == 1.0 for s in result.settings.values()) and len(result.settings) == len(ORDER)


def falls_with(pathway: str, kind: str) -> Any:
    """Synthetic walker that falls whenever `pathway` has a CPG of `kind`, and walks otherwise."""
    def walk(cells: list[Any]) -> list[dict[str, Any]]:
        return [{**c.label, "fell": c.overrides[f"cpg.{pathway}.type"] == TYPE_CODE[kind], "error": "",
                 "steady_speed_m_s": 1.0} for c in cells]

    return walk


def test_a_distal_pathway_no_cst_share_replaces_tries_the_oscillator() -> None:
    result = greedy_search(falls_with("GAS_from_GAS_force", "cst"), 3)
    assert result.settings["GAS_from_GAS_force"] == CpgSetting("osc", 1.0)
    gas = [(r["kind"], r["beta"]) for r in result.trials if r["pathway"] == "GAS_from_GAS_force"]
    assert gas == [("cst", b) for b in BETAS] + [("osc", 1.0), ("osc", 0.9), ("osc", 0.8)]  # one batch of 3


def test_trials_written_and_read_back_keep_their_types(tmp_path) -> None:  # noqa: ANN001 - pytest fixture
    from reflexwalk.cpg.fdb_min.fdb_min_search import TRIAL_COLUMNS, read_trials
    from reflexwalk.cpg.studies import write_csv

    rows = [{"pass": 1, "step": 0, "pathway": "SOL_from_SOL_force", "kind": "cst", "beta": 1.0, "alpha": 0.0,
             "walks": False, "fell": True, "fall_time_s": 7.5, "steady_speed_m_s": None, "error": "",
             "reproduce": "reflexwalk run a"},
            {"pass": 1, "step": 0, "pathway": "SOL_from_SOL_force", "kind": "cst", "beta": 0.9, "alpha": 0.1,
             "walks": True, "fell": False, "steady_speed_m_s": 0.91, "error": "", "reproduce": "reflexwalk run b"}]
    write_csv(tmp_path / "trials.csv", rows, TRIAL_COLUMNS)
    got = read_trials(tmp_path / "trials.csv")
    assert got["reflexwalk run a"]["fell"] is True and got["reflexwalk run a"]["steady_speed_m_s"] is None
    assert got["reflexwalk run b"]["fell"] is False and got["reflexwalk run b"]["steady_speed_m_s"] == 0.91
    assert walks(got["reflexwalk run b"], 0.5) and not walks(got["reflexwalk run a"], 0.5)


def test_fine_passes_add_small_shares_while_they_walk() -> None:
    """SOL walks up to a share of 0.55: the 0.1 grid stops at 0.5, fine passes reach 0.55 and stop."""

    def walk(cells: list[Any]) -> list[dict[str, Any]]:
        rows = []
        for c in cells:
            ok = _share(c.overrides, "SOL_from_SOL_force") <= 0.55 + 1e-9 and all(
                _share(c.overrides, p.name) == 0.0 for p in PATHWAYS if p.name != "SOL_from_SOL_force")
            rows.append({**c.label, "fell": not ok, "error": "", "steady_speed_m_s": 1.0})
        return rows

    result = greedy_search(walk, 2)
    assert result.settings == {"SOL_from_SOL_force": CpgSetting("cst", 0.55)}
    assert [r["beta"] for r in result.trials if r["pathway"] == "SOL_from_SOL_force" and r["pass"] >= 3] == [0.55, 0.6]


# -- the gait criterion (issue 17): a share is kept only if the gait stays the FBL's ---------------------------

from reflexwalk.cpg.fdb_min.gait_criterion import MEASURES, GaitCriterion, gait_measures, reference_cycles  # noqa: E402

FBL_SPEED = 1.4


def _criterion() -> GaitCriterion:
    return GaitCriterion({"hip": [0.0], "knee": [0.0], "ankle": [0.0]}, FBL_SPEED)


def _gait_row(**changes: float) -> dict[str, Any]:
    row: dict[str, Any] = {"fell": False, "error": "", "steady_speed_m_s": FBL_SPEED, **{m: 0.99 for m in MEASURES}}
    row.update(changes)
    return row


def test_the_criterion_accepts_only_the_fbls_gait() -> None:
    c = _criterion()
    assert c.accepts(_gait_row())
    assert c.accepts(_gait_row(lr_r_ankle=0.95, fbl_r_knee=0.9, steady_speed_m_s=FBL_SPEED * 0.9))  # the bounds
    assert c.failures(_gait_row(lr_r_knee=0.94)) == ["left/right r knee 0.940 < 0.95"]
    assert c.failures(_gait_row(fbl_r_hip=0.58)) == ["r with the FBL hip 0.580 < 0.9"]
    assert "not within 10 % of the FBL's 1.400 m/s" in c.failures(_gait_row(steady_speed_m_s=0.93))[0]
    assert not c.accepts(_gait_row(steady_speed_m_s=FBL_SPEED * 1.11))
    missing = _gait_row()
    del missing["lr_r_hip"]
    assert not c.accepts(missing)  # a trial without the measures is not accepted
    assert walks(_gait_row(), 0.5, c) and not walks(_gait_row(fbl_r_ankle=0.5), 0.5, c)
    assert walks(_gait_row(fbl_r_ankle=0.5), 0.5)  # without the criterion only falling and speed count


def test_the_search_with_the_criterion_stops_where_the_gait_changes() -> None:
    """A walker that never falls: SOL above a 0.5 share limps (knee asymmetric), GAS above 0.3 slows 15 %."""

    def walk(cells: list[Any]) -> list[dict[str, Any]]:
        rows = []
        for c in cells:
            sol, gas = _share(c.overrides, "SOL_from_SOL_force"), _share(c.overrides, "GAS_from_GAS_force")
            rows.append({**c.label, **_gait_row(lr_r_knee=0.8 if sol > 0.5 + 1e-9 else 0.99,
                                                steady_speed_m_s=FBL_SPEED * (0.85 if gas > 0.3 + 1e-9 else 1.0))})
        return rows

    free = greedy_search(walk, 3)
    assert all(s.beta == 1.0 for s in free.settings.values())  # "does it walk?" alone replaces everything
    kept = greedy_search(walk, 3, criterion=_criterion())
    assert kept.settings["SOL_from_SOL_force"].beta == 0.5
    assert kept.settings["GAS_from_GAS_force"].beta == 0.3
    assert kept.activity["all"] > free.activity["all"]
    rejected = [r for r in kept.trials if not r["walks"]]
    assert rejected and all(r["gait_failures"] for r in rejected)


def test_gait_measures_see_a_limp_and_a_changed_gait() -> None:
    from test_symmetry import synthetic_walk

    reference = reference_cycles(synthetic_walk())
    same = gait_measures(synthetic_walk(), reference)
    assert all(v > 0.999 for v in same.values())
    limp = gait_measures(synthetic_walk(right_offset=0.35, left_stance=0.8, left_distort=0.9), reference)
    assert min(limp[f"lr_r_{j}"] for j in ("hip", "knee", "ankle")) < 0.95
    assert min(limp[f"fbl_r_{j}"] for j in ("hip", "knee", "ankle")) < 0.95  # the left leg's curves changed


def test_osc_first_prefers_the_oscillator_and_falls_back_to_cst() -> None:
    """--kinds osc_first: every muscle pathway tries osc first; one that no osc share replaces tries cst."""
    rule = KIND_RULES["osc_first"]
    order = rule.order(ORDER)
    assert [n for n, _ in order] == [n for n, _ in ORDER]  # same sequence, other kinds
    assert {n for n, k in order if k == "cst"} == {"HF_from_trunk_lean"}

    result = greedy_search(falls_with("VAS_from_VAS_force", "osc"), 1, order=order, fallback=rule.fallback)
    assert result.settings["VAS_from_VAS_force"] == CpgSetting("cst", 1.0)
    assert result.settings["GAS_from_GAS_force"] == CpgSetting("osc", 1.0)
    vas = [(r["kind"], r["beta"]) for r in result.trials if r["pathway"] == "VAS_from_VAS_force"]
    assert vas == [("osc", b) for b in BETAS] + [("cst", 1.0)]


def test_with_the_push_check_a_trial_walks_only_if_it_survived_both_pushes() -> None:
    """`--push N`: search() sets push_fell on the trials that pass everything else; walks() then needs it False."""
    fine = {"fell": False, "error": "", "steady_speed_m_s": 1.0}
    assert walks({**fine, "push_fell": False}, 0.5)
    assert not walks({**fine, "push_fell": True}, 0.5)
    assert walks(fine, 0.5)  # no push check: no push_fell


def test_trials_keep_their_push_outcome_when_reused(tmp_path: Any) -> None:
    from reflexwalk.cpg.fdb_min.fdb_min_search import TRIAL_COLUMNS, read_trials
    from reflexwalk.cpg.studies import write_csv

    rows = [{"fell": False, "error": "", "reproduce": f"cmd {i}", "push_fell": value}
            for i, value in enumerate((True, False, None))]
    write_csv(tmp_path / "trials.csv", rows, TRIAL_COLUMNS)
    got = read_trials(tmp_path / "trials.csv")
    assert [got[f"cmd {i}"]["push_fell"] for i in range(3)] == [True, False, None]
