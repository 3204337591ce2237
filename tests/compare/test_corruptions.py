"""Issue 28 item 8: compare is strict and symmetric on corrupted run folders.

Each corruption is applied to a copy of a good run folder (trace.csv, trace.json, summary.json) and compared
against the good one in BOTH orders: it must never pass, and it must give the same exit code either way
(1 = differences, 2 = unusable input with one line naming the file). The audit found silent passes for a
glitch in BASE, a channel on one side only (missing, renamed) and a truncated trace.json.
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from walk_factory import walk

from reflexwalk.compare import main
from reflexwalk.runs.trace_io import Trace, read_trace, write_trace_object

KNEE = "left.knee.angle"


def _good_run(folder: Path) -> Path:
    folder.mkdir(parents=True)
    write_trace_object(folder / "trace.csv", walk(duration=4.0))
    (folder / "trace.json").write_text(json.dumps({"scenario": {"name": "synthetic", "duration_s": 4.0},
                                                   "parameters": {"reflex.G_VAS": 1.15},
                                                   "stop_reason": None, "complete": True}, indent=2))
    (folder / "summary.json").write_text(json.dumps({"duration_s": 4.0, "fell": False, "complete": True}))
    return folder


def _edit_trace(edit: Callable[[Trace], Trace]) -> Callable[[Path], None]:
    def apply(run: Path) -> None:
        write_trace_object(run / "trace.csv", edit(read_trace(run / "trace.csv")))
    return apply


def _edit_column(name: str, edit: Callable[[np.ndarray, np.ndarray], np.ndarray]) -> Callable[[Path], None]:
    def change(trace: Trace) -> Trace:
        values = trace.values.copy()
        i = trace.names.index(name)
        values[:, i] = edit(trace.time, values[:, i].copy())
        return Trace(time=trace.time, names=trace.names, values=values, source=trace.source)
    return _edit_trace(change)


def _spike(size: float, at: int = 1500, width: int = 1) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
    def edit(_t: np.ndarray, y: np.ndarray) -> np.ndarray:
        y[at:at + width] += size
        return y
    return edit


def _rename(old: str, new: str) -> Callable[[Trace], Trace]:
    return lambda tr: Trace(time=tr.time, names=[new if n == old else n for n in tr.names], values=tr.values)


def _drop(name: str) -> Callable[[Trace], Trace]:
    def change(tr: Trace) -> Trace:
        keep = [i for i, n in enumerate(tr.names) if n != name]
        return Trace(time=tr.time, names=[tr.names[i] for i in keep], values=tr.values[:, keep])
    return change


def _add(name: str) -> Callable[[Trace], Trace]:
    return lambda tr: Trace(time=tr.time, names=[*tr.names, name], values=np.column_stack([tr.values, tr.time]))


def _swap(a: str, b: str) -> Callable[[Trace], Trace]:
    swapped = {a: b, b: a}
    return lambda tr: Trace(time=tr.time, names=[swapped.get(n, n) for n in tr.names], values=tr.values)


def _rows(select: Callable[[int], np.ndarray]) -> Callable[[Trace], Trace]:
    def change(tr: Trace) -> Trace:
        keep = select(len(tr.time))
        return Trace(time=tr.time[keep], names=tr.names, values=tr.values[keep])
    return change


def _shift_time(dt: float) -> Callable[[Trace], Trace]:
    return lambda tr: Trace(time=tr.time + dt, names=tr.names, values=tr.values)


def _bytes(file: str, edit: Callable[[bytes], bytes]) -> Callable[[Path], None]:
    def apply(run: Path) -> None:
        path = run / file
        path.write_bytes(edit(path.read_bytes()))
    return apply


def _extra_cell(data: bytes) -> bytes:
    lines = data.split(b"\n")
    lines[1500] += b",1.0"
    return b"\n".join(lines)


def _duplicate_row(data: bytes) -> bytes:
    lines = data.split(b"\n")
    return b"\n".join([*lines[:1500], lines[1499], *lines[1500:]])


def _nan_cell(data: bytes) -> bytes:
    lines = data.split(b"\n")
    cells = lines[1500].split(b",")
    cells[3] = b"nan"
    lines[1500] = b",".join(cells)
    return b"\n".join(lines)


def _json_field(file: str, key: str, value: object) -> Callable[[Path], None]:
    def apply(run: Path) -> None:
        data = json.loads((run / file).read_text())
        data[key] = value
        (run / file).write_text(json.dumps(data))
    return apply


# (id, corruption, expected exit code in both orders)
CORRUPTIONS: list[tuple[str, Callable[[Path], None], int]] = [
    ("spike-one-sample", _edit_column(KNEE, _spike(0.2)), 1),
    ("small-spike", _edit_column(KNEE, _spike(0.02)), 1),
    ("negative-spike", _edit_column(KNEE, _spike(-0.2)), 1),
    ("glitch-20-samples", _edit_column(KNEE, _spike(0.05, width=20)), 1),
    ("force-spike", _edit_column("left.ground_force", _spike(300.0, at=2500)), 1),
    ("scaled-channel", _edit_column(KNEE, lambda _t, y: 1.05 * y), 1),
    ("offset-channel", _edit_column(KNEE, lambda _t, y: y + 0.01), 1),
    ("sign-flipped", _edit_column("trunk.pitch", lambda _t, y: -y), 1),
    ("flatlined", _edit_column(KNEE, lambda _t, y: np.full_like(y, y.mean())), 1),
    ("stuck-after-2s", _edit_column(KNEE, lambda t, y: np.where(t > 2.0, y[2000], y)), 1),
    ("time-warped-column", _edit_column(KNEE, lambda t, y: np.interp(t * 1.01, t, y)), 1),
    ("missing-channel", _edit_trace(_drop(KNEE)), 1),
    ("renamed-channel", _edit_trace(_rename(KNEE, "left.knee.angel")), 1),
    ("extra-channel", _edit_trace(_add("extra.signal")), 1),
    ("swapped-channels", _edit_trace(_swap(KNEE, "right.knee.angle")), 1),
    ("gap-of-100-rows", _edit_trace(_rows(lambda n: np.r_[0:1500, 1600:n])), 1),
    ("truncated-csv-rows", _edit_trace(_rows(lambda n: np.arange(n // 2))), 2),
    ("truncated-csv-mid-line", _bytes("trace.csv", lambda b: b[: len(b) // 2]), 2),
    ("time-shifted-5ms", _edit_trace(_shift_time(0.005)), 2),
    ("time-shifted-1s", _edit_trace(_shift_time(1.0)), 2),
    ("nan-cell", _bytes("trace.csv", _nan_cell), 2),
    ("inf-cell", _bytes("trace.csv", lambda b: _nan_cell(b).replace(b"nan", b"inf", 1)), 2),
    ("text-cell", _bytes("trace.csv", lambda b: _nan_cell(b).replace(b"nan", b"abc", 1)), 2),
    ("extra-cell", _bytes("trace.csv", _extra_cell), 2),
    ("duplicated-row", _bytes("trace.csv", _duplicate_row), 2),
    ("empty-csv", _bytes("trace.csv", lambda b: b""), 2),
    ("header-only-csv", _bytes("trace.csv", lambda b: b.split(b"\n")[0] + b"\n"), 2),
    ("duplicated-column-name", _bytes("trace.csv", lambda b: b.replace(b'"trunk.pitch"', f'"{KNEE}"'.encode(), 1)), 2),
    ("truncated-trace-json", _bytes("trace.json", lambda b: b[: len(b) // 2]), 2),
    ("empty-trace-json", _bytes("trace.json", lambda b: b""), 2),
    ("trace-json-not-an-object", _bytes("trace.json", lambda b: b"[1, 2]"), 2),
    ("trace-json-binary", _bytes("trace.json", lambda b: b"\x89PNG\x00\xff"), 2),
    ("trace-json-incomplete-run", _json_field("trace.json", "complete", False), 2),
    ("truncated-summary-json", _bytes("summary.json", lambda b: b[: len(b) // 2]), 2),
    ("summary-json-not-an-object", _bytes("summary.json", lambda b: b'"done"'), 2),
]


@pytest.fixture(scope="module")
def good(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return _good_run(tmp_path_factory.mktemp("good") / "run")


@pytest.mark.parametrize(("corrupt", "expected"), [c[1:] for c in CORRUPTIONS], ids=[c[0] for c in CORRUPTIONS])
@pytest.mark.parametrize("order", ["corrupt-is-NEW", "corrupt-is-BASE"])
def test_a_corruption_never_passes_in_either_order(good: Path, tmp_path: Path, capsys: pytest.CaptureFixture,
                                                   corrupt: Callable[[Path], None], expected: int,
                                                   order: str) -> None:
    bad = tmp_path / "bad"
    shutil.copytree(good, bad)
    corrupt(bad)
    argv = [str(good), str(bad)] if order == "corrupt-is-NEW" else [str(bad), str(good)]
    capsys.readouterr()
    status = main(argv)
    captured = capsys.readouterr()
    assert status == expected, captured.out + captured.err
    if expected == 2:  # one line that names the corrupted run's file, no traceback
        assert captured.err.count("\n") == 1 and "Traceback" not in captured.err
        assert str(bad) in captured.err
    else:
        assert "DIFFERENCES FOUND" in captured.out


def test_the_good_run_passes_against_itself(good: Path, tmp_path: Path) -> None:
    twin = tmp_path / "twin"
    shutil.copytree(good, twin)
    assert main([str(good), str(twin)]) == 0
    assert main([str(twin), str(good)]) == 0


@pytest.mark.parametrize("order", ["missing-in-NEW", "missing-in-BASE"])
def test_a_one_sided_channel_passes_only_when_excluded_by_name(good: Path, tmp_path: Path,
                                                               capsys: pytest.CaptureFixture, order: str) -> None:
    bad = tmp_path / "bad"
    shutil.copytree(good, bad)
    _edit_trace(_drop(KNEE))(bad)
    argv = [str(good), str(bad)] if order == "missing-in-NEW" else [str(bad), str(good)]
    out = tmp_path / "v.json"
    assert main([*argv, "--json", str(out)]) == 1
    data = json.loads(out.read_text())
    side = "missing_in_new" if order == "missing-in-NEW" else "missing_in_base"
    assert data["one_sided_signals"][side] == [KNEE] and data["passed"] is False
    assert KNEE in capsys.readouterr().out
    assert main([*argv, "--exclude", KNEE, "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["excluded_signals"] == [KNEE] and KNEE not in data["signals"]
    # a selection that leaves the channel out does not need the exclusion
    assert main([*argv, "--signals", "trunk.*"]) == 0
    # an exclusion that names no channel of either trace is a mistake (a typo would hide nothing)
    capsys.readouterr()
    assert main([*argv, "--exclude", "left.knee.angl"]) == 2
    assert "left.knee.angl" in capsys.readouterr().err


def test_a_glitch_is_reported_with_the_reverse_tube(good: Path, tmp_path: Path) -> None:
    """A spike in BASE widens BASE's tube, so NEW lies inside it; NEW's tube does not contain the spike."""
    bad = tmp_path / "bad"
    shutil.copytree(good, bad)
    _edit_column(KNEE, _spike(0.2))(bad)
    out = tmp_path / "v.json"
    assert main([str(bad), str(good), "--json", str(out)]) == 1
    knee = json.loads(out.read_text())["signals"][KNEE]
    assert knee["valid"] is False
    assert knee["n_errors"] == 0  # csv-compare's own count (NEW against BASE's tube) is unchanged
    assert knee["reverse"]["n_errors"] == 1 and knee["reverse"]["max_error"] > 0.1
