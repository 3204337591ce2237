"""docs/fmu_variables.md is the generated variable table, kept in step with fmu_build/variables.py."""

from pathlib import Path

from reflexwalk.fmu_build.generate import documentation_markdown

DOC = Path(__file__).resolve().parents[2] / "docs" / "fmu_variables.md"


def test_committed_variable_table_is_current() -> None:
    assert DOC.read_text(encoding="utf-8") == documentation_markdown(), (
        "docs/fmu_variables.md is stale: run `python -m reflexwalk.fmu_build --docs` and commit it")
