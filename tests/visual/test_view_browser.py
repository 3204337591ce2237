"""view.html in a real browser (headless Chromium over the DevTools protocol): it renders, logs no error, and
dragging the time slider moves the walker and the time cursors. The screenshots stay in build/test-artifacts/."""

from __future__ import annotations

import json
import time
from pathlib import Path

import pytest

from reflexwalk.cli import main as cli_main

from .chromium import Chromium, find_chromium
from .conftest import ARTIFACTS

BROWSER = find_chromium()
pytestmark = pytest.mark.skipif(
    BROWSER is None, reason="no Chromium on PATH (Debian: apt-get install -y chromium; .ci/run installs it)")

# the walker's figure is 'run-view', the time plots' (with the cursors) 'run-view-plots'
WALKER_LEFT_LEG = """(() => { const gd = document.getElementById('run-view');
  const plots = document.getElementById('run-view-plots');
  const tr = gd.data.find(d => d.name && d.name.endsWith(' left'));
  return JSON.stringify({x: Array.from(tr.x), shapes: (plots.layout.shapes || []).map(s => s.x0),
                         range: gd.layout.xaxis.range}); })()"""


def _wait_for(browser: Chromium, expression: str, timeout_s: float = 60.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not browser.evaluate(expression):
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {expression}")
        time.sleep(0.25)


def test_view_renders_and_slider_moves_the_walker(short_runs: dict[str, Path]) -> None:
    run_dir = short_runs["walk_flat"]
    assert cli_main(["view", str(run_dir)]) == 0
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    browser = Chromium(BROWSER)
    try:
        browser.open((run_dir / "view.html").resolve().as_uri())
        _wait_for(browser, "!!document.querySelector('#run-view-plots .main-svg') && "
                           "document.getElementById('run-view-plots')._fullLayout !== undefined")
        n_plots = browser.evaluate("document.querySelectorAll('.cartesianlayer .subplot').length")
        assert n_plots >= 8  # walker, 3 joints, ground forces, 2 activation rows, chosen channel
        n_lines = browser.evaluate("document.querySelectorAll('.scatterlayer .trace').length")
        assert n_lines > 20
        before_text = browser.evaluate(WALKER_LEFT_LEG)  # compared as the browser's own JSON text
        before = json.loads(before_text)
        browser.screenshot(ARTIFACTS / "view_start.png")

        rail = browser.evaluate("""(() => { const r = document.querySelector('#run-view-controls input[type=range]')
            .getBoundingClientRect(); return [r.left, r.top, r.width, r.height]; })()""")
        browser.click(rail[0] + 0.8 * rail[2], rail[1] + rail[3] / 2)  # 80 % along the slider
        # wait until the frame is applied: walker data, camera and cursors (the asserts below then say what moved)
        _wait_for(browser, f"{WALKER_LEFT_LEG} !== {json.dumps(before_text)} && "
                           f"(s => s.shapes.length > 0 && s.shapes[0] > 0.9)(JSON.parse({WALKER_LEFT_LEG}))",
                  timeout_s=30)
        after = json.loads(browser.evaluate(WALKER_LEFT_LEG))
        shot = browser.screenshot(ARTIFACTS / "view_after_slider.png")

        # the walker moved forward (it walks at ~1.3 m/s; 80 % of 1.5 s is ~1.2 s later), so did the camera
        xs_before = [v for v in before["x"] if v is not None]
        xs_after = [v for v in after["x"] if v is not None]
        assert min(xs_after) > min(xs_before) + 0.5
        assert after["range"][0] > before["range"][0] + 0.5
        # the time cursors follow: all at the same time, ~80 % of the run
        assert len(set(after["shapes"])) == 1 and 0.9 < after["shapes"][0] < 1.5
        assert shot.stat().st_size > 20_000
        # play moves the slider on by itself; pause stops it
        value = "Number(document.querySelector('#run-view-controls input').value)"
        browser.click(rail[0] + 0.1 * rail[2], rail[1] + rail[3] / 2)
        _wait_for(browser, f"{value} < 10", timeout_s=30)
        start = browser.evaluate(value)
        play, pause = browser.evaluate("""[...document.querySelectorAll('#run-view-controls button')].map(b => {
            const r = b.getBoundingClientRect(); return [r.left + r.width / 2, r.top + r.height / 2]; })""")
        browser.click(*play)
        _wait_for(browser, f"{value} > {start}", timeout_s=30)
        browser.click(*pause)
        time.sleep(0.5)
        paused = browser.evaluate(value)
        time.sleep(1.0)
        assert browser.evaluate(value) == paused
        errors = browser.console_errors()
        assert errors == [], errors
    finally:
        browser.close()


def test_compare_interactive_page_renders(short_runs: dict[str, Path], tmp_path: Path) -> None:
    """compare --report: interactive.html overlays both runs; it loads in the browser without errors."""
    report = tmp_path / "report"
    status = cli_main(["compare", str(short_runs["walk_flat"]), str(short_runs["push"]), "--signals", "left.*.angle",
                       "--report", str(report)])
    assert status in (0, 1)
    assert "interactive.html" in (report / "index.html").read_text(encoding="utf-8")
    browser = Chromium(BROWSER)
    try:
        browser.open((report / "interactive.html").resolve().as_uri())
        _wait_for(browser, "document.getElementById('compare-view')._fullLayout !== undefined")
        names = browser.evaluate("document.getElementById('compare-view').data.map(d => d.name).join('|')")
        assert "BASE left" in names and "NEW left" in names  # both walkers are drawn
        browser.screenshot(ARTIFACTS / "compare_interactive.png")
        assert browser.console_errors() == []
    finally:
        browser.close()
