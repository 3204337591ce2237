"""Microseconds per 1 ms mechanics step (sensors + step + fall check), median over steps and repeats.

Scenarios:
- standing: both feet flat, a joint PD stand-in for the controller holds the posture (5 s);
- pushed: the same, pushed forward with 100 N for 0.2 s at t = 1 s (3 s);
- falling: the GH2010 initial state with zero torques, until the fall is detected (about 0.5 s);
- walking-start: the GH2010 initial state with the PD stand-in holding the initial joint angles (1 s).

Run: .venv/bin/python benchmarks/bench_mechanics.py [--repeats 5]
The machine is shared, so the figures are medians; the real-time factor is 1000 / (us per step). Newton
iterations and Jacobians per step do not depend on the machine load (the run is deterministic).
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from reflexwalk.mechanics import InitialState, Mechanics, MechanicsConfig, Push

KP = np.array([3000.0, 3000.0, 3000.0] * 2)
KD = np.array([150.0, 150.0, 8.0] * 2)
SWAY = np.array([0.0, 0.0, 1000.0] * 2)


def standing_angles() -> tuple[float, ...]:
    """Upright stance with flat feet: hip 177.5 deg, knee 170 deg, ankle so that the foot is level."""
    a_thigh = math.radians(2.5)
    a_shank = a_thigh - math.radians(10.0)
    return (math.radians(177.5), math.radians(170.0), math.pi / 2 + a_shank) * 2


def scenario(name: str) -> tuple[MechanicsConfig, np.ndarray | None, int]:
    stand = InitialState(joint_angles=standing_angles(), trunk_pitch=0.0, forward_speed_mps=0.0, penetration_m=0.004)
    if name == "standing":
        return MechanicsConfig(initial=stand), np.array(standing_angles()), 5000
    if name == "pushed":
        return (MechanicsConfig(initial=stand, pushes=[Push(100.0, 1.0, 0.2)]), np.array(standing_angles()), 3000)
    if name == "falling":
        return MechanicsConfig(), None, 2000
    if name == "walking-start":
        return MechanicsConfig(), np.array(InitialState().joint_angles), 1000
    raise ValueError(f"unknown scenario {name!r}")


def run(name: str) -> tuple[np.ndarray, tuple[float, float], str | None, float]:
    """Per-step wall times (s), (Newton iterations, Jacobians) per step, fall reason, CPU time per step (s)."""
    cfg, target, steps = scenario(name)
    mech = Mechanics(cfg)
    times = np.empty(steps)
    zero = np.zeros(6)
    clock = time.perf_counter
    cpu0 = time.process_time()
    n = 0
    reason = None
    for n in range(steps):
        t0 = clock()
        s = mech.sensors()
        if target is None:
            tau = zero
        else:
            tau = KP * (target - s.joint_angle) - KD * s.joint_velocity + SWAY * s.com_velocity[0]
        mech.step(tau)
        reason = mech.fall_reason()
        times[n] = clock() - t0
        if reason is not None:
            break
    cpu = (time.process_time() - cpu0) / (n + 1)
    iterations, jacobians = mech.solver_counts()
    return times[: n + 1], (iterations / (n + 1), jacobians / (n + 1)), reason, cpu


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--scenarios", nargs="*", default=["standing", "pushed", "falling", "walking-start"])
    args = parser.parse_args()
    print(f"{'scenario':<14} {'steps':>6} {'median us':>10} {'p90 us':>8} {'cpu us':>8} {'RTF':>6} {'it/step':>8} "
          f"{'jac/step':>8}  outcome")
    for name in args.scenarios:
        runs = [run(name) for _ in range(args.repeats)]
        times = np.concatenate([r[0] for r in runs]) * 1e6
        cpu = float(np.median([r[3] for r in runs])) * 1e6
        median = float(np.median(times))
        outcome = runs[0][2] or "upright"
        iterations, jacobians = runs[0][1]  # deterministic: the same in every repeat
        print(f"{name:<14} {len(runs[0][0]):>6} {median:>10.1f} {np.percentile(times, 90):>8.1f} {cpu:>8.1f} "
              f"{1000.0 / median:>6.1f} {iterations:>8.2f} {jacobians:>8.3f}  {outcome}")


if __name__ == "__main__":
    main()
