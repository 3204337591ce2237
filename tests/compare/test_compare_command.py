"""``reflexwalk compare``: exit codes, JSON schema, report, gait-cycle comparison, unusable inputs."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from walk_factory import walk

from reflexwalk.compare import main, make_golden
from reflexwalk.compare.gait import compare_walks
from reflexwalk.runs.trace_io import Trace, read_trace, write_trace, write_trace_object


def _save(path: Path, trace: Trace) -> Path:
    write_trace_object(path, trace)
    return path


def test_identical_walks_pass_with_exit_0_and_json_schema(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    base = _save(tmp_path / "base.csv", walk())
    run_dir = tmp_path / "run"
    run_dir.mkdir()
    _save(run_dir / "trace.csv", walk())
    out = tmp_path / "verdict.json"
    assert main([str(base), str(run_dir), "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert set(data["signals"]) == set(walk().names)
    for entry in data["signals"].values():
        assert entry == {"valid": True, "n_errors": 0, "max_error": 0.0,
                         "reverse": {"valid": True, "n_errors": 0, "max_error": 0.0}}  # BASE in NEW's tube
    assert data["one_sided_signals"] == {"missing_in_new": [], "missing_in_base": []}
    assert data["passed"] is True and data["cycles"]["passed"] is True  # walks: cycles by default
    assert "PASSED" in capsys.readouterr().out


def test_a_changed_gait_gives_exit_1_and_names_what_differs(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    base = _save(tmp_path / "base.csv", walk())
    new = _save(tmp_path / "new.csv", walk(speed=1.4, knee_gain=1.2))
    out = tmp_path / "v.json"
    assert main([str(base), str(new), "--json", str(out)]) == 1
    data = json.loads(out.read_text())
    assert data["signals"]["left.knee.angle"]["valid"] is False
    assert data["signals"]["left.knee.angle"]["n_errors"] > 0
    assert data["signals"]["trunk.pitch"]["valid"] is True  # unchanged channel
    cyc = data["cycles"]
    assert cyc["metrics"]["speed"]["passed"] is False
    assert cyc["metrics"]["speed"]["relative_difference"] == pytest.approx(0.1 / 1.3, rel=1e-6)
    assert cyc["metrics"]["stride_time"]["passed"] is True
    assert cyc["channels"]["left.knee.angle"]["passed"] is False
    assert cyc["channels"]["trunk.pitch"]["passed"] is True
    assert "DIFFERENCES FOUND" in capsys.readouterr().out


def test_signal_patterns_restrict_the_comparison(tmp_path: Path) -> None:
    base = _save(tmp_path / "base.csv", walk())
    new = _save(tmp_path / "new.csv", walk(knee_gain=1.2))
    out = tmp_path / "v.json"
    assert main([str(base), str(new), "--signals", "trunk.*", "*.ground_force", "--json", str(out)]) == 0
    assert set(json.loads(out.read_text())["signals"]) == {"trunk.pitch", "left.ground_force", "right.ground_force"}


def test_cycle_comparison_known_differences() -> None:
    base = walk()
    # a knee offset of 0.1 rad: every normalised point differs by exactly 0.1
    r = compare_walks(base, walk(knee_offset=0.1), ["left.knee.angle", "trunk.pitch"])
    knee = r.channels["left.knee.angle"]
    assert knee.rmse == pytest.approx(0.1, abs=1e-9) and knee.max_difference == pytest.approx(0.1, abs=1e-9)
    assert knee.correlation == pytest.approx(1.0, abs=1e-12)
    # band: 5 % of the mean curve's range (SD over identical synthetic cycles is ~0), range ~0.8 rad
    assert not knee.passed and knee.n_outside_band == 101
    assert r.channels["trunk.pitch"].passed
    # a phase shift of 30 ms: cycle curves identical, events 30 ms late -> only the event check fails
    shifted = compare_walks(base, walk(phase_shift_s=0.03), ["left.knee.angle"])
    assert shifted.channels["left.knee.angle"].passed and shifted.channels["left.knee.angle"].rmse < 1e-6
    assert all(e.max_abs_difference == pytest.approx(0.03, abs=1e-6) for e in shifted.events)
    assert not any(e.passed for e in shifted.events)  # tolerance 20 ms
    assert all(m.passed for m in shifted.metrics.values())
    # metrics: stride 1.1 s, duty factor from the 20 N / 10 N crossings, speed 1.3 m/s, CoT = P / (m v)
    m = r.base_walk.metrics
    assert m["stride_time"] == pytest.approx(1.1, abs=1e-9) and m["speed"] == pytest.approx(1.3, abs=1e-9)
    assert m["stride_length"] == pytest.approx(1.43, abs=1e-9)
    assert m["cot"] == pytest.approx(250.0 / (80.0 * 1.3), rel=1e-9)
    assert 0.58 < m["duty_factor"] < 0.6  # 0.6 less the threshold-crossing delays (~4 ms each side of 660 ms)


def test_traces_without_com_or_energy_skip_those_metrics_with_a_note() -> None:
    full = walk()
    keep = [n for n in full.names if n not in ("body.com.x", "metabolic.energy")]
    lean = make_golden(full, keep)
    r = compare_walks(lean, lean, keep)
    assert set(r.metrics) == {"stride_time", "duty_factor"}
    assert any("body.com.x" in note for note in r.notes)


def test_report_writes_html_and_pngs(tmp_path: Path) -> None:
    base = _save(tmp_path / "base.csv", walk(duration=3.0))
    new = _save(tmp_path / "new.csv", walk(duration=3.0, knee_offset=0.05))
    assert main([str(base), str(new), "--signals", "left.*", "--report", str(tmp_path / "rep")]) == 1
    html = (tmp_path / "rep" / "index.html").read_text()
    pngs = sorted(p.name for p in (tmp_path / "rep").glob("*.png"))
    assert pngs == ["cycle_left.ground_force.png", "cycle_left.knee.angle.png", "tube_left.ground_force.png",
                    "tube_left.knee.angle.png"]
    assert all((tmp_path / "rep" / p).read_bytes().startswith(b"\x89PNG") for p in pngs)
    assert "tube_left.knee.angle.png" in html and "DIFFERENCES FOUND" in html


def test_make_golden_trims_and_down_samples(tmp_path: Path) -> None:
    g = make_golden(walk(duration=6.0), ["left.*", "trunk.pitch"], t_end=2.0, every_n=10)
    assert g.names == ["left.ground_force", "left.knee.angle", "trunk.pitch"]
    assert g.time[-1] == pytest.approx(2.0) and np.allclose(np.diff(g.time), 0.01)
    write_trace_object(tmp_path / "golden.csv", g)
    # the golden file as BASE: a fresh full-rate trace of the same walk passes the tube
    fresh = _save(tmp_path / "fresh.csv", walk(duration=2.0))
    assert main([str(tmp_path / "golden.csv"), str(fresh), "--signals", "trunk.pitch"]) == 0
    with pytest.raises(ValueError, match="no column matches"):
        make_golden(g, ["nope.*"])


def _unusable(tmp_path: Path, capsys: pytest.CaptureFixture, argv: list[str], message: str) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err and "Traceback" not in err


@pytest.mark.parametrize(
    ("new_content", "message"),
    [
        (None, "no such file or directory"),
        ("", "the file is empty"),
        ('"time","other"\n0,1\n1,2\n', "no common signals"),
        ('"time","a"\n0,1\n0,2\n', "not strictly increasing"),
        ('"time","a"\n0,1\n1,nan\n', "finite number"),
        ('"time","a"\n0,1\n1,x\n', "is not a number"),
        ('"time","a"\n0,1\n1\n', "has 1 cells; expected 2"),
        ('"a","time"\n0,1\n', "expected 'time'"),
    ],
)
def test_unusable_inputs_exit_2_with_one_line(tmp_path: Path, capsys: pytest.CaptureFixture,
                                              new_content: str | None, message: str) -> None:
    base = tmp_path / "base.csv"
    write_trace(base, np.array([0.0, 1.0]), ["a"], np.array([[1.0], [2.0]]))
    new = tmp_path / "new.csv"
    if new_content is not None:
        new.write_text(new_content)
    _unusable(tmp_path, capsys, [str(base), str(new)], message)


def test_other_unusable_inputs(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    base = _save(tmp_path / "base.csv", walk(duration=2.0))
    _unusable(tmp_path, capsys, [str(base), str(tmp_path)], "without trace.csv")
    _unusable(tmp_path, capsys, [str(base), str(base), "--signals", "nothing.*"], "no common signal matches")
    _unusable(tmp_path, capsys, [str(base), str(base), "--tolerance", "2"], "--tolerance 2.0 is out of range")
    flat = tmp_path / "flat.csv"
    write_trace(flat, np.array([0.0, 1.0]), ["left.ground_force"], np.array([[0.0], [0.0]]))
    _unusable(tmp_path, capsys, [str(flat), str(flat), "--cycles"], "right.ground_force")
    late = tmp_path / "late.csv"
    tr = read_trace(base)
    write_trace(late, tr.time + 100.0, tr.names, tr.values)
    _unusable(tmp_path, capsys, [str(base), str(late)], "not comparable")
    _unusable(tmp_path, capsys, [str(base), str(late), "--overlap"], "no common time")


def test_walks_are_scored_against_the_adult_norm_by_default(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    """Issue 13: BASE and NEW human-norm figures side by side (informational; the verdict is the tube's)."""
    base = _save(tmp_path / "base.csv", walk())
    new = _save(tmp_path / "new.csv", walk(knee_gain=1.5))
    out = tmp_path / "cmp.json"
    main([str(base), str(new), "--json", str(out)])
    block = json.loads(out.read_text())["human_norm"]
    assert block["norm"] == "bovi2011" and "adults" in block["base"]["label"]
    # 1.5 x the knee excursion: the ROM ratio against the same norm grows by 1.5 (same cycle shape)
    ratio = block["new"]["knee"]["rom_ratio"] / block["base"]["knee"]["rom_ratio"]
    assert ratio == pytest.approx(1.5, rel=0.02)
    assert "human norm (adults" in capsys.readouterr().out
    main([str(base), str(new), "--json", str(out), "--norm", "schwartz2008"])
    assert "children" in json.loads(out.read_text())["human_norm"]["base"]["label"]


def test_report_plots_keep_every_extreme_of_the_full_signal() -> None:
    """The time plots draw lines through the extreme samples of each pixel column: the same picture."""
    from reflexwalk.compare.report import band_envelope, envelope

    rng = np.random.default_rng(1)
    t = np.arange(20001) * 0.001
    y = np.cumsum(rng.normal(size=t.size))
    y[12345] += 100.0  # a one-sample spike must survive
    tt, yy = envelope(t, y, n_bins=500)
    assert tt.size <= 1002 and np.all(np.diff(tt) > 0)
    assert set(tt).issubset(set(t)) and yy.max() == y.max() and yy.min() == y.min()
    edges = np.linspace(0, t.size, 501).astype(int)
    for a, b in zip(edges[:-1], edges[1:], strict=True):  # every bin's extremes are drawn
        inside = (tt >= t[a]) & (tt <= t[b - 1])
        assert yy[inside].max() == y[a:b].max() and yy[inside].min() == y[a:b].min()
    tb, lo, hi = band_envelope(t, y - 1.0, y + 1.0, n_bins=500)
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        inside = (tb >= t[a]) & (tb <= t[b - 1])
        # the drawn band covers the full band
        assert lo[inside].min() <= (y[a:b] - 1.0).min() and hi[inside].max() >= (y[a:b] + 1.0).max()


def test_report_shows_a_glitch_in_base_as_reverse_errors(tmp_path: Path) -> None:
    glitched = walk(duration=3.0)
    glitched.values[1500, glitched.names.index("left.knee.angle")] += 0.2
    base = _save(tmp_path / "base.csv", glitched)
    new = _save(tmp_path / "new.csv", walk(duration=3.0))
    assert main([str(base), str(new), "--signals", "left.knee.angle", "--report", str(tmp_path / "rep")]) == 1
    page = (tmp_path / "rep" / "index.html").read_text()
    assert "BASE outside NEW&#x27;s tube" in page or "BASE outside NEW's tube" in page
    assert "<td>left.knee.angle</td><td>invalid</td><td>0</td><td>0</td><td>1</td>" in page


def test_report_pngs_from_the_helper_process_are_the_same(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Half of the PNGs of a large report come from a helper process: the files are the same bytes."""
    import reflexwalk.compare.report as report

    base = _save(tmp_path / "base.csv", walk(duration=3.0))
    new = _save(tmp_path / "new.csv", walk(duration=3.0, knee_offset=0.05))
    assert main([str(base), str(new), "--report", str(tmp_path / "alone")]) == 1
    monkeypatch.setattr(report, "PARALLEL_MIN_PLOTS", 0)
    monkeypatch.setattr(report.os, "cpu_count", lambda: 2)
    assert main([str(base), str(new), "--report", str(tmp_path / "two")]) == 1
    alone = sorted(p.name for p in (tmp_path / "alone").glob("*.png"))
    assert len(alone) == 14 and alone == sorted(p.name for p in (tmp_path / "two").glob("*.png"))
    for name in alone:
        assert (tmp_path / "alone" / name).read_bytes() == (tmp_path / "two" / name).read_bytes(), name
