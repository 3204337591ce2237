"""A modulability (or other 3FBL optimization) CONFIG moved onto a model built on another FBL base (the rebuild,
studies/cpg_rebuild/README.md).

    python -m reflexwalk.cpg.speed.rebase CONFIG --model MODEL_FILE --out DIR [--fbl BASE] [--from-fbl FILE]
                                          [--set KEY=VALUE ...]

The committed speed studies start from a model file built on GH2010's gains: `studies/cpg_speed/start.toml` is
params/3fbl_hipB_SOLcst.toml plus the kinds as design variables, `studies/cpg_speed_coopt/start.toml` is
params/3fbl_speed_mixing.toml's, `studies/cpg_speed_direct/start.toml` params/3fbl_speed.toml's; their CONFIGs name
those start files and give the co-optimized reflex gains ranges of about +-35 % around GH2010's. This writes, into
DIR, the same CONFIG on MODEL_FILE (e.g. a 3fbl_hipB_SOLcst.toml of `reflexwalk cpg models --base FILE`):

- `DIR/start.toml`: MODEL_FILE's values plus every `cpg.<pathway>.cst` design variable of the CONFIG from the
  model's kinds (1 for cst, 0 for osc; a pathway without a CPG gets the paper's kind, cst distal and osc proximal,
  as the committed starts do); a design variable the model does not set (`cpg.engage_ramp`) keeps the committed
  start's value. Its header names the model and its FBL base ("FBL gains of X"), which `speed_model` carries on;
- `DIR/<CONFIG name>`: the CONFIG with `start` (and `scenario`) pointing there, every `"reflex.<gain>" = [lo, hi]`
  range scaled by base / from-fbl (BASE's gain over `--from-fbl`'s, default params/gh2010.toml, the FBL the ranges
  were set around), so each range lies around the base's gain as it lay around GH2010's (clipped to the FMU's
  declared range), and each `--set KEY=VALUE` (a top-level key such as `generations`, or `evaluator.options.KEY`)
  applied: the rebuild's quick run shortens the holds and the budget this way.

On GH2010's own models (the committed params/3fbl_*.toml, BASE gh2010.toml) the start written equals the committed
start's values and the ranges stay as they are (tests/cpg/test_rebuild.py). A CONFIG that was rebased already is
refused (its ranges would be scaled twice): rebase the original.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ...errors import UserError
from ...params import ParamValue, load_params, write_params
from ...resources import default_fmu_path, params_dir, project_dir, resolve_params
from ..fdb_min.fdb_min_search import _KIND as PAPER_KIND  # the paper's kind: cst distal, osc proximal (2.6)
from ..model_files import base_name, fbl_base_of

KIND_SUFFIX = ".cst"  # reflexwalk.optimize.modulability: < 0.5 osc, >= 0.5 cst
TYPE_CST, TYPE_OSC = 2, 1
MARKER = "# rebased by reflexwalk.cpg.speed.rebase"


@dataclass(frozen=True)
class Rebased:
    config: Path
    start: Path
    ranges: dict[str, tuple[tuple[float, float], tuple[float, float]]]  # gain -> (old, new) range


def start_values(model: Mapping[str, ParamValue], design: Sequence[str],
                 committed_start: Mapping[str, ParamValue]) -> dict[str, ParamValue]:
    """The start: `model`'s values, each `cpg.<p>.cst` design variable from the model's kind, other design variables
    the model does not set from the committed start."""
    values: dict[str, ParamValue] = dict(model)
    for name in design:
        if name.startswith("cpg.") and name.endswith(KIND_SUFFIX):
            pathway = name[len("cpg."):-len(KIND_SUFFIX)]
            kind = int(model.get(f"cpg.{pathway}.type", 0))
            if kind == 0:
                cst = PAPER_KIND.get(pathway, "cst") == "cst"  # what the committed starts give such a pathway
            else:
                cst = kind == TYPE_CST
            values[name] = 1.0 if cst else 0.0
        elif name not in values and name in committed_start:
            values[name] = committed_start[name]
    return values


def _number(value: float) -> str:
    return repr(round(float(value), 6))


def scaled_ranges(text: str, base: Mapping[str, ParamValue], origin: Mapping[str, ParamValue],
                  limits: Mapping[str, tuple[float | None, float | None]]) -> tuple[str, dict[str, Any]]:
    """`text` with every `"reflex.<gain>" = [lo, hi]` line scaled by base / origin (unchanged where they are equal)."""
    changed: dict[str, Any] = {}
    pattern = re.compile(r'^(\s*"(reflex\.[A-Za-z0-9_]+)"\s*=\s*)\[\s*([^,\]]+)\s*,\s*([^\]]+?)\s*\](.*)$')
    lines = []
    for line in text.splitlines():
        found = pattern.match(line)
        if found:
            head, name, lo, hi, tail = found.groups()
            b, o = base.get(name), origin.get(name)
            if b is not None and o is not None and float(o) != 0.0 and float(b) != float(o):
                ratio = float(b) / float(o)
                new = sorted((float(lo) * ratio, float(hi) * ratio))
                low, high = limits.get(name, (None, None))
                new = [max(v, low) if low is not None else v for v in new]
                new = [min(v, high) if high is not None else v for v in new]
                changed[name] = ((float(lo), float(hi)), (new[0], new[1]))
                line = f"{head}[{_number(new[0])}, {_number(new[1])}]{tail}"
        lines.append(line)
    return "\n".join(lines) + ("\n" if text.endswith("\n") else ""), changed


def _toml_value(text: str) -> str:
    """A --set value as TOML: a number or boolean stays, anything else becomes a string."""
    try:
        tomllib.loads(f"x = {text}")
        return text
    except tomllib.TOMLDecodeError:
        return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def apply_settings(text: str, settings: Mapping[str, str]) -> str:
    """`KEY = value` lines replaced (or added) at the top level (KEY `generations`) or in `[evaluator.options]` (KEY
    `evaluator.options.NAME`); other lines and comments stay."""
    lines = text.splitlines()
    for key, value in settings.items():
        table, _, name = key.rpartition(".")
        if table not in ("", "evaluator.options") or not re.fullmatch(r"[A-Za-z0-9_]+", name):
            raise UserError(f"--set {key}={value}: expected a top-level key or evaluator.options.NAME")
        # the table's lines: from its header (or the file's start) to the next header
        headers = [i for i, line in enumerate(lines) if re.match(r"^\s*\[", line)]
        if table:
            at = next((i for i in headers if re.match(rf"^\s*\[{re.escape(table)}\]", lines[i])), None)
            if at is None:
                lines += ["", f"[{table}]"]
                headers.append(len(lines) - 1)
                at = len(lines) - 1
            first = at + 1
        else:
            first = 0
        end = next((i for i in headers if i >= first), len(lines))
        new = f"{name} = {_toml_value(value)}  # (rebuild)"
        for i in range(first, end):
            if re.match(rf"^\s*{re.escape(name)}\s*=", lines[i]):
                lines[i] = new
                break
        else:
            while end > first and not lines[end - 1].strip():  # before the blank lines that end the table
                end -= 1
            lines.insert(end, new)
    return "\n".join(lines) + "\n"


def _path_text(path: Path, config_out: Path) -> str:
    """A path as the written CONFIG gives it: relative to the project when the CONFIG lies in it (the optimizer
    resolves relative paths against the project root), else absolute."""
    from ...optimize.config import project_root

    root = project_root(config_out)
    try:
        return Path(os.path.relpath(path.resolve(), root.resolve())).as_posix() \
            if path.resolve().is_relative_to(root.resolve()) else str(path.resolve())
    except ValueError:
        return str(path.resolve())


def _replace_key(text: str, key: str, value: str) -> str:
    pattern = re.compile(rf'^(\s*{key}\s*=\s*)"[^"]*"(.*)$', re.M)
    if not pattern.search(text):
        raise UserError(f"no top-level {key} = \"...\" line to replace")
    return pattern.sub(lambda m: f'{m.group(1)}"{value}"{m.group(2)}', text, count=1)


def rebase(config: Path, model: Path, out_dir: Path, *, fbl: Path | None = None, from_fbl: Path | None = None,
           settings: Mapping[str, str] | None = None) -> Rebased:
    """Write `out_dir`/start.toml and `out_dir`/<config name> (module docstring)."""
    from ...fmu_interface import read_interface
    from ...optimize.config import load_config

    config, model, out_dir = Path(config), Path(model), Path(out_dir)
    text = config.read_text(encoding="utf-8")
    if MARKER in text:
        raise UserError(f"{config}: rebased already (its reflex ranges would be scaled twice); rebase the original")
    loaded = load_config(config)
    committed_start = load_params(loaded.start) if loaded.start is not None else {}
    model_values = load_params(model)
    design = [q.name for q in loaded.parameters]
    named = fbl_base_of(model)
    if fbl is None:
        if named is None:
            raise UserError(f"{model}: its header names no FBL base (\"FBL gains of X\"); give --fbl FILE")
        fbl = _named_file(named, model)
    from_fbl = from_fbl or params_dir() / "gh2010.toml"

    out_dir.mkdir(parents=True, exist_ok=True)
    start_out = out_dir / "start.toml"
    config_out = out_dir / config.name
    values = start_values(model_values, design, committed_start)
    header = (
        f"Start of the optimization {config_out.name} (rebased by reflexwalk.cpg.speed.rebase from {_shown(config)}):\n"
        f"{_shown(model)} (FBL gains of {named or base_name(fbl)}) plus the design variables cpg.<pathway>.cst "
        "(1 = cst, 0 = osc predictor; reflexwalk.optimize.modulability)"
        + (", and the committed start's " + ", ".join(sorted(k for k in design if k not in model_values
                                                             and not k.endswith(KIND_SUFFIX)))
           if any(k not in model_values and not k.endswith(KIND_SUFFIX) for k in design) else "") + ".\n"
        "Not a parameter file for `reflexwalk run`: the cst keys are not FMU parameters.")
    write_params(start_out, values, header=header)

    interface = read_interface(default_fmu_path())
    limits = {name: (v.min, v.max) for name, v in interface.parameters.items()}
    new_text, ranges = scaled_ranges(text, load_params(fbl), load_params(from_fbl), limits)
    new_text = _replace_key(new_text, "start", _path_text(start_out, config_out))
    if loaded.scenario is not None:
        new_text = _replace_key(new_text, "scenario", _path_text(loaded.scenario, config_out))
    if settings:
        new_text = apply_settings(new_text, settings)
    lines = [f"{MARKER} from {_shown(config)} onto {_shown(model)} (FBL gains of {named or base_name(fbl)}):",
             f"#   start {start_out.name} (written beside this file); reflex ranges scaled by {base_name(fbl)} / "
             f"{base_name(from_fbl)}" + (f" ({len(ranges)} of them)" if ranges else " (none changed)")
             + (f"; set: {', '.join(f'{k}={v}' for k, v in settings.items())}" if settings else "")]
    new_text = "\n".join(lines) + "\n" + new_text
    tomllib.loads(new_text)  # still TOML
    config_out.write_text(new_text, encoding="utf-8")
    load_config(config_out)  # and a CONFIG the optimizer accepts (one line naming it if not)
    return Rebased(config_out, start_out, ranges)


def _shown(path: Path) -> str:
    try:
        return Path(path).resolve().relative_to(project_dir().resolve()).as_posix()
    except ValueError:
        return str(path)


def _named_file(named: str, model: Path) -> Path:
    """The file a header's "FBL gains of X" names (X relative to params/, the project, or a path)."""
    for candidate in (params_dir() / named, project_dir() / named, Path(named), model.parent / named):
        if candidate.is_file():
            return candidate
    raise UserError(f"{model}: its FBL base {named} was not found; give --fbl FILE")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m reflexwalk.cpg.speed.rebase", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("config", type=Path, help="the committed CONFIG, e.g. studies/cpg_speed/modulability.toml")
    p.add_argument("--model", required=True, help="the model file to start from (path or shipped name)")
    p.add_argument("--out", type=Path, required=True, help="folder for start.toml and the CONFIG")
    p.add_argument("--fbl", help="the FBL base the ranges move to (default: the one the model's header names)")
    p.add_argument("--from-fbl", help="the FBL the CONFIG's ranges were set around (default params/gh2010.toml)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="a top-level key (generations=1) or evaluator.options.NAME (evaluator.options.hold_s=3)")
    args = p.parse_args(argv)
    try:
        settings = {}
        for item in args.set:
            key, sep, value = item.partition("=")
            if not sep or not key:
                raise UserError(f"--set {item}: expected KEY=VALUE")
            settings[key.strip()] = value.strip()
        done = rebase(args.config, resolve_params(args.model), args.out,
                      fbl=resolve_params(args.fbl) if args.fbl else None,
                      from_fbl=resolve_params(args.from_fbl) if args.from_fbl else None, settings=settings)
    except UserError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    for name, (old, new) in done.ranges.items():
        print(f"  {name}: [{old[0]:g}, {old[1]:g}] -> [{new[0]:.4g}, {new[1]:.4g}]")
    print(f"wrote {done.config} and {done.start}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
