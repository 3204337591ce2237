"""The planar 7-segment Geyer & Herr 2010 body on exudyn (see docs/mechanics.md)."""

from .body import Mechanics
from .config import STEP_S, InitialState, MechanicsConfig, Push
from .errors import MechanicsError
from .kinematics import BODY_NAMES, CONTACT_NAMES, JOINT_NAMES, stick_figure
from .parameters import GRAVITY, BodyParameters, ContactParameters, LigamentParameters
from .sensors import Sensors
from .terrain import Terrain, TerrainConfig

__all__ = [
    "BODY_NAMES", "CONTACT_NAMES", "GRAVITY", "JOINT_NAMES", "STEP_S", "BodyParameters", "ContactParameters",
    "InitialState", "LigamentParameters", "Mechanics", "MechanicsConfig", "MechanicsError", "Push", "Sensors",
    "Terrain", "TerrainConfig", "stick_figure",
]
