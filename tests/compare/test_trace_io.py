"""Trace files: round trip, determinism, atomic writes, speed, and every malformed input."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from reflexwalk.runs.trace_io import TraceError, read_trace, write_trace


def _trace(n: int = 50, m: int = 3) -> tuple[np.ndarray, list[str], np.ndarray]:
    t = np.arange(n) * 0.001
    rng = np.random.default_rng(1)
    return t, [f"sig{j}.value" for j in range(m)], rng.standard_normal((n, m)) * 100


def test_round_trip_values_within_ten_digits(tmp_path: Path) -> None:
    t, names, v = _trace()
    write_trace(tmp_path / "a.csv", t, names, v)
    tr = read_trace(tmp_path / "a.csv")
    assert tr.names == names
    assert np.array_equal(tr.time, t)  # time is written with repr: exact
    # values are written with %.10g: relative rounding error at most 5e-10
    assert np.allclose(tr.values, v, rtol=5e-10, atol=0)
    assert np.array_equal(tr["sig1.value"], tr.values[:, 1]) and tr.has("sig2.value") and not tr.has("x")


def test_header_is_quoted_fmi_dialect_and_bytes_deterministic(tmp_path: Path) -> None:
    t, names, v = _trace()
    write_trace(tmp_path / "a.csv", t, names, v)
    write_trace(tmp_path / "b.csv", t.copy(), list(names), v.copy())
    a = (tmp_path / "a.csv").read_bytes()
    assert a == (tmp_path / "b.csv").read_bytes()
    assert a.startswith(b'"time","sig0.value","sig1.value","sig2.value"\n0.0,')
    assert a.endswith(b"\n") and b"\r" not in a


def test_write_is_atomic_and_leaves_no_temporary(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    t, names, v = _trace()
    target = tmp_path / "trace.csv"
    write_trace(target, t, names, v)
    before = target.read_bytes()

    def fail(*_: object) -> None:
        raise OSError("disk full (simulated)")

    monkeypatch.setattr(os, "replace", fail)
    with pytest.raises(OSError, match="simulated"):
        write_trace(target, t, names, v * 2)
    assert target.read_bytes() == before  # the old file is untouched
    assert sorted(p.name for p in tmp_path.iterdir()) == ["trace.csv"]


def test_write_rejects_what_it_could_not_read_back(tmp_path: Path) -> None:
    t, names, v = _trace()
    bad = v.copy()
    bad[3, 1] = np.nan
    with pytest.raises(TraceError, match="sig1.value"):
        write_trace(tmp_path / "x.csv", t, names, bad)
    with pytest.raises(TraceError, match="strictly increasing"):
        write_trace(tmp_path / "x.csv", t[::-1], names, v)
    with pytest.raises(TraceError, match="shape"):
        write_trace(tmp_path / "x.csv", t, names[:2], v)
    with pytest.raises(TraceError, match="twice"):
        write_trace(tmp_path / "x.csv", t, ["a", "a", "b"], v)
    assert not (tmp_path / "x.csv").exists()


def test_fmpy_written_csv_reads(tmp_path: Path) -> None:
    fmpy_util = pytest.importorskip("fmpy.util")
    result = np.zeros(4, dtype=[("time", np.float64), ("h", np.float64), ("flag", np.bool_)])
    result["time"] = [0.0, 0.1, 0.2, 0.3]
    result["h"] = [1.0, 0.95, 0.8, 0.55]
    result["flag"] = [False, False, True, True]
    fmpy_util.write_csv(tmp_path / "fmpy.csv", result)
    tr = read_trace(tmp_path / "fmpy.csv")
    assert tr.names == ["h", "flag"]
    assert np.array_equal(tr["h"], result["h"]) and np.array_equal(tr["flag"], [0, 0, 1, 1])
    # and fmpy reads ours
    t, names, v = _trace(5, 2)
    write_trace(tmp_path / "ours.csv", t, names, v)
    back = fmpy_util.read_csv(tmp_path / "ours.csv")
    assert np.allclose(back["sig0.value"], v[:, 0], rtol=5e-10)


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("", "empty"),
        ("\n\n", "empty"),
        ('"t","a"\n0,1\n', "first column is 't'"),
        ('"a","time"\n0,1\n', "first column is 'a'"),
        ('"time","a"\n', "no samples"),
        ('"time","a"\n0,1\n0.1,abc\n', r"line 3, column 'a': 'abc' is not a number"),
        ('"time","a"\n0,1\n0.1,nan\n', r"line 3, column 'a'.*nan"),
        ('"time","a"\n0,1\n0.1,inf\n', "finite"),
        ('"time","a"\n0,1\n0.2,2\n0.1,3\n', r"not strictly increasing at line 4: 0.1 after 0.2"),
        ('"time","a"\n0,1\n0,2\n', "not strictly increasing"),
        ('"time","a","b"\n0,1,2\n0.1,3\n', r"line 3 has 2 cells; expected 3"),
        ('"time","a","b"\n0,1,2\n0.1,3,4,5\n', r"line 3 has 4 cells"),
        ('"time","a",""\n0,1,2\n', "non-empty name"),
        ('"time","a","a"\n0,1,2\n', "twice"),
    ],
)
def test_malformed_files_are_rejected_with_a_precise_message(tmp_path: Path, content: str, message: str) -> None:
    path = tmp_path / "bad.csv"
    path.write_text(content)
    with pytest.raises(TraceError, match=message) as info:
        read_trace(path)
    assert str(path) in str(info.value)


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(TraceError, match="no such file"):
        read_trace(tmp_path / "nothing.csv")


def test_unknown_column_names_the_trace(tmp_path: Path) -> None:
    t, names, v = _trace()
    write_trace(tmp_path / "a.csv", t, names, v)
    with pytest.raises(KeyError, match=r"a\.csv: no column 'nope'.*sig0\.value"):
        read_trace(tmp_path / "a.csv")["nope"]
