"""The exudyn solver's own share of a walking step (issue 16): microseconds per 1 ms step that exudyn spends
on its own, for the project's solver settings and for the settings that could make it cheaper.

    .venv/bin/python benchmarks/bench_solver_floor.py [--duration 6] [--repeats 3] [--variants default tol1e-5 ...]

walk_flat runs exactly as `reflexwalk run` runs it without a trace (`Mechanics.run`: exudyn owns the loop and
calls the project's step callback before every solver step, where the FMU exchange happens). The benchmark
times the intervals between two calls of that callback: exudyn's Newton (residuals, Jacobians, LU, back
substitutions) and its step bookkeeping, with no Python in them. Summed per 1 ms step (a halved step has two
intervals), that is the floor of the mechanics in exudyn for this model: no Python around the solver can take
a step below it. Printed are, over the steps after the first second (the start-up Jacobians excluded), the mean
and the median per step, the medians over the rounds, the Newton iterations and Jacobians per step
(load-independent), and the steady speed of the walk (a variant that changes the solver's bits walks a slightly
different gait; the speed shows whether it is still the same gait).
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import time
from collections.abc import Callable
from pathlib import Path

import exudyn as exu
import numpy as np

from reflexwalk.mechanics import body as body_module
from reflexwalk.scenario import load_scenario
from reflexwalk.simulation import simulate

REPO = Path(__file__).resolve().parents[1]
WARM_UP_STEPS = 1000

Settings = exu.SimulationSettings
# name -> (what it changes, a function applied to the project's exudyn settings)
VARIANTS: dict[str, tuple[str, Callable[[Settings], None]]] = {
    "default": ("the shipped settings: generalized-alpha rho 0.8, modified Newton, rel. tol. 1e-6, EigenDense",
                lambda ss: None),
    "tol1e-5": ("Newton relative tolerance 1e-5 (docs/performance.md: gait-equivalent)",
                lambda ss: setattr(ss.timeIntegration.newton, "relativeTolerance", 1e-5)),
    "tol1e-4": ("Newton relative tolerance 1e-4",
                lambda ss: setattr(ss.timeIntegration.newton, "relativeTolerance", 1e-4)),
    "newmark-index2": ("Newmark (trapezoidal) with index-2 constraints instead of generalized-alpha",
                       lambda ss: (setattr(ss.timeIntegration.generalizedAlpha, "useNewmark", True),
                                   setattr(ss.timeIntegration.generalizedAlpha, "useIndex2Constraints", True))),
    "exudense": ("exudyn's own dense LU instead of Eigen's",
                 lambda ss: setattr(ss.linearSolver, "solverType", exu.LinearSolverType.EXUdense)),
    "contractivity0.8": ("modified Newton keeps its Jacobian while the residual shrinks by 0.8 (default 0.5)",
                         lambda ss: setattr(ss.timeIntegration.newton, "modifiedNewtonContractivity", 0.8)),
    "no-adapt-residual": ("Newton without adaptInitialResidual",
                          lambda ss: setattr(ss.timeIntegration.newton, "adaptInitialResidual", False)),
}


class _TimedMechanics(body_module.Mechanics):
    """Mechanics that records, for every step of run(), the wall time exudyn spends between two calls of the
    project's step callback: the solver's own work on that step, without any Python."""

    def __init__(self, cfg=None) -> None:
        super().__init__(cfg)
        self.solver_seconds: list[tuple[int, float]] = []  # (1 ms step, seconds in exudyn)
        self._left_callback: float | None = None

    def _run_initialize_step(self, solver, mbs, settings) -> bool:
        entered = time.perf_counter()
        if self._left_callback is not None:
            self.solver_seconds.append((self.step_index, entered - self._left_callback))
        ok = super()._run_initialize_step(solver, mbs, settings)
        self._left_callback = time.perf_counter()
        return ok


def measure(variant: str, duration_s: float) -> dict[str, float]:
    """One walk of walk_flat with the variant's solver settings; per-step figures after the warm-up."""
    from reflexwalk import simulation

    change = VARIANTS[variant][1]
    shipped_settings = body_module._simulation_settings
    made: list[_TimedMechanics] = []

    def settings(cfg) -> Settings:
        ss = shipped_settings(cfg)
        change(ss)
        return ss

    def mechanics(cfg=None) -> _TimedMechanics:
        made.append(_TimedMechanics(cfg))
        return made[-1]

    scenario = dataclasses.replace(load_scenario(REPO / "scenarios" / "walk_flat.toml"), duration_s=duration_s)
    body_module._simulation_settings, simulation.Mechanics = settings, mechanics
    try:
        result = simulate(scenario, record=False)
    finally:
        body_module._simulation_settings, simulation.Mechanics = shipped_settings, body_module.Mechanics
    mech = made[0]
    steps_and_seconds = np.array(mech.solver_seconds)
    per_step = np.bincount(steps_and_seconds[:, 0].astype(int), weights=steps_and_seconds[:, 1])
    seconds = per_step[WARM_UP_STEPS:] * 1e6
    iterations, jacobians = mech.solver_counts()
    steps = mech.step_index
    return {"mean_us": float(seconds.mean()), "median_us": float(np.median(seconds)),
            "iterations": iterations / steps, "jacobians": jacobians / steps,
            "speed": float(result.summary["steady_speed_m_s"] or float("nan")), "fell": bool(result.fell)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--duration", type=float, default=6.0, help="simulated seconds per walk (default 6)")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    args = parser.parse_args()
    if args.duration * 1000 <= WARM_UP_STEPS + 100:
        parser.error(f"--duration {args.duration:g}: must be above {(WARM_UP_STEPS + 100) / 1000:g} s")

    rows = {name: [] for name in args.variants}
    for _ in range(args.repeats):  # interleaved: every variant once per round
        for name in args.variants:
            rows[name].append(measure(name, args.duration))
    print(f"walk_flat, {args.duration:g} s, steps after {WARM_UP_STEPS / 1000:g} s, {args.repeats} rounds; "
          "us per 1 ms step in exudyn, between the step callbacks (medians over the rounds)")
    print(f"{'variant':<20}{'mean us':>9}{'median us':>11}{'Newton it':>11}{'Jacobians':>11}{'speed m/s':>11}  fell")
    for name, runs in rows.items():
        med = {k: statistics.median(r[k] for r in runs) for k in ("mean_us", "median_us", "iterations",
                                                                    "jacobians", "speed")}
        print(f"{name:<20}{med['mean_us']:>9.1f}{med['median_us']:>11.1f}{med['iterations']:>11.3f}"
              f"{med['jacobians']:>11.3f}{med['speed']:>11.4f}  {any(r['fell'] for r in runs)}")
    for name in args.variants:
        print(f"  {name}: {VARIANTS[name][0]}")


if __name__ == "__main__":
    main()
