"""Property test (issue 12): whatever scenario file, parameter overrides and flags a user gives, `reflexwalk run`
exits 0 or 2, never with a traceback, and DIR is afterwards either one complete new run or exactly as before.

Hypothesis generates the cases from valid and invalid values of every scenario section, `--set`, `--params`,
`--duration` (tiny ones too), `--seed` and `--out` (new, an earlier run, a file, under a file, empty, a folder
with the user's own files). The budget is fixed (EXAMPLES, derandomized, so CI runs the same cases) and the
valid runs simulate 1 to 5 ms, so the test takes well under a minute. report.png is drawn by a stub here
(drawing takes ~10 s on the loaded machine); the kill tests and test_walk draw the real one.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path

import pytest
from hypothesis import HealthCheck, Phase, event, given, settings
from hypothesis import strategies as st
from test_run_folder import snapshot, strays

import reflexwalk.runs.output as output
from reflexwalk.cli import main

EXAMPLES = 250
REPO = Path(__file__).resolve().parents[2]
PARAMS = REPO / "params" / "gh2010.toml"


def toml_value(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "nan" if math.isnan(value) else ("inf" if value == math.inf else
                                                 "-inf" if value == -math.inf else repr(value))
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, str):
        return json.dumps(value)
    return str(value)


def mostly(valid: list[object], invalid: list[object]) -> st.SearchStrategy[object]:
    """A valid value three times out of four."""
    return st.one_of(st.sampled_from(valid), st.sampled_from(valid), st.sampled_from(valid),
                     st.sampled_from(invalid))


def section(name: str, fields: dict[str, st.SearchStrategy[object]]) -> st.SearchStrategy[str]:
    """A TOML table with a random subset of `fields` (empty string: the section is left out)."""
    chosen = st.fixed_dictionaries({}, optional=fields)
    return st.one_of(st.just(""), st.just(""), chosen.map(
        lambda d: f"[{name}]\n" + "".join(f"{k} = {toml_value(v)}\n" for k, v in d.items())))


LENGTHS = mostly([[0.5, 2.0], [0.2, 0.3]], [[1e-300, 1e-300], [0.5, math.inf], [2.0, 1.0], [0.0, 1.0]])
TERRAIN = section("terrain", {
    "kind": mostly(["flat", "slope", "random", "step"], ["lava", 3]),
    "slope_percent": mostly([0.0, 5.0, -3.0], [99.0, 150.0, math.nan]),
    "ramp_length_m": LENGTHS, "plateau_length_m": LENGTHS, "gap_length_m": LENGTHS,
    "step_height_m": mostly([0.05, -0.03], [5.0, math.inf]),
    "max_slope_percent": mostly([5.0], [0.0, 200.0]),
})
INITIAL = section("initial", {
    "trunk_pitch": mostly([0.1047, 0.0], [1.5, 2.0, math.nan]),
    "joint_velocities": mostly([[0.0] * 6, [0.5, 0, 0, 0, 0, 0]], [[1e300, 0, 0, 0, 0, 0], [1.0, 2.0]]),
    "stance_foot": mostly(["left", "right"], ["middle"]),
    "forward_speed_mps": mostly([1.3, 0.0], [20.0, math.nan]),
    "penetration_m": mostly([0.0, -0.01], [1.0]),
})
CONTACT = section("contact", {
    "normal_relaxation_speed": mostly([0.03, 0.3], [0.0, -0.03, math.nan]),
    "mu_slide": mostly([0.8, 0.5], [0.95, math.inf]),  # 0.95 > mu_stick: refused
    "enabled": mostly([True], ["yes", 1]),
})
RECORD = section("record", {
    "interval_s": mostly([0.001, 0.002], [1.0, 0.0015, 0.0, -1.0]),
    "channels": mostly([["*"], ["left.*", "body.*"]], [[], ["nothing"], "all"]),
})
PUSH = st.one_of(st.just(""), st.fixed_dictionaries({
    "force_n": mostly([50.0, -20.0], [math.nan, math.inf]),
    "start_s": mostly([0.0, 0.002], [-0.1, 0.0005]),
    "duration_s": mostly([0.001, 0.002], [0.0, 0.0105]),
}).map(lambda d: "[[push]]\n" + "".join(f"{k} = {toml_value(v)}\n" for k, v in d.items())))
DURATION = mostly([0.001, 0.002, 0.003, 0.005], [0.0, -0.001, 1e-320, 0.0005, 1e9, math.nan, "x"])
EXTRA_KEY = mostly([""], ['colour = "red"\n', "seed = -1\n", 'params = "missing.toml"\n'])
ENCODING = mostly(["utf-8"], ["latin-1", "binary"])

SET = st.lists(mostly(["reflex.G_SOL=1.2", "delay.neural_step=0.0005", "reflex.G_VAS=2"],
                      ["delay.neural_step=0.0007", "reflex.G_SOL=-5", "reflex.G_SOL=1e9", "nope.x=1", "G_SOL",
                       "reflex.G_SOL=high", "reflex.G_SOL=inf", "reflex.G_SOL=[1,2]"]), max_size=2)
FLAG_DURATION = mostly([None, None, "0.002"], ["1e-320", "nan", "-1", "0.0005", "abc"])
FLAG_SEED = mostly([None, "3"], ["-1", "x"])
FLAG_PARAMS = mostly([None, "gh2010"], ["missing", "latin-1", "nul"])
OUT = mostly(["fresh", "previous", "nested"], ["file", "under-file", "empty", "foreign", "nul"])


@dataclass
class Case:
    scenario: str
    encoding: str
    sets: list[str]
    duration: str | None
    seed: str | None
    params: str | None
    out: str


CASES = st.builds(
    Case,
    scenario=st.tuples(DURATION, EXTRA_KEY, TERRAIN, INITIAL, CONTACT, RECORD, PUSH).map(
        lambda p: f"duration_s = {toml_value(p[0])}\nparams = {toml_value(str(PARAMS))}\n{p[1]}" + "".join(p[2:])),
    encoding=ENCODING, sets=SET, duration=FLAG_DURATION, seed=FLAG_SEED, params=FLAG_PARAMS, out=OUT)


def _arguments(case: Case, work: Path) -> tuple[list[str], Path | None]:
    """argv for the case, and the DIR whose state is checked (None if --out names no folder)."""
    scenario = work / "s.toml"
    if case.encoding == "binary":
        scenario.write_bytes(b"\x89\x00\xff" + case.scenario.encode())
    elif case.encoding == "latin-1":
        scenario.write_bytes(case.scenario.encode() + '# Gel\xe4nde\n'.encode("latin-1"))
    else:
        scenario.write_text(case.scenario, encoding="utf-8")
    out = {"fresh": work / "new", "previous": work / "DIR", "nested": work / "a" / "b" / "run",
           "file": work / "afile", "under-file": work / "afile" / "run", "empty": "", "foreign": work / "mine",
           "nul": "o\0x"}[case.out]
    argv = ["run", str(scenario), "--out", str(out)]
    for item in case.sets:
        argv += ["--set", item]
    if case.duration is not None:
        argv += ["--duration", case.duration]
    if case.seed is not None:
        argv += ["--seed", case.seed]
    if case.params is not None:
        params = {"gh2010": str(PARAMS), "missing": str(work / "missing.toml"),
                  "latin-1": str(work / "latin.toml"), "nul": "p\0.toml"}[case.params]
        (work / "latin.toml").write_bytes(b"[reflex]\nG_SOL = 1.2 # \xe4\n")
        argv += ["--params", params]
    return argv, (out if isinstance(out, Path) else None)


def _prepare(work: Path) -> None:
    (work / "DIR").mkdir()
    for name in output.RUN_FILES:
        (work / "DIR" / name).write_bytes(f"previous {name}".encode())
    (work / "afile").write_text("a file, not a folder")
    (work / "mine").mkdir()
    (work / "mine" / "notes.txt").write_text("the user's own file")


def _state(work: Path) -> dict[str, bytes]:
    return snapshot(work)


@pytest.fixture
def fast_report(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(output, "write_report", lambda path, *a, **k: Path(path).write_bytes(b"\x89PNG stub"))


@settings(max_examples=EXAMPLES, deadline=None, derandomize=True, database=None,
          phases=[Phase.explicit, Phase.generate, Phase.shrink],
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture,
                                 HealthCheck.data_too_large])
@given(case=CASES)
def test_any_input_exits_0_or_2_and_dir_is_new_and_complete_or_untouched(case: Case, fast_report: None) -> None:
    work = Path(tempfile.mkdtemp(prefix="rw-prop-"))
    try:
        _prepare(work)
        argv, out = _arguments(case, work)
        before = _state(work)
        err = io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            try:
                status = main(argv)
                parsed = True
            except SystemExit as exit_:  # argparse: a flag value of the wrong type ("--seed x")
                status, parsed = exit_.code, False
        text = err.getvalue()
        assert status in (0, 2), (argv, text)
        assert "Traceback" not in text, text
        assert strays(work) == [] and (out is None or not out.parent.is_dir() or strays(out.parent) == [])
        event(f"exit {status}")
        if status == 2:
            if parsed:
                assert len(text.strip().splitlines()) == 1, text
            assert _state(work) == before, "a refused run changed files"
            return
        assert out is not None
        files = snapshot(out)
        assert set(files) <= set(output.RUN_FILES) and {"summary.json", "trace.json"} <= set(files)
        assert not any(data.startswith(b"previous") for data in files.values()), "a file of the earlier run stayed"
        summary = json.loads(files["summary.json"])
        provenance = json.loads(files["trace.json"])
        assert summary["complete"] is True and summary["ended"] in ("reached its duration", "fell", "stopped early")
        assert provenance["scenario"]["source"] == str((work / "s.toml").resolve())
        if summary["ended"] == "reached its duration":
            assert "trace.csv" in files
        outside = {k: v for k, v in _state(work).items() if not (work / k).is_relative_to(out)}
        assert outside == {k: v for k, v in before.items() if not (work / k).is_relative_to(out)}
    finally:
        shutil.rmtree(work, ignore_errors=True)
