"""`reflexwalk export ssp`: the walker as an SSP 1.0 package (docs/fmu_walker.md).

walker.ssp is a zip: SystemStructure.ssd (the system: the controller FMU and the body FMU, a connection for each
of the 16 sensors and the 6 torques, the 1 ms step), resources/NeuromuscularController.fmu,
resources/ReflexwalkBody.fmu (the scenario's body, body_fmu.py) and resources/<scenario>.ssv (the scenario's
controller parameters, bound to the controller).
"""

from __future__ import annotations

import shutil
import tempfile
import zipfile
from pathlib import Path
from typing import Any
from xml.etree import ElementTree

from ..fmu_interface import FmuInterface, read_interface
from ..params import check_params
from ..runs import channels as ch
from ..scenario import EXCHANGE_STEP_S, Scenario
from .body_fmu import BODY_MODEL_NAME, build_body_fmu, check_exportable

SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
OSP = "http://opensimulationplatform.com/SSP/OSPAnnotations"
for _prefix, _uri in (("ssd", SSD), ("ssc", SSC), ("ssv", SSV), ("osp", OSP)):
    ElementTree.register_namespace(_prefix, _uri)

CONTROLLER = "controller"
BODY = "body"
CONTROLLER_FMU = "resources/NeuromuscularController.fmu"
BODY_FMU = f"resources/{BODY_MODEL_NAME}.fmu"

_BASE_UNITS = {"rad": {"rad": "1"}, "rad/s": {"rad": "1", "s": "-1"}, "N": {"kg": "1", "m": "1", "s": "-2"},
               "N.m": {"kg": "1", "m": "2", "s": "-2"}, "J": {"kg": "1", "m": "2", "s": "-2"}, "m": {"m": "1"},
               "m/s": {"m": "1", "s": "-1"}}


def _q(namespace: str, tag: str) -> str:
    return f"{{{namespace}}}{tag}"


def _fmu_variables(fmu: Path) -> list[dict[str, str]]:
    """name, causality, type and unit of every variable of an FMU's model description."""
    with zipfile.ZipFile(fmu) as z:
        root = ElementTree.fromstring(z.read("modelDescription.xml"))
    found = []
    for variable in root.iter("ScalarVariable"):
        kind = next(child for child in variable if child.tag in ("Real", "Integer", "Boolean", "String",
                                                                  "Enumeration"))
        found.append({"name": variable.get("name", ""), "causality": variable.get("causality", "local"),
                      "type": kind.tag, "unit": kind.get("unit", ""), "start": kind.get("start", "")})
    return found


def enumeration_parameters_set(params: dict[str, Any], controller_fmu: Path) -> list[str]:
    """The parameters of `params` that are FMI Enumerations set away from their start value: libcosim ignores
    Enumeration variables (it says so in a warning per variable), so in libcosim these keep their defaults."""
    declared = {v["name"]: v for v in _fmu_variables(controller_fmu)}
    return sorted(name for name, value in params.items()
                  if declared[name]["type"] == "Enumeration" and str(int(value)) != declared[name]["start"])


def _connector(parent: ElementTree.Element, name: str, kind: str, unit: str) -> None:
    connector = ElementTree.SubElement(parent, _q(SSD, "Connector"), name=name, kind=kind)
    real = ElementTree.SubElement(connector, _q(SSC, "Real"))
    if unit:
        real.set("unit", unit)


def parameter_set(params: dict[str, Any], interface: FmuInterface, name: str) -> bytes:
    """The SSV file of a checked parameter set (values by the FMU's declared types)."""
    root = ElementTree.Element(_q(SSV, "ParameterSet"), version="1.0", name=name)
    parameters = ElementTree.SubElement(root, _q(SSV, "Parameters"))
    declared = interface.parameters
    for key in sorted(params):
        value = params[key]
        kind = declared[key].type
        parameter = ElementTree.SubElement(parameters, _q(SSV, "Parameter"), name=key)
        if kind == "Boolean":
            ElementTree.SubElement(parameter, _q(SSV, "Boolean"), value="true" if value else "false")
        elif kind in ("Integer", "Enumeration"):
            ElementTree.SubElement(parameter, _q(SSV, "Integer"), value=str(int(value)))
        else:
            ElementTree.SubElement(parameter, _q(SSV, "Real"), value=repr(float(value)))
    ElementTree.indent(root)
    return ElementTree.tostring(root, encoding="UTF-8", xml_declaration=True)


def system_structure(scenario: Scenario, controller_vars: list[dict[str, str]], body_vars: list[dict[str, str]],
                     ssv_name: str) -> bytes:
    """SystemStructure.ssd: both components, their connectors, every sensor and torque connection, the 1 ms step."""
    root = ElementTree.Element(_q(SSD, "SystemStructureDescription"), version="1.0", name=scenario.name)
    system = ElementTree.SubElement(root, _q(SSD, "System"), name="walker",
                                    description=f"reflexwalk controller FMU + body FMU of scenario {scenario.name}")
    elements = ElementTree.SubElement(system, _q(SSD, "Elements"))
    units: set[str] = set()

    controller = ElementTree.SubElement(elements, _q(SSD, "Component"), name=CONTROLLER,
                                        type="application/x-fmu-sharedlibrary", source=CONTROLLER_FMU)
    connectors = ElementTree.SubElement(controller, _q(SSD, "Connectors"))
    by_name = {v["name"]: v for v in controller_vars}
    for name in ch.FMU_INPUTS:
        _connector(connectors, name, "input", by_name[name]["unit"])
        units.add(by_name[name]["unit"])
    for name in ch.TORQUES:
        _connector(connectors, name, "output", by_name[name]["unit"])
        units.add(by_name[name]["unit"])
    bindings = ElementTree.SubElement(controller, _q(SSD, "ParameterBindings"))
    ElementTree.SubElement(bindings, _q(SSD, "ParameterBinding"), source=f"resources/{ssv_name}")

    body = ElementTree.SubElement(elements, _q(SSD, "Component"), name=BODY, type="application/x-fmu-sharedlibrary",
                                  source=BODY_FMU)
    connectors = ElementTree.SubElement(body, _q(SSD, "Connectors"))
    for v in body_vars:
        if v["causality"] in ("input", "output") and v["type"] == "Real":
            _connector(connectors, v["name"], v["causality"], v["unit"])
            units.add(v["unit"])

    connections = ElementTree.SubElement(system, _q(SSD, "Connections"))
    for name in ch.FMU_INPUTS:
        ElementTree.SubElement(connections, _q(SSD, "Connection"), startElement=BODY, startConnector=name,
                               endElement=CONTROLLER, endConnector=name)
    for name in ch.TORQUES:
        ElementTree.SubElement(connections, _q(SSD, "Connection"), startElement=CONTROLLER, startConnector=name,
                               endElement=BODY, endConnector=name)

    unit_table = ElementTree.SubElement(root, _q(SSD, "Units"))
    for name in sorted(u for u in units if u):
        unit = ElementTree.SubElement(unit_table, _q(SSC, "Unit"), name=name)
        ElementTree.SubElement(unit, _q(SSC, "BaseUnit"), _BASE_UNITS[name])

    experiment = ElementTree.SubElement(root, _q(SSD, "DefaultExperiment"), startTime="0.0",
                                        stopTime=repr(scenario.duration_s))
    annotations = ElementTree.SubElement(experiment, _q(SSD, "Annotations"))
    annotation = ElementTree.SubElement(annotations, _q(SSC, "Annotation"), type="com.opensimulationplatform")
    algorithm = ElementTree.SubElement(annotation, _q(OSP, "Algorithm"))
    ElementTree.SubElement(algorithm, _q(OSP, "FixedStepAlgorithm"), baseStepSize=repr(EXCHANGE_STEP_S))
    ElementTree.indent(root)
    return ElementTree.tostring(root, encoding="UTF-8", xml_declaration=True)


def build_ssp(scenario: Scenario, out: Path, controller_fmu: Path) -> Path:
    """Write the SSP of `scenario` (controller FMU `controller_fmu`, the scenario's body FMU) to `out`."""
    check_exportable(scenario)
    interface = read_interface(controller_fmu)
    source = str(scenario.source or scenario.name)
    params = check_params(scenario.params, interface, f"{scenario.params_file} (via {source})")
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    ssv_name = f"{scenario.name}.ssv"
    with tempfile.TemporaryDirectory(prefix="reflexwalk-ssp-") as tmp:
        body_fmu = build_body_fmu(scenario, Path(tmp) / f"{BODY_MODEL_NAME}.fmu")
        ssd = system_structure(scenario, _fmu_variables(controller_fmu), _fmu_variables(body_fmu), ssv_name)
        partial = Path(tmp) / "walker.ssp"
        with zipfile.ZipFile(partial, "w", zipfile.ZIP_DEFLATED) as z:
            z.writestr("SystemStructure.ssd", ssd)
            z.write(controller_fmu, CONTROLLER_FMU)
            z.write(body_fmu, BODY_FMU)
            z.writestr(f"resources/{ssv_name}", parameter_set(params, interface, scenario.name))
        shutil.move(str(partial), out)
    return out
