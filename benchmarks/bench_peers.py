"""This project's mechanics next to MuJoCo on the same planar body, mechanics only, in the same time window.

Both engines step the same body (the 7 segments of `BodyParameters`: lengths, masses, inertias; the heel and
ball points of both feet as the only contacts) by 1 ms steps with the same joint PD stand-in for the
controller (benchmarks/bench_mechanics.py: Kp 3000 N m/rad, Kd 150 / 150 / 8 N m s/rad, an ankle term on the
centre-of-mass speed) holding the standing posture of bench_mechanics.py, pushed forward with 100 N for 0.2 s
at t = 1 s (the push moves the contact state). Each engine keeps its own formulation:

- reflexwalk: exudyn, 7 rigid bodies + 6 revolute joints (redundant coordinates), implicit generalized-alpha,
  one step per 1 ms, the Geyer & Herr contact law with stiction (docs/mechanics.md); ligaments as in a run;
- MuJoCo: a kinematic tree (planar root: slide x, slide z, hinge; 6 hinges, minimal coordinates), its own soft
  contact (spheres of 5 mm radius at heel and ball on a plane, default solver parameters and pyramidal
  friction cone), `implicitfast` integrator, timestep 1 ms; no joint limits.

The two are not the same model (contact law, joint limits, integrator), so this is the cost floor this project
is measured against, not an accuracy comparison. The timed part is the step call of each engine (thread CPU
time around `Mechanics.step`, which includes this project's Python around exudyn, and around `mujoco.mj_step`);
the PD torques and the state reads are outside. Rounds alternate the two engines (`--rounds`, each round one
run of each), so load from other processes hits both alike; the figures are medians over rounds and the ratio
is the median of the per-round ratios.

    .venv/bin/python benchmarks/bench_peers.py [--rounds 11] [--duration 3]

Needs the optional `bench` extra: `.venv/bin/python -m pip install -e ".[bench]"` (PyPI `mujoco`).
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from pathlib import Path

import numpy as np

from reflexwalk.mechanics import InitialState, Mechanics, MechanicsConfig, Push
from reflexwalk.mechanics.kinematics import JOINTS, BodyLayout
from reflexwalk.mechanics.parameters import BodyParameters

KP = np.array([3000.0, 3000.0, 3000.0] * 2)
KD = np.array([150.0, 150.0, 8.0] * 2)
SWAY = np.array([0.0, 0.0, 1000.0] * 2)
PUSH = Push(100.0, 1.0, 0.2)  # N, start s, duration s
CONTACT_RADIUS_M = 0.005
STEP_S = 0.001


def standing_angles() -> tuple[float, ...]:
    """bench_mechanics.py's stance: hip 177.5 deg, knee 170 deg, the foot level."""
    a_thigh = math.radians(2.5)
    a_shank = a_thigh - math.radians(10.0)
    return (math.radians(177.5), math.radians(170.0), math.pi / 2 + a_shank) * 2


def _config() -> MechanicsConfig:
    stand = InitialState(joint_angles=standing_angles(), trunk_pitch=0.0, forward_speed_mps=0.0, penetration_m=0.004)
    return MechanicsConfig(initial=stand, pushes=[PUSH])


# ------------------------------------------------------------------------------------------------ reflexwalk
def run_reflexwalk(steps: int) -> tuple[float, str]:
    """CPU seconds per step and the outcome."""
    mech = Mechanics(_config())
    target = np.array(standing_angles())
    clock = time.thread_time
    cpu = 0.0
    for _ in range(steps):
        s = mech.sensors()
        tau = KP * (target - s.joint_angle) - KD * s.joint_velocity + SWAY * s.com_velocity[0]
        c0 = clock()
        mech.step(tau)
        cpu += clock() - c0
        if mech.fall_reason() is not None:
            break
    cpu /= max(1, mech.step_index)
    hip = mech.hip_position()
    return cpu, f"{mech.fall_reason() or 'upright'} after {mech.step_index} steps, hip ({hip[0]:.3f}, {hip[1]:.3f}) m"


# ------------------------------------------------------------------------------------------------ MuJoCo
def mujoco_xml() -> str:
    """MJCF of the body in the initial pose of the reflexwalk run (MuJoCo x forward, z up; the planar y of this
    project is MuJoCo's z). Every body frame sits at its segment's centre of mass, unrotated, so that a joint
    coordinate of 0 is the initial pose."""
    mech = Mechanics(_config())
    layout = BodyLayout.from_parameters(BodyParameters())
    poses = mech.initial_poses()

    def world(b: int, local: np.ndarray) -> np.ndarray:
        c, s = math.cos(poses[b, 2]), math.sin(poses[b, 2])
        return poses[b, :2] + np.array((c * local[0] - s * local[1], s * local[0] + c * local[1]))

    def xz(v: np.ndarray) -> str:
        return f"{v[0]:.9g} 0 {v[1]:.9g}"

    def inertial(b: int) -> str:
        i = float(layout.inertias[b])
        return f'<inertial pos="0 0 0" mass="{layout.masses[b]:.9g}" diaginertia="{i:.9g} {i:.9g} {i:.9g}"/>'

    parent_of = {dist: (prox, j) for j, (prox, dist, *_rest) in enumerate(JOINTS)}
    children: dict[int, list[int]] = {}
    for child, (parent, _) in parent_of.items():
        children.setdefault(parent, []).append(child)

    def body_xml(b: int, parent: int | None) -> str:
        pos = poses[b, :2] - (poses[parent, :2] if parent is not None else 0.0)
        parts = [f'<body name="b{b}" pos="{xz(pos)}">', inertial(b)]
        if parent is None:  # planar root at the HAT centre of mass
            parts += ['<joint name="root_x" type="slide" axis="1 0 0"/>', '<joint name="root_z" type="slide" '
                      'axis="0 0 1"/>', '<joint name="root_a" type="hinge" axis="0 -1 0"/>']
        else:  # hinge at the joint point; axis -y: positive = counter-clockwise in the x-z plane, as here
            on_prox, _ = layout.joint_points(parent_of[b][1])
            at = world(parent, on_prox) - poses[b, :2]
            parts.append(f'<joint name="j{parent_of[b][1]}" type="hinge" axis="0 -1 0" pos="{xz(at)}"/>')
        if b in (3, 6):  # feet: heel and ball spheres, their lowest point at the contact point
            for local in (layout.heel, layout.ball):
                p = world(b, local) - poses[b, :2] + np.array((0.0, CONTACT_RADIUS_M))
                parts.append(f'<geom type="sphere" size="{CONTACT_RADIUS_M}" pos="{xz(p)}"/>')
        parts += [body_xml(c, b) for c in children.get(b, [])]
        parts.append("</body>")
        return "\n".join(parts)

    return f"""<mujoco model="reflexwalk_planar_body">
  <option timestep="{STEP_S}" integrator="implicitfast" gravity="0 0 -9.81"/>
  <default><geom contype="1" conaffinity="1" friction="0.8 0.005 0.0001"/></default>
  <worldbody>
    <geom name="floor" type="plane" size="100 100 0.1"/>
    {body_xml(0, None)}
  </worldbody>
</mujoco>"""


def run_mujoco(model, steps: int) -> tuple[float, str]:  # noqa: ANN001 - mujoco.MjModel
    import mujoco

    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    target = np.array(standing_angles())
    geyer_sign = np.array([-1.0, 1.0, -1.0] * 2)  # Geyer angle = constant + sign * relative rotation (kinematics)
    constant = np.array([j[2] for j in JOINTS])
    rel0 = (target - constant) / geyer_sign  # the relative rotations of the initial pose
    dof = np.array([model.joint(f"j{j}").dofadr[0] for j in range(6)])
    qadr = np.array([model.joint(f"j{j}").qposadr[0] for j in range(6)])
    push_dof = model.joint("root_x").dofadr[0]
    push_start, push_stop = round(PUSH.start_s / STEP_S), round((PUSH.start_s + PUSH.duration_s) / STEP_S)
    clock = time.thread_time
    cpu = 0.0
    n = 0
    for n in range(steps):
        angle = constant + geyer_sign * (rel0 + data.qpos[qadr])
        rate = geyer_sign * data.qvel[dof]
        mujoco.mj_subtreeVel(model, data)  # the whole body's centre-of-mass velocity (subtree of the HAT)
        com_vx = float(data.subtree_linvel[1, 0])
        tau = KP * (target - angle) - KD * rate + SWAY * com_vx
        data.qfrc_applied[dof] = geyer_sign * tau
        data.qfrc_applied[push_dof] = PUSH.force_n if push_start <= n < push_stop else 0.0
        c0 = clock()
        mujoco.mj_step(model, data)
        cpu += clock() - c0
        if data.qpos[1] < -0.4:
            break
    cpu /= n + 1
    return cpu, f"after {n + 1} steps, HAT ({data.qpos[0]:.3f}, {data.qpos[1]:.3f}) m from its start"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--rounds", type=int, default=11)
    parser.add_argument("--duration", type=float, default=3.0, help="simulated seconds per run")
    parser.add_argument("--xml", type=Path, default=None, help="also write the MuJoCo model to this file")
    args = parser.parse_args()
    try:
        import mujoco
    except ImportError:
        raise SystemExit("bench_peers.py needs MuJoCo: .venv/bin/python -m pip install -e \".[bench]\"") from None
    xml = mujoco_xml()
    if args.xml is not None:
        args.xml.write_text(xml)
    model = mujoco.MjModel.from_xml_string(xml)
    steps = round(args.duration / STEP_S)
    ours, theirs, ratios = [], [], []
    load0 = Path("/proc/loadavg").read_text().split()[:3]
    for _ in range(args.rounds):
        a, outcome_a = run_reflexwalk(steps)
        b, outcome_b = run_mujoco(model, steps)
        ours.append(a)
        theirs.append(b)
        ratios.append(a / b)
    load1 = Path("/proc/loadavg").read_text().split()[:3]
    print(f"planar body, PD stance pushed 100 N at 1 s, {args.duration:g} s of 1 ms steps, {args.rounds} alternating "
          f"rounds, thread CPU time; load average {' '.join(load0)} -> {' '.join(load1)}; MuJoCo {mujoco.__version__}")
    print(f"{'engine':<34}{'median us/step':>15}{'min':>9}{'max':>9}   outcome (last round)")
    for name, values, outcome in (("reflexwalk (exudyn GA, G&H contact)", ours, outcome_a),
                                  ("MuJoCo (implicitfast, soft contact)", theirs, outcome_b)):
        us = [1e6 * v for v in values]
        print(f"{name:<34}{statistics.median(us):>15.1f}{min(us):>9.1f}{max(us):>9.1f}   {outcome}")
    print(f"ratio reflexwalk / MuJoCo (median of per-round ratios): {statistics.median(ratios):.1f}")


if __name__ == "__main__":
    main()
