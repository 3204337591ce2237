"""Generators: variable table -> modelDescription.xml, C header, C dispatch table, HTML docs."""

from __future__ import annotations

import hashlib
import html
from xml.sax.saxutils import quoteattr

from .variables import (
    DEFAULT_STEP,
    INTERNEURONS,
    MODEL_DESCRIPTION,
    MODEL_IDENTIFIER,
    MODEL_NAME,
    UNITS,
    Variable,
    value_references,
    variables,
)

GENERATION_TOOL = "reflexwalk.fmu_build"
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
            v.name, v.type, v.causality, v.variability, refs[v.name], v.unit, v.start, v.min, v.max)))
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
        f'description={quoteattr(MODEL_DESCRIPTION)} generationTool="{GENERATION_TOOL}" '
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
        out.append(f'    <Unit name="{unit}"><BaseUnit {base}/></Unit>' if base else f'    <Unit name="{unit}"/>')
    out.append("  </UnitDefinitions>")
    out.append("  <LogCategories>")
    for name, text in LOG_CATEGORIES:
        out.append(f'    <Category name="{name}" description={quoteattr(text)}/>')
    out.append("  </LogCategories>")
    out.append(f'  <DefaultExperiment startTime="0" stepSize="{_number(DEFAULT_STEP)}"/>')
    out.append("  <ModelVariables>")
    for i, v in enumerate(vs, start=1):
        attrs = (f'name={quoteattr(v.name)} valueReference="{refs[v.name]}" description={quoteattr(v.description)} '
                 f'causality="{v.causality}" variability="{v.variability}"')
        if v.causality == "output":
            attrs += ' initial="calculated"'
        type_attrs = []
        if v.unit is not None:
            type_attrs.append(f'unit="{v.unit}"')
        if v.start is not None:
            type_attrs.append(f'start="{_number(v.start)}"')
        if v.min is not None:
            type_attrs.append(f'min="{_number(v.min)}"')
        if v.max is not None:
            type_attrs.append(f'max="{_number(v.max)}"')
        out.append(f"    <!-- {i} -->")
        out.append(f"    <ScalarVariable {attrs}>")
        out.append(f"      <{v.type} {' '.join(type_attrs)}/>" if type_attrs else f"      <{v.type}/>")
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


def documentation_html(vs: list[Variable] | None = None) -> str:
    """documentation/index.html: conventions and the complete variable table."""
    vs = variables() if vs is None else vs
    refs = value_references(vs)
    rows = []
    for v in vs:
        cells = (v.name, v.type, str(refs[v.name]), v.causality, v.variability, v.unit or "",
                 "" if v.start is None else _number(v.start), "" if v.min is None else _number(v.min),
                 "" if v.max is None else _number(v.max), v.description)
        rows.append("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in cells) + "</tr>")
    pathway_rows = "".join(
        f"<tr><td>{html.escape(name)}</td><td>{html.escape(effect)}</td><td>{html.escape(law)}</td></tr>"
        for _, name, effect, law in INTERNEURONS)
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{MODEL_IDENTIFIER} variables</title>
<style>body{{font-family:sans-serif;max-width:80em;margin:auto}}table{{border-collapse:collapse}}
td,th{{border:1px solid #bbb;padding:2px 6px;font-size:90%}}th{{background:#eee}}</style></head><body>
<h1>{MODEL_IDENTIFIER}</h1>
<p>{html.escape(MODEL_DESCRIPTION)}</p>
<p>GUID <code>{guid(vs)}</code>, generated by {GENERATION_TOOL}. FMI 2.0 Co-Simulation.</p>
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
<li>The communication step must be a whole multiple of delay.neural_step (default 0.5 ms); every delay must be
a whole number of neural steps; muscle.substeps are per 1 ms and must give whole sub-steps per neural step.</li>
<li>Interneuron outputs are X_in before gating; the effect column gives sign, target, gate and delay class.</li>
</ul>
<h2>Interneurons</h2>
<table><tr><th>name (left./right.interneuron.*)</th><th>effect</th><th>activity</th></tr>{pathway_rows}</table>
<h2>Variables</h2>
<table><tr><th>name</th><th>type</th><th>vr</th><th>causality</th><th>variability</th><th>unit</th><th>start</th>
<th>min</th><th>max</th><th>description</th></tr>
{chr(10).join(rows)}
</table></body></html>
"""


def _md_cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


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
        f"GUID `{guid(vs)}`. Conventions: docs/conventions.md; the model: docs/controller.md and docs/cpg.md.",
        "",
        "## Interneurons",
        "",
        "| name (`left.` / `right.interneuron.*`) | effect | activity |",
        "|---|---|---|",
    ]
    out += [f"| `{name}` | {_md_cell(effect)} | {_md_cell(law)} |" for _, name, effect, law in INTERNEURONS]
    out += ["", "## Variables", "",
            "| name | type | vr | causality | variability | unit | start | min | max | description |",
            "|---|---|---|---|---|---|---|---|---|---|"]
    for v in vs:
        cells = (f"`{v.name}`", v.type, str(refs[v.name]), v.causality, v.variability, v.unit or "",
                 "" if v.start is None else _number(v.start), "" if v.min is None else _number(v.min),
                 "" if v.max is None else _number(v.max), _md_cell(v.description))
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out) + "\n"
