"""`reflexwalk cpg fdbmin`: the paper's construction of 3FBL_fdb_min (section 2.6), rerun on this FBL gait.

The paper builds its minimal-feedback model by a procedure, and Table 3 lists what that procedure gave on the
authors' FBL gait: "IN_cpg are added starting from pathways acting on distal muscles. Pathways acting on distal
muscles use CPG-CST models and pathways acting on proximal muscles use CPG-OSC models, using the lowest possible
alpha (in the [0, 1] range)". Table 3 as printed cannot go below 48.7 % of all feedbacks with our N = 15 (docs/cpg.md),
and the shares that suited the authors' gait need not suit ours. So the procedure itself is rerun here:

1. the pathways in `ORDER` (ankle, then knee, then hip; within the ankle see `ORDERS`), each with its CPG kind:
   cst on ankle and knee muscles, osc on hip muscles, cst for the trunk-lean pathway (it samples one value per
   step, paper's table note); with `--kinds osc_first` (a deviation, `KIND_RULES`) every muscle pathway prefers
   osc and falls back to cst, which gives params/3fbl_fdb_min.toml (39.7 % of all feedbacks, the FBL's gait kept);
2. for each pathway in turn, with the pathways before it fixed, the CPG share beta = 1 - alpha is tried from 1.0
   down in steps of 0.1 (on the Dask pool, a batch of one walk per worker at a time); the first beta whose walk
   neither falls nor slows below `min_speed_m_s` within `duration_s` is kept: that is the lowest possible alpha.
   If none walks, a distal pathway tries the osc predictor the same way (deviation, `FALLBACK`), else it stays
   pure feedback. Then the pathways are gone through again (at most `MAX_PASSES` passes, until one changes
   nothing), each trying only shares above its current one; then fine passes add `FINE_STEP` (0.05) of share
   to each pathway that still walks with it, until a pass changes nothing;
   With the gait criterion (`--keep-gait`, the default since issue 17) a share is kept only if its walk is also
   still the FBL's gait (`gait_criterion.GaitCriterion`: symmetric, joint angles like the FBL's, speed within
   10 %); without it (`--no-keep-gait`) the search ends in the limping params/3fbl_fdb_min_limping.toml;
3. the result is written as a parameter file (the base file + the chosen types and alphas), with every trial in
   `trials.csv`; a final walk of `check_duration_s` checks it.

The search is deterministic: the walks are, and the first walking beta in descending order does not depend on the
batch size.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ...params import ParamValue, load_params, write_params
from ...runs import committed
from ..models import CpgSetting, cpg_parameters, feedback_activity
from ..studies import Cell
from .gait_criterion import MEASURES, GaitCriterion
from .push_check import PUSH_WALK_S

_KIND = {"SOL_from_SOL_force": "cst", "TA_from_SOL_force": "cst", "TA_from_TA_length": "cst",
         "GAS_from_GAS_force": "cst", "VAS_from_VAS_force": "cst", "VAS_from_contralateral_load": "cst",
         "HAM_from_HAM_force": "osc", "GLU_from_GLU_force": "osc", "HF_from_HF_length": "osc",
         "HF_from_HAM_length": "osc", "HF_from_trunk_lean": "cst"}
_KNEE_AND_HIP = ("VAS_from_VAS_force", "VAS_from_contralateral_load", "HAM_from_HAM_force", "GLU_from_GLU_force",
                 "HF_from_HF_length", "HF_from_HAM_length", "HF_from_trunk_lean")
#: Distal to proximal (paper 2.6), each pathway with the CPG kind the procedure gives it. The paper orders the
#: joints but not the pathways of one joint; the greedy result depends on that order a lot (docs/cpg.md):
#: - "ta_first" (default): TA <- SOL, TA <- TA, GAS, then SOL: 8.9 % / 32.7 % feedback activity on this gait;
#: - "sol_first": SOL first: 35.6 % / 48.0 %, the slowed gait leaves less room for the later pathways.
#: The procedure aims at the least feedback, so the default is the order that gave less.
ORDERS: dict[str, tuple[tuple[str, str], ...]] = {
    name: tuple((p, _KIND[p]) for p in (*ankle, *_KNEE_AND_HIP))
    for name, ankle in (("ta_first", ("TA_from_SOL_force", "TA_from_TA_length", "GAS_from_GAS_force",
                                      "SOL_from_SOL_force")),
                        ("sol_first", ("SOL_from_SOL_force", "TA_from_SOL_force", "TA_from_TA_length",
                                       "GAS_from_GAS_force")))
}
ORDER = ORDERS["ta_first"]
BETAS = tuple(round(1.0 - 0.1 * i, 1) for i in range(10))  # 1.0, 0.9, ..., 0.1
SEARCH_DURATION_S = 60.0  # 30 s trials were too short: that search's model fell in the 60 s check (docs/cpg.md)
CHECK_DURATION_S = 60.0
#: Deviation from the paper: a distal pathway that no cst share can replace tries an osc predictor, which follows
#: the feedback far more closely (studies/cpg_alpha); in the sol_first order GAS would else stay pure feedback.
FALLBACK = {"cst": ("osc",)}
#: Deviation from the paper's kinds (`--kinds osc_first`): every pathway but the trunk-lean one tries the osc
#: predictor first and falls back to cst. Alone, each osc predictor replaces its pathway fully and keeps the FBL's
#: speed (studies/cpg_replacement), whereas the cst shares of GAS, SOL and VAS slow the gait (GAS cst at alpha 0.9
#: already costs 9 %, studies/cpg_fdb_min/trials.csv), a margin the later pathways then lack.
OSC_FIRST_FALLBACK = {"osc": ("cst",)}


def osc_first(order: tuple[tuple[str, str], ...]) -> tuple[tuple[str, str], ...]:
    """`order` with the osc predictor preferred on every pathway except HF <- trunk lean (cst, see step 1)."""
    return tuple((name, "cst" if name == "HF_from_trunk_lean" else "osc") for name, _ in order)


@dataclass(frozen=True)
class KindRule:
    """How `--kinds` chooses each pathway's CPG kind, and where its search writes by default."""
    order: Callable[[tuple[tuple[str, str], ...]], tuple[tuple[str, str], ...]]  # ORDERS entry -> (pathway, kind)
    fallback: Mapping[str, tuple[str, ...]]  # kinds tried when no share of the preferred one is accepted
    header: str  # the parameter file's description of the rule
    deviation: str  # "" for the paper's rule
    params_file: str  # default --out in params/
    trials_dir: str  # default --trials in studies/


KIND_RULES = {
    "paper": KindRule(lambda order: order, FALLBACK, "cst on ankle and knee, osc on hip", "",
                      "3fbl_fdb_min_paper_kinds.toml", "cpg_fdb_min"),
    "osc_first": KindRule(osc_first, OSC_FIRST_FALLBACK, "osc first on every muscle pathway, cst where osc cannot",
                          " with the osc predictor tried first (deviation: fdb_min_search.KIND_RULES)",
                          "3fbl_fdb_min.toml", "cpg_fdb_min_osc"),
}
MAX_PASSES = 3  # coarse passes over all pathways; coarse and fine passes stop once a pass changes nothing
FINE_STEP = 0.05
MAX_FINE_PASSES = 10
MIN_SPEED_M_S = 0.5  # a "walk" that creeps slower than this is not walking (no fall criterion sees it)
TRIAL_COLUMNS = ("pass", "step", "pathway", "kind", "beta", "alpha", "walks", "fell", "fall_time_s", "steady_speed_m_s",
                 "stride_length_m", "cot_j_per_kg_m", *MEASURES, "gait_failures", "push_fell", "error", "reproduce")


@dataclass(frozen=True)
class SearchResult:
    settings: dict[str, CpgSetting]
    trials: list[dict[str, Any]]
    activity: dict[str, float]


def walks(row: Mapping[str, Any], min_speed_m_s: float, criterion: GaitCriterion | None = None) -> bool:
    """The walk completed without falling and at a walking speed (and, with a criterion, kept the FBL's gait; with
    the push check, `push_fell` set by `search`, also survived both pushes)."""
    speed = row.get("steady_speed_m_s")
    walked = not row.get("fell") and not row.get("error") and speed is not None and float(speed) >= min_speed_m_s
    return walked and (criterion is None or criterion.accepts(row)) and not row.get("push_fell")


def search(base_params: Path, *, duration_s: float = SEARCH_DURATION_S, min_speed_m_s: float = MIN_SPEED_M_S,
           scheduler: str | None = None, workers: int | None = None, progress: bool = True,
           reuse: Mapping[str, dict[str, Any]] | None = None,
           order: tuple[tuple[str, str], ...] = ORDER, keep_gait: bool = True,
           fallback: Mapping[str, tuple[str, ...]] = FALLBACK, push_n: float = 0.0,
           walked: dict[str, dict[str, Any]] | None = None, passes: int = MAX_PASSES,
           fine_passes: int = MAX_FINE_PASSES) -> SearchResult:
    """Run the procedure of the module docstring on the Dask pool. `reuse`: rows of an earlier search keyed by
    their `reproduce` command; a trial with the same command is not walked again (walks are deterministic; with
    `keep_gait` only rows that carry the gait measures are reused). `keep_gait`: the gait criterion, against a
    reference walk of `base_params` with no CPG acting (the FBL). `push_n` > 0: a trial that walks (and keeps the
    gait) is also walked with a forward and a backward trunk push of `push_n` N (`push_check`) and counts only if
    it survives both (`push_fell`). `walked`: filled with every trial row by its reproduce command as it is known
    (the rows to keep when the search is stopped; they are what `reuse` reads back). `passes`, `fine_passes`: at most
    that many coarse and fine passes (`greedy_search`; fewer for a quick trial of the procedure)."""
    from reflexwalk.optimize.dask_pool import dask_client

    from ..studies import reproduce_command, run_cells

    known = walked if walked is not None else {}
    known.update({k: r for k, r in (reuse or {}).items()
                  if not keep_gait or all(r.get(m) is not None for m in MEASURES)})
    criterion = None
    options: dict[str, Any] = {}
    if keep_gait:
        criterion = reference_criterion(base_params, duration_s)
        options = {"reference": criterion.reference_cycles}

    def walk(cells: list[Cell], client: Any) -> list[dict[str, Any]]:
        keys = [reproduce_command(base_params, duration_s, c.overrides) for c in cells]
        todo = [c for c, key in zip(cells, keys, strict=True) if key not in known]
        rows = run_cells(todo, base_params, duration_s, client=client, options=options,
                         **({"evaluator": GAIT_EVALUATOR} if keep_gait else {})) if todo else []
        for row in rows:
            known[row["reproduce"]] = row
        if push_n > 0:  # only trials that pass everything else are pushed (2 short walks each)
            todo = [(c, known[key]) for c, key in zip(cells, keys, strict=True)
                    if known[key].get("push_fell") is None and walks(known[key], min_speed_m_s, criterion)]
            check_pushes(todo, client)
        return [{**known[key], **c.label} for c, key in zip(cells, keys, strict=True)]

    def check_pushes(todo: list[tuple[Cell, dict[str, Any]]], client: Any) -> None:
        if not todo:
            return
        fell = [False] * len(todo)
        for force in (push_n, -push_n):
            pushed = run_cells([c for c, _ in todo], base_params, PUSH_WALK_S, client=client,
                               evaluator=PUSH_EVALUATOR, options={"push_n": force})
            fell = [f or bool(p["fell"]) for f, p in zip(fell, pushed, strict=True)]
        for (_, row), f in zip(todo, fell, strict=True):
            row["push_fell"] = f

    with dask_client(scheduler, workers) as client:
        infos = client.scheduler_info(n_workers=-1)["workers"].values()
        batch = max(1, sum(int(w.get("nthreads", 1)) for w in infos))
        return greedy_search(lambda cells: walk(cells, client), batch, min_speed_m_s, progress, passes=passes,
                             order=order, criterion=criterion, fallback=fallback, fine_passes=fine_passes)


GAIT_EVALUATOR = "reflexwalk.cpg.fdb_min.gait_criterion:evaluate"
PUSH_EVALUATOR = "reflexwalk.cpg.fdb_min.push_check:evaluate"


def reference_criterion(base_params: Path, duration_s: float, fmu_path: Path | None = None) -> GaitCriterion:
    """The gait criterion against the FBL: `base_params` walked with no CPG acting, recorded."""
    from ...resources import scenarios_dir
    from ..studies import WALK
    from .gait_criterion import recorded_walk, reference_cycles

    result = recorded_walk(scenarios_dir() / Path(WALK).name, base_params, duration_s, cpg_parameters({}), fmu_path)
    if result.fell or result.trace is None:
        raise RuntimeError(f"{base_params}: the FBL reference walk fell ({result.stop_reason})")
    return GaitCriterion(reference_cycles(result.trace), float(result.summary["steady_speed_m_s"]))


def read_trials(path: Path) -> dict[str, dict[str, Any]]:
    """The rows of an earlier trials.csv keyed by `reproduce`, with their values typed again."""
    import csv

    rows: dict[str, dict[str, Any]] = {}
    with open(path, encoding="utf-8", newline="") as fh:
        for r in csv.DictReader(fh):
            typed: dict[str, Any] = {k: (float(v) if v not in ("", None) else None)
                                     for k, v in r.items() if k in ("fall_time_s", "steady_speed_m_s",
                                                                     "stride_length_m", "cot_j_per_kg_m",
                                                                     *MEASURES)}
            typed.update(fell=r["fell"] == "True", error=r["error"], reproduce=r["reproduce"],
                         push_fell={"True": True, "False": False}.get(r.get("push_fell") or "", None))
            rows[r["reproduce"]] = typed
    return rows


def greedy_search(walk: Callable[[list[Cell]], list[dict[str, Any]]], batch: int, min_speed_m_s: float = MIN_SPEED_M_S,
                  progress: bool = False, passes: int = MAX_PASSES,
                  order: tuple[tuple[str, str], ...] = ORDER, criterion: GaitCriterion | None = None,
                  fallback: Mapping[str, tuple[str, ...]] = FALLBACK,
                  fine_passes: int = MAX_FINE_PASSES) -> SearchResult:
    """Steps 1 and 2 of the module docstring; `walk` runs cells and returns their rows in cell order.

    Later passes go through the pathways again and try the shares above each one's current share: a pathway
    that could not be replaced early may become replaceable once the pathways after it act (the gait changed).
    A pathway that no share of its preferred predictor can replace tries the `fallback` kinds. Then fine
    passes try `FINE_STEP` more share on every pathway, until one changes nothing (the 0.1 grid may stop short
    of what walks). With a `criterion`, "walks" also means "keeps the FBL's gait" (`walks`)."""
    settings: dict[str, CpgSetting] = {}
    trials: list[dict[str, Any]] = []

    def coarse(beta: float) -> list[float]:
        return [b for b in BETAS if b > beta + 1e-9]

    def fine(beta: float) -> list[float]:
        return [round(beta + FINE_STEP, 2)] if beta + FINE_STEP <= 1.0 + 1e-9 else []

    done = 0
    for pass_index in range(1, passes + 1):
        done = pass_index
        if not _one_pass(walk, batch, min_speed_m_s, settings, trials, pass_index, coarse, progress, order,
                         criterion, fallback):
            break
    for pass_index in range(done + 1, done + 1 + fine_passes):
        if not _one_pass(walk, batch, min_speed_m_s, settings, trials, pass_index, fine, progress, order,
                         criterion, fallback):
            break
    return SearchResult(settings, trials, feedback_activity(settings))


def _one_pass(walk: Callable[[list[Cell]], list[dict[str, Any]]], batch: int, min_speed_m_s: float,
              settings: dict[str, CpgSetting], trials: list[dict[str, Any]], pass_index: int,
              shares_above: Callable[[float], list[float]], progress: bool,
              order: tuple[tuple[str, str], ...], criterion: GaitCriterion | None = None,
              fallback: Mapping[str, tuple[str, ...]] = FALLBACK) -> bool:
    """One pass over `order`; each pathway tries `shares_above(its share)` in order. True if anything changed."""
    changed = False
    for step, (name, preferred) in enumerate(order):
        current = settings.get(name)
        kinds = [current.kind] if current else [preferred, *fallback.get(preferred, ())]
        betas = shares_above(current.beta if current else 0.0)
        chosen = None
        for kind in kinds:
            chosen = _first_walking(walk, batch, min_speed_m_s, settings, name, kind, betas,
                                    {"pass": pass_index, "step": step}, trials, criterion)
            if chosen is not None:
                settings[name] = CpgSetting(kind, float(chosen["beta"]))
                changed = True
                break
        if progress and betas:
            got = (f"{chosen['kind']} beta {chosen['beta']:.2f} (alpha {chosen['alpha']:.2f}), "
                   f"{float(chosen['steady_speed_m_s']):.3f} m/s" if chosen else
                   f"keeps {current.kind + ' beta ' + format(current.beta, '.2f') if current else 'feedback'}"
                   " (no larger share walks)")
            print(f"pass {pass_index}, [{step + 1}/{len(order)}] {name}: {got}", flush=True)
    return changed


def _first_walking(walk: Callable[[list[Cell]], list[dict[str, Any]]], batch: int, min_speed_m_s: float,
                   settings: Mapping[str, CpgSetting], name: str, kind: str, betas: list[float],
                   label: Mapping[str, Any], trials: list[dict[str, Any]],
                   criterion: GaitCriterion | None = None) -> dict[str, Any] | None:
    """Walk `name` with `kind` at the shares `betas` (descending), a batch at a time; the first row that walks."""
    for start in range(0, len(betas), batch):
        cells = [Cell({**label, "pathway": name, "kind": kind, "beta": beta, "alpha": round(1.0 - beta, 2)},
                      cpg_parameters({**settings, name: CpgSetting(kind, beta)}))
                 for beta in betas[start:start + batch]]
        rows = walk(cells)
        for row in rows:
            row["walks"] = walks(row, min_speed_m_s, criterion)
            if criterion is not None:
                row["gait_failures"] = "; ".join(criterion.failures(row))
        trials.extend(rows)
        walking = [r for r in rows if r["walks"]]
        if walking:
            return walking[0]  # rows are in descending beta order
    return None


def write_result(path: Path, base_params: Path, result: SearchResult, command: str, check: Mapping[str, Any],
                 kinds: str = "paper", push_n: float = 0.0) -> None:
    from ..model_files import fbl_base_of

    values: dict[str, ParamValue] = {**load_params(base_params), **cpg_parameters(result.settings)}
    lines = [f"{name}: {s.kind} 1 - alpha = {s.beta:.2f}" for name, s in result.settings.items()]
    fbl = fbl_base_of(base_params)
    header = (
        f"3FBL_fdb_min: the paper's minimal-feedback procedure (section 2.6){KIND_RULES[kinds].deviation} rerun on "
        f"{base_params.name}" + (f" (FBL gains of {fbl})" if fbl else "") + "\n"
        f"Generated by: {command}\n"
        f"Distal to proximal, {KIND_RULES[kinds].header}, lowest alpha that walks (docs/cpg.md)"
        + (f" and survives trunk pushes of +-{push_n:g} N (0.2 s at 8 s, push_check)" if push_n > 0 else "") + ":\n"
        + "\n".join(f"  {line}" for line in lines) + "\n"
        f"Feedback activity sum(alpha)/N: {100 * result.activity['muscle']:.1f} % of the 9 muscle-sensor pathways, "
        f"{100 * result.activity['all']:.1f} % of all 15 feedbacks.\n"
        f"Check walk ({check.get('duration_s', 0):g} s, walk_flat): fell {check.get('fell')}, "
        f"steady speed {check.get('steady_speed_m_s', float('nan')):.3f} m/s."
    )
    write_params(path, values, header=header)


def configure_parser(sub: Any) -> None:
    from ...resources import params_dir

    q = sub.add_parser("fdbmin", help="rerun the paper's fdb_min procedure on Dask",
                       description="Rerun the paper's fdb_min procedure (section 2.6): the lowest feedback share "
                       "that still walks, pathway by pathway.",
                       epilog="example:\n  reflexwalk cpg fdbmin --kinds osc_first       -> "
                       "runs/cpg_fdb_min_osc/3fbl_fdb_min.toml, trials.csv",
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    q.add_argument("--base", default=str(params_dir() / "3fbl_passive.toml"), metavar="FILE",
                   help="FBL gains + CPG shapes to start from, also the FBL of the gait criterion (its walk with no "
                   "CPG acting; default params/3fbl_passive.toml, the GH2010 gait; a rebuild on another FBL passes "
                   "its own 3fbl_passive.toml, studies/cpg_rebuild)")
    q.add_argument("--out", metavar="FILE", help="parameter file to write (default runs/<trials folder>/ + "
                   "KIND_RULES[kinds].params_file: 3fbl_fdb_min_paper_kinds.toml, with osc_first 3fbl_fdb_min.toml; "
                   "with --update-committed in params/)")
    q.add_argument("--keep-gait", action=argparse.BooleanOptionalAction, default=True,
                   help="accept a share only if the gait stays the FBL's (gait_criterion; default on). "
                   "--no-keep-gait is the search that gave params/3fbl_fdb_min_limping.toml")
    q.add_argument("--trials", metavar="DIR", help="folder for trials.csv and provenance.json (default "
                   "runs/cpg_fdb_min, with osc_first runs/cpg_fdb_min_osc; with --update-committed under studies/)")
    q.add_argument("--duration", type=float, default=SEARCH_DURATION_S, metavar="S", help="per trial walk (60 s)")
    q.add_argument("--check-duration", type=float, default=CHECK_DURATION_S, metavar="S",
                   help="final check walk (60 s)")
    q.add_argument("--min-speed", type=float, default=MIN_SPEED_M_S, metavar="M_S")
    q.add_argument("--order", choices=tuple(ORDERS), default="ta_first", help="order of the ankle pathways (ORDERS)")
    q.add_argument("--push", type=float, default=0.0, metavar="N",
                   help="also require surviving a forward and a backward trunk push of N newton (0.2 s at 8 s, "
                   "push_check; 0 = off)")
    q.add_argument("--kinds", choices=tuple(KIND_RULES), default="paper",
                   help="CPG kind per pathway: the paper's rule or osc first (KIND_RULES)")
    q.add_argument("--passes", type=int, default=MAX_PASSES, metavar="N",
                   help=f"at most N coarse passes over the pathways ({MAX_PASSES}; 1 for a quick trial)")
    q.add_argument("--fine-passes", type=int, default=MAX_FINE_PASSES, metavar="N",
                   help=f"at most N fine passes of +{FINE_STEP:g} share after them ({MAX_FINE_PASSES}; 0 = none)")
    q.add_argument("--reuse", metavar="CSV", help="trials.csv of an earlier search: identical trials are not walked "
                   "again (the walks are deterministic)")
    q.add_argument("--scheduler", metavar="ADDRESS")
    q.add_argument("--workers", type=int, metavar="N")
    committed.add_option(q, "params/ and studies/")


def run(args: argparse.Namespace) -> int:
    import shlex
    import sys

    from ...errors import UserError
    from ...resources import project_dir, resolve_params
    from ...runs import interrupt
    from ...runs.partial import command_line
    from ..runs import check_model_file, scenario_with
    from ..runs import run as run_walk
    from ..studies import write_csv, write_provenance

    rule = KIND_RULES[args.kinds]
    if args.passes < 1 or args.fine_passes < 0:
        raise UserError(f"--passes {args.passes} --fine-passes {args.fine_passes}: expected at least 1 coarse pass "
                        "and 0 or more fine passes")
    base = resolve_params(args.base)  # a path, or a shipped name as `reflexwalk run --params` takes
    update = getattr(args, "update_committed", False)
    trials_default = project_dir() / "studies" / rule.trials_dir if update else Path("runs") / rule.trials_dir
    args.trials = args.trials or str(trials_default)
    args.out = args.out or str(project_dir() / "params" / rule.params_file if update
                               else Path(args.trials) / rule.params_file)
    trials_dir = Path(args.trials)
    for path, what in ((args.out, "--out"), (trials_dir / "trials.csv", "--trials"),
                       (trials_dir / "provenance.json", "--trials")):
        committed.refuse_committed(path, update, what)
    check_model_file(base)  # a mistake in it: one line naming it, before the reference walk and the trials
    reuse = read_trials(Path(args.reuse)) if args.reuse else None
    write_provenance(trials_dir, args, base)
    walked: dict[str, dict[str, Any]] = {}
    try:
        result = search(base, duration_s=args.duration, min_speed_m_s=args.min_speed, scheduler=args.scheduler,
                        workers=args.workers, reuse=reuse, order=rule.order(ORDERS[args.order]),
                        keep_gait=args.keep_gait, fallback=rule.fallback, push_n=args.push, walked=walked,
                        passes=args.passes, fine_passes=args.fine_passes)
    except KeyboardInterrupt:
        kept = trials_dir / "trials.partial.csv"
        if walked:
            write_csv(kept, list(walked.values()), TRIAL_COLUMNS)
        again = list(getattr(args, "argv", None) or ["cpg", "fdbmin"])
        if "--reuse" in again:  # the kept trials include the reused ones
            del again[again.index("--reuse"):again.index("--reuse") + 2]
        again = [a for a in again if not a.startswith("--reuse=")]
        how = f"kept {len(walked)} trials in {kept}; continue with: {command_line(again)} --reuse {kept}" \
            if walked else "no trial finished"
        print(f"reflexwalk cpg fdbmin: stopped by {interrupt.received() or 'SIGINT'}; {how}", file=sys.stderr)
        return interrupt.exit_status()
    write_csv(trials_dir / "trials.csv", result.trials, TRIAL_COLUMNS)
    overrides = cpg_parameters(result.settings)
    check = run_walk(scenario_with(params_file=base, duration_s=args.check_duration), overrides, record=False)
    summary = {**check.summary, "duration_s": args.check_duration}
    command = "reflexwalk cpg " + shlex.join(sys.argv[2:] if len(sys.argv) > 2 else ["fdbmin"])
    write_result(Path(args.out), base, result, command, summary, args.kinds, args.push)
    print(f"feedback activity {100 * result.activity['muscle']:.1f} % (muscle), {100 * result.activity['all']:.1f} % "
          f"(all 15); check walk {args.check_duration:g} s: fell {check.summary['fell']}, steady speed "
          f"{check.summary['steady_speed_m_s']} m/s; wrote {args.out}")
    return 0 if not check.summary["fell"] else 1
