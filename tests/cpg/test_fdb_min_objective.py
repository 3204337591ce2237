"""fdb_min as an optimization (issue 17): the staged objective, the feedback share, the optimizer's stage names."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest

from reflexwalk.cpg.fdb_min.fdb_min_objective import (
    MISSING_SHORTFALL,
    STAGE_NAMES,
    fdb_min_fitness,
    feedback_share,
    gait_shortfall,
)
from reflexwalk.cpg.fdb_min.gait_criterion import MEASURES, GaitCriterion
from reflexwalk.cpg.models import CpgSetting, cpg_parameters, feedback_activity
from reflexwalk.cpg.pathways import PATHWAYS
from reflexwalk.optimize.config import load_config
from reflexwalk.optimize.fitness import stage_fitness, stage_names

FBL_SPEED = 1.4
CRITERION = GaitCriterion({"hip": [0.0], "knee": [0.0], "ankle": [0.0]}, FBL_SPEED)
REPO = Path(__file__).resolve().parents[2]


def _row(**changes: Any) -> dict[str, Any]:
    row: dict[str, Any] = {"fell": False, "steady_speed_m_s": FBL_SPEED, **{m: 0.99 for m in MEASURES}}
    row.update(changes)
    return row


def test_the_feedback_share_is_the_papers_activity_of_the_acting_pathways() -> None:
    settings = {"TA_from_SOL_force": CpgSetting("cst", 1.0), "GLU_from_GLU_force": CpgSetting("osc", 0.3)}
    parameters = cpg_parameters(settings)
    assert feedback_share(parameters) == pytest.approx(feedback_activity(settings))
    assert feedback_share({}) == {"muscle": 1.0, "all": 1.0}
    # an alpha below 1 does not count while its pathway has no CPG (type 0): that pathway is pure feedback
    assert feedback_share({"cpg.SOL_from_SOL_force.alpha": 0.0})["all"] == 1.0
    everything = {**{f"cpg.{p.name}.type": 2 for p in PATHWAYS}, **{f"cpg.{p.name}.alpha": 0.0 for p in PATHWAYS}}
    assert feedback_share(everything)["all"] == pytest.approx(4 / 15)  # the 4 pathways without a CPG stay


def test_the_shortfall_is_zero_exactly_when_the_criterion_accepts() -> None:
    assert gait_shortfall(_row(), CRITERION) == 0.0
    assert gait_shortfall(_row(lr_r_knee=0.90), CRITERION) == pytest.approx(1.0)  # one symmetry margin (0.05)
    assert gait_shortfall(_row(fbl_r_ankle=0.85), CRITERION) == pytest.approx(0.5)  # half a shape margin (0.1)
    assert gait_shortfall(_row(steady_speed_m_s=FBL_SPEED * 0.8), CRITERION) == pytest.approx(1.0)  # 10 % too slow
    assert gait_shortfall(_row(lr_r_hip=math.nan), CRITERION) == MISSING_SHORTFALL
    for row in (_row(), _row(lr_r_ankle=0.949), _row(steady_speed_m_s=FBL_SPEED * 1.101), _row(fbl_r_hip=None)):
        assert (gait_shortfall(row, CRITERION) == 0.0) == CRITERION.accepts(row)


def test_stages_rank_walking_then_the_gait_then_less_feedback() -> None:
    fell = fdb_min_fitness(_row(fell=True, fall_time_s=15.0), 60.0, CRITERION, 0.3, 0.5)
    creeps = fdb_min_fitness(_row(steady_speed_m_s=0.25), 60.0, CRITERION, 0.3, 0.5)
    limps = fdb_min_fitness(_row(lr_r_ankle=0.5), 60.0, CRITERION, 0.3, 0.5)
    keeps = fdb_min_fitness(_row(), 60.0, CRITERION, 0.8, 0.5)
    keeps_less = fdb_min_fitness(_row(), 60.0, CRITERION, 0.4, 0.5)
    assert fell == (1, 0.25) and creeps == (1, 0.5)
    assert limps[0] == 2 and limps[1] < 0
    assert keeps == (3, -0.8) and keeps_less == (3, -0.4)
    assert fell < creeps < limps < keeps < keeps_less  # tuples order lexicographically, as the optimizer does


def test_the_study_config_names_its_stages_from_its_evaluator_module() -> None:
    config = load_config(REPO / "studies" / "cpg_fdb_min_opt" / "fdb_min.toml")
    assert stage_names(config.fitness) == STAGE_NAMES
    summary = {"objective_stage": 3, "objective_value": -0.5}
    assert stage_fitness(summary, config.fitness).stage_name == "feedback"
    with pytest.raises(ValueError, match="expected 1..3"):
        stage_fitness({"objective_stage": 4, "objective_value": 0.0}, config.fitness)
    modulability = load_config(REPO / "studies" / "cpg_speed_coopt" / "modulability.toml")
    assert stage_names(modulability.fitness)[-1] == "steady"


def test_the_committed_study_result_is_its_historys_best_with_its_share() -> None:
    """studies/cpg_fdb_min_opt/best.toml (fdb_min_result.py) is the fittest record of the committed history, and
    its feedback activity is the value the optimizer ranked it by (its walk: docs/cpg.md)."""
    import json

    from reflexwalk.optimize.selection.best_design import best_record
    from reflexwalk.params import load_params

    folder = REPO / "studies" / "cpg_fdb_min_opt"
    config = load_config(folder / "fdb_min.toml")
    records = [json.loads(line) for line in (folder / "history.jsonl").read_text().splitlines()]
    best = best_record(records, stage_names(config.fitness))
    values = load_params(folder / "best.toml")
    assert best["stage"] == 3 and best["value"] == pytest.approx(-feedback_share(values)["all"], abs=1e-12)
    header = (folder / "best.toml").read_text().splitlines()[:6]
    assert f"generation {best['generation']}, candidate {best['index']}" in "\n".join(header)


def test_an_evaluator_objective_without_stage_names_is_refused_in_one_line(tmp_path: Path) -> None:
    from reflexwalk.optimize.config import OptimizeConfigError

    text = (REPO / "studies" / "cpg_fdb_min_opt" / "fdb_min.toml").read_text()
    text = text.replace("reflexwalk.cpg.fdb_min.fdb_min_objective:evaluate", "reflexwalk.optimize.synthetic:evaluate")
    text = text.replace('start = "studies/', f'start = "{REPO}/studies/').replace('scenario = "scenarios/',
                                                                             f'scenario = "{REPO}/scenarios/')
    config = tmp_path / "bad.toml"
    config.write_text(text)
    with pytest.raises(OptimizeConfigError, match="must name its stages in a tuple STAGE_NAMES") as error:
        load_config(config)
    assert "\n" not in str(error.value)


def test_a_walking_evaluator_gets_the_runs_frozen_fmu_copy(tmp_path: Path) -> None:
    """Every evaluator that walks (not only the simulation evaluator) walks the run folder's own FMU copy: the
    project's FMU is rebuilt whenever the C sources change, which once broke a running study's generations."""
    from reflexwalk.optimize.run import Optimization
    from reflexwalk.optimize.simulation_evaluator import FROZEN_FMU

    (tmp_path / "run").mkdir()  # the run creates its folder before it freezes the FMU
    optimization = Optimization(load_config(REPO / "studies" / "cpg_fdb_min_opt" / "fdb_min.toml"), tmp_path / "run")
    optimization._freeze_fmu()
    assert optimization.fmu_path == (tmp_path / "run" / FROZEN_FMU).resolve()
    assert optimization.fmu_path.is_file() and len(optimization.fmu_sha256 or "") == 64
