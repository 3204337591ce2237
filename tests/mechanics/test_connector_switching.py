"""Contact and ligament connectors are switched off far from the ground / far inside the joint limits,
for speed only: the trajectory must be bitwise the same as with every connector always on."""

import numpy as np
import pytest

from reflexwalk.mechanics import InitialState, Mechanics, MechanicsConfig, MechanicsError, Push
from reflexwalk.mechanics import contact as contact_module
from reflexwalk.mechanics import ligaments as ligaments_module

# GH2010 start, a joint PD holding its angles, a push: the swing foot is in the air and lands, the
# stance knee works near its 175 deg limit, the body collapses within 1 s (contact events on many steps)
KP = np.array([3000.0, 3000.0, 3000.0] * 2)
KD = np.array([150.0, 150.0, 8.0] * 2)
STEPS = 600


def run() -> tuple[np.ndarray, list[list[bool]], list[list[bool]]]:
    ini = InitialState()
    target = np.array(ini.joint_angles)
    mech = Mechanics(MechanicsConfig(initial=ini, pushes=[Push(80.0, 0.1, 0.1)]))
    states, contact_on, ligament_on = [], [], []
    for _ in range(STEPS):
        s = mech.sensors()
        mech.step(KP * (target - s.joint_angle) - KD * s.joint_velocity)
        q, qt = mech.coordinates()
        states.append(np.concatenate((q, qt, mech.contact_forces().ravel())))
        contact_on.append(list(mech.contact.active))
        ligament_on.append(list(mech.ligaments.active))
    return np.array(states), contact_on, ligament_on


def test_switching_connectors_off_changes_no_bit(monkeypatch: pytest.MonkeyPatch) -> None:
    switched, contact_on, ligament_on = run()
    # the feature does work in this run: a swing-foot point and some ligaments spend steps switched off
    assert sum(row.count(False) for row in contact_on) > 100
    assert sum(row.count(False) for row in ligament_on) > 100
    assert any(row.count(True) > 0 for row in ligament_on)
    # margins so large that every connector stays on
    monkeypatch.setattr(contact_module, "ACTIVATION_CLEARANCE_M", 1e3)
    monkeypatch.setattr(ligaments_module, "ACTIVATION_MARGIN_RAD", 1e3)
    always_on, contact_on, ligament_on = run()
    assert all(all(row) for row in contact_on) and all(all(row) for row in ligament_on)
    assert switched.tobytes() == always_on.tobytes()


def test_a_margin_that_is_too_small_is_reported(monkeypatch: pytest.MonkeyPatch) -> None:
    # no margin at all: a contact point switched off above the ground lands within the next step
    monkeypatch.setattr(contact_module, "ACTIVATION_CLEARANCE_M", 0.0)
    monkeypatch.setattr(contact_module, "ACTIVATION_LOOKAHEAD_S", 0.0)
    with pytest.raises(MechanicsError, match="activation margin too small"):
        run()
