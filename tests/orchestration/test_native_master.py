"""The compiled exchange step (orchestration/native) and the Python reference master give the same run, bit for
bit: every recorded value, every time, the stop reason and the summary (docs/performance.md, "The native step").

Durations are short but each case passes through what makes its scenario different: walk_flat's touchdowns and
stick/slip switches, walk_slopes' changes of ground line (its slopes start at x = 3 m, about 2.3 s in), a push,
a 3FBL model after its CPGs engage with the supraspinal inputs driven, and a fall.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from reflexwalk.mechanics import Push
from reflexwalk.native.library import available
from reflexwalk.resources import scenarios_dir
from reflexwalk.scenario import load_scenario
from reflexwalk.simulation import simulate

pytestmark = pytest.mark.skipif(available() is not None, reason=f"compiled step unavailable: {available()}")


def _both(scenario):  # noqa: ANN001, ANN202
    python = simulate(scenario, master="python")
    native = simulate(scenario, master="native")
    assert python.provenance["master"] == "python" and native.provenance["master"] == "native"
    return python, native


def _assert_same_run(python, native) -> None:  # noqa: ANN001
    assert native.trace.names == python.trace.names
    assert native.trace.time.tobytes() == python.trace.time.tobytes()
    assert native.trace.values.shape == python.trace.values.shape
    differ = np.nonzero((native.trace.values != python.trace.values).any(axis=0))[0]
    assert native.trace.values.tobytes() == python.trace.values.tobytes(), (
        f"channels differ: {[python.trace.names[i] for i in differ[:10]]}")
    assert native.stop_reason == python.stop_reason
    for key, value in python.summary.items():
        if key in ("wall_time_s", "realtime_factor"):
            continue
        other = native.summary[key]
        assert other == value or (isinstance(value, float) and np.isnan(value) and np.isnan(other)), key


CASES = {
    "walk_flat": (scenarios_dir() / "walk_flat.toml", 4.0),
    "walk_slopes": (scenarios_dir() / "walk_slopes.toml", 6.0),
    "push": (scenarios_dir() / "push.toml", 0.0),  # its push, moved to 1.5 s (below)
    "3fbl_speed_transition": (scenarios_dir() / "speed_transition.toml", 6.5),  # CPGs engage at 5 s
}


@pytest.mark.parametrize("case", list(CASES))
def test_native_step_gives_the_python_trace_bit_for_bit(case: str) -> None:
    path, duration = CASES[case]
    scenario = load_scenario(path)
    if case == "push":
        push = scenario.pushes[0]
        scenario = dataclasses.replace(scenario, pushes=(Push(push.force_n, 1.5, push.duration_s),))
        duration = 3.5
    scenario = dataclasses.replace(scenario, duration_s=duration)
    if case.startswith("3fbl"):
        scenario = dataclasses.replace(scenario, record=dataclasses.replace(scenario.record, channels=["*"]))
    python, native = _both(scenario)
    assert python.stop_reason is None, python.stop_reason
    _assert_same_run(python, native)


def test_a_fall_ends_both_paths_at_the_same_step_with_the_same_reason() -> None:
    scenario = load_scenario(scenarios_dir() / "walk_flat.toml")
    scenario = dataclasses.replace(scenario, duration_s=6.0, pushes=(Push(400.0, 1.0, 0.3),))
    python, native = _both(scenario)
    assert python.fell and python.stop_reason.startswith("fell at t = ")
    _assert_same_run(python, native)


def test_native_step_without_recording_gives_the_same_summary() -> None:
    scenario = dataclasses.replace(load_scenario(scenarios_dir() / "walk_flat.toml"), duration_s=3.0)
    python = simulate(scenario, master="python", record=False)
    native = simulate(scenario, master="native", record=False)
    assert native.trace is None
    assert {k: v for k, v in native.summary.items() if isinstance(v, float) and not np.isnan(v)
            and k not in ("wall_time_s", "realtime_factor")} == {
        k: v for k, v in python.summary.items() if isinstance(v, float) and not np.isnan(v)
        and k not in ("wall_time_s", "realtime_factor")}


def test_an_unknown_master_is_refused() -> None:
    scenario = load_scenario(scenarios_dir() / "walk_flat.toml")
    with pytest.raises(ValueError, match="master='fortran'"):
        simulate(scenario, master="fortran")
