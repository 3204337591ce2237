"""The exudyn solver's own share of a walking step (issue 16): microseconds inside exudyn's SolveSteps per 1 ms,
for the project's solver settings and for the settings that could make it cheaper.

    .venv/bin/python benchmarks/bench_solver_floor.py [--duration 6] [--repeats 3] [--variants default tol1e-5 ...]

The co-simulation of walk_flat runs as `reflexwalk run` does (same FMU, same exchange), except that the body is
advanced by ``Mechanics.step`` (one ``SolveSteps`` call per 1 ms) instead of ``Mechanics.run`` (the exchange
inside the solver's step callback), so that the time spent in exudyn can be told apart from the Python around
it. Inside that call are exudyn's Newton (residuals, Jacobians, LU, back substitutions) and the one Python
``InitializeStep`` callback of the project (time and Jacobian bookkeeping, about 1-2 us). Everything else of the
step (sensors, contact and ligament switching, forces, FMU, master) is outside it. The trajectory of
``step`` is bitwise that of ``run`` (tests/mechanics), so the default variant is the shipped walk.

The figure is the floor of the mechanics in exudyn for this model: no Python outside the solver can take
it below this. The steps after the first second are measured (the start-up Jacobians are excluded); printed
are the medians over the repeats of each run's mean and median per step, the Newton iterations and Jacobians
per step (load-independent), and the steady speed of the walk (a variant that changes the solver's bits
walks a slightly different gait; the speed shows it stays the same gait).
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


class _TimedSolver:
    """Delegates to exudyn's solver and records the wall time of every SolveSteps call."""

    def __init__(self, solver: exu.MainSolverImplicitSecondOrder) -> None:
        self._solver = solver
        self.seconds: list[float] = []

    def SolveSteps(self, mbs: exu.MainSystem, settings: Settings) -> bool:  # noqa: N802 - exudyn's name
        start = time.perf_counter()
        ok = self._solver.SolveSteps(mbs, settings)
        self.seconds.append(time.perf_counter() - start)
        return ok

    def __getattr__(self, name: str):
        return getattr(self._solver, name)


class _SteppedMechanics(body_module.Mechanics):
    """Mechanics whose run() takes one step() per 1 ms, with exudyn's SolveSteps timed."""

    timed: _TimedSolver | None = None

    def run(self, controller, max_steps: int) -> int:  # type: ignore[override]
        if self.timed is None:
            self.timed = self._solver = _TimedSolver(self._solver)
        start = self.step_index
        while self.step_index - start < max_steps:
            torques = controller()
            if torques is None:
                break
            self.step(torques)
        return self.step_index - start


def measure(variant: str, duration_s: float) -> dict[str, float]:
    """One walk of walk_flat with the variant's solver settings; per-step figures after the warm-up."""
    change = VARIANTS[variant][1]
    shipped_settings = body_module._simulation_settings
    made: list[_SteppedMechanics] = []

    def settings(cfg):
        ss = shipped_settings(cfg)
        change(ss)
        return ss

    class Recorded(_SteppedMechanics):
        def __init__(self, cfg=None) -> None:
            super().__init__(cfg)
            made.append(self)

    scenario = dataclasses.replace(load_scenario(REPO / "scenarios" / "walk_flat.toml"), duration_s=duration_s)
    from reflexwalk import simulation

    body_module._simulation_settings, simulation.Mechanics = settings, Recorded
    try:
        result = simulate(scenario, record=False)
    finally:
        body_module._simulation_settings, simulation.Mechanics = shipped_settings, body_module.Mechanics
    mech = made[0]
    seconds = np.array(mech.timed.seconds[WARM_UP_STEPS:]) * 1e6
    iterations, jacobians = mech.solver_counts()
    steps = len(mech.timed.seconds)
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
          "us per 1 ms step inside exudyn's SolveSteps (medians over the rounds)")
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
