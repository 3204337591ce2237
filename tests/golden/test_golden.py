"""Fresh runs of the canonical scenarios stay inside the csv-compare tube of their committed goldens.

A failure here means the model's behaviour changed. If that was deliberate, regenerate with
`python -m reflexwalk.golden --update` in the commit that changes the model (docs/compare.md).
"""

import pytest

from reflexwalk.compare import compare_traces
from reflexwalk.compare.command import summary_lines
from reflexwalk.golden import CASES, fresh_trace
from reflexwalk.runs.trace_io import read_trace


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_fresh_run_matches_golden(case) -> None:  # noqa: ANN001
    golden = read_trace(case.path)
    fresh = fresh_trace(case)
    assert fresh.names == golden.names
    assert fresh.time[-1] == pytest.approx(case.duration_s)
    result = compare_traces(golden, fresh, cycles=False)
    assert result.passed, "\n".join(summary_lines(result))
