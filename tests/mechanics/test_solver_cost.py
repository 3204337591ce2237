"""Machine-independent cost of a step: Newton iterations and Jacobians per step (deterministic counts),
so that a change of the solver settings or of the Jacobian-reuse policy that makes stepping slower fails here
rather than only in a noisy timing benchmark (docs/mechanics.md, timing)."""

import numpy as np
from mechanics_helpers import hold, standing_angles, standing_initial

from reflexwalk.mechanics import Mechanics, MechanicsConfig


def test_standing_reuses_one_jacobian_for_many_steps() -> None:
    mech = Mechanics(MechanicsConfig(initial=standing_initial()))
    hold(mech, np.array(standing_angles()), 2000)
    iterations, jacobians = mech.solver_counts()
    # measured 2.04 iterations (2 is the least: Newton starts from zero Lagrange multipliers) and 0.017
    # Jacobians per step (mostly while the body settles); refreshing only after steps with more than 3
    # iterations lets the Jacobian age until every step takes 3
    assert iterations / 2000 < 2.1
    assert jacobians / 2000 < 0.03


def test_plain_solver_path_needs_a_jacobian_per_step() -> None:
    # the counts are real: without the reuse, every step computes at least one Jacobian
    mech = Mechanics(MechanicsConfig(initial=standing_initial(), reuse_jacobian=False))
    hold(mech, np.array(standing_angles()), 200)
    assert mech.solver_counts()[1] >= 200
