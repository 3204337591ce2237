"""The FBL results walk the paper-procedure family params/fbl_paper/solNN.toml (issue 27), and nothing else: the
small-budget sets moved to studies/optimize/quick_fbl/ and are no fallback; with no solution shipped the results
refuse with a clear error."""

from __future__ import annotations

from pathlib import Path

import pytest

from reflexwalk.errors import UserError
from reflexwalk.reproduce import fbl_results


def test_the_results_walk_the_shipped_family_in_order() -> None:
    names = fbl_results.optimized()
    assert names and all(n.startswith("fbl_paper/sol") and n.endswith(".toml") for n in names)
    assert list(names) == sorted(names)
    assert all((fbl_results.PARAMS / n).is_file() for n in names)
    assert f"the {len(names)} of 10 of the paper-procedure family" in fbl_results.family_note()


def test_an_empty_family_is_a_clear_error(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "fbl_paper").mkdir()
    monkeypatch.setattr(fbl_results, "PARAMS", tmp_path)
    with pytest.raises(UserError, match=r"fbl_paper: no optimized FBL solution \(solNN.toml\) shipped; "
                                        r"studies/optimize/paper_fbl/ship.py writes them"):
        fbl_results.optimized()
    with pytest.raises(UserError):
        fbl_results.family_note()
