"""Every row of `reflexwalk reproduce` that differs from the paper links to the experiment that explains it
(issue 27 item 4): explanations.toml's entries name real rows and real studies, and the reports show them."""

from __future__ import annotations

from pathlib import Path

from reflexwalk.reproduce.core import EXPLANATION_KINDS, Row, explanations, paper_values
from reflexwalk.reproduce.report import why_lines

ROOT = Path(__file__).resolve().parents[2]


def test_every_explanation_names_a_row_a_study_and_a_kind() -> None:
    rows = paper_values()
    for key, why in explanations().items():
        assert key in rows, f"explanations.toml: {key} is not a paper_values.toml row"
        assert (ROOT / why["study"]).is_file(), f"explanations.toml: {key}: {why['study']} does not exist"
        assert why["study"].startswith("studies/"), key
        assert why["kind"] in EXPLANATION_KINDS, f"{key}: kind {why['kind']!r}"
        assert len(why["reason"]) > 40, f"{key}: say what the experiment shows"


def test_a_differing_row_shows_its_explanation_or_says_it_has_none() -> None:
    explained = Row("fig4.human_cot", 3.2)  # above 2.625: differs
    unexplained = next(Row(k, 99.0) for k, v in paper_values().items()
                       if v["kind"] in ("max", "value") and k not in explanations())
    matching = Row("fig4.human_cot", 2.0)
    assert explained.verdict.startswith("differs") and unexplained.verdict.startswith("differs")
    lines = why_lines([explained, unexplained, matching], "../")
    assert len(lines) == 2
    assert "why it differs" in lines[0] and "(../studies/fbl_energy/README.md)" in lines[0]
    assert "not yet explained" in lines[1] and unexplained.paper["quantity"] in lines[1]
