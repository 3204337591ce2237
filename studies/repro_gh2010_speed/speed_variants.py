"""How far does the GH2010 gait's steady speed move with the details the paper's port changes or leaves open?

    .venv/bin/python studies/repro_gh2010_speed/speed_variants.py            # writes speed_variants.csv here

The seed paper (Dzeladini et al. 2014, section 2.3) reports 1.1 m/s for the Geyer & Herr 2010 gains in its Webots
port and blames "a different simulation environment, bringing differences in the contact model and ground
sensors"; this project walks the same gains at 1.41 m/s (docs/reproduction.md, row fig5.gh2010_speed). Each
variant walks scenarios/walk_flat.toml with params/gh2010.toml on flat ground for --duration s (30 s, as the
reproduce row), one factor changed against the reference:

* the ground law (ContactParameters, as a scenario's [contact] table): stiffness, damping (relaxation speeds)
  and friction, within physically plausible ranges;
* the foot's contact points (BodyParameters.foot_length: the ball point moves forward or back; heel, ankle, foot
  centre of mass, mass and inertia stay): the body is not a scenario option, so the study builds the mechanics
  with it by wrapping reflexwalk.simulation's MechanicsConfig for that walk only (no default changes);
* the start (InitialState: initial speed, trunk lean);
* the ground sensor and one controller detail of the authors' library (FMU parameters): the load above which the
  state machine counts a leg as in contact (reflex.stance_threshold; the paper's Webots touch sensors are another
  sensor, section 2.2.3; libnmm also low-pass filters the load and gates it below about 100 N, docs/model.md 4.1,
  which the FMU does not offer) and the signed trunk-balance term of libnmm (choice.trunk_balance_rectified =
  false, docs/walking.md "Gait modes").

One walk at a time, in this process. Columns of the CSV: group, variant, the changes, fell, fall_time_s,
steady_speed_m_s (5 s to the end), stride_length_m, stride_time_s, duty_factor, cot_j_per_kg_m.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import functools
import math
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import reflexwalk.simulation as simulation
from reflexwalk.mechanics import MechanicsConfig
from reflexwalk.mechanics.parameters import GRAVITY, BodyParameters, ContactParameters
from reflexwalk.scenario import load_with_options

HERE = Path(__file__).resolve().parent
MG = 80.0 * GRAVITY  # N, the GH2010 body weight that sets k_y = m g / 1 cm and k_x = m g / 10 cm


@dataclass(frozen=True)
class Variant:
    group: str
    label: str
    overrides: dict[str, float | bool] = field(default_factory=dict)  # FMU parameters (--set)
    contact: dict[str, float] = field(default_factory=dict)  # ContactParameters fields ([contact])
    initial: dict[str, float] = field(default_factory=dict)  # InitialState fields ([initial])
    body: dict[str, float] = field(default_factory=dict)  # BodyParameters fields (study only)


VARIANTS = [
    Variant("reference", "GH2010 as shipped (k_y = m g / 1 cm, v_y,max 0.03, mu 0.8/0.9, ball 16 cm from ankle)"),
    Variant("contact stiffness", "k_y = m g / 2 cm (softer ground, x0.5)", contact={"normal_stiffness": MG / 0.02}),
    Variant("contact stiffness", "k_y = m g / 0.5 cm (stiffer ground, x2)", contact={"normal_stiffness": MG / 0.005}),
    Variant("contact stiffness", "k_y = m g / 0.25 cm (x4)", contact={"normal_stiffness": MG / 0.0025}),
    Variant("contact damping", "v_y,max 0.015 m/s (more vertical damping, x0.5)",
            contact={"normal_relaxation_speed": 0.015}),
    Variant("contact damping", "v_y,max 0.3 m/s (less vertical damping, x10)",
            contact={"normal_relaxation_speed": 0.3}),
    Variant("contact damping", "v_y,max 1 m/s (x33)", contact={"normal_relaxation_speed": 1.0}),
    Variant("contact stiffness", "k_x = m g / 5 cm (stiffer stiction, x2)",
            contact={"tangential_stiffness": MG / 0.05}),
    Variant("contact stiffness", "k_x = m g / 20 cm (softer stiction, x0.5)",
            contact={"tangential_stiffness": MG / 0.2}),
    Variant("contact damping", "v_x,max 0.3 m/s (less stiction damping, x10)",
            contact={"tangential_relaxation_speed": 0.3}),
    Variant("friction", "mu_slide 0.5, mu_stick 0.6", contact={"mu_slide": 0.5, "mu_stick": 0.6}),
    Variant("friction", "mu_slide 1.0, mu_stick 1.1", contact={"mu_slide": 1.0, "mu_stick": 1.1}),
    Variant("foot contact points", "ball 2 cm forward (foot 0.22 m)", body={"foot_length": 0.22}),
    Variant("foot contact points", "ball 4 cm forward (foot 0.24 m)", body={"foot_length": 0.24}),
    Variant("foot contact points", "ball 2 cm back (foot 0.18 m)", body={"foot_length": 0.18}),
    Variant("start", "initial speed 1.1 m/s", initial={"forward_speed_mps": 1.1}),
    Variant("start", "initial speed 1.5 m/s", initial={"forward_speed_mps": 1.5}),
    Variant("start", "initial trunk lean 3 deg", initial={"trunk_pitch": math.radians(3.0)}),
    Variant("ground sensor", "stance threshold 50 N (a less sensitive contact sensor; shipped 0.1 N)",
            overrides={"reflex.stance_threshold": 50.0}),
    Variant("ground sensor", "stance threshold 100 N (~0.13 BW)", overrides={"reflex.stance_threshold": 100.0}),
    Variant("controller (libnmm)", "signed trunk balance (choice.trunk_balance_rectified = false)",
            overrides={"choice.trunk_balance_rectified": False}),
    Variant("controller (libnmm) + contact", "signed trunk balance, k_y = m g / 2 cm",
            overrides={"choice.trunk_balance_rectified": False}, contact={"normal_stiffness": MG / 0.02}),
    Variant("controller (libnmm) + contact", "signed trunk balance, v_y,max 0.3 m/s",
            overrides={"choice.trunk_balance_rectified": False}, contact={"normal_relaxation_speed": 0.3}),
]


@contextmanager
def body_parameters(changes: dict[str, float]) -> Iterator[None]:
    """Build this walk's mechanics with other BodyParameters (the scenario has no [body] table)."""
    if not changes:
        yield
        return
    original = simulation.MechanicsConfig
    simulation.MechanicsConfig = functools.partial(MechanicsConfig, body=BodyParameters(**changes))  # type: ignore[misc]
    try:
        yield
    finally:
        simulation.MechanicsConfig = original  # type: ignore[misc]


def walk(variant: Variant, duration_s: float, params: str) -> dict[str, Any]:
    """One walk of the variant; its summary's gait numbers."""
    scenario = load_with_options("walk_flat", duration_s=duration_s, params=params)
    scenario = dataclasses.replace(scenario, contact=dataclasses.replace(ContactParameters(), **variant.contact),
                                   initial=dataclasses.replace(scenario.initial, **variant.initial))
    with body_parameters(variant.body):
        s = simulation.simulate(scenario, overrides=variant.overrides, record=False).summary
    changes = {**variant.overrides, **variant.contact, **variant.initial, **variant.body}
    return {"group": variant.group, "variant": variant.label,
            "changes": "; ".join(f"{k}={v:.6g}" if isinstance(v, float) else f"{k}={v}" for k, v in changes.items()),
            "fell": s["fell"], "fall_time_s": s["fall_time_s"],
            **{k: s[k] for k in ("steady_speed_m_s", "stride_length_m", "stride_time_s", "duty_factor",
                                 "cot_j_per_kg_m")}}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=30.0, help="walk length in s (default 30)")
    parser.add_argument("--params", default="gh2010", help="parameter file or shipped name (default gh2010)")
    parser.add_argument("--out", type=Path, default=HERE / "speed_variants.csv")
    args = parser.parse_args(argv)
    rows = []
    for variant in VARIANTS:
        rows.append(walk(variant, args.duration, args.params))
        r = rows[-1]
        outcome = f"fell at {r['fall_time_s']:.2f} s" if r["fell"] else "walks"
        print(f"{r['variant']}: {outcome}, {r['steady_speed_m_s']} m/s, duty {r['duty_factor']}", flush=True)
    with open(args.out, "w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        for r in rows:
            writer.writerow({k: f"{v:.4f}" if isinstance(v, float) else v for k, v in r.items()})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
