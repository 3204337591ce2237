"""Speed transition (paper 3.3 / 4.2.1): omega and mu scheduled during one walk, speed over time plotted."""

from __future__ import annotations

import io
import json
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ...params import load_params
from ...runs.atomic import write_bytes_atomic, write_text_atomic
from ...runs.folder import OutputFolder
from ...runs.progress import heartbeat
from ...scenario import SupraspinalPoint, load_scenario
from ..runs import check_model_file, run

TRANSITION_FILES = ("speed.png", "summary.json")
WINDOW_S = 2.0  # moving window of the forward speed (about two strides)


def speed_over_time(time: np.ndarray, com_x: np.ndarray, window_s: float = WINDOW_S) -> tuple[np.ndarray, np.ndarray]:
    """Forward speed as the CoM displacement over a centred window (removes the within-stride oscillation)."""
    dt = float(time[1] - time[0])
    half = max(1, round(window_s / dt / 2))
    centre = np.arange(half, len(time) - half)
    return time[centre], (com_x[centre + half] - com_x[centre - half]) / (time[centre + half] - time[centre - half])


def held_speed_command(points: Sequence[SupraspinalPoint], a: float, b: float) -> float | None:
    """The speed command held from a to b (the schedule points at both ends ask the same speed), else None."""
    at = {p.time_s: p.speed_m_s for p in points}
    start = at.get(a)
    if start is None and a == 0.0 and points and points[0].time_s > 0.0:
        start = points[0].speed_m_s  # held before the first point
    end = at.get(b, start if b >= max(at, default=0.0) else None)
    return start if start is not None and end == start else None


def run_transition(scenario_path: Path, out_dir: Path | str, duration_s: float | None = None,
                   params_file: Path | None = None) -> int:
    """Walk the scenario (for `duration_s` if given, e.g. to stop before a final jump; with `params_file` in place
    of its own parameter file, as `reflexwalk run --params`) and write the plot."""
    import dataclasses

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ...errors import UserError
    from ...scenario import check_runnable, duration_problem

    folder = OutputFolder(out_dir, owned=lambda name: name in TRANSITION_FILES)
    scenario = load_scenario(scenario_path)
    if params_file is not None:
        check_model_file(params_file)  # a mistake in it: one line naming it, before the scenario's commands use it
        scenario = dataclasses.replace(scenario, params=load_params(params_file), params_file=params_file.resolve())
        check_runnable(scenario)  # its speed commands through this file's [speed_map]
    else:
        check_model_file(scenario.params_file)  # its [speed_map] too, which the walk reads only for speed commands
    if duration_s is not None:
        problem = duration_problem(duration_s)
        if problem:
            raise UserError(f"--duration {duration_s!r}: {problem}")
        scenario = dataclasses.replace(scenario, duration_s=float(duration_s))
        check_runnable(scenario)
    folder.probe()
    with heartbeat(f"reflexwalk cpg transition: {scenario.name}"):  # off a terminal: a line every 20 s
        result = run(scenario, progress=sys.stderr.isatty())
    trace = result.trace
    t, v = speed_over_time(trace.time, trace["body.com.x"])
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 6), sharex=True, constrained_layout=True)
    a1.plot(t, v)
    a1.set_ylabel(f"forward speed [m/s] ({WINDOW_S:g} s window)")
    a1.set_title(f"{scenario.name}: {'fell: ' + str(result.stop_reason) if result.fell else 'walked'}")
    a2.plot(trace.time, trace["supraspinal.frequency_in_use"], label="omega [Hz]")
    a2.plot(trace.time, trace["supraspinal.amplitude_in_use"], label="mu")
    a2.set_xlabel("time [s]")
    a2.legend()
    png = io.BytesIO()
    fig.savefig(png, format="png", dpi=110)
    plt.close(fig)
    inside = [p.time_s for p in scenario.supraspinal if 0.0 < p.time_s < scenario.duration_s]
    points = [0.0, *inside, scenario.duration_s]
    plateaus = []
    for a, b in zip(points[:-1], points[1:], strict=True):
        sel = (t >= a + WINDOW_S) & (t <= b - WINDOW_S / 2)
        if sel.any():
            plateau = {"from_s": a, "to_s": b, "mean_speed_m_s": float(v[sel].mean())}
            command = held_speed_command(scenario.supraspinal, a, b)
            if command is not None:  # a hold of a speed command: what was asked and how close the walk came
                plateau.update(speed_command_m_s=command, speed_error_m_s=plateau["mean_speed_m_s"] - command)
            plateaus.append(plateau)
    from ..model_files import base_name, fbl_base_of

    summary = {"params_file": base_name(scenario.params_file), "fbl_base": fbl_base_of(scenario.params_file),
               "fell": result.fell, "stop_reason": result.stop_reason, "plateaus": plateaus,
               "steady_speed_m_s": result.summary.get("steady_speed_m_s")}

    def fill(tmp: Path) -> None:
        write_bytes_atomic(tmp / "speed.png", png.getvalue())
        write_text_atomic(tmp / "summary.json", json.dumps(summary, indent=2) + "\n")

    folder.write(fill)  # the folder is replaced whole (reflexwalk.runs.folder)
    for p in plateaus:
        asked = f" (command {p['speed_command_m_s']:.3f} m/s)" if "speed_command_m_s" in p else ""
        print(f"{p['from_s']:6.1f} .. {p['to_s']:6.1f} s: {p['mean_speed_m_s']:.3f} m/s{asked}")
    print("fell: " + str(result.stop_reason) if result.fell else "walked the whole scenario")
    return 0 if not result.fell else 1


# -- the transition scenario on another model (the rebuild, studies/cpg_rebuild) -----------------------------------

NOMINAL_TOLERANCE = 1e-3  # a schedule value this close to the template model's start value is its nominal command


def scenario_on_model(template: Path, params_file: Path, out: Path) -> str:
    """`template`'s text (scenarios/speed_transition.toml) walked by `params_file` instead of its own model: `params`
    points at it, and every `frequency` / `amplitude` of the schedule that is the template model's nominal command
    (its `supraspinal.frequency_start` / `amplitude_start`: 0.9502 Hz, the GH2010 gait's) becomes `params_file`'s.
    The other commands (0.3 Hz) stay as they are. A schedule holds its first point from t = 0, so without this a model
    with another gait frequency would be commanded the GH2010 frequency from the start (the rebuilt 3FBL_hipA on
    fbl_paper/sol01, nominal 0.760 Hz, fell at 8 s so)."""
    import os
    import re

    scenario = load_scenario(template)
    old, new = load_params(scenario.params_file), load_params(params_file)
    nominal = {key: (float(old.get(f"supraspinal.{start}", 1.0)), float(new.get(f"supraspinal.{start}", 1.0)))
               for key, start in (("frequency", "frequency_start"), ("amplitude", "amplitude_start"))}
    params_rel = Path(os.path.relpath(Path(params_file).resolve(), Path(out).resolve().parent)).as_posix()
    lines = []
    for line in template.read_text(encoding="utf-8").splitlines():
        found = re.match(r"^(\s*)(frequency|amplitude)(\s*=\s*)([0-9.eE+-]+)(.*)$", line)
        if found and abs(float(found.group(4)) - nominal[found.group(2)][0]) <= NOMINAL_TOLERANCE:
            line = f"{found.group(1)}{found.group(2)}{found.group(3)}{nominal[found.group(2)][1]!r}{found.group(5)}"
        elif re.match(r"^\s*params\s*=", line):
            line = f'params = "{params_rel}"'
        lines.append(line)
    head = [f"# written by python -m reflexwalk.cpg.speed.transition {params_file} --out {out} --scenario {template}:",
            f"# the nominal command {nominal['frequency'][0]:g} Hz, mu {nominal['amplitude'][0]:g} of "
            f"{Path(scenario.params_file).name} replaced by {Path(params_file).name}'s own "
            f"{nominal['frequency'][1]:g} Hz, mu {nominal['amplitude'][1]:g}; the other commands as they were"]
    return "\n".join(head + lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    import argparse

    from ...errors import UserError
    from ...resources import resolve_params, scenarios_dir
    from ...runs import committed

    p = argparse.ArgumentParser(prog="python -m reflexwalk.cpg.speed.transition",
                                description="Write the speed-transition scenario for another 3FBL model: its params "
                                "and its own nominal command (scenario_on_model).")
    p.add_argument("params", help="the model's parameter file (path or shipped name), e.g. a rebuilt 3fbl_hipA.toml")
    p.add_argument("--out", type=Path, required=True, help="the scenario file to write")
    p.add_argument("--scenario", type=Path, default=scenarios_dir() / "speed_transition.toml",
                   help="the template (default scenarios/speed_transition.toml)")
    committed.add_option(p, "a tracked scenario such as scenarios/speed_transition.toml")
    args = p.parse_args(argv)
    try:
        committed.refuse_committed(args.out, args.update_committed)
        params = resolve_params(args.params)
        check_model_file(params)
        text = scenario_on_model(args.scenario, params, args.out)
    except UserError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    args.out.parent.mkdir(parents=True, exist_ok=True)
    write_text_atomic(args.out, text)
    load_scenario(args.out)  # what it wrote loads (and its schedule is runnable)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
