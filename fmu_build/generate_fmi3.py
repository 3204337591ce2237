"""Generators of the FMI 3.0 Co-Simulation twin from the same variable table (fmu_build/variables.py).

The FMI 3 interface has one value-reference space for all types. Each FMI 3 variable is a scalar of the
FMI 2 table, or an array of consecutive scalars of one type: the CPG shapes ``cpg.<pathway>.shape.kNN``
(80 knots each) become one Float64 array ``cpg.<pathway>.shape`` with ``<Dimension start="80"/>``, which
is how a reader thinks of them. ``rw_fmi3_variables.c`` maps every FMI 3 value reference to its type,
the index of its first element in the FMI 2 per-type table (rw_variables.c) and its element count, so
the FMI 3 glue reuses the offsets, start values and ranges of the FMI 2 table.
"""

from __future__ import annotations

import html
import re
from dataclasses import dataclass
from xml.sax.saxutils import quoteattr

from .generate import (
    DISPLAY_UNITS,
    GENERATION_TOOL,
    STEP_SEMANTICS,
    _enumeration_rows,
    _number,
    _unit_cell,
    generation_time,
    guid,
    package_version,
)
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

FMI3_TYPES = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "Enumeration": "Enumeration"}
#: C type codes; an FMI 3 Enumeration is read and written with fmi3GetInt64 / fmi3SetInt64 (FMI 3.0, 2.4.7.4)
_C_TYPES = {"Real": "RW3_FLOAT64", "Integer": "RW3_INT32", "Boolean": "RW3_BOOLEAN", "Enumeration": "RW3_ENUMERATION"}
_ARRAY_ELEMENT = re.compile(r"^(?P<base>.+\.shape)\.k(?P<k>\d+)$")
LOG_CATEGORIES = (
    ("logEvents", "limb-state transitions and initialisation results"),
    ("logStatusError", "every call that returns fmi3Error, with the function, variable and value"),
)


@dataclass(frozen=True)
class Fmi3Variable:
    """One FMI 3 variable: ``elements`` consecutive scalars of the FMI 2 table (one for a scalar)."""

    name: str
    elements: tuple[Variable, ...]
    first_index: int  # index of elements[0] in the FMI 2 table of its type (= its FMI 2 value reference)

    @property
    def is_array(self) -> bool:
        return len(self.elements) > 1

    @property
    def head(self) -> Variable:
        return self.elements[0]


def fmi3_variables(vs: list[Variable] | None = None, arrays: bool = True) -> list[Fmi3Variable]:
    """The FMI 3 variables in table order; value reference = position in this list. With ``arrays`` False
    every FMI 2 scalar stays a scalar (the scalar variant for importers that cannot read arrays)."""
    vs = variables() if vs is None else vs
    refs = value_references(vs)
    out: list[Fmi3Variable] = []
    i = 0
    while i < len(vs):
        v = vs[i]
        m = _ARRAY_ELEMENT.match(v.name) if arrays else None
        if m is None or int(m.group("k")) != 0:
            out.append(Fmi3Variable(v.name, (v,), refs[v.name]))
            i += 1
            continue
        group = [v]
        while i + len(group) < len(vs):
            w = vs[i + len(group)]
            mw = _ARRAY_ELEMENT.match(w.name)
            if mw is None or mw.group("base") != m.group("base") or int(mw.group("k")) != len(group):
                break
            group.append(w)
        same = all((w.fmi_type, w.causality, w.variability, w.unit, w.min, w.max)
                   == (v.fmi_type, v.causality, v.variability, v.unit, v.min, v.max) for w in group)
        consecutive = all(refs[w.name] == refs[v.name] + k for k, w in enumerate(group))
        if not (same and consecutive):
            raise ValueError(f"{m.group('base')}: array elements differ in type/range or are not consecutive")
        out.append(Fmi3Variable(m.group("base"), tuple(group), refs[v.name]))
        i += len(group)
    return out


def _description(fv: Fmi3Variable) -> str:
    if not fv.is_array:
        return fv.head.description
    n = len(fv.elements)
    text = re.sub(r"g\(theta = 0/\d+\)", f"g(theta = k/{n}) for k = 0 .. {n - 1}", fv.head.description)
    return text


def model_description(source_files: list[str], vs: list[Variable] | None = None, arrays: bool = True) -> str:
    """The FMI 3.0 modelDescription.xml text (instantiationToken = the FMI 2 GUID)."""
    vs = variables() if vs is None else vs
    fvs = fmi3_variables(vs, arrays)
    del source_files  # FMI 3 lists sources in sources/buildDescription.xml (build_description)
    out = ['<?xml version="1.0" encoding="UTF-8"?>']
    out.append(
        f'<fmiModelDescription fmiVersion="3.0" modelName={quoteattr(MODEL_NAME)} '
        f'instantiationToken="{guid(vs)}" description={quoteattr(MODEL_DESCRIPTION)} author={quoteattr(AUTHOR)} '
        f'version={quoteattr(package_version())} copyright={quoteattr(COPYRIGHT)} license={quoteattr(LICENSE)} '
        f'generationTool="{GENERATION_TOOL}" generationDateAndTime="{generation_time()}" '
        'variableNamingConvention="structured">')
    out.append(
        f'  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" canHandleVariableCommunicationStepSize="true" '
        'canGetAndSetFMUState="true" canSerializeFMUState="true" hasEventMode="false" '
        'providesIntermediateUpdate="false" canReturnEarlyAfterIntermediateUpdate="false" '
        'maxOutputDerivativeOrder="0"/>')
    out.append("  <UnitDefinitions>")
    for unit in sorted({v.unit for v in vs if v.unit is not None}):
        base = " ".join(f'{k}="{e}"' for k, e in UNITS[unit].items())
        display = ""
        if unit in DISPLAY_UNITS:
            name, factor = DISPLAY_UNITS[unit]
            display = f'<DisplayUnit name="{name}" factor="{_number(factor)}"/>'
        unit_xml = f'<Unit name="{unit}"><BaseUnit {base}/>{display}</Unit>' if base else f'<Unit name="{unit}"/>'
        out.append("    " + unit_xml)
    out.append("  </UnitDefinitions>")
    used = sorted({v.enumeration for v in vs if v.enumeration is not None})
    if used:
        out.append("  <TypeDefinitions>")
        for type_name in used:
            text, items = ENUMERATIONS[type_name]
            out.append(f'    <EnumerationType name="{type_name}" description={quoteattr(text)}>')
            for item, value, item_text in items:
                out.append(f'      <Item name="{item}" value="{value}" description={quoteattr(item_text)}/>')
            out.append("    </EnumerationType>")
        out.append("  </TypeDefinitions>")
    out.append("  <LogCategories>")
    for name, text in LOG_CATEGORIES:
        out.append(f'    <Category name="{name}" description={quoteattr(text)}/>')
    out.append("  </LogCategories>")
    out.append(f'  <DefaultExperiment startTime="0" stopTime="{_number(DEFAULT_STOP_TIME)}" '
               f'stepSize="{_number(DEFAULT_STEP)}"/>')
    out.append("  <ModelVariables>")
    out.append('    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" '
               'unit="s" description="simulation time"/>')
    for vr, fv in enumerate(fvs, start=1):
        v = fv.head
        attrs = [f"name={quoteattr(fv.name)}", f'valueReference="{vr}"', f"description={quoteattr(_description(fv))}",
                 f'causality="{v.causality}"', f'variability="{v.variability}"']
        if v.causality == "output":
            attrs.append('initial="calculated"')
        if v.enumeration is not None:
            attrs.append(f'declaredType="{v.enumeration}"')
        if v.unit is not None and v.type == "Real":
            attrs.append(f'unit="{v.unit}"')
            if v.unit in DISPLAY_UNITS:
                attrs.append(f'displayUnit="{DISPLAY_UNITS[v.unit][0]}"')
        if v.min is not None and v.type != "Boolean":
            attrs.append(f'min="{_number(v.min)}"')
        if v.max is not None and v.type != "Boolean":
            attrs.append(f'max="{_number(v.max)}"')
        if v.start is not None:
            attrs.append(f'start="{" ".join(_number(w.start) for w in fv.elements)}"')
        tag = FMI3_TYPES[v.fmi_type]
        if fv.is_array:
            out.append(f"    <{tag} {' '.join(attrs)}>")
            out.append(f'      <Dimension start="{len(fv.elements)}"/>')
            out.append(f"    </{tag}>")
        else:
            out.append(f"    <{tag} {' '.join(attrs)}/>")
    out.append("  </ModelVariables>")
    out.append("  <ModelStructure>")
    outputs = [vr for vr, fv in enumerate(fvs, start=1) if fv.head.causality == "output"]
    # No direct feedthrough: outputs change only inside fmi3DoStep (neural delays + step hold).
    for vr in outputs:
        out.append(f'    <Output valueReference="{vr}" dependencies=""/>')
    # At initialisation the outputs are the muscle equilibrium for the inputs and parameters.
    for vr in outputs:
        out.append(f'    <InitialUnknown valueReference="{vr}"/>')
    out.append("  </ModelStructure>")
    out.append("</fmiModelDescription>")
    return "\n".join(out) + "\n"


def build_description(source_files: list[str]) -> str:
    """sources/buildDescription.xml (FMI 3.0, section 2.5.1.5): one build configuration of the C sources."""
    files = "\n".join(f'      <SourceFile name="{f}"/>' for f in source_files)
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<fmiBuildDescription fmiVersion="3.0">
  <BuildConfiguration modelIdentifier="{MODEL_IDENTIFIER}">
    <SourceFileSet language="C99">
{files}
    </SourceFileSet>
  </BuildConfiguration>
</fmiBuildDescription>
"""


def c_header(vs: list[Variable] | None = None, arrays: bool = True) -> str:
    """rw_fmi3_variables.h: the count and layout of the FMI 3 value-reference table."""
    fvs = fmi3_variables(vs, arrays)
    return f"""/* Generated by reflexwalk.fmu_build.generate_fmi3 from fmu_build/variables.py; do not edit. */
#ifndef RW_FMI3_VARIABLES_H
#define RW_FMI3_VARIABLES_H

#include "rw_variables.h"

/* FMI 3 value references 1 .. RW3_N_VARIABLES (0 is the independent variable time). */
#define RW3_N_VARIABLES {len(fvs)}

/* RW3_ENUMERATION: an Integer of the FMI 2 table declared as an FMI 3 Enumeration (fmi3Get/SetInt64) */
enum {{ RW3_FLOAT64 = 0, RW3_INT32, RW3_BOOLEAN, RW3_ENUMERATION }};

typedef struct {{
    int type;    /* RW3_FLOAT64 -> rw_real_variables, RW3_INT32 and RW3_ENUMERATION -> rw_integer_variables,
                  * RW3_BOOLEAN -> rw_boolean_variables */
    int first;   /* index of the first element in that table */
    int count;   /* number of elements: 1 for a scalar */
}} Rw3Variable;

RW_HIDDEN_BEGIN
extern const Rw3Variable rw3_variables[RW3_N_VARIABLES + 1];
RW_HIDDEN_END

#endif
"""


def c_table(vs: list[Variable] | None = None, arrays: bool = True) -> str:
    """rw_fmi3_variables.c: for each FMI 3 value reference its type, first FMI 2 table index and count."""
    fvs = fmi3_variables(vs, arrays)
    rows = ["    {RW3_FLOAT64, -1, 1}, /* 0: time (the instance's communication time) */"]
    for vr, fv in enumerate(fvs, start=1):
        entry = f"{{{_C_TYPES[fv.head.fmi_type]}, {fv.first_index}, {len(fv.elements)}}}"
        rows.append(f"    {entry}, /* {vr}: {fv.name} */")
    body = "\n".join(rows)
    return f"""/* Generated by reflexwalk.fmu_build.generate_fmi3 from fmu_build/variables.py; do not edit. */
#include "rw_fmi3_variables.h"

const Rw3Variable rw3_variables[RW3_N_VARIABLES + 1] = {{
{body}
}};
"""


def _fmi3_type_cell(fv: Fmi3Variable) -> str:
    v = fv.head
    if v.enumeration is not None:
        return f"Enumeration {v.enumeration} (fmi3GetInt64 / fmi3SetInt64)"
    return FMI3_TYPES[v.type] + (f"[{len(fv.elements)}]" if fv.is_array else "")


def documentation_html(vs: list[Variable] | None = None, arrays: bool = True) -> str:
    """documentation/index.html of the FMI 3 twin: its own variables, FMI 3 types and value references."""
    vs = variables() if vs is None else vs
    fvs = fmi3_variables(vs, arrays)
    rows = ["<tr><td>time</td><td>Float64</td><td>0</td><td>independent</td><td>continuous</td><td>s</td>"
            "<td></td><td></td><td></td><td>simulation time (the instance's communication time)</td></tr>"]
    for vr, fv in enumerate(fvs, start=1):
        v = fv.head
        cells = (fv.name, _fmi3_type_cell(fv), str(vr), v.causality, v.variability, _unit_cell(v),
                 "" if v.start is None else _number(v.start), "" if v.min is None else _number(v.min),
                 "" if v.max is None else _number(v.max), _description(fv))
        rows.append("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in cells) + "</tr>")
    pathway_rows = "".join(
        f"<tr><td>{html.escape(name)}</td><td>{html.escape(effect)}</td><td>{html.escape(law)}</td></tr>"
        for _, name, effect, law in INTERNEURONS)
    enum_rows = "".join(f"<tr><td>{html.escape(a)}</td><td>{html.escape(b)}</td><td>{html.escape(c)}</td></tr>"
                        for a, b, c in _enumeration_rows())
    semantics = STEP_SEMANTICS.replace("fmi2DoStep", "fmi3DoStep")
    n_arrays = sum(fv.is_array for fv in fvs)
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{MODEL_IDENTIFIER} (FMI 3.0) variables</title>
<style>body{{font-family:sans-serif;max-width:80em;margin:auto}}table{{border-collapse:collapse}}
td,th{{border:1px solid #bbb;padding:2px 6px;font-size:90%}}th{{background:#eee}}</style></head><body>
<h1>{MODEL_IDENTIFIER} (FMI 3.0 Co-Simulation{"" if arrays else ", scalar variables only"})</h1>
<p>{html.escape(MODEL_DESCRIPTION)}</p>
<p>instantiationToken <code>{guid(vs)}</code>, version {html.escape(package_version())}, generated by
{GENERATION_TOOL}. FMI 3.0 Co-Simulation. {html.escape(COPYRIGHT)}; license: {html.escape(LICENSE)}.</p>
<p>{len(fvs) + 1} variables (<code>time</code> included, {n_arrays} of them arrays); value references are those of
this FMU's modelDescription.xml, not the FMI 2 FMU's.</p>
<h2>Conventions</h2>
<ul>
<li>SI units. Joint angles in the Geyer convention: hip and knee 180 deg (pi) when straight, smaller = flexion;
ankle 90 deg (pi/2) neutral, larger = plantarflexion. Trunk pitch from vertical, forward lean positive.</li>
<li>Output torques are muscle torques only (no ligaments); a positive torque increases the Geyer angle.</li>
<li>Limb states: 0 SW, 1 ST, 2 STend.</li>
<li>Inputs are held over a communication step. Outputs change only inside fmi3DoStep (no direct
feedthrough).</li>
<li>{html.escape(semantics)}</li>
<li>Types: Float64 (fmi3GetFloat64 / fmi3SetFloat64), Int32 (fmi3GetInt32 / fmi3SetInt32), Boolean
(fmi3GetBoolean / fmi3SetBoolean); Enumerations (limb states, CPG types, moment-arm models) are read and written
with fmi3GetInt64 / fmi3SetInt64 and the item values below. An array (type[n]) is read and written as n
consecutive values of its one value reference. Angles are in rad with the display unit deg.</li>
<li>Event mode, clocks, intermediate update, early return and Model Exchange are not provided.</li>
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
