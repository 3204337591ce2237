"""docs/fmu_variables.md is the generated variable table, kept in step with fmu_build/variables.py; its counts
are those of the built FMUs, and the FMI 3 twin carries its own generated documentation (issue 28)."""

import re
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

from reflexwalk.fmu_build.fmi3 import build_fmu3
from reflexwalk.fmu_build.generate import counts_text, documentation_markdown, variable_counts

DOC = Path(__file__).resolve().parents[2] / "docs" / "fmu_variables.md"


def test_committed_variable_table_is_current() -> None:
    assert DOC.read_text(encoding="utf-8") == documentation_markdown(), (
        "docs/fmu_variables.md is stale: run `python -m reflexwalk.fmu_build --docs` and commit it")


def test_variable_counts_in_the_docs_are_those_of_the_built_fmus(fmu_path: Path) -> None:
    """Issue 28 item 3: the counts are generated from the table and equal the modelDescriptions' counts."""

    counts = variable_counts()
    assert counts_text() in DOC.read_text(encoding="utf-8")
    with zipfile.ZipFile(fmu_path) as z:
        fmi2 = ET.fromstring(z.read("modelDescription.xml"))
    scalars = fmi2.findall("./ModelVariables/ScalarVariable")
    assert len(scalars) == counts["fmi2"]
    assert sum(s.find("Enumeration") is not None for s in scalars) == counts["Enumeration"]
    assert sum(s.get("causality") == "output" for s in scalars) == counts["output"]
    with zipfile.ZipFile(build_fmu3(fmu_path.parent)) as z:
        fmi3 = ET.fromstring(z.read("modelDescription.xml"))
        html = z.read("documentation/index.html").decode()
    assert len(list(fmi3.find("ModelVariables"))) == counts["fmi3"]
    assert len(fmi3.findall("./ModelVariables/*/Dimension")) == counts["fmi3_arrays"]
    # the hand-written docs carry no count of their own that could go stale
    controller = (DOC.parent / "controller.md").read_text(encoding="utf-8")
    assert not re.search(r"\b\d{3,4} (FMI [23] )?(variables|scalars)\b", controller)
    assert f"{counts['fmi3']} variables" in html


def test_fmi3_twin_ships_its_own_documentation(fmu_path: Path) -> None:
    """Issue 28 item 2: documentation/index.html of the FMI 3 FMU has the FMI 3 types and value references."""

    with zipfile.ZipFile(build_fmu3(fmu_path.parent)) as z:
        md = ET.fromstring(z.read("modelDescription.xml"))
        html = z.read("documentation/index.html").decode()
    assert "FMI 3.0 Co-Simulation" in html and "fmi2" not in html
    rows = dict(re.findall(r"<tr><td>([^<]+)</td><td>[^<]+</td><td>(\d+)</td>", html))
    declared = {v.get("name"): v.get("valueReference") for v in md.find("ModelVariables")}
    assert rows == declared
    assert "Float64[80]" in html and "fmi3GetInt64" in html
