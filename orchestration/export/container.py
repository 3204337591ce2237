"""`reflexwalk export fmu`: the whole walker as one FMI 2.0 container FMU (docs/fmu_walker.md).

fmu-manipulation-toolbox's FMU container holds the controller FMU and the scenario's body FMU and steps them
inside at 1 ms in sequence, controller first: the body's sensors at t_n into the controller, its doStep, its
torques into the body, the body's doStep; the order of the native master (docs/conventions.md), so the
container walks the master's walk. The scenario's controller parameters are start values inside the container.
Outputs: every body output (trunk, COM, ground forces, joint angles, ...), the 6 torques, the limb states and the
metabolic energy, by their names; inputs: the controller's supraspinal.frequency and supraspinal.amplitude.
"""

from __future__ import annotations

import logging
import shutil
import tempfile
import zipfile
from pathlib import Path

from ..fmu_interface import read_interface
from ..params import check_params
from ..runs import channels as ch
from ..scenario import EXCHANGE_STEP_S, Scenario
from .body_fmu import BODY_MODEL_NAME, ExportError, build_body_fmu, check_exportable
from .ssp import _fmu_variables

CONTROLLER_FMU = "NeuromuscularController.fmu"
BODY_FMU = f"{BODY_MODEL_NAME}.fmu"


def _start_value(value: float | int | bool) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(value)


_INIT_ORDER_LINE = "# Initialization order of the embedded FMU's"


def _initialize_body_first(container: Path) -> None:
    """The body leaves initialization first, then the controller, with the body's initial sensors.

    The controller computes its initial muscle state from its inputs when it leaves initialization (the master's
    _initialize sets them to the body's sensors at t = 0). The container's builder sees a loop of links
    (controller <-> body) and cuts it before its first FMU, the controller, which would then start from inputs
    of zero (a fall within 0.2 s: measured). Its configuration (resources/container.txt, the line after
    _INIT_ORDER_LINE) gives the initialization order apart from the stepping order: 1 0, the body first."""
    with zipfile.ZipFile(container) as z:
        entries = {info.filename: z.read(info.filename) for info in z.infolist()}
    lines = entries["resources/container.txt"].decode("utf-8").split("\n")
    at = lines.index(_INIT_ORDER_LINE) + 1
    if lines[at].split() != ["0", "1"]:
        raise ExportError(f"fmu-manipulation-toolbox wrote an unexpected initialization order {lines[at]!r}")
    lines[at] = "1 0"
    entries["resources/container.txt"] = "\n".join(lines).encode("utf-8")
    with zipfile.ZipFile(container, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in entries.items():
            z.writestr(name, data)


def build_container_fmu(scenario: Scenario, out: Path, controller_fmu: Path) -> Path:
    """Write the container FMU of `scenario` to `out`. Needs fmu-manipulation-toolbox (the `ssp` extra)."""
    check_exportable(scenario)
    try:
        from fmu_manipulation_toolbox.assembly import AssemblyNode
    except ImportError:
        raise ExportError("the container FMU is built with fmu-manipulation-toolbox, which is not installed: "
                          "pip install 'reflexwalk[ssp]' (or pip install fmu-manipulation-toolbox)") from None
    interface = read_interface(controller_fmu)
    source = str(scenario.source or scenario.name)
    params = check_params(scenario.params, interface, f"{scenario.params_file} (via {source})")
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="reflexwalk-container-") as tmp:
        folder = Path(tmp)
        shutil.copy2(controller_fmu, folder / CONTROLLER_FMU)
        body = build_body_fmu(scenario, folder / BODY_FMU)
        node = AssemblyNode("walker.fmu", step_size=EXCHANGE_STEP_S, sequential=True, auto_link=False,
                            auto_input=False, auto_output=False)
        node.add_fmu(CONTROLLER_FMU)  # first: the order of the exchange step
        node.add_fmu(BODY_FMU)
        for name in ch.FMU_INPUTS:
            node.add_link(BODY_FMU, name, CONTROLLER_FMU, name)
        for name in ch.TORQUES:
            node.add_link(CONTROLLER_FMU, name, BODY_FMU, name)
            node.add_output(CONTROLLER_FMU, name, name)
        for variable in _fmu_variables(body):
            if variable["causality"] == "output":
                node.add_output(BODY_FMU, variable["name"], variable["name"])
        for name in ch.SUPRASPINAL_INPUTS:  # omega and mu of the CPGs: 0 (not driven) unless the importer sets them
            node.add_input(name, CONTROLLER_FMU, name)
        for name in ch.LIMB_STATES:
            node.add_output(CONTROLLER_FMU, name, name)
        node.add_output(CONTROLLER_FMU, ch.METABOLIC_ENERGY, ch.METABOLIC_ENERGY)
        for name, value in sorted(params.items()):
            node.add_start_value(CONTROLLER_FMU, name, _start_value(value))
        toolbox_log = logging.getLogger("fmu_manipulation_toolbox")
        level = toolbox_log.level
        toolbox_log.setLevel(logging.ERROR)  # its warnings are about what this module does on purpose (above)
        try:
            node.make_fmu(folder)
        finally:
            toolbox_log.setLevel(level)
        _initialize_body_first(folder / "walker.fmu")
        shutil.move(str(folder / "walker.fmu"), out)
    return out
