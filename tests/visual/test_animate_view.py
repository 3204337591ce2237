"""`reflexwalk animate` and `reflexwalk view` on a short run of every scenario in scenarios/."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from reflexwalk.cli import main as cli_main
from reflexwalk.mechanics import BodyParameters
from reflexwalk.runs.channels import SEGMENTS
from reflexwalk.runs.trace_io import read_trace, write_trace
from reflexwalk.visual.geometry import frame_times, walker_frames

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
    assert "Provenance" in page and "steady_speed_m_s" in page
    assert page.count('"name":"') > 100  # frames and traces are in the page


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
