"""How much of a stance pathway's CPG pattern lands in the stance at another omega (issue 17, the ankle model).

    python -m reflexwalk.cpg.speed.push_off [--params params/3fbl_ankle.toml] [--stance-fraction 0.594]

A touchdown-synchronised oscillator restarts at every touchdown and runs at omega whatever the gait does
(Dzeladini et al. 2014, eqs. 11, 14, 15). With a stance of fixed length T_st, a lower omega stretches the
learnt pattern so that its push-off part falls after take-off; a higher omega compresses the whole cycle, swing
included, into the stance. This module evaluates the pattern open-loop: the phase in closed form at constant
omega (docs/cpg.md, "Phase, eqs. 11, 14": theta = omega t up to p = `cpg.slowdown_onset`, then
1 - (1 - p) exp(-omega (t - p/omega) / (1 - p))), the shape as the FMU's periodic cubic spline through the knots
(eq. 13). It prints, per omega, the pattern's integral over the stance and over its second half (the push-off)
relative to the nominal omega, and when in the stance the pattern peaks. That is the CPG half of SOL and GAS in
3FBL_ankle at mu = 1; mu multiplies it.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline

from ...params import load_params
from ...resources import params_dir
from ..pathways import KNOTS, shape_key

SLOWDOWN_ONSET = 0.9  # cpg.slowdown_onset, the FMU's default (fmu_build/variables.py)
GRID_OMEGAS = (0.2, 0.43, 0.66, 0.89, 1.12, 1.35, 1.58, 2.04, 2.5)  # Hz, columns of the 11 x 11 grid
FBL_STANCE_FRACTION = 0.594  # duty factor of the FBL reference walk (30 s, gait_symmetry.stance_fraction)


def phase(t: np.ndarray, omega: float, p: float = SLOWDOWN_ONSET) -> np.ndarray:
    """theta(t) after a reset at t = 0 at constant omega [Hz] (eqs. 11, 14; closed form of docs/cpg.md)."""
    t = np.asarray(t, dtype=float)
    onset = p / omega
    return np.where(t < onset, omega * t, 1.0 - (1.0 - p) * np.exp(-(t - onset) * omega / (1.0 - p)))


def shape(params: dict, pathway: str) -> CubicSpline:
    """The pathway's learnt pattern g(theta): periodic cubic spline through its knots (eq. 13)."""
    knots = np.array([float(params[shape_key(pathway, k)]) for k in range(KNOTS)])
    return CubicSpline(np.r_[np.arange(KNOTS) / KNOTS, 1.0], np.r_[knots, knots[0]], bc_type="periodic")


def stance_drive(g: CubicSpline, omega: float, nominal: float, stance_s: float) -> dict[str, float]:
    """Integral of g(theta(t)) over the stance and over its second half, relative to `nominal` omega, and the
    time of the pattern's peak in the stance [s]."""
    t = np.linspace(0.0, stance_s, 2001)
    y, y0 = g(phase(t, omega)), g(phase(t, nominal))
    late = t >= stance_s / 2
    return {"stance": float(np.trapezoid(y, t) / np.trapezoid(y0, t)),
            "push_off": float(np.trapezoid(y[late], t[late]) / np.trapezoid(y0[late], t[late])),
            "peak_s": float(t[np.argmax(y)])}


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m reflexwalk.cpg.speed.push_off", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--params", type=Path, default=params_dir() / "3fbl_ankle.toml")
    ap.add_argument("--stance-fraction", type=float, default=FBL_STANCE_FRACTION)
    args = ap.parse_args(argv)
    params = load_params(args.params)
    nominal = float(params["supraspinal.frequency_start"])
    stance = args.stance_fraction / nominal
    for pathway in ("SOL_from_SOL_force", "GAS_from_GAS_force"):
        g = shape(params, pathway)
        print(f"{pathway}: stance {stance:.3f} s; relative to omega = {nominal:.3f} Hz")
        for omega in GRID_OMEGAS:
            d = stance_drive(g, omega, nominal, stance)
            print(f"  omega {omega:4.2f} Hz: stance {d['stance']:.2f}, push-off (2nd half) {d['push_off']:.2f}, "
                  f"peak at {d['peak_s']:.3f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
