"""Generators: variable table -> modelDescription.xml, C header, C dispatch table, HTML docs."""

from __future__ import annotations

import hashlib
import html
import math
import os
import time
from importlib import metadata
from pathlib import Path
from xml.sax.saxutils import quoteattr

from .variables import (
    AUTHOR,
    COPYRIGHT,
    DEFAULT_STEP,
    DEFAULT_STOP_TIME,
    ENUMERATIONS,
    INTERNEURONS,
    LICENSE,
    MODEL_DESCRIPTION,
    MODEL_IDENTIFIER,
    MODEL_NAME,
    UNITS,
    Variable,
    value_references,
    variables,
)

GENERATION_TOOL = "reflexwalk.fmu_build"
#: Display units: unit -> (display unit, factor); value in the display unit = factor x value.
DISPLAY_UNITS = {"rad": ("deg", 180.0 / math.pi), "rad/s": ("deg/s", 180.0 / math.pi)}

#: What one communication step means (the same text in index.html and docs/fmu_variables.md).
STEP_SEMANTICS = (
    "Any positive communication step works. The FMU keeps a fixed internal grid (delay.neural_step, default "
    "0.5 ms, with muscle.substeps Euler sub-steps per 1 ms): fmi2DoStep(t, h) advances through every grid point "
    "inside (t, t + h], a grid point within 1e-9 of its index (at most 1e-3 neural steps) of t + h counting as "
    "inside, and holds the outputs in between. So 1 ms steps cross 2 grid points, a 0.3 ms step 0 or 1, and a "
    "2e-13 s step (as OMSimulator takes to land on stopTime) none: a legal no-op. The communication point must be "
    "the end of the previous step; one step may cross at most 2^21 grid points; times must stay within 2^40 "
    "neural steps of 0. Every delay must be a whole number of neural steps; muscle.substeps must give whole "
    "sub-steps per neural step.")


def package_version() -> str:
    """The reflexwalk package version (pyproject.toml), as installed or read from the source tree."""
    try:
        return metadata.version("reflexwalk")
    except metadata.PackageNotFoundError:
        text = (Path(__file__).resolve().parents[1] / "pyproject.toml").read_text()
        return next(line.split('"')[1] for line in text.splitlines() if line.startswith("version"))


def generation_time() -> str:
    """UTC time of generation; SOURCE_DATE_EPOCH (reproducible builds) overrides the clock."""
    epoch = os.environ.get("SOURCE_DATE_EPOCH")
    seconds = int(epoch) if epoch is not None and epoch.isdigit() else int(time.time())
    return time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(seconds))
LOG_CATEGORIES = (
    ("logEvents", "limb-state transitions and initialisation results"),
    ("logStatusError", "every call that returns fmi2Error, with the function, variable and value"),
)


def _number(x: float | int | bool) -> str:
    """Shortest round-trip text of a value, identical in XML and C."""
    if isinstance(x, bool):
        return "true" if x else "false"
    if isinstance(x, int):
        return str(x)
    return repr(float(x))


def interface_text(vs: list[Variable] | None = None) -> str:
    """Canonical text of the interface; its hash is the GUID."""
    vs = variables() if vs is None else vs
    refs = value_references(vs)
    lines = [MODEL_IDENTIFIER, _number(DEFAULT_STEP)]
    for v in vs:
        lines.append("|".join(str(x) for x in (
            v.name, v.type, v.causality, v.variability, refs[v.name], v.unit, v.start, v.min, v.max, v.enumeration)))
    return "\n".join(lines)


def guid(vs: list[Variable] | None = None) -> str:
    """GUID = SHA-256 of the interface text, formatted as a UUID."""
    h = hashlib.sha256(interface_text(vs).encode()).hexdigest()
    return "{" + f"{h[:8]}-{h[8:12]}-{h[12:16]}-{h[16:20]}-{h[20:32]}" + "}"


def model_description(source_files: list[str], vs: list[Variable] | None = None) -> str:
    """The FMI 2.0 modelDescription.xml text."""
    vs = variables() if vs is None else vs
    refs = value_references(vs)
    out = ['<?xml version="1.0" encoding="UTF-8"?>']
    out.append(
        f'<fmiModelDescription fmiVersion="2.0" modelName={quoteattr(MODEL_NAME)} guid="{guid(vs)}" '
        f'description={quoteattr(MODEL_DESCRIPTION)} author={quoteattr(AUTHOR)} '
        f'version={quoteattr(package_version())} copyright={quoteattr(COPYRIGHT)} license={quoteattr(LICENSE)} '
        f'generationTool="{GENERATION_TOOL}" generationDateAndTime="{generation_time()}" '
        f'variableNamingConvention="structured" numberOfEventIndicators="0">')
    out.append(
        f'  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" canHandleVariableCommunicationStepSize="true" '
        'canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true">')
    out.append("    <SourceFiles>")
    for f in source_files:
        out.append(f'      <File name="{f}"/>')
    out.append("    </SourceFiles>")
    out.append("  </CoSimulation>")
    out.append("  <UnitDefinitions>")
    for unit in sorted({v.unit for v in vs if v.unit is not None}):
        exps = UNITS[unit]
        base = " ".join(f'{k}="{e}"' for k, e in exps.items())
        display = ""
        if unit in DISPLAY_UNITS:
            name, factor = DISPLAY_UNITS[unit]
            display = f'<DisplayUnit name="{name}" factor="{_number(factor)}"/>'
        if base:
            out.append(f'    <Unit name="{unit}"><BaseUnit {base}/>{display}</Unit>')
        else:
            out.append(f'    <Unit name="{unit}"/>')
    out.append("  </UnitDefinitions>")
    out.append("  <TypeDefinitions>")
    for type_name in sorted({v.enumeration for v in vs if v.enumeration is not None}):
        text, items = ENUMERATIONS[type_name]
        out.append(f'    <SimpleType name="{type_name}" description={quoteattr(text)}>')
        out.append("      <Enumeration>")
        for item, value, item_text in items:
            out.append(f'        <Item name="{item}" value="{value}" description={quoteattr(item_text)}/>')
        out.append("      </Enumeration>")
        out.append("    </SimpleType>")
    out.append("  </TypeDefinitions>")
    out.append("  <LogCategories>")
    for name, text in LOG_CATEGORIES:
        out.append(f'    <Category name="{name}" description={quoteattr(text)}/>')
    out.append("  </LogCategories>")
    out.append(f'  <DefaultExperiment startTime="0" stopTime="{_number(DEFAULT_STOP_TIME)}" '
               f'stepSize="{_number(DEFAULT_STEP)}"/>')
    out.append("  <ModelVariables>")
    for i, v in enumerate(vs, start=1):
        attrs = (f'name={quoteattr(v.name)} valueReference="{refs[v.name]}" description={quoteattr(v.description)} '
                 f'causality="{v.causality}" variability="{v.variability}"')
        if v.causality == "output":
            attrs += ' initial="calculated"'
        type_attrs = []
        if v.enumeration is not None:
            type_attrs.append(f'declaredType="{v.enumeration}"')
        if v.unit is not None:
            type_attrs.append(f'unit="{v.unit}"')
            if v.unit in DISPLAY_UNITS:
                type_attrs.append(f'displayUnit="{DISPLAY_UNITS[v.unit][0]}"')
        if v.start is not None:
            type_attrs.append(f'start="{_number(v.start)}"')
        if v.min is not None:
            type_attrs.append(f'min="{_number(v.min)}"')
        if v.max is not None:
            type_attrs.append(f'max="{_number(v.max)}"')
        out.append(f"    <!-- {i} -->")
        out.append(f"    <ScalarVariable {attrs}>")
        out.append(f"      <{v.fmi_type} {' '.join(type_attrs)}/>" if type_attrs else f"      <{v.fmi_type}/>")
        out.append("    </ScalarVariable>")
    out.append("  </ModelVariables>")
    out.append("  <ModelStructure>")
    out.append("    <Outputs>")
    outputs = [i for i, v in enumerate(vs, start=1) if v.causality == "output"]
    # No direct feedthrough: outputs change only inside fmi2DoStep (neural delays + 1 ms hold).
    for i in outputs:
        out.append(f'      <Unknown index="{i}" dependencies=""/>')
    out.append("    </Outputs>")
    out.append("    <InitialUnknowns>")
    # At initialisation the outputs are the muscle equilibrium for the inputs and parameters:
    # no dependencies attribute = may depend on every known.
    for i in outputs:
        out.append(f'      <Unknown index="{i}"/>')
    out.append("    </InitialUnknowns>")
    out.append("  </ModelStructure>")
    out.append("</fmiModelDescription>")
    return "\n".join(out) + "\n"


def _c_ident(name: str) -> str:
    return "RW_VR_" + name.upper().replace(".", "_")


def c_header(vs: list[Variable] | None = None) -> str:
    """rw_variables.h: GUID, counts and value-reference macros."""
    vs = variables() if vs is None else vs
    refs = value_references(vs)
    counts = {t: sum(v.type == t for v in vs) for t in ("Real", "Integer", "Boolean")}
    out = ["/* Generated by reflexwalk.fmu_build.generate from fmu_build/variables.py; do not edit. */",
           "#ifndef RW_VARIABLES_H", "#define RW_VARIABLES_H", "", '#include "rw_variable_table.h"', "",
           f'#define RW_MODEL_IDENTIFIER "{MODEL_IDENTIFIER}"', f'#define RW_GUID "{guid(vs)}"',
           f"#define RW_N_REAL {counts['Real']}", f"#define RW_N_INTEGER {counts['Integer']}",
           f"#define RW_N_BOOLEAN {counts['Boolean']}", ""]
    for v in vs:
        out.append(f"#define {_c_ident(v.name)} {refs[v.name]} /* {v.type} */")
    out += ["", "RW_HIDDEN_BEGIN",
            "extern const RwVariable rw_real_variables[RW_N_REAL];",
            "extern const RwVariable rw_integer_variables[RW_N_INTEGER];",
            "extern const RwVariable rw_boolean_variables[RW_N_BOOLEAN];",
            "RW_HIDDEN_END", "", "#endif", ""]
    return "\n".join(out)


_CAUSALITY = {"parameter": "RW_CAUSALITY_PARAMETER", "input": "RW_CAUSALITY_INPUT", "output": "RW_CAUSALITY_OUTPUT"}
_VARIABILITY = {"fixed": "RW_VARIABILITY_FIXED", "tunable": "RW_VARIABILITY_TUNABLE",
                "continuous": "RW_VARIABILITY_CONTINUOUS", "discrete": "RW_VARIABILITY_DISCRETE"}


def _c_double(x: float | int | bool | None, default: str) -> str:
    if x is None:
        return default
    if isinstance(x, bool):
        return "1.0" if x else "0.0"
    text = repr(float(x))
    return text if ("." in text or "e" in text) else text + ".0"


def c_table(vs: list[Variable] | None = None) -> str:
    """rw_variables.c: per-type tables of name, causality, variability, offset, start, min, max."""
    vs = variables() if vs is None else vs
    out = ["/* Generated by reflexwalk.fmu_build.generate from fmu_build/variables.py; do not edit. */",
           "#include <stddef.h>", "", '#include "model.h"', '#include "rw_variables.h"', ""]
    for t, array in (("Real", "rw_real_variables"), ("Integer", "rw_integer_variables"),
                     ("Boolean", "rw_boolean_variables")):
        out.append(f"const RwVariable {array}[RW_N_{t.upper()}] = {{")
        for v in (v for v in vs if v.type == t):
            has_start = v.start is not None
            out.append(
                f'    {{"{v.name}", {_CAUSALITY[v.causality]}, {_VARIABILITY[v.variability]}, '
                f"offsetof(RwModel, {v.c_field}), {1 if has_start else 0}, {_c_double(v.start, '0.0')}, "
                f"{_c_double(v.min, '-RW_HUGE')}, {_c_double(v.max, 'RW_HUGE')}}},")
        out.append("};")
        out.append("")
    return "\n".join(out)


def _type_cell(v: Variable) -> str:
    return f"Enumeration {v.enumeration}" if v.enumeration is not None else v.type


def _unit_cell(v: Variable) -> str:
    if v.unit is None:
        return ""
    return f"{v.unit} (display {DISPLAY_UNITS[v.unit][0]})" if v.unit in DISPLAY_UNITS else v.unit


def _enumeration_rows() -> list[tuple[str, str, str]]:
    """(type, "item = value", description) for every Enumeration type."""
    return [(name, f"{item} = {value}", text) for name, (_, items) in ENUMERATIONS.items()
            for item, value, text in items]


def documentation_html(vs: list[Variable] | None = None) -> str:
    """documentation/index.html: conventions and the complete variable table."""
    vs = variables() if vs is None else vs
    refs = value_references(vs)
    rows = []
    for v in vs:
        cells = (v.name, _type_cell(v), str(refs[v.name]), v.causality, v.variability, _unit_cell(v),
                 "" if v.start is None else _number(v.start), "" if v.min is None else _number(v.min),
                 "" if v.max is None else _number(v.max), v.description)
        rows.append("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in cells) + "</tr>")
    pathway_rows = "".join(
        f"<tr><td>{html.escape(name)}</td><td>{html.escape(effect)}</td><td>{html.escape(law)}</td></tr>"
        for _, name, effect, law in INTERNEURONS)
    enum_rows = "".join(f"<tr><td>{html.escape(a)}</td><td>{html.escape(b)}</td><td>{html.escape(c)}</td></tr>"
                        for a, b, c in _enumeration_rows())
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{MODEL_IDENTIFIER} variables</title>
<style>body{{font-family:sans-serif;max-width:80em;margin:auto}}table{{border-collapse:collapse}}
td,th{{border:1px solid #bbb;padding:2px 6px;font-size:90%}}th{{background:#eee}}</style></head><body>
<h1>{MODEL_IDENTIFIER}</h1>
<p>{html.escape(MODEL_DESCRIPTION)}</p>
<p>GUID <code>{guid(vs)}</code>, version {html.escape(package_version())}, generated by {GENERATION_TOOL}.
FMI 2.0 Co-Simulation. {html.escape(COPYRIGHT)}; license: {html.escape(LICENSE)}.</p>
<h2>Conventions</h2>
<ul>
<li>SI units. Joint angles in the Geyer convention: hip and knee 180 deg (pi) when straight, smaller = flexion;
ankle 90 deg (pi/2) neutral, larger = plantarflexion. Trunk pitch from vertical, forward lean positive.</li>
<li>Output torques are muscle torques only (no ligaments); a positive torque increases the Geyer angle.
Torque of muscle m on joint j: tau = -s_j r_j(phi) F_SE (s = -1 for extensors and plantarflexors).</li>
<li>Vertical ground forces in N (heel + ball); the controller normalises them by reflex.body_weight. A leg is
in contact when its force exceeds reflex.stance_threshold (raw, no filter). Limb states: 0 SW, 1 ST, 2 STend.</li>
<li>Inputs are held over a communication step. Outputs change only inside fmi2DoStep (no direct
feedthrough): on top of the neural delays the master adds one communication step of transport delay.</li>
<li>{html.escape(STEP_SEMANTICS)}</li>
<li>Enumerations (limb states, CPG types, moment-arm models) are Integers on the FMI API: set and get them with
fmi2SetInteger / fmi2GetInteger and the item values below. Angles are in rad with the display unit deg.</li>
<li>Interneuron outputs are X_in before gating; the effect column gives sign, target, gate and delay class.</li>
</ul>
<h2>Interneurons</h2>
<table><tr><th>name (left./right.interneuron.*)</th><th>effect</th><th>activity</th></tr>{pathway_rows}</table>
<h2>Enumerations</h2>
<table><tr><th>type</th><th>item = value</th><th>meaning</th></tr>{enum_rows}</table>
<h2>Variables</h2>
<table><tr><th>name</th><th>type</th><th>vr</th><th>causality</th><th>variability</th><th>unit</th><th>start</th>
<th>min</th><th>max</th><th>description</th></tr>
{chr(10).join(rows)}
</table></body></html>
"""


def _md_cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def variable_counts(vs: list[Variable] | None = None) -> dict[str, int]:
    """How many variables each FMU declares, from the table: ``fmi2`` (ScalarVariables) with its ``Real``,
    ``Integer`` (Enumerations included), ``Enumeration``, ``Boolean``, ``input``, ``output`` and ``parameter``
    shares; ``fmi3`` (``time`` included) and ``fmi3_arrays``."""
    from .generate_fmi3 import fmi3_variables  # noqa: PLC0415 - generate_fmi3 imports this module

    vs = variables() if vs is None else vs
    fvs = fmi3_variables(vs)
    counts = {"fmi2": len(vs), "fmi3": len(fvs) + 1, "fmi3_arrays": sum(fv.is_array for fv in fvs),
              "Enumeration": sum(v.enumeration is not None for v in vs)}
    for key in ("Real", "Integer", "Boolean"):
        counts[key] = sum(v.type == key for v in vs)
    for key in ("input", "output", "parameter"):
        counts[key] = sum(v.causality == key for v in vs)
    return counts


def counts_text(vs: list[Variable] | None = None) -> str:
    """The sentence of docs/fmu_variables.md with the variable counts (tested against the built FMUs)."""
    n = variable_counts(vs)
    return (f"The FMI 2 FMU has {n['fmi2']} variables ({n['Real']} Real, {n['Integer']} Integer of which "
            f"{n['Enumeration']} Enumerations, {n['Boolean']} Boolean; {n['input']} inputs, {n['output']} outputs, "
            f"{n['parameter']} parameters). The FMI 3.0 twin (`reflexwalk build --fmi3`) has {n['fmi3']} variables: "
            f"`time` and {n['fmi3_arrays']} arrays of CPG shape knots included, its own value references "
            "(its documentation/index.html).")


def documentation_markdown(vs: list[Variable] | None = None) -> str:
    """docs/fmu_variables.md: the variable table for readers of the repository (same content as index.html).

    Regenerate with `python -m reflexwalk.fmu_build --docs`; a test keeps the committed file up to date.
    """
    vs = variables() if vs is None else vs
    refs = value_references(vs)
    out = [
        f"# {MODEL_IDENTIFIER}: FMU variables",
        "",
        "Generated from `fmu_build/variables.py` by `python -m reflexwalk.fmu_build --docs`; do not edit by hand.",
        f"GUID `{guid(vs)}`, version {package_version()}. Conventions: docs/conventions.md; the model: "
        "docs/controller.md and docs/cpg.md.",
        "",
        counts_text(vs),
        "",
        f"Communication steps: {STEP_SEMANTICS}",
        "",
        "Enumerations are Integers on the FMI API (fmi2SetInteger / fmi2GetInteger with the item values); angles "
        "are in rad with the display unit deg.",
        "",
        "## Interneurons",
        "",
        "| name (`left.` / `right.interneuron.*`) | effect | activity |",
        "|---|---|---|",
    ]
    out += [f"| `{name}` | {_md_cell(effect)} | {_md_cell(law)} |" for _, name, effect, law in INTERNEURONS]
    out += ["", "## Enumerations", "", "| type | item = value | meaning |", "|---|---|---|"]
    out += [f"| {a} | `{b}` | {_md_cell(c)} |" for a, b, c in _enumeration_rows()]
    out += ["", "## Variables", "",
            "| name | type | vr | causality | variability | unit | start | min | max | description |",
            "|---|---|---|---|---|---|---|---|---|---|"]
    for v in vs:
        cells = (f"`{v.name}`", _type_cell(v), str(refs[v.name]), v.causality, v.variability, _unit_cell(v),
                 "" if v.start is None else _number(v.start), "" if v.min is None else _number(v.min),
                 "" if v.max is None else _number(v.max), _md_cell(v.description))
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out) + "\n"
