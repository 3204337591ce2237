"""`reflexwalk animate` and `reflexwalk view` on a short run of every scenario in scenarios/."""

from __future__ import annotations

import base64
import gzip
import html
import json
import re
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from reflexwalk.cli import main as cli_main
from reflexwalk.mechanics import BodyParameters
from reflexwalk.runs.channels import SEGMENTS
from reflexwalk.runs.trace_io import read_trace, write_trace
from reflexwalk.visual.animate import WalkerFigure
from reflexwalk.visual.geometry import frame_times, walker_frames
from reflexwalk.visual.plotly_walker import plotly_js_gzip_base64
from reflexwalk.visual.run_folder import load_run
from reflexwalk.visual.view import summary_rows

from .conftest import ARTIFACTS, SCENARIOS

STEMS = [s.stem for s in SCENARIOS]


@pytest.mark.parametrize("stem", STEMS)
def test_animate_gif_of_every_scenario(short_runs: dict[str, Path], stem: str) -> None:
    run_dir = short_runs[stem]
    out = run_dir / "walk.gif"
    # 0.4 s at speed 1 and 10 fps: 5 frames, small enough for the default suite
    assert cli_main(["animate", str(run_dir), "--out", str(out), "--from", "0.8", "--to", "1.2", "--speed", "1",
                     "--fps", "10", "--size", "480x320"]) == 0
    with Image.open(out) as im:
        assert im.size == (480, 320)
        assert im.n_frames == 5
        im.seek(2)
        pixels = np.asarray(im.convert("RGB"))
    assert len(np.unique(pixels.reshape(-1, 3), axis=0)) > 8  # drawn, not blank
    if stem == "walk_flat":
        ARTIFACTS.mkdir(parents=True, exist_ok=True)
        Image.fromarray(pixels).save(ARTIFACTS / "animate_frame.png")


def test_animate_mp4(short_runs: dict[str, Path]) -> None:
    run_dir = short_runs["walk_flat"]
    assert cli_main(["animate", str(run_dir), "--from", "1.0", "--to", "1.2", "--size", "320x240"]) == 0
    data = (run_dir / "walk.mp4").read_bytes()
    assert data[4:8] == b"ftyp" and len(data) > 1000  # an MP4 container written by ffmpeg


@pytest.mark.parametrize("stem", STEMS)
def test_view_of_every_scenario_is_self_contained(short_runs: dict[str, Path], stem: str) -> None:
    run_dir = short_runs[stem]
    assert cli_main(["view", str(run_dir), "--channel", "body.com.vx"]) == 0
    page = (run_dir / "view.html").read_text(encoding="utf-8")
    assert "Plotly.newPlot" in page
    assert not re.search(r"<script[^>]+src=", page)  # the library is inlined, nothing is fetched
    assert not re.search(r"<link[^>]+href=\"?https?:", page)
    assert "Provenance" in page and "<td>steady speed</td>" in page
    animation = _page_json(page, "run-view-animation")
    assert len(animation["time"]) == len(animation["walkers"][0]["pose"]) // 21 > 20  # 20 frames a second


def test_walker_has_the_body_proportions(short_runs: dict[str, Path]) -> None:
    trace = read_trace(short_runs["walk_slopes"] / "trace.csv")
    frames = walker_frames(trace, frame_times(trace, 10, 1.0))
    p = BodyParameters()
    lengths = np.linalg.norm(frames.segments[:, :, 1] - frames.segments[:, :, 0], axis=-1)
    expected = {"HAT": p.hat_length, "thigh": p.thigh_length, "shank": p.shank_length, "foot": p.foot_length}
    for b, seg in enumerate(SEGMENTS):
        np.testing.assert_allclose(lengths[:, b], expected[seg.split("_")[-1]], rtol=1e-6)
    # segments join: the thigh's top end is the hip, the shank's top end the knee
    np.testing.assert_allclose(frames.segments[:, 1, 0], frames.hip, atol=1e-9)
    np.testing.assert_allclose(frames.segments[:, 2, 0], frames.segments[:, 1, 1], atol=1e-9)


def test_bad_input_is_one_line_and_exit_2(tmp_path: Path, short_runs: dict[str, Path],
                                          capsys: pytest.CaptureFixture[str]) -> None:
    assert cli_main(["animate", str(tmp_path)]) == 2
    assert "no trace.csv" in capsys.readouterr().err
    assert cli_main(["animate", str(short_runs["push"]), "--out", str(tmp_path / "x.avi")]) == 2
    assert ".mp4 or .gif" in capsys.readouterr().err
    assert cli_main(["animate", str(short_runs["push"]), "--from", "5", "--to", "6"]) == 2
    assert "empty time window" in capsys.readouterr().err
    # a run recorded without the pose channels (a [record] channels selection) cannot be drawn: one line
    trace = read_trace(short_runs["push"] / "trace.csv")
    keep = [i for i, n in enumerate(trace.names) if not n.startswith("pose.")]
    no_pose = tmp_path / "no_pose"
    no_pose.mkdir()
    write_trace(no_pose / "trace.csv", trace.time, [trace.names[i] for i in keep], trace.values[:, keep])
    assert cli_main(["animate", str(no_pose)]) == 2
    assert "the walker needs the pose channels" in capsys.readouterr().err
    assert not (no_pose / "walk.mp4").exists()
    assert cli_main(["view", str(short_runs["push"]), "--channel", "left.nothing"]) == 2
    assert "not recorded" in capsys.readouterr().err


def test_run_animate_writes_the_video_with_the_run(tmp_path: Path) -> None:
    scenario = SCENARIOS[0].parent / "walk_flat.toml"
    assert cli_main(["run", str(scenario), "--out", str(tmp_path), "--duration", "0.2", "--animate"]) == 0
    assert (tmp_path / "walk.mp4").read_bytes()[4:8] == b"ftyp"


def _page_json(page: str, element_id: str) -> object:
    """A JSON data element of a page written by view (or compare --report)."""
    match = re.search(f'<script type="application/json" id="{element_id}">(.*?)</script>', page, re.S)
    assert match, element_id
    return json.loads(match.group(1))


def test_video_frames_do_not_keep_traces_of_earlier_frames(short_runs: dict[str, Path]) -> None:
    """Blitting restores the background for every frame: a frame drawn after others is the frame drawn first."""
    run = load_run(short_runs["walk_slopes"])
    figure = WalkerFigure(walker_frames(run.trace, frame_times(run.trace, 10, 1.0)), run.terrain, run.title,
                          (320, 240))
    try:
        first = figure.rgb(6)
        for k in (0, 3, 9, 12):
            figure.rgb(k)
        again = figure.rgb(6)
        assert not np.array_equal(first, figure.rgb(0))  # the walker and the camera moved
    finally:
        figure.close()
    np.testing.assert_array_equal(first, again)


def test_view_frames_hold_every_pose_once(short_runs: dict[str, Path]) -> None:
    """The page carries the body's local points once and, per frame, the poses, activations and forces from
    which the walker of every frame is rebuilt: the same geometry as walker_frames, to the page's rounding."""
    run_dir = short_runs["walk_flat"]
    assert cli_main(["view", str(run_dir), "--fps", "20"]) == 0
    page = (run_dir / "view.html").read_text(encoding="utf-8")
    animation = _page_json(page, "run-view-animation")
    trace = read_trace(run_dir / "trace.csv")
    times = np.asarray(animation["time"])
    np.testing.assert_allclose(times, np.arange(0, float(trace.time[-1]) + 1e-9, 0.05), atol=5e-4)
    frames = walker_frames(trace, times)
    walker = animation["walkers"][0]
    poses = np.asarray(walker["pose"]).reshape(len(times), 7, 3)
    np.testing.assert_allclose(poses, frames.poses, atol=0.5e-4 + 1e-9)  # 0.1 mm, 0.1 mrad
    activation = np.asarray(walker["activation"]).reshape(len(times), 14) / 100
    np.testing.assert_allclose(activation, np.stack(list(frames.activation.values()), axis=1), atol=0.005 + 1e-9)
    force = np.asarray(walker["force"]).reshape(len(times), 2, 2)
    np.testing.assert_allclose(force, np.stack(list(frames.force.values()), axis=1), atol=0.5 + 1e-9)
    # the segment ends of every frame from the poses and the shared local points, as the page script does
    drawn = set()
    for group in animation["points"]["groups"]:  # [body, local x, local y] of each segment's two ends
        for top, bottom in zip(group[::2], group[1::2], strict=True):
            body = top[0]
            for end, (_, lx, ly) in enumerate((top, bottom)):
                x, y, a = poses[:, body, 0], poses[:, body, 1], poses[:, body, 2]
                world = np.column_stack((x + np.cos(a) * lx - np.sin(a) * ly, y + np.sin(a) * lx + np.cos(a) * ly))
                np.testing.assert_allclose(world, frames.segments[:, body, end], atol=2e-4)
            drawn.add(body)
    assert drawn == set(range(len(SEGMENTS)))


def test_view_page_is_small(short_runs: dict[str, Path]) -> None:
    """view.html of a 1.5 s run: plotly.js compressed (about 2 MB) and little else. A 20 s run stays under
    4 MB (benchmarks/bench_outputs.py measures it)."""
    run_dir = short_runs["walk_flat"]
    assert cli_main(["view", str(run_dir)]) == 0
    size = (run_dir / "view.html").stat().st_size
    library = len(plotly_js_gzip_base64())
    assert library < 2_100_000
    assert size - library < 300_000, size - library
    # the inlined library is the one plotly.py ships, whole
    packed = re.search(r'id="plotly-js-gz">(.*?)</script>', (run_dir / "view.html").read_text(), re.S).group(1)
    assert gzip.decompress(base64.b64decode(packed)).startswith(b"/**\n* plotly.js v")


def test_summary_is_a_table_with_units(short_runs: dict[str, Path]) -> None:
    summary = json.loads((short_runs["walk_flat"] / "summary.json").read_text())
    rows = {(section, label): (value, unit) for section, label, value, unit in summary_rows(summary)}
    assert len(rows) == len(summary_rows(summary))  # no quantity named twice in one section
    assert rows[("", "steady speed")][1] == "m/s"
    assert rows[("", "stride length")][1] == "m"
    assert rows[("", "cost of transport")][1] == "J/(kg m)"
    assert rows[("", "cadence")][1] == "steps/min"
    assert rows[("", "duration")] == (f"{summary['duration_s']:.4g}", "s")
    norm = [key for key in rows if key[0].startswith("human norm")]
    assert ("human norm: hip", "RMSE") in norm and rows[("human norm: hip", "RMSE")][1] == "deg"
    page = (short_runs["walk_flat"] / "view.html")
    if not page.exists():
        assert cli_main(["view", str(short_runs["walk_flat"])]) == 0
    text = page.read_text(encoding="utf-8")
    table = text[text.index("<h2>Summary</h2>"):text.index("<h2>Provenance</h2>")]
    assert "<th>unit</th>" in table and "{" not in html.unescape(table)  # no raw Python or JSON dict
    # every number has its unit, or is a count, a ratio, a flag or a name
    for section, label, value, unit in summary_rows(summary):
        if re.fullmatch(r"-?[0-9.e+-]+", value) and not unit:
            assert label in ("strides", "cycles"), (section, label)
