"""Pure crane dynamics: parameters, equations of motion, actuators and integrators.

Nothing here imports gymnasium; the envs, the controllers and the checks all use these
same equations.
"""

from crane_gym.models.actuators import ACTUATORS, Actuator, make_actuator
from crane_gym.models.integrators import rk4
from crane_gym.models.parameters import PRESET_ACTUATORS, PRESETS, PlanarCraneParams, make_params

__all__ = [
    "ACTUATORS",
    "PRESETS",
    "PRESET_ACTUATORS",
    "Actuator",
    "PlanarCraneParams",
    "make_actuator",
    "make_params",
    "rk4",
]
