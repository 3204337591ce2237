"""3FBL studies on the optimizer's Dask pool (`reflexwalk.optimize.dask_pool`): one walk per cell.

- grid: omega x mu, 11 x 11 over [0.2, 2.5] Hz x [0.1, 4.0] (paper 3.3.2, Figure 8) -> grid.csv + heat maps;
  omega and mu are set as the start parameters `supraspinal.frequency_start/amplitude_start`, so each
  row's `reproduce` command (`reflexwalk run ... --set ...`) recomputes that cell.
- replacement: beta = 1 - alpha from 0 to 1 in steps of 0.1 per muscle-sensor pathway with an oscillator
  (paper 3.2.2, Table 4) -> replacement.csv + sensitivity.csv (FDB_sen = largest beta still walking ...
  reported as the first beta that falls, 0 if none falls).
- alpha: alpha from 1 to 0 in steps of 0.1 per pathway with cst and osc (paper 3.2.3, Figure 6) -> alpha.csv
  + speed / stride / CoT plots.
- transition: `scenarios/speed_transition.toml` (omega and mu scheduled during the run) -> speed plot.

Each writes `runs/cpg_<study>` by default and its committed folder `studies/cpg_<study>` with
`--update-committed` (reflexwalk.runs.committed). Ctrl-C or SIGTERM keeps the finished cells in
`<out>/<study>.partial.json`; `--resume` walks only the rest.
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import shlex
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import UserError
from ..resources import default_fmu_path, params_dir, project_dir, scenarios_dir
from ..runs import committed, interrupt
from ..runs.folder import OutputFolder
from ..runs.partial import PartialRows, command_line
from ..runs.progress import Progress
from .models import MODELS
from .pathways import PATHWAYS, TYPE_CODE
from .runs import check_model_file

GRID_OMEGA = (0.2, 2.5)  # Hz, paper 3.3.2
GRID_MU = (0.1, 4.0)
GRID_N = 11
STUDY_DURATION_S = 20.0
WALK = "scenarios/walk_flat.toml"
EVALUATOR = "reflexwalk.cpg.studies:evaluate"
KEEP = ("fell", "fall_time_s", "steady_speed_m_s", "stride_length_m", "stride_time_s", "cot_j_per_kg_m",
        "distance_m")


@dataclass(frozen=True)
class Cell:
    label: dict[str, Any]  # the study coordinates (written to the CSV)
    overrides: dict[str, float | int]


def evaluate(request: Any, params_file: str) -> dict[str, Any]:
    """Dask evaluator: one walk of `request.scenario` with `params_file` and the request's overrides."""
    from .runs import run, scenario_with

    scenario = scenario_with(request.scenario, params_file=Path(params_file), duration_s=request.duration_s)
    result = run(scenario, request.overrides, record=False, fmu_path=request.fmu_path)
    return {k: result.summary.get(k) for k in KEEP}


def _relative(path: Path) -> str:
    try:
        return str(Path(path).resolve().relative_to(project_dir()))
    except ValueError:
        return str(path)


def reproduce_command(params_file: Path, duration_s: float, overrides: Mapping[str, Any]) -> str:
    parts = ["reflexwalk", "run", WALK, "--params", _relative(params_file), "--duration", f"{duration_s:g}"]
    for name, value in overrides.items():
        parts += ["--set", f"{name}={value!r}" if isinstance(value, float) else f"{name}={value}"]
    return shlex.join(parts)


def run_cells(cells: Sequence[Cell], params_file: Path, duration_s: float, *, scheduler: str | None = None,
              workers: int | None = None, timeout_s: float = 600.0, client: Any = None,
              evaluator: str = EVALUATOR, options: Mapping[str, Any] | None = None,
              finished: dict[str, dict[str, Any]] | None = None,
              progress: Progress | None = None) -> list[dict[str, Any]]:
    """Every cell on the Dask pool (`client`, or a new one from `scheduler` / `workers`); rows = label + summary +
    reproduce command, in cell order. `evaluator`/`options`: another Dask evaluator (e.g. the fdb_min search's
    gait criterion, `gait_criterion.evaluate`) and its options besides `params_file`.

    With `finished` (rows by reproduce command) or `progress`, the cells go in batches of two per worker thread:
    a cell already in `finished` is not walked again, each batch's rows are added to it as the batch ends (so a
    Ctrl-C loses at most the batch in flight) and counted in `progress`."""
    from reflexwalk.optimize.dask_pool import EvaluationPool, dask_client
    from reflexwalk.optimize.evaluation import EvaluationRequest

    if client is None:
        with contextlib.ExitStack() as stack:
            own = stack.enter_context(dask_client(scheduler, workers))  # its workers never see Ctrl-C
            return run_cells(cells, params_file, duration_s, timeout_s=timeout_s, client=own, evaluator=evaluator,
                             options=options, finished=finished, progress=progress)
    fmu = default_fmu_path()
    pool = EvaluationPool(client, timeout_s)
    keys = [reproduce_command(params_file, duration_s, c.overrides) for c in cells]
    store = finished if finished is not None else {}
    todo = [i for i, key in enumerate(keys) if key not in store]
    batch = len(todo)
    if finished is not None or progress is not None:
        batch = 2 * max(1, sum(int(n) for n in client.nthreads().values()))
    rows: dict[int, dict[str, Any]] = {}
    for start in range(0, len(todo), max(1, batch)):
        chunk = todo[start:start + batch]
        requests = [EvaluationRequest(overrides=dict(cells[i].overrides), unit_point=(), terrain_seed=0,
                                      duration_s=duration_s, scenario=scenarios_dir() / Path(WALK).name, fmu_path=fmu)
                    for i in chunk]
        outcomes = pool.map(evaluator, {"params_file": str(params_file), **(options or {})}, requests)
        for i, outcome in zip(chunk, outcomes, strict=True):
            row = dict(cells[i].label)
            row.update({k: outcome.summary.get(k) for k in KEEP})
            row.update({k: v for k, v in outcome.summary.items() if k not in KEEP})
            if outcome.error:
                row["fell"] = True
            row["error"] = outcome.error or ""
            row["reproduce"] = keys[i]
            rows[i] = row
            store[keys[i]] = row
        if progress is not None:
            progress.update(len(chunk))
    return [rows[i] if i in rows else {**store[keys[i]], **cells[i].label} for i in range(len(cells))]


def write_csv(path: Path, rows: Sequence[Mapping[str, Any]], columns: Sequence[str]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=list(columns), extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in columns})


# -- grid --------------------------------------------------------------------------------------------------

def grid_cells(n: int = GRID_N) -> list[Cell]:
    cells = []
    for omega in np.linspace(*GRID_OMEGA, n):
        for mu in np.linspace(*GRID_MU, n):
            o, m = round(float(omega), 6), round(float(mu), 6)
            cells.append(Cell({"omega": o, "mu": m},
                              {"supraspinal.frequency_start": o, "supraspinal.amplitude_start": m}))
    return cells


GRID_COLUMNS = ("omega", "mu", "fell", "steady_speed_m_s", "stride_length_m", "stride_time_s", "cot_j_per_kg_m",
                "fall_time_s", "error", "reproduce")


def grid_heat_maps(rows: Sequence[Mapping[str, Any]], out_png: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = [{**r, "omega": float(r["omega"]), "mu": float(r["mu"])} for r in rows]  # also rows read from CSV
    omegas = sorted({r["omega"] for r in rows})
    mus = sorted({r["mu"] for r in rows})
    speed = np.full((len(mus), len(omegas)), np.nan)
    stride = np.full_like(speed, np.nan)
    for r in rows:
        i, j = mus.index(r["mu"]), omegas.index(r["omega"])
        if not _truthy(r["fell"]) and r.get("steady_speed_m_s") not in (None, ""):
            speed[i, j] = float(r["steady_speed_m_s"])
            stride[i, j] = float(r["stride_length_m"])
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), constrained_layout=True)
    d_omega = (omegas[-1] - omegas[0]) / max(1, len(omegas) - 1) / 2  # cell centres on the grid values
    d_mu = (mus[-1] - mus[0]) / max(1, len(mus) - 1) / 2
    extent = (omegas[0] - d_omega, omegas[-1] + d_omega, mus[0] - d_mu, mus[-1] + d_mu)
    for ax, data, label in ((axes[0], speed, "steady speed [m/s]"), (axes[1], stride, "stride length [m]")):
        im = ax.imshow(data, origin="lower", aspect="auto", extent=extent, cmap="viridis")
        ax.set_xlabel("omega [Hz]")
        ax.set_ylabel("mu")
        ax.set_title(f"{title}: {label} (blank = fell)")
        fig.colorbar(im, ax=ax)
    fig.savefig(out_png, dpi=110)
    plt.close(fig)


def _truthy(v: Any) -> bool:
    return v is True or str(v).lower() == "true"


# -- single-pathway sweeps (replacement, alpha) ---------------------------------------------------------------

SWEEP_STEPS = 11  # beta = 0, 0.1, ..., 1 (paper 3.2.2, 3.2.3)


def sweep_cells(kinds: Sequence[str], steps: int = SWEEP_STEPS, pathways: Sequence[str] | None = None) -> list[Cell]:
    names = pathways or [p.name for p in PATHWAYS if p.muscle_sensor]
    cells = []
    for kind in kinds:
        for name in names:
            for i in range(steps):
                beta = round(i / (steps - 1), 6)
                cells.append(Cell({"kind": kind, "pathway": name, "beta": beta, "alpha": round(1 - beta, 6)},
                                  {f"cpg.{name}.type": TYPE_CODE[kind], f"cpg.{name}.alpha": round(1 - beta, 6)}))
    return cells


SWEEP_COLUMNS = ("kind", "pathway", "beta", "alpha", "fell", "steady_speed_m_s", "stride_length_m", "cot_j_per_kg_m",
                 "fall_time_s", "error", "reproduce")


def sensitivity(rows: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Per pathway: FDB_sen (paper 2.5.3) = 1 - alpha at the first beta whose walk falls (0 if none)."""
    out = []
    for name in dict.fromkeys(r["pathway"] for r in rows):
        mine = sorted((r for r in rows if r["pathway"] == name), key=lambda r: r["beta"])
        falls = [r["beta"] for r in mine if _truthy(r["fell"])]
        out.append({"pathway": name, "fdb_sen": falls[0] if falls else 0.0,
                    "replaceable": "fully" if not falls else f"up to beta {max(0.0, falls[0] - 0.1):.1f}"})
    return out


def sweep_plots(rows: Sequence[Mapping[str, Any]], out_png: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    kinds = list(dict.fromkeys(r["kind"] for r in rows))
    fig, axes = plt.subplots(3, len(kinds), figsize=(6 * len(kinds), 9), squeeze=False, constrained_layout=True)
    for col, kind in enumerate(kinds):
        for name in dict.fromkeys(r["pathway"] for r in rows if r["kind"] == kind):
            mine = [r for r in rows if r["kind"] == kind and r["pathway"] == name and not _truthy(r["fell"])]
            a = [r["alpha"] for r in mine]
            for row, key in enumerate(("steady_speed_m_s", "stride_length_m", "cot_j_per_kg_m")):
                axes[row][col].plot(a, [float(r[key]) for r in mine], "o-", label=name, ms=3)
        for row, key in enumerate(("speed [m/s]", "stride length [m]", "CoT [J/(kg m)]")):
            axes[row][col].set_ylabel(key)
            axes[row][col].set_xlabel("alpha (feedback share)")
            axes[row][col].set_title(f"IN_cpg^{kind}")
        axes[0][col].legend(fontsize=6)
    fig.savefig(out_png, dpi=110)
    plt.close(fig)


# -- commands ----------------------------------------------------------------------------------------------

STUDY_OUT = {"grid": "cpg_grid_{model}", "replacement": "cpg_replacement", "alpha": "cpg_alpha",
             "transition": "cpg_transition"}
"""Each study's folder: under runs/ by default, under studies/ (committed) with --update-committed."""


def configure_study_parsers(sub: Any) -> None:
    def out_option(q: argparse.ArgumentParser, study: str) -> None:
        q.add_argument("--out", metavar="DIR", help=f"output folder (default runs/{STUDY_OUT[study]}, with "
                       f"--update-committed studies/{STUDY_OUT[study]})")
        committed.add_option(q, f"studies/{STUDY_OUT[study]}/")

    def common(q: argparse.ArgumentParser, study: str) -> None:
        out_option(q, study)
        q.add_argument("--duration", type=float, default=STUDY_DURATION_S, metavar="S", help="per walk (20 s)")
        q.add_argument("--scheduler", metavar="ADDRESS", help="existing Dask scheduler (default: local cluster)")
        q.add_argument("--workers", type=int, metavar="N", help="local workers (default: one per core)")
        q.add_argument("--resume", action="store_true",
                       help=f"walk only the cells a stopped study did not finish (DIR/{study}.partial.json)")

    def steps_option(q: argparse.ArgumentParser) -> None:
        q.add_argument("--steps", type=int, default=SWEEP_STEPS, metavar="N",
                       help=f"shares per pathway, evenly from 0 to 1 ({SWEEP_STEPS}: steps of 0.1)")

    def example(q: argparse.ArgumentParser, text: str) -> None:
        q.epilog = f"example:\n  {text}"
        q.formatter_class = argparse.RawDescriptionHelpFormatter

    q = sub.add_parser("grid", help="walk the omega x mu grid of one 3FBL model on Dask (Figure 8)",
                       description="The omega x mu grid of one 3FBL model on Dask (Figure 8): grid.csv and "
                       "heat_maps.png.")
    q.add_argument("model", choices=MODELS)
    q.add_argument("--params", metavar="FILE", help="the model's parameter file (path or shipped name; default "
                   "params/3fbl_<MODEL>.toml), e.g. a model rebuilt on another FBL base (studies/cpg_rebuild)")
    q.add_argument("--n", type=int, default=GRID_N, help="points per axis (11)")
    q.add_argument("--replot", action="store_true", help="only redraw heat_maps.png from an existing grid.csv")
    common(q, "grid")
    example(q, "reflexwalk cpg grid hipB --n 5 --duration 10     -> runs/cpg_grid_hipB/")
    q = sub.add_parser("replacement", help="sweep the feedback replacement per pathway (osc; Table 4)",
                       description="Feedback replacement: a beta sweep per pathway with the osc predictor "
                       "(Table 4): replacement.csv and sensitivity.csv.")
    q.add_argument("--params", default=str(params_dir() / "3fbl_passive.toml"), metavar="FILE")
    steps_option(q)
    common(q, "replacement")
    example(q, "reflexwalk cpg replacement --duration 10            -> runs/cpg_replacement/")
    q = sub.add_parser("alpha", help="sweep alpha per pathway with cst and osc (Figure 6)",
                       description="Alpha sweeps with the cst and osc predictors per pathway (Figure 6): "
                       "alpha.csv and figure6.png.")
    q.add_argument("--params", default=str(params_dir() / "3fbl_passive.toml"), metavar="FILE")
    steps_option(q)
    common(q, "alpha")
    example(q, "reflexwalk cpg alpha --duration 10                  -> runs/cpg_alpha/")
    q = sub.add_parser("transition", help="walk a speed-transition scenario and plot the speed over time",
                       description="Walk a speed-transition scenario: the speed over time in speed.png, each "
                       "hold's speed in summary.json.")
    q.add_argument("--scenario", default=str(scenarios_dir() / "speed_transition.toml"), metavar="FILE")
    q.add_argument("--params", metavar="FILE", help="walk the scenario with this parameter file (path or shipped "
                   "name, as `reflexwalk run --params`; default: the scenario's own), e.g. a 3FBL_hipA rebuilt on "
                   "another FBL base")
    q.add_argument("--duration", type=float, metavar="S", help="simulated seconds (default: the scenario's)")
    out_option(q, "transition")
    example(q, "reflexwalk cpg transition --scenario speed_sweep_direct --duration 85   -> runs/cpg_transition/")


def study_out(args: argparse.Namespace, study: str) -> str:
    """--out, else runs/<study folder> (the project's studies/<study folder> with --update-committed); refused if
    it would overwrite committed files without --update-committed."""
    update = getattr(args, "update_committed", False)
    out = args.out or str((project_dir() / "studies" if update else Path("runs")) / STUDY_OUT[study])
    out = out.format(model=getattr(args, "model", ""))
    committed.refuse_committed(out, update)
    return out


def _relative(value: Any) -> Any:
    """A path argument inside the checkout as a checkout-relative path (provenance reads the same anywhere)."""
    if isinstance(value, (str, Path)) and Path(value).is_absolute():
        try:
            return str(Path(value).relative_to(project_dir()))
        except ValueError:
            return str(value)
    return value


def write_provenance(out: Path, args: argparse.Namespace, params: Path | None = None) -> None:
    """The command and the code it ran on (git HEAD, and whether the tree had local changes); with `params`, the
    model file the study walked and the FBL base its header names (`model_files.fbl_base_of`)."""
    import json
    import subprocess
    import sys

    def git(*cmd: str) -> str:
        done = subprocess.run(["git", *cmd], cwd=project_dir(), capture_output=True, text=True)
        return done.stdout.strip() if done.returncode == 0 else "unknown"

    out.mkdir(parents=True, exist_ok=True)
    info = {"command": "reflexwalk cpg " + shlex.join(sys.argv[1:] if sys.argv[0].endswith("cli.py") else sys.argv[2:]),
            "arguments": {k: _relative(v) for k, v in vars(args).items() if k != "func"},
            "git_head": git("rev-parse", "HEAD"), "local_changes": bool(git("status", "--porcelain", "--",
                                                                              "controller_c", "fmu_build",
                                                                              "mechanics", "orchestration",
                                                                              "params"))}
    if params is not None:
        from .model_files import fbl_base_of

        info["params_file"] = _relative(Path(params).resolve())
        info["fbl_base"] = fbl_base_of(Path(params))
    (out / "provenance.json").write_text(json.dumps(info, indent=2, default=str) + "\n")


STUDY_FILES = {
    "grid": ("provenance.json", "grid.csv", "heat_maps.png"),
    "replacement": ("provenance.json", "replacement.csv", "sensitivity.csv"),
    "alpha": ("provenance.json", "alpha.csv", "figure6.png"),
}
"""What each study writes into its --out folder, which is replaced whole when the study ends
(reflexwalk.runs.folder); a folder holding anything else (but a stopped run's <study>.partial.json) is refused
before the study starts."""


def study_folder(out: str, command: str) -> OutputFolder:
    files = (*STUDY_FILES[command], f"{command}.partial.json")
    return OutputFolder(out, owned=lambda name: name in files)


def _walk_cells(args: argparse.Namespace, folder: OutputFolder, cells: list[Cell],
                params: Path) -> list[dict[str, Any]] | None:
    """Every cell of the study `args.cpg_command` with progress; None when Ctrl-C or SIGTERM stopped it, after
    keeping the finished cells in the folder and saying how to continue."""
    study = args.cpg_command
    config = {"study": study, "params": _relative(params), "duration_s": args.duration,
              "cells": len(cells)}
    partial = PartialRows(folder, study, config)
    done = partial.load(getattr(args, "resume", False))
    folder.probe()
    n_done = sum(reproduce_command(params, args.duration, c.overrides) in done for c in cells)
    try:
        with Progress(len(cells), f"reflexwalk cpg {study}", unit="cells", done=n_done) as progress:
            return run_cells(cells, params, args.duration, scheduler=args.scheduler, workers=args.workers,
                             finished=done, progress=progress)
    except KeyboardInterrupt:
        line = partial.stop(f"reflexwalk cpg {study}", len(cells), "cells",
                            command_line(getattr(args, "argv", None) or ["cpg", study]))
        print(line, file=sys.stderr)
        return None


def run_study(args: argparse.Namespace) -> int:
    if args.cpg_command == "grid":
        out = study_out(args, "grid")
        folder = study_folder(out, "grid")
        params = params_dir() / f"3fbl_{args.model}.toml"
        if getattr(args, "params", None):
            from ..resources import resolve_params

            params = resolve_params(args.params)
        if args.replot:
            grid_csv = Path(out) / "grid.csv"
            if not grid_csv.is_file():
                raise UserError(f"{grid_csv}: not found; --replot redraws an existing grid")
            with open(grid_csv, encoding="utf-8") as fh:
                rows = list(csv.DictReader(fh))
            folder.write(lambda tmp: grid_heat_maps(rows, tmp / "heat_maps.png", f"3FBL_{args.model}"),
                         keep_existing=True)
            _print_range(rows)
            return 0
        check_model_file(params)  # a mistake in it: one line naming it, before any walk
        found = _walk_cells(args, folder, grid_cells(args.n), params)
        if found is None:
            return interrupt.exit_status()
        rows = found

        def fill_grid(tmp: Path) -> None:
            write_provenance(tmp, args, params)
            write_csv(tmp / "grid.csv", rows, GRID_COLUMNS)
            grid_heat_maps(rows, tmp / "heat_maps.png", f"3FBL_{args.model}")

        folder.write(fill_grid)
        _print_range(rows)
        return 0
    if args.cpg_command in ("replacement", "alpha"):
        folder = study_folder(study_out(args, args.cpg_command), args.cpg_command)
        check_model_file(Path(args.params))
        kinds = ["osc"] if args.cpg_command == "replacement" else ["cst", "osc"]
        steps = getattr(args, "steps", SWEEP_STEPS)
        if steps < 2:
            raise UserError(f"--steps {steps}: expected at least 2 (the shares 0 and 1)")
        found = _walk_cells(args, folder, sweep_cells(kinds, steps), Path(args.params))
        if found is None:
            return interrupt.exit_status()
        rows = found
        table = sensitivity(rows) if args.cpg_command == "replacement" else []

        def fill_sweep(tmp: Path) -> None:
            write_provenance(tmp, args, Path(args.params))
            write_csv(tmp / f"{args.cpg_command}.csv", rows, SWEEP_COLUMNS)
            if args.cpg_command == "replacement":
                write_csv(tmp / "sensitivity.csv", table, ("pathway", "fdb_sen", "replaceable"))
            else:
                sweep_plots(rows, tmp / "figure6.png")

        folder.write(fill_sweep)
        for r in table:
            print(f"{r['pathway']:30s} FDB_sen {r['fdb_sen']:.1f}")
        return 0
    from ..resources import resolve_params, resolve_scenario
    from .speed.transition import run_transition

    params = getattr(args, "params", None)
    return run_transition(resolve_scenario(args.scenario), Path(study_out(args, "transition")),
                          duration_s=getattr(args, "duration", None),
                          params_file=resolve_params(params) if params else None)


def _print_range(rows: Sequence[Mapping[str, Any]]) -> None:
    speeds = [float(r["steady_speed_m_s"]) for r in rows if not _truthy(r["fell"]) and r["steady_speed_m_s"]]
    walked = len(speeds)
    if speeds:
        print(f"{walked}/{len(rows)} cells walk; speed {min(speeds):.3f} .. {max(speeds):.3f} m/s "
              f"(range {max(speeds) - min(speeds):.3f} m/s)")
    else:
        print(f"0/{len(rows)} cells walk")
