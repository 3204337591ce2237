"""A 3FBL model's speed sweep scenario, written from its measured speed map (issue 17).

    python -m reflexwalk.cpg.speed.sweep PARAMS --out runs/speed_sweep.toml [--jump-s 2]
    python -m reflexwalk.cpg.speed.sweep PARAMS --out scenarios/speed_sweep.toml --update-committed   (maintainers)

The sweep asks speeds only (`[[supraspinal]] speed_m_s`; the master turns them into omega and mu through the
map, the reflex gains never change): the model's nominal command (its `supraspinal.frequency_start` and
`amplitude_start`, the FMU's default mu 1 if it sets none) until `SETTLE_S` (the CPGs engage at 5 s), then the
slowest speed of the map, up through every speed of the map to the fastest, down again to the slowest, each
reached in a ramp of `RAMP_S` and held `HOLD_S` (the timing of the modulability optimization walks), then one
jump across the whole range, slowest to fastest, in a ramp of `jump_s`, held `JUMP_HOLD_S`.
It starts from the reference walk's initial state (scenarios/walk_flat.toml). `reflexwalk cpg transition
--scenario FILE` walks it and lists each hold's reached speed.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from ...errors import ParamsError, UserError
from ...params import SpeedMap, load_params, load_speed_map
from ...resources import scenarios_dir
from ...runs import committed
from ...scenario import load_scenario

DEFAULT_MU = 1.0  # the FMU's supraspinal.amplitude_start: the learnt amplitude
SETTLE_S, RAMP_S, HOLD_S, JUMP_HOLD_S = 8.0, 1.0, 6.0, 10.0


def sweep_schedule(speed_map: SpeedMap, jump_s: float = 2.0) -> list[tuple[float, float]]:
    """(time_s, speed_m_s) points after the nominal command: up, down, then the jump."""
    speeds = list(speed_map.speed_m_s)
    points, t = [], SETTLE_S
    for speed in speeds + speeds[-2::-1]:
        points += [(t + RAMP_S, speed), (t + RAMP_S + HOLD_S, speed)]
        t += RAMP_S + HOLD_S
    return points + [(t + jump_s, speeds[-1])]


def _num(value: float) -> str:
    return f"{value:g}" if float(value).is_integer() else repr(float(value))


def sweep_scenario_text(params_file: Path, out: Path, name: str, jump_s: float = 2.0) -> str:
    """The scenario file's text; its `params` is `params_file` relative to the scenario's folder."""
    speed_map = load_speed_map(params_file)
    if speed_map is None:
        raise ParamsError(f"{params_file}: no [speed_map] table; write one with `reflexwalk cpg speedmap MODEL`")
    values = load_params(Path(params_file))
    if "supraspinal.frequency_start" not in values:
        raise ParamsError(f"{params_file}: no supraspinal.frequency_start, the model's nominal CPG frequency "
                          "(`reflexwalk cpg models` writes it)")
    nominal = (float(values["supraspinal.frequency_start"]),
               float(values.get("supraspinal.amplitude_start", DEFAULT_MU)))
    points = sweep_schedule(speed_map, jump_s)
    low, high = speed_map.range_m_s
    duration = points[-1][0] + JUMP_HOLD_S
    params_rel = Path(os.path.relpath(Path(params_file).resolve(), Path(out).resolve().parent)).as_posix()
    initial = load_scenario(scenarios_dir() / "walk_flat.toml").initial
    lines = [
        f"# 3FBL speed sweep (issue 17) of {Path(params_file).name}, written by",
        f"#   python -m reflexwalk.cpg.speed.sweep {params_file} --out {out} --jump-s {_num(jump_s)}",
        "# from its measured speed map ([speed_map], docs/cpg.md): speed commands only, the slowest speed of the map,",
        "# up through every speed of the map to the fastest, down again to the slowest, then one jump across the",
        f"# whole range in {_num(jump_s)} s. Holds of {_num(HOLD_S)} s after {_num(RAMP_S)} s ramps. The reflex gains",
        "# never change; the master turns each speed into omega and mu. The CPGs engage at 5 s at the nominal command,",
        f"# which holds until {_num(SETTLE_S)} s.",
        f"# Run: reflexwalk cpg transition --scenario {out} --out DIR",
        "#      (speed over time -> speed.png; summary.json lists each hold's command and reached speed)",
        f'name = "{name}"',
        f'description = "{Path(params_file).stem}: {low:.2f} -> {high:.2f} -> {low:.2f} m/s through the speed map '
        f'({_num(HOLD_S)} s holds), then a jump to {high:.2f} m/s"',
        f"duration_s = {_num(duration)}",
        "seed = 0",
        f'params = "{params_rel}"',
        "",
        "[terrain]",
        'kind = "flat"',
        "",
        "[initial]",
        f"joint_angles = [{', '.join(repr(float(a)) for a in initial.joint_angles)}]",
        f"trunk_pitch = {initial.trunk_pitch!r}",
        f"forward_speed_mps = {initial.forward_speed_mps!r}",
        "",
        "[record]",
        "interval_s = 0.01  # every channel (animate and view need the pose and joint channels), every 10 ms",
    ]
    for t in (0.0, SETTLE_S):
        lines += ["", "[[supraspinal]]", f"time_s = {_num(t)}", f"frequency = {_num(nominal[0])}",
                  f"amplitude = {_num(nominal[1])}"]
    for t, speed in points:
        lines += ["", "[[supraspinal]]", f"time_s = {_num(t)}", f"speed_m_s = {speed!r}"]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    from ...runs.atomic import write_text_atomic

    p = argparse.ArgumentParser(prog="python -m reflexwalk.cpg.speed.sweep", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("params", type=Path, help="a 3FBL parameter file with a [speed_map]")
    p.add_argument("--out", type=Path, required=True, help="the scenario file to write")
    p.add_argument("--name", default=None, help="scenario name (default: the file's stem)")
    p.add_argument("--jump-s", type=float, default=2.0, help="duration of the final jump's ramp [s] (default 2)")
    committed.add_option(p, "a tracked scenario such as scenarios/speed_sweep.toml")
    args = p.parse_args(argv)
    if not args.jump_s > 0.0:
        p.error(f"--jump-s {args.jump_s}: expected a duration > 0 s")
    try:
        committed.refuse_committed(args.out, args.update_committed)
        text = sweep_scenario_text(args.params, args.out, args.name or args.out.stem, args.jump_s)
    except UserError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    write_text_atomic(args.out, text)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
