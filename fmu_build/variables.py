"""The one declarative table of FMU variables.

Everything about the FMU interface lives here: names, types, causality, variability, units,
descriptions, start values, ranges and the C field (relative to the model struct ``RwModel`` in
``controller_c/src/model.h``) that holds each value. ``generate.py`` turns this table into
``modelDescription.xml``, the C value-reference header, the C get/set dispatch table and the
HTML variable documentation, so no list is kept in sync by hand.

Default values are the Geyer & Herr 2010 hand-tuned set as collected in
docs/model.md (section numbers cited per group).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

VarType = Literal["Real", "Integer", "Boolean"]
Causality = Literal["parameter", "input", "output"]
Variability = Literal["fixed", "tunable", "continuous", "discrete"]

MODEL_IDENTIFIER = "NeuromuscularController"
MODEL_NAME = "reflexwalk.NeuromuscularController"  # no spaces: some tools use it as a file or class name
MODEL_DESCRIPTION = (
    "Geyer & Herr 2010 reflex controller (FBL) with 2 x 7 Hill muscles; inputs: Geyer joint angles, "
    "trunk pitch and vertical ground forces; outputs: muscle joint torques (no direct feedthrough)."
)
#: Communication step the FMU is designed for [s] (DefaultExperiment stepSize); any positive step works.
DEFAULT_STEP = 0.001
#: DefaultExperiment stopTime [s]: the length of the reference walk (scenarios/walk_flat.toml).
DEFAULT_STOP_TIME = 20.0
AUTHOR = "reflexwalk contributors"
LICENSE = "MIT (see the reflexwalk repository); the model: Geyer & Herr 2010, Dzeladini et al. 2014"
COPYRIGHT = "Copyright (c) 2026 reflexwalk contributors"

#: Enumeration types (FMI 2.0 TypeDefinitions). An Enumeration variable is an Integer on the FMI API
#: (fmi2GetInteger / fmi2SetInteger, the Integer value references); name -> (description, items).
ENUMERATIONS: dict[str, tuple[str, tuple[tuple[str, int, str], ...]]] = {
    "LimbState": ("state of a leg in the limb state machine", (
        ("SW", 0, "swing: no load"),
        ("ST", 1, "stance"),
        ("STend", 2, "stance end: the trailing leg in double support"))),
    "CpgType": ("CPG model of a pathway (Dzeladini et al. 2014, section 2.5)", (
        ("none", 0, "no CPG: pure feedback"),
        ("osc", 1, "morphed oscillator"),
        ("cst", 2, "constant model"))),
    "MomentArm": ("moment-arm model of a muscle at a joint", (
        ("cosine", 0, "r0 cos(phi - phi_max)"),
        ("constant", 1, "constant r0"))),
}

LEGS = ("left", "right")
JOINTS = ("hip", "knee", "ankle")
MUSCLES = ("GLU", "HF", "HAM", "VAS", "GAS", "SOL", "TA")
C_LEG = {"left": "RW_LEFT", "right": "RW_RIGHT"}
C_JOINT = {"hip": "RW_HIP", "knee": "RW_KNEE", "ankle": "RW_ANKLE"}


@dataclass(frozen=True)
class Variable:
    """One FMU variable and where its value lives in the C model struct."""

    name: str
    type: VarType
    causality: Causality
    variability: Variability
    c_field: str
    description: str
    unit: str | None = None
    start: float | int | bool | None = None
    min: float | int | None = None
    max: float | int | None = None
    #: an Enumeration type of ENUMERATIONS (Integer variables only; FMI type Enumeration)
    enumeration: str | None = None

    @property
    def fmi_type(self) -> str:
        """The FMI 2.0 type element: Real, Integer, Boolean or Enumeration."""
        return "Enumeration" if self.enumeration is not None else self.type


#: Unit name -> SI base-unit exponents (FMI BaseUnit attributes).
UNITS: dict[str, dict[str, int]] = {
    "1": {},
    "rad": {"rad": 1},
    "rad/s": {"rad": 1, "s": -1},
    "1/rad": {"rad": -1},
    "s/rad": {"s": 1, "rad": -1},
    "1/s": {"s": -1},
    "Hz": {"s": -1},
    "s": {"s": 1},
    "m": {"m": 1},
    "kg": {"kg": 1},
    "N": {"kg": 1, "m": 1, "s": -2},
    "N.m": {"kg": 1, "m": 2, "s": -2},
    "W": {"kg": 1, "m": 2, "s": -3},
    "J": {"kg": 1, "m": 2, "s": -2},
    "W/kg": {"m": 2, "s": -3},
    "kg/m3": {"kg": 1, "m": -3},
    "Pa": {"kg": 1, "m": -1, "s": -2},
}

# --- muscle constants, model.md 3.2 ([G06-M]) ---------------------------------------------
MUSCLE_CONSTANTS: dict[str, dict[str, float]] = {
    #        F_max [N]  v_max [l_opt/s]  l_opt [m]  l_slack [m]  slow-twitch fraction [HWN]
    "GLU": {"F_max": 1500.0, "v_max": 12.0, "l_opt": 0.11, "l_slack": 0.13, "slow_twitch_fraction": 0.50},
    "HF": {"F_max": 2000.0, "v_max": 12.0, "l_opt": 0.11, "l_slack": 0.10, "slow_twitch_fraction": 0.50},
    "HAM": {"F_max": 3000.0, "v_max": 12.0, "l_opt": 0.10, "l_slack": 0.31, "slow_twitch_fraction": 0.44},
    "VAS": {"F_max": 6000.0, "v_max": 12.0, "l_opt": 0.08, "l_slack": 0.23, "slow_twitch_fraction": 0.50},
    "GAS": {"F_max": 1500.0, "v_max": 12.0, "l_opt": 0.05, "l_slack": 0.40, "slow_twitch_fraction": 0.54},
    "SOL": {"F_max": 4000.0, "v_max": 6.0, "l_opt": 0.04, "l_slack": 0.26, "slow_twitch_fraction": 0.81},
    "TA": {"F_max": 800.0, "v_max": 12.0, "l_opt": 0.06, "l_slack": 0.24, "slow_twitch_fraction": 0.70},
}

# --- geometry, model.md 3.4 (GH2010 Table / [SEED] Table 2) --------------------------------
# (muscle, joint, C pair enum, r0 [m], phi_max [deg], phi_ref [deg], rho, arm model 0 cos / 1 const)
# Hip arms are constant in GH2010; their phi_max (180 deg) is used only if the cosine model is chosen.
PAIRS: tuple[tuple[str, str, str, float, float, float, float, int], ...] = (
    ("GLU", "hip", "RW_PAIR_GLU_HIP", 0.10, 180.0, 150.0, 0.5, 1),
    ("HF", "hip", "RW_PAIR_HF_HIP", 0.10, 180.0, 180.0, 0.5, 1),
    ("HAM", "hip", "RW_PAIR_HAM_HIP", 0.08, 180.0, 155.0, 0.7, 1),
    ("HAM", "knee", "RW_PAIR_HAM_KNEE", 0.05, 180.0, 180.0, 0.7, 0),
    ("VAS", "knee", "RW_PAIR_VAS_KNEE", 0.06, 165.0, 125.0, 0.7, 0),
    ("GAS", "knee", "RW_PAIR_GAS_KNEE", 0.05, 140.0, 165.0, 0.7, 0),
    ("GAS", "ankle", "RW_PAIR_GAS_ANKLE", 0.05, 110.0, 80.0, 0.7, 0),
    ("SOL", "ankle", "RW_PAIR_SOL_ANKLE", 0.05, 110.0, 80.0, 0.5, 0),
    ("TA", "ankle", "RW_PAIR_TA_ANKLE", 0.04, 80.0, 110.0, 0.7, 0),
)

# --- reflex parameters, model.md 4.4 / 4.6 "GH2010" column ----------------------------------
# name: (default, unit, min, max, description)
REFLEX: dict[str, tuple[float, str, float, float, str]] = {
    "G_SOL": (1.2, "1", 0.0, 10.0, "SOL force feedback gain on SOL in stance (F/F_max)"),
    "G_SOL_TA": (0.3, "1", 0.0, 10.0, "SOL force inhibition gain on TA in stance (F/F_max)"),
    "G_GAS": (1.1, "1", 0.0, 10.0, "GAS force feedback gain on GAS in stance (F/F_max)"),
    "G_VAS": (1.15, "1", 0.0, 10.0, "VAS force feedback gain on VAS in stance (F/F_max)"),
    "G_HAM": (0.65, "1", 0.0, 10.0, "HAM force feedback gain on HAM in swing (F/F_max)"),
    "G_GLU": (0.40, "1", 0.0, 10.0, "GLU force feedback gain on GLU in swing (F/F_max)"),
    "G_TA": (1.1, "1", 0.0, 10.0, "TA length feedback gain on TA, whole cycle (l_opt)"),
    "G_HF": (0.35, "1", 0.0, 10.0, "HF length feedback gain on HF in swing (l_opt)"),
    "G_HAM_HF": (4.0, "1", 0.0, 20.0, "HAM length inhibition gain on HF in swing (l_opt)"),
    "l_off_TA": (0.71, "1", 0.0, 2.0, "TA length offset of the TA length reflex (l_opt)"),
    "l_off_HF": (0.60, "1", 0.0, 2.0, "HF length offset of the HF length reflex (l_opt)"),
    "l_off_HAM": (0.85, "1", 0.0, 2.0, "HAM length offset of the HAM -> HF inhibition (l_opt)"),
    "k_bw": (1.2, "1", 0.0, 10.0, "load gain of the trunk balance and contralateral-load terms (F/(m g))"),
    "k_p": (1.91, "1/rad", 0.0, 50.0, "trunk balance position gain"),
    "k_d": (0.25, "s/rad", 0.0, 10.0, "trunk balance velocity gain"),
    "theta_ref": (0.105, "rad", -0.5, 0.5, "trunk reference pitch (forward lean positive)"),
    "delta_S": (0.25, "1", 0.0, 1.0, "swing initiation in stance end: -delta_S on GLU, +delta_S on HF"),
    "k_lean": (1.15, "1/rad", 0.0, 10.0, "HF gain on the trunk lean at take-off in swing"),
    "k_phi": (2.0, "1/rad", 0.0, 10.0, "knee over-extension inhibition gain on VAS in stance (fixed in the paper)"),
    "phi_k_off": (2.97, "rad", 0.0, math.pi, "knee angle above which over-extension inhibits VAS (fixed in the paper)"),
    "stance_threshold": (0.1, "N", 0.0, 1000.0, "vertical ground force above which a leg is in contact (raw load)"),
    "body_weight": (784.8, "N", 1.0, 1.0e4, "m g used to normalise the ground load (80 kg x 9.81)"),
}

# Basal stimulation per phase, model.md 4.6 (S0 rows; swing 0.01 = Geyer code, VAS gated to
# stance: with 0.09 in swing the GH2010 gains fall, docs/walking.md).
BASAL_STANCE = {"GLU": 0.05, "HF": 0.05, "HAM": 0.05, "VAS": 0.09, "GAS": 0.01, "SOL": 0.01, "TA": 0.01}
BASAL_SWING = {m: 0.01 for m in MUSCLES}
#: Loading response (basal.loading.*, not GH2010): initial contact to foot flat, about the first 10 % of an adult
#: gait cycle of about 1 s (Perry & Burnfield, Gait Analysis, 2010).
LOADING_TIME_S = 0.1

# Interneurons (C enum, FMU name suffix, effect, description); order = enum order in rw_config.h.
INTERNEURONS: tuple[tuple[str, str, str, str], ...] = (
    ("RW_IN_SOL_SOL_FORCE", "SOL_from_SOL_force", "+SOL stance, long", "G_SOL F_SOL"),
    ("RW_IN_TA_SOL_FORCE", "TA_from_SOL_force", "-TA stance, long", "G_SOL_TA F_SOL"),
    ("RW_IN_GAS_GAS_FORCE", "GAS_from_GAS_force", "+GAS stance, long", "G_GAS F_GAS"),
    ("RW_IN_VAS_VAS_FORCE", "VAS_from_VAS_force", "+VAS stance, medium", "G_VAS F_VAS"),
    ("RW_IN_TA_TA_LENGTH", "TA_from_TA_length", "+TA cycle, long", "G_TA [L_TA - l_off_TA]+"),
    ("RW_IN_HF_HF_LENGTH", "HF_from_HF_length", "+HF swing, short", "G_HF [L_HF - l_off_HF]+"),
    ("RW_IN_HF_HAM_LENGTH", "HF_from_HAM_length", "-HF swing, short", "G_HAM_HF [L_HAM - l_off_HAM]+"),
    ("RW_IN_HAM_HAM_FORCE", "HAM_from_HAM_force", "+HAM swing, short", "G_HAM F_HAM"),
    ("RW_IN_GLU_GLU_FORCE", "GLU_from_GLU_force", "+GLU swing, short", "G_GLU F_GLU"),
    ("RW_IN_HF_TRUNK", "HF_from_trunk_balance", "+HF stance, short", "k_bw |load| [-P]+ (signed: -k_bw |load| P)"),
    ("RW_IN_HAM_TRUNK", "HAM_from_trunk_balance", "+HAM stance, short", "k_bw |load| [P]+"),
    ("RW_IN_GLU_TRUNK", "GLU_from_trunk_balance", "+GLU stance, short", "k_bw |load| [P_GLU]+"),
    ("RW_IN_VAS_CONTRA_LOAD", "VAS_from_contralateral_load", "-VAS stance end, short", "k_bw |load_contra|"),
    ("RW_IN_HF_LEAN", "HF_from_trunk_lean", "+HF swing, short", "k_lean (theta_TO - theta_ref)"),
    ("RW_IN_VAS_KNEE", "VAS_from_knee_overextension", "-VAS stance, medium",
     "k_phi [phi_knee - phi_k_off]+ while the knee extends"),
)


# --- 3FBL CPG predictors (Dzeladini et al. 2014, sections 2.4 to 2.7; docs/cpg.md) ---------------
#: Knots per CPG shape (must equal RW_CPG_KNOTS in controller_c/src/cpg.h).
CPG_KNOTS = 80
#: CPG pathways (C enum, interneuron FMU name suffix); order = enum order in cpg.h. The 9 muscle-sensor
#: interneurons of Table 3 plus VAS <- contralateral load and HF <- trunk lean (3FBL_fdb_min).
CPG_PATHWAYS: tuple[tuple[str, str], ...] = (
    ("RW_CPG_SOL_SOL_FORCE", "SOL_from_SOL_force"),
    ("RW_CPG_TA_SOL_FORCE", "TA_from_SOL_force"),
    ("RW_CPG_GAS_GAS_FORCE", "GAS_from_GAS_force"),
    ("RW_CPG_VAS_VAS_FORCE", "VAS_from_VAS_force"),
    ("RW_CPG_TA_TA_LENGTH", "TA_from_TA_length"),
    ("RW_CPG_HF_HF_LENGTH", "HF_from_HF_length"),
    ("RW_CPG_HF_HAM_LENGTH", "HF_from_HAM_length"),
    ("RW_CPG_HAM_HAM_FORCE", "HAM_from_HAM_force"),
    ("RW_CPG_GLU_GLU_FORCE", "GLU_from_GLU_force"),
    ("RW_CPG_VAS_CONTRA_LOAD", "VAS_from_contralateral_load"),
    ("RW_CPG_HF_LEAN", "HF_from_trunk_lean"),
)
#: The two oscillators of a leg (C enum, FMU name suffix).
CPG_OSCILLATORS: tuple[tuple[str, str], ...] = (("RW_OSC_TOUCHDOWN", "touchdown"), ("RW_OSC_TAKEOFF", "takeoff"))
#: Nominal CPG frequency [Hz] when no parameter file sets it (about the GH2010 gait frequency).
CPG_FREQUENCY_DEFAULT = 1.0


def _cpg_inputs() -> list[Variable]:
    return [
        Variable("supraspinal.frequency", "Real", "input", "continuous", "in.supraspinal_frequency",
                 "supraspinal CPG frequency omega in Hz (cycles per second, all oscillators); 0 = not driven, "
                 "supraspinal.frequency_start holds", "Hz", 0.0, 0.0, 10.0),
        Variable("supraspinal.amplitude", "Real", "input", "continuous", "in.supraspinal_amplitude",
                 "supraspinal CPG activity mu, multiplies X_in,cpg of osc and cst pathways; 0 = not driven, "
                 "supraspinal.amplitude_start holds", "1", 0.0, 0.0, 10.0),
    ]


def _cpg_outputs(leg: str) -> list[Variable]:
    out: list[Variable] = []
    for c_enum, name in CPG_PATHWAYS:
        out.append(Variable(
            f"{leg}.cpg.{name}", "Real", "output", "continuous", f"out.cpg[{C_LEG[leg]}][{c_enum}]",
            f"{leg} CPG predictor X_in,cpg of {leg}.interneuron.{name} (mu included; 0 for type none), "
            "computed whatever alpha", "1"))
    for c_enum, name in CPG_OSCILLATORS:
        out.append(Variable(
            f"{leg}.cpg.phase.{name}", "Real", "output", "continuous", f"out.cpg_phase[{C_LEG[leg]}][{c_enum}]",
            f"{leg} phase theta in [0, 1] of the oscillator synchronised at {name}, at the last neural update "
            f"(the phase {leg}.cpg.* were computed at)", "1"))
    return out


def _cpg_parameters() -> list[Variable]:
    out: list[Variable] = []
    for c_enum, name in CPG_PATHWAYS:
        base = f"par.cpg.pathway[{c_enum}]"
        out.append(Variable(f"cpg.{name}.type", "Integer", "parameter", "fixed", f"{base}.type",
                            f"CPG of interneuron {name}: 0 none, 1 morphed oscillator (osc), 2 constant (cst)",
                            start=0, min=0, max=2, enumeration="CpgType"))
        out.append(_param(f"cpg.{name}.alpha", f"{base}.alpha", 1.0, "1", 0.0, 1.0,
                          f"eq. 9 share of the feedback on {name} (1 - alpha goes to the CPG)", "tunable"))
        out.append(_param(f"cpg.{name}.mean", f"{base}.mean", 0.0, "1", -100.0, 100.0,
                          f"cst model of {name}: mean of the interneuron over its active phase", "tunable"))
        for k in range(CPG_KNOTS):
            out.append(_param(f"cpg.{name}.shape.k{k:02d}", f"{base}.shape[{k}]", 0.0, "1", -100.0, 100.0,
                              f"osc shape of {name}: g(theta = {k}/{CPG_KNOTS}), periodic cubic spline, "
                              "both legs"))
    out.append(_param("cpg.gamma", "par.cpg.gamma", 100.0, "1/s", 1.0, 1.0e4,
                      "eq. 12 rate at which a morphed oscillator converges to its shape"))
    out.append(_param("cpg.slowdown_onset", "par.cpg.slowdown_onset", 0.9, "1", 0.05, 0.99,
                      "eq. 14 p: phase from which the oscillator slows down so that theta never exceeds 1"))
    out.append(_param("cpg.engage_time", "par.cpg.engage_time", 0.0, "s", 0.0, 3600.0,
                      "CPGs act (alpha < 1) only from the first synchronisation event at or after this time"))
    out.append(_param("cpg.engage_ramp", "par.cpg.engage_ramp", 0.0, "s", 0.0, 60.0,
                      "from that event each CPG share rises linearly from 0 to 1 - alpha over this time (0: at once)"))
    out.append(_param("supraspinal.frequency_start", "par.cpg.frequency_start", CPG_FREQUENCY_DEFAULT, "Hz",
                      0.05, 10.0, "omega while the input supraspinal.frequency is 0 (not driven)", "tunable"))
    out.append(_param("supraspinal.amplitude_start", "par.cpg.amplitude_start", 1.0, "1", 0.0, 10.0,
                      "mu while the input supraspinal.amplitude is 0 (not driven)", "tunable"))
    return out


def _param(name: str, c_field: str, start: float, unit: str, lo: float, hi: float, description: str,
           variability: Variability = "fixed") -> Variable:
    return Variable(name, "Real", "parameter", variability, c_field, description, unit, start, lo, hi)


#: Declared ranges of the body inputs, checked at every fmi2SetReal (fmi2Error outside). Wide on purpose:
#: any posture and motion of a walking or falling body fits, while a wrong unit (deg for rad) or garbage
#: (1e155) does not. Angles: a full turn beyond the physical range either way [rad]; rates [rad/s]; forces [N].
ANGLE_RANGE = (-math.pi, 3 * math.pi)
PITCH_RANGE = (-2 * math.pi, 2 * math.pi)
RATE_RANGE = (-1000.0, 1000.0)
FORCE_RANGE = (-1.0e6, 1.0e6)


def _inputs() -> list[Variable]:
    out: list[Variable] = []
    neutral = {"hip": math.pi, "knee": math.pi, "ankle": math.pi / 2}
    for leg in LEGS:
        for joint in JOINTS:
            out.append(Variable(
                f"{leg}.{joint}.angle", "Real", "input", "continuous",
                f"in.angle[{C_LEG[leg]}][{C_JOINT[joint]}]",
                f"{leg} {joint} angle, Geyer convention (hip/knee 180 deg straight, ankle 90 deg neutral)",
                "rad", neutral[joint], *ANGLE_RANGE))
        for joint in JOINTS:
            out.append(Variable(
                f"{leg}.{joint}.angular_velocity", "Real", "input", "continuous",
                f"in.angular_velocity[{C_LEG[leg]}][{C_JOINT[joint]}]",
                f"time derivative of {leg}.{joint}.angle", "rad/s", 0.0, *RATE_RANGE))
    out.append(Variable("trunk.pitch", "Real", "input", "continuous", "in.pitch",
                        "trunk (HAT) pitch from vertical, forward lean positive", "rad", 0.0, *PITCH_RANGE))
    out.append(Variable("trunk.pitch_rate", "Real", "input", "continuous", "in.pitch_rate",
                        "time derivative of trunk.pitch", "rad/s", 0.0, *RATE_RANGE))
    for leg in LEGS:
        out.append(Variable(f"{leg}.ground_force", "Real", "input", "continuous", f"in.ground_force[{C_LEG[leg]}]",
                            f"vertical ground reaction force on the {leg} foot (heel + ball), up positive", "N", 0.0,
                            *FORCE_RANGE))
    return out + _cpg_inputs()


def _outputs() -> list[Variable]:
    out: list[Variable] = []
    for leg in LEGS:
        for joint in JOINTS:
            out.append(Variable(
                f"{leg}.{joint}.torque", "Real", "output", "continuous",
                f"out.torque[{C_LEG[leg]}][{C_JOINT[joint]}]",
                f"net muscle torque at the {leg} {joint}; positive increases the Geyer angle", "N.m"))
    diagnostics = (
        ("stimulation", "stimulation", "1", "stimulation applied over the last internal step, in [0.01, 1]"),
        ("activation", "activation", "1", "muscle activation"),
        ("force", "force", "N", "MTU (tendon) force"),
        ("fiber_length", "fiber_length", "m", "contractile element length"),
        ("metabolic_power", "metabolic_power", "W", "metabolic power, mean over the last communication step"),
    )
    for leg in LEGS:
        for m_i, muscle in enumerate(MUSCLES):
            for suffix, field, unit, text in diagnostics:
                out.append(Variable(
                    f"{leg}.{muscle}.{suffix}", "Real", "output", "continuous",
                    f"out.{field}[{C_LEG[leg]}][{m_i}]", f"{leg} {muscle} {text}", unit))
        for c_enum, suffix, effect, law in INTERNEURONS:
            out.append(Variable(
                f"{leg}.interneuron.{suffix}", "Real", "output", "continuous",
                f"out.interneuron[{C_LEG[leg]}][{c_enum}]",
                f"{leg} interneuron activity X_in = {law} (effect {effect} delay), before gating", "1"))
        out.append(Variable(f"{leg}.limb_state", "Integer", "output", "discrete", f"out.limb_state[{C_LEG[leg]}]",
                            f"{leg} limb state: 0 SW (swing), 1 ST (stance), 2 STend (trailing leg in double support)",
                            min=0, max=2, enumeration="LimbState"))
        out.extend(_cpg_outputs(leg))
    out.append(Variable("metabolic.power", "Real", "output", "continuous", "out.metabolic_power_total",
                        "total metabolic power of the 14 muscles, mean over the last communication step", "W"))
    out.append(Variable("metabolic.energy", "Real", "output", "continuous", "out.metabolic_energy",
                        "cumulative metabolic energy of the 14 muscles since initialisation", "J"))
    out.append(Variable("supraspinal.frequency_in_use", "Real", "output", "continuous", "out.omega",
                        "CPG frequency omega in use (the input, or supraspinal.frequency_start while it is 0)", "Hz"))
    out.append(Variable("supraspinal.amplitude_in_use", "Real", "output", "continuous", "out.mu",
                        "CPG activity mu in use (the input, or supraspinal.amplitude_start while it is 0)", "1"))
    return out


def _parameters() -> list[Variable]:
    out: list[Variable] = []
    for name, (start, unit, lo, hi, text) in REFLEX.items():
        out.append(_param(f"reflex.{name}", f"par.reflex.{name}", start, unit, lo, hi, text, "tunable"))
    for m_i, muscle in enumerate(MUSCLES):
        out.append(_param(f"basal.stance.{muscle}", f"par.reflex.basal_stance[{m_i}]", BASAL_STANCE[muscle], "1",
                          0.0, 1.0, f"basal stimulation of {muscle} in stance (ST and STend)", "tunable"))
    for m_i, muscle in enumerate(MUSCLES):
        out.append(_param(f"basal.swing.{muscle}", f"par.reflex.basal_swing[{m_i}]", BASAL_SWING[muscle], "1",
                          0.0, 1.0, f"basal stimulation of {muscle} in swing (SW)", "tunable"))
    for m_i, muscle in enumerate(MUSCLES):
        out.append(_param(f"basal.loading.{muscle}", f"par.reflex.basal_loading[{m_i}]", 0.0, "1", 0.0, 1.0,
                          f"not GH2010: stimulation of {muscle} added in the first basal.loading_time of stance "
                          "(loading response; 0 = off)", "tunable"))
    out.append(_param("basal.loading_time", "par.reflex.loading_time", LOADING_TIME_S, "s", 0.0, 1.0,
                      "duration of the loading response after each touchdown (basal.loading.*)", "tunable"))
    out.append(_param("choice.glu_position_factor", "par.reflex.glu_position_factor", 0.68, "1", 0.0, 2.0,
                      "factor on k_p in the GLU trunk-balance term (Geyer's Simulink model; 1 = as HAM)", "tunable"))
    out.append(Variable("choice.trunk_balance_rectified", "Boolean", "parameter", "tunable",
                        "par.reflex.trunk_balance_rectified",
                        "true: HAM/GLU take k_bw|load|[P]+ and HF k_bw|load|[-P]+; false: signed P as in libnmm",
                        start=True))
    muscle_fields = (
        ("F_max", "N", 1.0, 1.0e5, "maximal isometric force"),
        ("v_max", "1/s", 0.1, 100.0, "maximal contraction velocity in l_opt per second"),
        ("l_opt", "m", 1.0e-3, 1.0, "optimal contractile element length"),
        ("l_slack", "m", 1.0e-3, 2.0, "tendon slack length"),
        ("slow_twitch_fraction", "1", 0.0, 1.0, "fraction of slow-twitch fibres (metabolic model only)"),
    )
    for m_i, muscle in enumerate(MUSCLES):
        for field, unit, lo, hi, text in muscle_fields:
            out.append(_param(f"muscle.{muscle}.{field}", f"par.muscle[{m_i}].{field}",
                              MUSCLE_CONSTANTS[muscle][field], unit, lo, hi, f"{muscle} {text}"))
    for muscle, joint, c_pair, r0, phi_max, phi_ref, rho, arm in PAIRS:
        base = f"muscle.{muscle}.{joint}"
        out.append(_param(f"{base}.r0", f"par.pair[{c_pair}].r0", r0, "m", 0.0, 0.5,
                          f"{muscle} moment arm at the {joint} (maximal arm of the cosine model)"))
        out.append(_param(f"{base}.phi_max", f"par.pair[{c_pair}].phi_max", math.radians(phi_max), "rad",
                          0.0, 2 * math.pi, f"{joint} angle of the maximal {muscle} moment arm (cosine model only)"))
        out.append(_param(f"{base}.phi_ref", f"par.pair[{c_pair}].phi_ref", math.radians(phi_ref), "rad",
                          0.0, 2 * math.pi, f"{joint} angle at which the {muscle} MTU length is l_slack + l_opt"))
        out.append(_param(f"{base}.rho", f"par.pair[{c_pair}].rho", rho, "1", 0.01, 1.0,
                          f"{muscle} geometry (pennation) factor of the length change at the {joint}"))
        out.append(Variable(f"choice.moment_arm.{muscle}.{joint}", "Integer", "parameter", "fixed",
                            f"par.pair[{c_pair}].arm_model",
                            f"{muscle} moment arm at the {joint}: 0 = r0 cos(phi - phi_max), 1 = constant r0",
                            start=arm, min=0, max=1, enumeration="MomentArm"))
    shape = (
        ("w", 0.56, "1", 0.05, 2.0, "width of the force-length relation (l_opt)"),
        ("c", 0.05, "1", 1.0e-6, 0.99, "force-length factor remaining at +-w"),
        ("N", 1.5, "1", 1.001, 5.0, "eccentric force enhancement"),
        ("K", 5.0, "1", 0.1, 50.0, "force-velocity curvature"),
        ("eps_ref", 0.04, "1", 1.0e-3, 0.5, "tendon strain at F_max"),
    )
    for name, start, unit, lo, hi, text in shape:
        out.append(_param(f"muscle.{name}", f"par.shape.{name}", start, unit, lo, hi, f"all muscles: {text}"))
    out.append(_param("muscle.tau_activation", "par.tau_activation", 0.01, "s", 1.0e-4, 1.0,
                      "excitation-contraction time constant (activation and deactivation)"))
    out.append(_param("muscle.initial_activation", "par.initial_activation", 0.01, "1", 0.01, 1.0,
                      "activation of every muscle at initialisation (equilibrium is computed at it)"))
    out.append(Variable("muscle.substeps", "Integer", "parameter", "fixed", "par.substeps",
                        "explicit Euler muscle sub-steps per 1 ms (must give whole sub-steps per neural step)",
                        start=20, min=1, max=1000))
    delays = (("short", "RW_DELAY_SHORT", 0.0025, "hip muscles, trunk and contralateral load"),
              ("medium", "RW_DELAY_MEDIUM", 0.005, "knee muscles (VAS) and knee angle"),
              ("long", "RW_DELAY_LONG", 0.010, "ankle muscles (SOL, TA, GAS)"))
    for name, c_enum, start, text in delays:
        out.append(_param(f"delay.{name}", f"par.delay[{c_enum}]", start, "s", 0.0, 0.1,
                          f"one-way neural delay (sensor -> interneuron and motoneuron -> muscle) of {text}"))
    out.append(_param("delay.neural_step", "par.neural_step", 0.0005, "s", 1.0e-5, 0.001,
                      "internal neural step; delays and the communication step must be whole multiples"))
    energy = (
        ("activation_heat_slow", 40.0, "W/kg", 0.0, "activation heat rate of slow fibres"),
        ("activation_heat_fast", 133.0, "W/kg", 0.0, "activation heat rate of fast fibres"),
        ("maintenance_heat_slow", 74.0, "W/kg", 0.0, "maintenance heat rate of slow fibres"),
        ("maintenance_heat_fast", 111.0, "W/kg", 0.0, "maintenance heat rate of fast fibres"),
        ("shortening_heat", 0.25, "1", 0.0, "shortening heat coefficient (times F_SE v_shortening)"),
        ("tissue_density", 1060.0, "kg/m3", 1.0, "muscle tissue density (muscle mass model)"),
        ("specific_tension", 250000.0, "Pa", 1.0, "muscle specific tension (muscle mass model)"),
    )
    for name, start, unit, lo, text in energy:
        out.append(_param(f"metabolic.{name}", f"par.energy.{name}", start, unit, lo, 1.0e7,
                          f"Bhargava et al. 2004 (reflexwalk docs/model.md 5): {text}"))
    out.extend(_cpg_parameters())
    return out


def _importer_twins() -> list[Variable]:
    """Plain Integer twins of the Enumeration outputs for importers that drop Enumeration variables
    (libcosim; docs/controller.md "Importers"). Same C field, so the same value at no cost; at the end of the
    table, so no value reference of the standard variables moves."""
    return [Variable(f"{leg}.limb_state_integer", "Integer", "output", "discrete", f"out.limb_state[{C_LEG[leg]}]",
                     f"{leg}.limb_state as a plain Integer (0 SW, 1 ST, 2 STend) for importers without "
                     "Enumerations", min=0, max=2) for leg in LEGS]


def variables() -> list[Variable]:
    """All FMU variables in modelDescription order."""
    return _inputs() + _outputs() + _parameters() + _importer_twins()


def value_references(vs: list[Variable]) -> dict[str, int]:
    """Value references: consecutive per type in table order (Real, Integer, Boolean)."""
    counters: dict[str, int] = {"Real": 0, "Integer": 0, "Boolean": 0}
    refs: dict[str, int] = {}
    for v in vs:
        refs[v.name] = counters[v.type]
        counters[v.type] += 1
    return refs
