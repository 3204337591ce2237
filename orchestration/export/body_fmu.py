"""Export the body of one scenario as an FMI 2.0 Co-Simulation FMU (pythonfmu), docs/fmu_walker.md.

The FMU holds body_slave.py (its model), a copy of the mechanics package and the scenario's body
configuration (terrain with the scenario's seed, pushes, initial state, contact law) as JSON: the body of that
scenario, baked in. It needs Python, NumPy and exudyn in the process that loads it (pythonfmu runs the model in
the importer's Python interpreter: fmpy, libcosimpy, ...).
"""

from __future__ import annotations

import dataclasses
import json
import shutil
import sys
import tempfile
import zipfile
from pathlib import Path
from typing import Any
from xml.etree import ElementTree

from ..errors import UserError
from ..scenario import Scenario

BODY_MODEL_NAME = "ReflexwalkBody"
BODY_FMU_REQUIREMENTS = "Python >= 3.11 with numpy and exudyn >= 1.13.6, in the process that loads the FMU"

# The Scenario fields the body FMU (or the SSV of the controller's parameters) represents. A field not named
# here that differs from its default is refused by name (a feature added to scenarios later is refused until
# the exporter learns it).
_REPRESENTED = {"name", "description", "duration_s", "seed", "params_file", "params", "terrain", "pushes",
                "initial", "contact", "source",
                "record"}  # what a trace records: the importing tool records what it wants


class ExportError(UserError):
    """A scenario the exported FMUs cannot represent, or an export argument that cannot work."""


def check_exportable(scenario: Scenario) -> None:
    """ExportError (one line, naming the feature) if the scenario uses what the body FMU cannot represent."""
    where = str(scenario.source or scenario.name)
    if scenario.supraspinal:
        raise ExportError(f"{where}: its [[supraspinal]] schedule (CPG frequency and amplitude over time) cannot be "
                          "exported: the body FMU is the body only and drives no controller input besides the "
                          "sensors; export a scenario without [[supraspinal]] and connect your own source to "
                          "supraspinal.frequency and supraspinal.amplitude")
    default = Scenario(name="", description="", duration_s=1.0, seed=0, params_file=Path(), params={})
    for f in dataclasses.fields(Scenario):
        if f.name not in _REPRESENTED and getattr(scenario, f.name) != getattr(default, f.name):
            raise ExportError(f"{where}: the scenario feature {f.name!r} cannot be represented by the body FMU "
                              "(reflexwalk export knows no way to bake it in)")
    if not scenario.contact.enabled:
        raise ExportError(f"{where} [contact]: enabled = false (a body without ground) cannot be exported: the "
                          "controller FMU's walk needs ground forces")


def body_config_table(scenario: Scenario) -> dict[str, Any]:
    """What the body FMU builds its Mechanics from (body_slave.config_from_json): JSON-friendly."""
    terrain = scenario.terrain
    if hasattr(terrain, "seed"):  # as the master does: the scenario's seed is the terrain's
        terrain = dataclasses.replace(terrain, seed=scenario.seed)
    return {
        "scenario": scenario.name,
        "source": str(scenario.source) if scenario.source else None,
        "terrain": dataclasses.asdict(terrain),
        "pushes": [dataclasses.asdict(p) for p in scenario.pushes],
        "initial": dataclasses.asdict(scenario.initial),
        "contact": dataclasses.asdict(scenario.contact),
    }


_UNITS = ("rad", "rad/s", "N", "N.m", "J", "m", "m/s")
_UNIT_BASE = {"rad": {"rad": "1"}, "rad/s": {"rad": "1", "s": "-1"}, "N": {"kg": "1", "m": "1", "s": "-2"},
              "N.m": {"kg": "1", "m": "2", "s": "-2"}, "J": {"kg": "1", "m": "2", "s": "-2"}, "m": {"m": "1"},
              "m/s": {"m": "1", "s": "-1"}}


def _documentation(folder: Path, scenario: Scenario) -> None:
    folder.mkdir()
    (folder / "index.html").write_text(
        "<html><body><h1>ReflexwalkBody</h1>"
        f"<p>The planar 7-segment Geyer &amp; Herr 2010 body of reflexwalk scenario <b>{scenario.name}</b> on "
        "exudyn: ground contact, ligaments, terrain, pushes and initial state of the scenario, baked in.</p>"
        f"<p>Requirements: {BODY_FMU_REQUIREMENTS}. The binary is pythonfmu's: it runs the model in the "
        "Python interpreter of the importing process (fmpy, libcosimpy).</p>"
        "<p>Inputs: the 6 joint torques of the controller FMU (N m, same names and signs). Outputs: the "
        "controller FMU's 16 sensor inputs (same names), the COM, hip, contact points, segment poses and ground "
        "reaction forces. doStep takes whole milliseconds; step the controller first, then the body, for the "
        "native master's walk bit for bit.</p></body></html>\n", encoding="utf-8")


def _finish_model_description(fmu: Path, scenario: Scenario) -> None:
    """What pythonfmu does not write: the SI unit of every Real (unit definitions and unit attributes), the
    default experiment (the scenario's duration at the 1 ms step) and the dependencies of the outputs."""
    from .body_slave import unit_of

    with zipfile.ZipFile(fmu) as z:
        entries = {info.filename: z.read(info.filename) for info in z.infolist()}
    root = ElementTree.fromstring(entries["modelDescription.xml"])
    definitions = ElementTree.Element("UnitDefinitions")
    for name in _UNITS:
        unit = ElementTree.SubElement(definitions, "Unit", name=name)
        ElementTree.SubElement(unit, "BaseUnit", _UNIT_BASE[name])
    root.insert(list(root).index(root.find("CoSimulation")) + 1, definitions)  # the schema's order
    experiment = root.find("DefaultExperiment")
    if experiment is None:
        experiment = ElementTree.Element("DefaultExperiment")
        root.insert(list(root).index(root.find("ModelVariables")), experiment)
    experiment.attrib.update(startTime="0.0", stopTime=repr(scenario.duration_s), stepSize="0.001")
    for variable in root.iter("ScalarVariable"):
        real = variable.find("Real")
        if real is not None:
            real.set("unit", unit_of(variable.get("name", "")))
    # no direct feedthrough (the outputs are the state after doStep) and initial values from the baked-in
    # initial state alone: dependencies="" on every output, which is also every initial unknown
    structure = root.find("ModelStructure")
    outputs = structure.find("Outputs")
    initial = ElementTree.SubElement(structure, "InitialUnknowns")
    for unknown in outputs:
        unknown.set("dependencies", "")
        ElementTree.SubElement(initial, "Unknown", index=unknown.get("index"), dependencies="")
    ElementTree.indent(root)
    entries["modelDescription.xml"] = ElementTree.tostring(root, encoding="UTF-8", xml_declaration=True)
    with zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in entries.items():
            z.writestr(name, data)


def build_body_fmu(scenario: Scenario, out: Path) -> Path:
    """Write the body FMU of `scenario` to `out` (a .fmu file); ExportError if the scenario cannot be exported.

    Needs pythonfmu (the `ssp` extra of reflexwalk)."""
    check_exportable(scenario)
    try:
        from pythonfmu import FmuBuilder
    except ImportError:
        raise ExportError("the body FMU is built with pythonfmu, which is not installed: "
                          "pip install 'reflexwalk[ssp]' (or pip install pythonfmu)") from None
    from reflexwalk import mechanics

    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="reflexwalk-body-") as tmp:
        stage = Path(tmp)
        script = stage / f"{BODY_MODEL_NAME}.py"
        shutil.copy2(Path(__file__).with_name("body_slave.py"), script)
        package = stage / "reflexwalk_body"
        package.mkdir()
        for source in sorted(Path(mechanics.__file__).parent.glob("*.py")):
            shutil.copy2(source, package / source.name)
        config = stage / "body_config.json"
        config.write_text(json.dumps(body_config_table(scenario), indent=1), encoding="utf-8")
        _documentation(stage / "documentation", scenario)
        try:
            built = FmuBuilder.build_FMU(script, dest=stage / "out", project_files=[package, config],
                                         documentation_folder=stage / "documentation",
                                         canHandleVariableCommunicationStepSize=True)
        finally:  # the builder imports the model from the staging folder: forget it, and its copy of mechanics
            while str(stage) in sys.path:
                sys.path.remove(str(stage))
            for name in [n for n in sys.modules if n == BODY_MODEL_NAME or n.split(".")[0] == "reflexwalk_body"]:
                del sys.modules[name]
        _finish_model_description(Path(built), scenario)
        shutil.move(str(built), out)
    return out
