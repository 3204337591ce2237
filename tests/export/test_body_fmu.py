"""The body FMU (pythonfmu): valid for fmpy and fmutool, and coupled to the controller FMU by a small fmpy master
it walks the native master's walk bit for bit (docs/fmu_walker.md)."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from export_coupling import CouplingError, run_coupled
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from reflexwalk.export.body_fmu import ExportError, build_body_fmu
from reflexwalk.fmu_interface import read_interface
from reflexwalk.params import check_params
from reflexwalk.runs import channels as ch
from reflexwalk.scenario import Scenario, SupraspinalPoint, load_scenario
from reflexwalk.simulation import simulate

ROOT = Path(__file__).resolve().parents[2]


def test_the_body_fmu_passes_fmpy_validation(body_fmu: Path) -> None:
    assert validate_fmu(str(body_fmu)) == []


def test_the_body_fmu_passes_the_fmutool_checker(body_fmu: Path) -> None:
    fmutool = Path(sys.executable).with_name("fmutool")
    if not fmutool.exists():
        pytest.skip("fmu-manipulation-toolbox is not installed")
    out = subprocess.run([str(fmutool), "-input", str(body_fmu), "-check"], capture_output=True, text=True,
                         timeout=120)
    text = out.stdout + out.stderr
    assert "seems to be compliant with FMI-2.0" in text, text
    assert "No semantic error" in text, text


def test_its_interface_is_the_controllers(body_fmu: Path, controller_fmu: Path) -> None:
    """Inputs: the controller's torques; outputs: every body input of the controller; same names and units."""
    body = {v.name: v for v in read_model_description(str(body_fmu)).modelVariables}
    ctrl = {v.name: v for v in read_model_description(str(controller_fmu)).modelVariables}
    assert [n for n, v in body.items() if v.causality == "input"] == ch.TORQUES
    for name in ch.TORQUES:
        assert ctrl[name].causality == "output" and body[name].unit == ctrl[name].unit
    for name in ch.FMU_INPUTS:
        assert body[name].causality == "output" and ctrl[name].causality == "input"
        assert body[name].unit == ctrl[name].unit, name
    assert {"body.com.x", "body.com.vx", "left.ground_force_x", "body.hip.height"} <= set(body)


def _params(scenario: Scenario, controller_fmu: Path) -> dict:
    return check_params(scenario.params, read_interface(controller_fmu), "test")


def test_coupled_by_fmpy_it_walks_the_native_masters_walk_bit_for_bit(body_fmu: Path, controller_fmu: Path,
                                                                      walk_flat: Scenario) -> None:
    """2 s of walk_flat: controller FMU + body FMU, sensors at t_n -> controller doStep -> torques -> body doStep,
    against simulate(master="python"). The master's trace row n + 1 holds the inputs and torques of step n."""
    scenario = dataclasses.replace(walk_flat, duration_s=2.0)
    reference = simulate(scenario, master="python").trace
    run = run_coupled(controller_fmu, body_fmu, _params(scenario, controller_fmu), scenario.n_steps,
                      extra=["body.com.x", "body.com.vx", "body.hip.height"])
    n = scenario.n_steps
    assert np.array_equal(run.sensors, reference.values[1:n + 1, [reference.names.index(c) for c in ch.FMU_INPUTS]])
    assert np.array_equal(run.torques, reference.values[1:n + 1, [reference.names.index(c) for c in ch.TORQUES]])
    assert np.array_equal(run.outputs["body.com.x"], reference.values[:n, reference.names.index("body.com.x")])
    assert run.outputs["body.hip.height"].min() > 0.8
    assert run.outputs["body.com.x"][-1] > 2.0  # 2 s at about 1.3 m/s


def test_a_wrong_connection_meets_the_controllers_range_check(body_fmu: Path, controller_fmu: Path,
                                                              walk_flat: Scenario) -> None:
    """The vertical ground force (about 800 N) wired to the hip angle: the controller refuses it, with a log line
    naming the input, instead of a silent fall."""
    connect = {name: name for name in ch.FMU_INPUTS} | {"left.hip.angle": "left.ground_force"}
    with pytest.raises(CouplingError) as failure:
        run_coupled(controller_fmu, body_fmu, _params(walk_flat, controller_fmu), 10, connect=connect)
    log = str(failure.value)
    assert "left.hip.angle" in log and "outside its range" in log, log


def test_a_supraspinal_schedule_is_refused_by_name(tmp_path: Path, walk_flat: Scenario) -> None:
    scenario = dataclasses.replace(walk_flat, supraspinal=(SupraspinalPoint(0.0, 1.0, 1.0),))
    with pytest.raises(ExportError, match=r"\[\[supraspinal\]\]"):
        build_body_fmu(scenario, tmp_path / "body.fmu")
    assert not (tmp_path / "body.fmu").exists()


def test_the_scenario_is_baked_in(tmp_path: Path) -> None:
    """Terrain (with the scenario's seed), pushes and initial state travel in the FMU's body_config.json."""
    import json
    import zipfile

    scenario = load_scenario(ROOT / "scenarios" / "walk_slopes_pushes.toml")
    fmu = build_body_fmu(scenario, tmp_path / "body.fmu")
    with zipfile.ZipFile(fmu) as z:
        table = json.loads(z.read("resources/body_config.json"))
    assert table["terrain"]["kind"] == scenario.terrain.kind
    assert table["terrain"]["seed"] == scenario.seed
    assert [p["force_n"] for p in table["pushes"]] == [p.force_n for p in scenario.pushes]
    assert table["initial"]["forward_speed_mps"] == scenario.initial.forward_speed_mps


def test_a_body_without_ground_is_refused_by_name(walk_flat: Scenario) -> None:
    from reflexwalk.export.body_fmu import check_exportable

    scenario = dataclasses.replace(walk_flat, contact=dataclasses.replace(walk_flat.contact, enabled=False))
    with pytest.raises(ExportError, match=r"\[contact\]: enabled = false"):
        check_exportable(scenario)


def test_a_scenario_feature_the_exporter_does_not_know_is_refused_by_its_name(walk_flat: Scenario,
                                                                             monkeypatch: pytest.MonkeyPatch) -> None:
    """A Scenario field added later, set away from its default, is refused until the exporter learns it (here the
    pushes stand in for such a field)."""
    from reflexwalk.export import body_fmu
    from reflexwalk.mechanics import Push

    monkeypatch.setattr(body_fmu, "_REPRESENTED", body_fmu._REPRESENTED - {"pushes"})
    body_fmu.check_exportable(walk_flat)  # at its default: nothing to represent
    with pytest.raises(ExportError, match="the scenario feature 'pushes' cannot be represented"):
        body_fmu.check_exportable(dataclasses.replace(walk_flat, pushes=(Push(50.0, 1.0, 0.1),)))
