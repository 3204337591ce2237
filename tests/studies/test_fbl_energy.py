"""studies/fbl_energy/energy_breakdown.py: the activation and maintenance heat recomputed from a trace's stimulation
and fibre length (energy.c's formulas, constants from the FMU) plus the remainder give the recorded metabolic power,
and while a muscle lengthens (no shortening heat, no positive work) they alone give it."""

from __future__ import annotations

import dataclasses
import importlib.util
import sys
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[2]
DURATION_S = 3.0  # a short GH2010 walk: about 1 s of wall time
# muscle masses of the authors' body file ([HWN] body.yaml, which docs/model.md 5 says the /rho reproduces), kg
HWN_MASS_KG = {"SOL": 1.36, "TA": 0.29, "GAS": 0.45, "VAS": 2.91, "HAM": 1.82, "GLU": 1.40, "HF": 1.87}


def load_script() -> ModuleType:
    path = REPO / "studies" / "fbl_energy" / "energy_breakdown.py"
    spec = importlib.util.spec_from_file_location("fbl_energy_breakdown", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclasses look their module up while they are built
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def walked() -> tuple[ModuleType, object, object]:
    eb = load_script()
    from reflexwalk.params import load_params

    params_file = REPO / "params" / "gh2010.toml"
    k = eb.constants(load_params(params_file))
    trace, summary = eb.walk(params_file, DURATION_S)
    assert not summary["fell"]
    return eb, k, trace


def test_masses_are_the_authors(walked) -> None:
    eb, k, _ = walked
    for m, mass in HWN_MASS_KG.items():
        assert k.muscles[m].mass == pytest.approx(mass, abs=0.006), m


def test_activation_maintenance_and_remainder_give_the_recorded_power(walked) -> None:
    eb, k, trace = walked
    n_lengthening = 0
    for leg in eb.LEGS:
        for m in eb.MUSCLES:
            mt = eb.muscle_terms(trace, leg, k.muscles[m], k)
            recorded = trace[f"{leg}.{m}.metabolic_power"][1:]
            am = (mt.activation + mt.maintenance)[1:]
            np.testing.assert_allclose(am + mt.remainder[1:], recorded, rtol=0, atol=1e-9)
            assert np.all(mt.activation >= 0.0) and np.all(mt.maintenance >= 0.0), f"{leg}.{m}"
            # below the total (shortening heat and work are >= 0): over the walk, and in every step whose recorded
            # stimulation did not change (where it did, the step's first 0.5 ms neural step had another one,
            # which the 1 ms trace does not hold); 0.3 % for g(l) sampled at the ends of the step only
            assert np.sum(am) < np.sum(recorded), f"{leg}.{m}"
            u = trace[f"{leg}.{m}.stimulation"]
            same_u = u[1:] == u[:-1]
            assert np.sum(same_u) > 200
            assert np.all(am[same_u] <= 1.003 * recorded[same_u]), f"{leg}.{m}"
            sel = mt.lengthening[1:]
            n_lengthening += int(np.sum(sel))
            if np.any(sel):  # lengthening at an unchanged stimulation: the recorded power is A + M alone
                np.testing.assert_allclose(am[sel], recorded[sel], rtol=3e-3, err_msg=f"{leg}.{m}")
    assert n_lengthening > 500  # the check above is not vacuous


def test_the_lengthening_check_would_catch_a_wrong_mass(walked) -> None:
    """Bhargava's mass without the division by rho (0.5 to 0.7 of the modelled one) misses by 30 % or more."""
    eb, k, trace = walked
    errors = []
    for m in ("SOL", "VAS", "GAS"):
        wrong = dataclasses.replace(k.muscles[m], mass=k.muscles[m].mass_without_rho)
        mt = eb.muscle_terms(trace, "left", wrong, k)
        sel = mt.lengthening
        am = mt.activation[sel] + mt.maintenance[sel]
        errors.append(float(np.median(np.abs(trace[f"left.{m}.metabolic_power"][sel] / am - 1.0))))
    assert min(errors) > 0.3
