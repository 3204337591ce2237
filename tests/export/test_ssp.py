"""`reflexwalk export ssp`: an SSP 1.0 package that validates against the SSP schemas, reads back with
pyssp-standard, and walks in libcosim (docs/fmu_walker.md)."""

from __future__ import annotations

import zipfile
from pathlib import Path

import pytest

from reflexwalk.export.ssp import build_ssp
from reflexwalk.runs import channels as ch
from reflexwalk.scenario import Scenario

pytest.importorskip("pyssp_standard", reason="pyssp-standard reads the SSP back (pip install 'reflexwalk[ssp]')")

STEP_NS = 1_000_000


@pytest.fixture(scope="module")
def walker_ssp(tmp_path_factory: pytest.TempPathFactory, walk_flat: Scenario, controller_fmu: Path) -> Path:
    return build_ssp(walk_flat, tmp_path_factory.mktemp("ssp") / "walker.ssp", controller_fmu)


def test_the_package_holds_the_system_both_fmus_and_the_parameter_set(walker_ssp: Path) -> None:
    with zipfile.ZipFile(walker_ssp) as z:
        assert set(z.namelist()) == {"SystemStructure.ssd", "resources/NeuromuscularController.fmu",
                                     "resources/ReflexwalkBody.fmu", "resources/walk_flat.ssv"}


def test_it_validates_against_the_ssp_schemas_and_reads_back(walker_ssp: Path, walk_flat: Scenario) -> None:
    from pyssp_standard.ssp import SSP

    with SSP(walker_ssp, mode="r") as ssp:
        ssd = ssp.system_structure
        ssd.__check_compliance__()  # xmlschema against SystemStructureDescription.xsd (SSP 1.0); raises if not
        connections = {(c.start_element, c.start_connector, c.end_element, c.end_connector)
                       for c in ssd.connections()}
        assert connections == ({("body", n, "controller", n) for n in ch.FMU_INPUTS}
                               | {("controller", n, "body", n) for n in ch.TORQUES})
        assert ssd.default_experiment.stop_time == walk_flat.duration_s
        [ssv] = ssp.ssv
        ssv.__check_compliance__()
        values = {p["name"]: p for p in ssv.parameters}
        assert set(values) == set(walk_flat.params)


def test_libcosim_walks_it_three_seconds_upright_and_forward(walker_ssp: Path) -> None:
    """libcosim's fixed-step algorithm steps both FMUs in parallel, so the torques reach the body one step later
    than in the native master (docs/fmu_walker.md): the same gait, not the same bits."""
    pytest.importorskip("libcosimpy")
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.ERROR)
    execution = CosimExecution.from_ssp_file(ssp_path=str(walker_ssp))
    index = {info.name.decode(): info.index for info in execution.slave_infos()}
    refs = {v.name.decode(): v.reference for v in execution.slave_variables(index["body"])}
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer=observer)
    names = ["body.hip.height", "body.com.x", "body.com.vx"]
    lowest = 10.0
    for target in range(100, 3001, 100):  # 3 s, watched every 0.1 s
        assert execution.simulate_until(target_time=target * STEP_NS)
        height, com_x, com_vx = observer.last_real_values(index["body"], [refs[n] for n in names])
        lowest = min(lowest, height)
    assert lowest > 0.8
    assert com_x > 3.0 and com_vx > 0.5
