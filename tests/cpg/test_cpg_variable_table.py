"""The CPG part of the variable table matches the C enums and knot count (the C unit tests of the CPG core
run in tests/controller/test_c_units.py)."""

from __future__ import annotations

import re
from pathlib import Path

from reflexwalk.fmu_build.variables import CPG_KNOTS, CPG_PATHWAYS

ROOT = Path(__file__).resolve().parents[2]

def test_variable_table_matches_the_c_enums() -> None:
    header = (ROOT / "controller_c" / "src" / "cpg.h").read_text()
    assert int(re.search(r"#define RW_CPG_KNOTS (\d+)", header).group(1)) == CPG_KNOTS
    enum = re.search(r"RW_CPG_SOL_SOL_FORCE = 0,(.*?)RW_N_CPG", header, re.S).group(0)
    assert re.findall(r"RW_CPG_[A-Z_]+", enum) == [c for c, _ in CPG_PATHWAYS]
