"""Rebuild every 3FBL model and study on another FBL base, in dependency order (studies/cpg_rebuild/README.md).

    .venv/bin/python studies/cpg_rebuild/rebuild.py BASE OUT [--quick] [--only STEP ...] [--dry-run]
                                                    [--update-committed]

BASE: an FBL parameter file (path or shipped name, as `reflexwalk run --params`: params/fbl_paper/sol01.toml,
fbl_paper/sol01). OUT: a folder laid out like the checkout (OUT/params/3fbl_*.toml, OUT/studies/cpg_*/,
OUT/scenarios/, OUT/runs/optimize/, OUT/logs/); nothing outside it is written. Each step is one command of the
project (printed as it starts, its output in OUT/logs/NN_<step>.log); a step whose outputs exist is skipped, so the
same command continues an interrupted rebuild (a stopped grid or sweep resumes from its partial file, a stopped
fdbmin reuses its kept trials, a stopped optimization resumes from its checkpoint, the terrain walks from their
JSONL file). A step that fails is reported, the steps that need its outputs are skipped, the others still run;
the summary at the end lists every step with its status and wall time (also OUT/rebuild.json).

--quick: each command's small settings (short walks, 3 x 3 grids, 3 shares per sweep, one coarse fdbmin pass, one
generation of 2 candidates with short holds, 2 terrains of 10 s): minutes, for checking the sequence, not results.

--update-committed: write the committed files of the checkout instead (params/, studies/, scenarios/; OUT keeps the
logs and the optimization runs), every command with its --update-committed. Steps are then skipped only when this
rebuild recorded them done in OUT/rebuild.json (the committed outputs exist from the start). Only for the
maintainers, after keeping the GH2010-based files as labelled variants (README, "Installing a rebuild").

One walk at a time: every Dask study gets --workers 1 (--workers N to change).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import shlex
import signal
import subprocess
import sys
import time
import tomllib
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from reflexwalk.resources import project_dir, resolve_params

HERE = Path(__file__).resolve().parent
#: Grids the committed studies have (studies/cpg_grid_<model>/), in the order they are rebuilt.
GRID_MODELS = ("ankle", "biArt", "hipA", "hipB", "hipB_SOLcst", "fdb_min_table3", "fdb_min", "fdb_min_sol_first",
               "fdb_min_limping")
SPEED_GRID_MODELS = ("speed_mixing", "speed", "speed_direct")
#: The files `cpg models` writes.
MODEL_FILES = ("ankle", "biArt", "hipA", "hipB", "fdb_min_table3", "hipB_SOLcst", "passive")
#: The fdb_min searches: (step, model file stem, trials folder, options), as the committed studies ran them
#: (docs/cpg.md, "The models"; each study's README).
FDB_MIN = (
    ("fdbmin_osc_first", "fdb_min", "cpg_fdb_min_osc", ["--kinds", "osc_first"]),
    ("fdbmin_paper_kinds", "fdb_min_paper_kinds", "cpg_fdb_min", []),
    ("fdbmin_robust", "fdb_min_robust", "cpg_fdb_min_robust", ["--kinds", "osc_first", "--push", "35"]),
    ("fdbmin_sol_first", "fdb_min_sol_first", "cpg_fdb_min_sol_first", ["--order", "sol_first"]),
    ("fdbmin_limping", "fdb_min_limping", "cpg_fdb_min_limping", ["--no-keep-gait"]),
)
#: The speed models: (model, study folder, committed CONFIG, the model its start is built on).
SPEED = (
    ("speed_mixing", "cpg_speed", "studies/cpg_speed/modulability.toml", "hipB_SOLcst"),
    ("speed", "cpg_speed_coopt", "studies/cpg_speed_coopt/modulability.toml", "speed_mixing"),
    ("speed_direct", "cpg_speed_direct", "studies/cpg_speed_direct/modulability.toml", "speed"),
)
#: --quick: what each command gets instead of its full settings.
QUICK = {
    "passive": ["--duration", "20"],  # one walk; with 10 s the check is too short to mean anything
    "fdbmin": ["--duration", "12", "--check-duration", "12", "--passes", "1", "--fine-passes", "0"],
    "sweep": ["--steps", "3", "--duration", "8"],
    "grid": ["--n", "3", "--duration", "8"],
    "transition": ["--duration", "25"],
    "sweep_walk": ["--duration", "20"],
    "validate": ["--seeds", "1001-1002", "--duration", "10"],
}
FULL = {
    "passive": ["--duration", "20"],
    "fdbmin": [],  # 60 s trials and check walk, 3 coarse passes, fine passes
    "sweep": ["--duration", "20"],
    "grid": ["--duration", "30"],
    "transition": [],
    "sweep_walk": [],
    "validate": ["--seeds", "1001-1020", "--duration", "60"],
}
#: --quick settings of the optimizations (only the keys a CONFIG has are set): one generation of 2 candidates,
#: 3 s holds measured over their last 2 s, a 2 s tail, 8 s direct starts.
QUICK_OPTIMIZE = {"generations": "1", "population": "2", "evaluator.options.hold_s": "3",
                  "evaluator.options.measure_s": "2", "evaluator.options.tail_s": "2",
                  "evaluator.options.direct_s": "8"}


@dataclass
class Step:
    name: str
    argv: list[str]
    outputs: list[Path]
    needs: list[Path] = field(default_factory=list)
    complete: Callable[[], bool] | None = None  # default: every output exists
    stdout_to: Path | None = None  # the command's printed output is this step's output (written on success)
    #: arguments known only when the step starts: the options that continue a stopped run (--resume, --reuse)
    extra: Callable[[], list[str]] = field(default=lambda: [])
    mkdir: list[Path] = field(default_factory=list)  # folders the command expects to exist

    def done(self) -> bool:
        return self.complete() if self.complete is not None else all(p.exists() for p in self.outputs)


def reflexwalk_cmd() -> list[str]:
    script = Path(sys.executable).with_name("reflexwalk")
    return [str(script)] if script.is_file() else [sys.executable, "-m", "reflexwalk.cli"]


def module_cmd(module: str) -> list[str]:
    return [sys.executable, "-m", module]


def _optimization_complete(config: Path, run: Path) -> Callable[[], bool]:
    def complete() -> bool:
        try:
            wanted = tomllib.loads(config.read_text(encoding="utf-8"))["generations"]
            done = json.loads((run / "checkpoint.json").read_text(encoding="utf-8"))["generations_done"]
        except (OSError, KeyError, ValueError):
            return False
        return int(done) >= int(wanted)
    return complete


def _has_speed_map(path: Path) -> Callable[[], bool]:
    return lambda: path.is_file() and "\n[speed_map]\n" in path.read_text(encoding="utf-8")


def steps_for(base: Path, out: Path, *, quick: bool, workers: int, update: bool) -> list[Step]:
    """The whole sequence, in dependency order."""
    root = project_dir() if update else out
    P, S, SC = root / "params", root / "studies", root / "scenarios"
    R = out / "runs"
    settings = QUICK if quick else FULL
    rw, w = reflexwalk_cmd(), ["--workers", str(workers)]
    upd = ["--update-committed"] if update else []
    model = {m: P / f"3fbl_{m}.toml" for m in (*MODEL_FILES, *(f[1] for f in FDB_MIN), *(s[0] for s in SPEED))}
    steps: list[Step] = []

    # 1. the CPG shapes and the Table 3 models, from the base's reference walk
    steps.append(Step("models", [*rw, "cpg", "models", "--base", str(base), "--out", str(P), "--duration", "30", *upd],
                      [model[m] for m in MODEL_FILES]))
    passive = S / "cpg_models" / "passive.json"
    steps.append(Step("passive", [*rw, "cpg", "passive", "--params", str(model["passive"]), "--out", str(passive),
                                  *settings["passive"]], [passive], [model["passive"]]))

    # 2. fdb_min: the paper's procedure on the base's passive set (its gait criterion walks the base, no CPG acting)
    for name, stem, trials, options in FDB_MIN:
        folder = S / trials

        def reuse(folder: Path = folder, name: str = name) -> list[str]:
            kept = folder / "trials.partial.csv"
            if kept.is_file():
                return ["--reuse", str(kept)]
            if name == "fdbmin_robust" and (S / "cpg_fdb_min_osc" / "trials.csv").is_file():
                return ["--reuse", str(S / "cpg_fdb_min_osc" / "trials.csv")]  # as the committed search did
            return []
        steps.append(Step(name, [*rw, "cpg", "fdbmin", *options, "--base", str(model["passive"]),
                                 "--out", str(model[stem]), "--trials", str(folder), *settings["fdbmin"], *w, *upd],
                          [model[stem], folder / "trials.csv"], [model["passive"]], extra=reuse))

    # 3. the single-pathway sweeps on the passive set (Table 4, Figure 6)
    for study in ("replacement", "alpha"):
        folder = S / f"cpg_{study}"
        steps.append(Step(study, [*rw, "cpg", study, "--params", str(model["passive"]), "--out", str(folder),
                                  *settings["sweep"], *w, *upd],
                          [folder / f"{study}.csv"], [model["passive"]],
                          extra=_partial(folder, study)))

    # 4. the omega x mu grids of the Table 3 and fdb_min models (Figure 8)
    for m in GRID_MODELS:
        steps.append(_grid(rw, m, model[m], S, settings, w, upd))

    # 5. the speed models: each modulability CONFIG moved onto the rebuilt model it starts from, optimized, shipped
    #    with its measured speed map (each study's README has the committed commands)
    for m, study, config, start_model in SPEED:
        folder, run = S / study, R / "optimize" / study
        rebased = folder / Path(config).name
        sets: list[str] = []
        if quick:
            keys = _config_keys(project_dir() / config)
            for key, value in QUICK_OPTIMIZE.items():
                if key in keys:
                    sets += ["--set", f"{key}={value}"]
        steps.append(Step(f"{m}_config", [*module_cmd("reflexwalk.cpg.speed.rebase"), str(project_dir() / config),
                                          "--model", str(model[start_model]), "--fbl", str(base), "--out",
                                          str(folder), *sets],
                          [rebased, folder / "start.toml"], [model[start_model]]))
        steps.append(Step(f"{m}_optimize", [*rw, "optimize", str(rebased), "--out", str(run), *w],
                          [run / "checkpoint.json"], [rebased], complete=_optimization_complete(rebased, run),
                          extra=lambda run=run: ["--resume"] if (run / "checkpoint.json").is_file() else []))
        design = folder / "design.toml"  # the fittest design, before its map (speedmap writes the model file)
        steps.append(Step(f"{m}_design", [*module_cmd("reflexwalk.cpg.speed.speed_model"), str(rebased), str(run),
                                          "--out", str(design), "--path", str(folder / "path.csv"),
                                          "--history", str(folder / "history.jsonl"), *upd],
                          [design, folder / "path.csv"], [run / "checkpoint.json"]))
        steps.append(Step(f"{m}_speedmap", [*rw, "cpg", "speedmap", m, "--grid", str(folder / "path.csv"),
                                            "--params", str(design), "--out", str(model[m]), *upd],
                          [model[m]], [design, folder / "path.csv"], complete=_has_speed_map(model[m])))
    for m in SPEED_GRID_MODELS:
        steps.append(_grid(rw, m, model[m], S, settings, w, upd))

    # 6. speed over time: the omega transition of 3FBL_hipA, the speed models' sweeps through their maps
    #    (scenarios/speed_transition.toml holds GH2010's 0.9502 Hz from t = 0: the rebuilt hipA gets its own nominal)
    transition, transition_file = S / "cpg_transition", SC / "speed_transition.toml"
    steps.append(Step("transition_scenario", [*module_cmd("reflexwalk.cpg.speed.transition"), str(model["hipA"]),
                                              "--out", str(transition_file), *upd], [transition_file],
                      [model["hipA"]]))
    steps.append(Step("transition", [*rw, "cpg", "transition", "--scenario", str(transition_file), "--out",
                                     str(transition), *settings["transition"], *upd],
                      [transition / "summary.json"], [transition_file]))
    for m, scenario, study in (("speed", "speed_sweep", "cpg_speed_coopt"),
                               ("speed_direct", "speed_sweep_direct", "cpg_speed_direct")):
        file = SC / f"{scenario}.toml"
        steps.append(Step(f"{scenario}_scenario", [*module_cmd("reflexwalk.cpg.speed.sweep"), str(model[m]),
                                                   "--out", str(file), *upd], [file], [model[m]]))
        sweep = S / study / "sweep"
        steps.append(Step(f"{scenario}_walk", [*rw, "cpg", "transition", "--scenario", str(file), "--out", str(sweep),
                                               *settings["sweep_walk"], *upd],
                          [sweep / "summary.json"], [file]))

    # 7. 60 s on the 20 fresh slope terrains: the base and every rebuilt file at its nominal command
    files = [model[m] for m in ("passive", "hipA", "hipB", "hipB_SOLcst", "biArt", "ankle", "fdb_min_table3",
                                "fdb_min", "fdb_min_paper_kinds", "fdb_min_robust", "fdb_min_sol_first",
                                "fdb_min_limping", "speed", "speed_direct", "speed_mixing")]
    v20 = S / "cpg_validate20"
    jsonl = v20 / f"walks_{base.stem}.jsonl"  # a file of its own: validate resumes by file path, and the committed
    #                                           walks.jsonl holds the GH2010 models' walks under the same paths
    steps.append(Step("validate20", [*module_cmd("reflexwalk.optimize.selection.validate"), *settings["validate"],
                                     "--no-flat", "--no-trace", *w, "--jsonl", str(jsonl), str(base)],
                      [v20 / f"survival_{base.stem}.txt"], [], stdout_to=v20 / f"survival_{base.stem}.txt",
                      extra=lambda: [str(f) for f in files if f.exists()],  # those a failed step left out: none
                      mkdir=[v20]))  # validate appends to its JSONL file but does not make its folder
    return steps


def _partial(folder: Path, study: str) -> Callable[[], list[str]]:
    return lambda: ["--resume"] if (folder / f"{study}.partial.json").is_file() else []


def _grid(rw: list[str], m: str, params: Path, S: Path, settings: dict[str, list[str]], w: list[str],
          upd: list[str]) -> Step:
    folder = S / f"cpg_grid_{m}"
    return Step(f"grid_{m}", [*rw, "cpg", "grid", m, "--params", str(params), "--out", str(folder),
                              *settings["grid"], *w, *upd],
                [folder / "grid.csv"], [params], extra=_partial(folder, "grid"))


def _config_keys(config: Path) -> set[str]:
    data = tomllib.loads(config.read_text(encoding="utf-8"))
    return {k for k in data if not isinstance(data[k], dict)} | {
        f"evaluator.options.{k}" for k in data.get("evaluator", {}).get("options", {})}


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _shown(argv: Sequence[str]) -> str:
    """A command as the README gives it: `reflexwalk ...` / `python -m ...`, paths in the checkout relative."""
    root = str(project_dir()) + os.sep
    parts = [Path(a).name if i == 0 and a.endswith("reflexwalk") else a.replace(root, "") for i, a in enumerate(argv)]
    if parts[0] == sys.executable or parts[0].endswith("python"):
        parts[0] = "python"
    return shlex.join(parts)


STOPPED_BY: list[str] = []  # the signal that stopped the driver, passed on to the running command


def run_step(step: Step, log: Path) -> int:
    """Run the command, its output to the terminal and to `log`; with `stdout_to`, its printed output becomes that
    file when it succeeds."""
    log.parent.mkdir(parents=True, exist_ok=True)
    for folder in step.mkdir:
        folder.mkdir(parents=True, exist_ok=True)
    argv = [*step.argv, *step.extra()]
    with open(log, "w", encoding="utf-8") as fh:
        fh.write(f"$ {_shown(argv)}\n")
        fh.flush()
        # its own process group: a Ctrl-C reaches the driver only, which passes it on once (a second signal would
        # make the command stop at once, without keeping what it has)
        proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, bufsize=1,
                                stdin=subprocess.DEVNULL, cwd=project_dir(), process_group=0)
        printed: list[str] = []
        assert proc.stdout is not None
        try:
            for line in proc.stdout:
                sys.stdout.write("    " + line)
                fh.write(line)
                printed.append(line)
        except KeyboardInterrupt:  # Ctrl-C or SIGTERM: the command stops itself and keeps what it has
            proc.send_signal(signal.SIGTERM if STOPPED_BY == ["SIGTERM"] else signal.SIGINT)
            for line in proc.stdout:
                sys.stdout.write("    " + line)
                fh.write(line)
            proc.wait()
            raise
        code = proc.wait()
    if step.stdout_to is not None and code == 0:
        step.stdout_to.parent.mkdir(parents=True, exist_ok=True)
        tmp = step.stdout_to.with_suffix(".tmp")
        tmp.write_text("".join(printed), encoding="utf-8")
        tmp.replace(step.stdout_to)
    return code


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="studies/cpg_rebuild/rebuild.py", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("base", help="FBL parameter file (path or shipped name)")
    p.add_argument("out", type=Path, help="output folder (created; laid out like the checkout)")
    p.add_argument("--quick", action="store_true", help="every command's small settings (minutes)")
    p.add_argument("--workers", type=int, default=1, help="Dask workers of the studies (1: one walk at a time)")
    p.add_argument("--only", nargs="+", metavar="STEP", help="run only these steps (names: --dry-run lists them)")
    p.add_argument("--dry-run", action="store_true", help="list the steps and their commands, run nothing")
    p.add_argument("--update-committed", action="store_true",
                   help="maintainers: write params/, studies/, scenarios/ of the checkout (module docstring)")
    args = p.parse_args(argv)

    base = resolve_params(args.base).resolve()
    out = args.out.resolve()
    steps = steps_for(base, out, quick=args.quick, workers=args.workers, update=args.update_committed)
    names = [s.name for s in steps]
    unknown = sorted(set(args.only or ()) - set(names))
    if unknown:
        p.error(f"unknown step(s) {', '.join(unknown)}; the steps: {', '.join(names)}")
    state_file = out / "rebuild.json"
    settings = {"base": str(base), "base_sha256": _sha256(base), "quick": args.quick,
                "update_committed": args.update_committed}
    state = json.loads(state_file.read_text(encoding="utf-8")) if state_file.is_file() else {}
    if state and state.get("settings") != settings:
        p.error(f"{state_file}: this folder was made with other settings ({state.get('settings')}); use a new OUT")
    record: dict[str, dict] = state.get("steps", {})

    def is_done(step: Step) -> bool:
        """Its outputs exist (with --update-committed: and this rebuild made them)."""
        return step.done() and (not args.update_committed or record.get(step.name, {}).get("status") == "done")

    if args.dry_run:
        for i, s in enumerate(steps, 1):
            print(f"[{i:2d}] {s.name:26s} {'done' if is_done(s) else 'todo'}  {_shown(s.argv)}")
        return 0
    out.mkdir(parents=True, exist_ok=True)
    state.setdefault("settings", settings)
    state["steps"] = record

    def save() -> None:
        tmp = state_file.with_suffix(".tmp")
        tmp.write_text(json.dumps(state, indent=2) + "\n", encoding="utf-8")
        tmp.replace(state_file)

    save()

    def stop(signum: int, frame: object) -> None:
        STOPPED_BY[:] = [signal.Signals(signum).name]
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, stop)
    failed: set[str] = set()
    started_all = time.perf_counter()
    for i, step in enumerate(steps, 1):
        if args.only and step.name not in args.only:
            continue
        head = f"[{i}/{len(steps)}] {step.name}"
        if is_done(step):
            print(f"{head}: done already, skipped", flush=True)
            record.setdefault(step.name, {"status": "done"})
            continue
        missing = [str(n) for n in step.needs if not n.exists()]
        if missing:
            print(f"{head}: skipped, needs {', '.join(missing)} (an earlier step failed)", flush=True)
            record[step.name] = {"status": "blocked", "missing": missing}
            failed.add(step.name)
            save()
            continue
        print(f"{head}: {_shown([*step.argv, *step.extra()])}   ({time.strftime('%H:%M:%S')})", flush=True)
        t0 = time.perf_counter()
        try:
            code = run_step(step, out / "logs" / f"{i:02d}_{step.name}.log")
        except KeyboardInterrupt:
            print(f"\nstopped in step {step.name}; the same command continues "
                  f"({_shown([sys.argv[0], *(argv if argv is not None else sys.argv[1:])])})", flush=True)
            save()
            return 130
        wall = time.perf_counter() - t0
        ok = step.done()
        status = "done" if ok else "failed"
        record[step.name] = {"status": status, "exit": code, "wall_s": round(wall, 1),
                             "command": _shown(step.argv), "log": f"logs/{i:02d}_{step.name}.log"}
        save()
        note = f" (exit {code}: a check inside it failed, see the log)" if ok and code != 0 else ""
        print(f"{head}: {status} in {wall:.0f} s{note}", flush=True)
        if not ok:
            failed.add(step.name)
    total = time.perf_counter() - started_all
    print(f"\n{'step':28s} {'status':8s} {'exit':>4s} {'wall':>8s}")
    for step in steps:
        r = record.get(step.name, {})
        print(f"{step.name:28s} {r.get('status', '-'):8s} {str(r.get('exit', '')):>4s} "
              f"{(str(r['wall_s']) + ' s') if 'wall_s' in r else '':>8s}")
    print(f"this session: {total:.0f} s; {len(failed)} step(s) failed or blocked" if failed else
          f"this session: {total:.0f} s; every step done")
    state["last_session_s"] = round(total, 1)
    save()
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
