"""Pure crane dynamics: parameters, plants, drives, MJCF models and integrators.

Nothing here imports gymnasium; the envs, the controllers and the checks all use these
same equations. One plant per crane (:class:`~crane_gym.models.plant.Plant`):

==================================================  ==============================================
plant                                               crane
==================================================  ==============================================
:class:`~crane_gym.models.crane1d.Crane1DPlant`     Crane1D: trolley, rigid rope, point payload
:class:`~crane_gym.models.crane2d.Crane2DPlant`     Crane2D: trolley and girder, spherical pendulum
:class:`~crane_gym.models.gantry.GantryPlant`       Crane2D ``paper002``: rigid-body payload, torsion
:class:`~crane_gym.models.hoisting.HoistPlant`      HoistCrane: trolley and hoist
:class:`~crane_gym.models.hoisting.Hoist2DPlant`    HoistCrane ``axes=2``: trolley, girder, hoist
:class:`~crane_gym.models.path.PathPlant`           PathPendulum: paper 003's rig
:class:`~crane_gym.models.flexible.FlexiblePlant`   Crane1DFlexible: rope, hook and sling (MuJoCo)
==================================================  ==============================================

The drives (:mod:`crane_gym.models.drives`) move the plants' driven coordinates.
"""

from crane_gym.models.drives import (
    AccelerationDrive,
    Drive,
    ForceDrive,
    HoistDrive,
    ServoDrive,
    TorqueDrive,
    trolley_drive,
)
from crane_gym.models.integrators import rk4
from crane_gym.models.parameters import PRESET_ACTUATORS, PRESETS, CraneParams, make_params
from crane_gym.models.plant import Plant

__all__ = [
    "PRESETS",
    "PRESET_ACTUATORS",
    "AccelerationDrive",
    "Drive",
    "ForceDrive",
    "HoistDrive",
    "CraneParams",
    "Plant",
    "ServoDrive",
    "TorqueDrive",
    "make_params",
    "rk4",
    "trolley_drive",
]
