"""Each crane's transfer core from its ``gym.make`` arguments: the plant, its drives, the task
and the integrator, composed (:class:`~crane_gym.envs.transfer_core.TransferCore`).

These factories are the public way to build the batched core behind an env id
(:func:`make_core`), for the Gymnasium envs and the SB3 adapter alike. A new crane is a
plant module in :mod:`crane_gym.models`, a factory here and its line in
:data:`crane_gym.registration.ENVS`.
"""

from __future__ import annotations

import importlib
from typing import Any

import gymnasium as gym
import numpy as np

from crane_gym.envs.transfer_core import TransferCore, make_task
from crane_gym.models import gantry
from crane_gym.models.crane1d import Crane1DPlant
from crane_gym.models.crane2d import Crane2DPlant
from crane_gym.models.hoisting import Hoist2DPlant, HoistPlant
from crane_gym.models.parameters import PRESET_ACTUATORS, PRESETS, make_params
from crane_gym.models.path import PathPlant
from crane_gym.models.path import make_params as make_path_params
from crane_gym.path_task import PathTask
from crane_gym.tasks import HoistPlaneTransferTask, HoistTransferTask, PlaneTransferTask, TransferTask


def crane1d(
    n: int,
    preset: str = "paper000",
    params: dict[str, Any] | None = None,
    actuator: str | None = None,
    dt: float = 0.05,
    substeps: int | None = None,
    task: dict[str, Any] | None = None,
    backend: str = "analytic",
) -> TransferCore:
    """``n`` cranes of ``CraneGym/Crane1D-v0`` (:class:`~crane_gym.models.crane1d.Crane1DPlant`).

    ``preset`` names a parameter set (:data:`crane_gym.models.parameters.PRESETS`),
    ``params`` overrides its fields, ``actuator`` defaults to the preset's
    (:data:`~crane_gym.models.parameters.PRESET_ACTUATORS`); ``substeps`` defaults to enough
    RK4 steps for ``h omega <= 0.025`` (5 on the paper-000 rig at 50 ms, 12 on paper 001's
    0.3 m rope); ``task`` overrides :class:`~crane_gym.tasks.TransferTask`'s fields.
    """
    plant = Crane1DPlant(make_params(preset, params))
    drives = plant.make_drives(PRESET_ACTUATORS[preset] if actuator is None else actuator)
    return TransferCore(n, plant, drives, make_task(TransferTask, task), dt, substeps, backend)


#: Presets of the 2D crane: the point-mass presets and paper 002's gantry.
CRANE2D_PRESETS = (*PRESETS, *gantry.GANTRY_PRESETS)


def crane2d(
    n: int,
    preset: str = "paper000",
    params: dict[str, Any] | None = None,
    actuator: str | None = None,
    dt: float = 0.05,
    substeps: int | None = None,
    task: dict[str, Any] | None = None,
    backend: str = "analytic",
) -> TransferCore:
    """``n`` cranes of ``CraneGym/Crane2D-v0``: the point-mass 2D crane
    (:class:`~crane_gym.models.crane2d.Crane2DPlant`; presets ``"paper000"``,
    ``"paper001"``) or paper 002's gantry (:class:`~crane_gym.models.gantry.GantryPlant`,
    ``preset="paper002"``). Arguments as :func:`crane1d`; the limits apply per axis."""
    if preset in gantry.GANTRY_PRESETS:
        plant: Crane2DPlant = gantry.GantryPlant(gantry.make_gantry_params(preset, params))
    elif preset in PRESETS:
        plant = Crane2DPlant(make_params(preset, params))
    else:
        raise ValueError(f"unknown preset {preset!r}; allowed: {', '.join(CRANE2D_PRESETS)}")
    drives = plant.make_drives(actuator)
    return TransferCore(n, plant, drives, make_task(PlaneTransferTask, task), dt, substeps, backend)


def hoist_crane(
    n: int,
    axes: int = 1,
    preset: str = "paper000",
    params: dict[str, Any] | None = None,
    actuator: str | None = None,
    dt: float = 0.05,
    substeps: int | None = None,
    task: dict[str, Any] | None = None,
    backend: str = "analytic",
) -> TransferCore:
    """``n`` cranes of ``CraneGym/HoistCrane-v0``: trolley and hoist (``axes=1``,
    :class:`~crane_gym.models.hoisting.HoistPlant`) or trolley, girder and hoist (``axes=2``,
    :class:`~crane_gym.models.hoisting.Hoist2DPlant`). ``actuator``:
    ``"acceleration"`` (default) or ``"velocity"``, for trolley and hoist alike; the task
    is :class:`~crane_gym.tasks.HoistTransferTask` (or its two-axis version), whose rope
    lengths must lie in the hoist's range."""
    if axes == 1:
        plant_cls, task_cls = HoistPlant, HoistTransferTask
    elif axes == 2:
        plant_cls, task_cls = Hoist2DPlant, HoistPlaneTransferTask
    else:
        raise ValueError(f"axes must be 1 (trolley and hoist) or 2 (trolley, girder and hoist), got {axes!r}")
    plant = plant_cls(make_params(preset, params))
    drives = plant.make_drives(actuator)
    spec = make_task(task_cls, task)
    lo, hi = plant.params.min_rope_length, plant.params.max_rope_length
    for name in ("initial_length_range", "target_length_range"):
        a, b = getattr(spec, name)
        if not (lo <= a and b <= hi):
            raise ValueError(
                f"task {name} {getattr(spec, name)} must lie within the rope range "
                f"[min_rope_length={lo}, max_rope_length={hi}] m"
            )
    return TransferCore(n, plant, drives, spec, dt, substeps, backend)


def path_pendulum(
    n: int,
    params: dict[str, Any] | None = None,
    dt: float = 0.02,
    substeps: int | None = None,
    task: dict[str, Any] | None = None,
    backend: str = "analytic",
) -> TransferCore:
    """``n`` rigs of ``CraneGym/PathPendulum-v0`` (:class:`~crane_gym.models.path.PathPlant`):
    ``params`` overrides :class:`~crane_gym.models.path.PathPendulumParams`' fields, ``task``
    :class:`~crane_gym.path_task.PathTask`'s. From the move time on, the drive ignores the
    action and brakes the head (at up to ``max_accel``) to a stop and holds it."""
    plant = PathPlant(make_path_params(params))
    return TransferCore(n, plant, plant.make_drives(None), make_task(PathTask, task), dt, substeps, backend)


def crane1d_flexible(
    n: int,
    preset: str = "paper000",
    params: dict[str, Any] | None = None,
    actuator: str | None = None,
    dt: float = 0.05,
    substeps: int | None = None,
    task: dict[str, Any] | None = None,
    rope: dict[str, Any] | None = None,
    backend: str = "mujoco",
) -> TransferCore:
    """``n`` cranes of ``CraneGym/Crane1DFlexible-v0``
    (:class:`~crane_gym.models.flexible.FlexiblePlant`), simulated by MuJoCo only:
    :func:`crane1d`'s arguments plus ``rope`` (:class:`~crane_gym.models.flexible.FlexibleRope`
    fields). ``substeps`` defaults to enough MuJoCo steps for the fastest swing mode."""
    from crane_gym.models.flexible import FlexiblePlant, make_rope

    if backend != "mujoco":
        raise ValueError(
            f"the flexible rope is simulated by MuJoCo only: backend must be 'mujoco', got {backend!r}"
        )
    plant = FlexiblePlant(make_params(preset, params), make_rope(rope))
    drives = plant.make_drives(PRESET_ACTUATORS[preset] if actuator is None else actuator)
    return TransferCore(n, plant, drives, make_task(TransferTask, task), dt, substeps, backend)


def make_core(env_id: str, num: int = 1, **kwargs: Any) -> TransferCore:
    """The batched core of ``num`` cranes of a registered crane env id, built from the same
    arguments as ``gym.make(env_id, **kwargs)`` (the registered defaults included) less the
    rendering ones.

    Parameters
    ----------
    env_id : str
        A registered id (:data:`crane_gym.ENV_IDS`).
    num : int
        How many cranes the core steps at once.
    **kwargs
        The env's arguments (its page's *Arguments*), e.g. ``conditions``, ``task``,
        ``dt``, plus ``observe_time`` and ``fast``.

    Returns
    -------
    TransferCore
        The core: ``reset_rows``, ``step`` and ``observation`` over arrays of ``num`` rows,
        what the env and the vector env step.

    Raises
    ------
    ValueError
        For an id that is not a crane-gym env, or bad arguments.
    """
    from crane_gym.registration import ENVS

    if env_id not in ENVS:
        raise ValueError(f"{env_id!r} is not a crane-gym env; known: {', '.join(ENVS)}")
    module, name = ENVS[env_id].factory.split(":")
    factory = getattr(importlib.import_module(module), name)
    spec_kwargs = dict(gym.spec(env_id).kwargs) if env_id in gym.registry else {}
    return build_core(factory, num, {**spec_kwargs, **kwargs})


def build_core(factory: Any, num: int, kwargs: dict[str, Any]) -> TransferCore:
    """``factory(num, **kwargs)``, with the env-level options taken out of ``kwargs`` and
    applied to the core: ``observe_time`` (append the time left to the observation) and
    ``fast`` (``False``: step the numpy reference instead of the compiled kernels,
    :mod:`crane_gym.fast`) and ``conditions`` (the operating conditions,
    :mod:`crane_gym.conditions`: a dict, or the name of a documented set)."""
    kwargs = dict(kwargs)
    conditions = kwargs.pop("conditions", None)
    options = {name: kwargs.pop(name, default) for name, default in (("observe_time", False), ("fast", True))}
    for name, value in options.items():
        if not isinstance(value, (bool, np.bool_)):
            raise ValueError(f"{name} must be True or False, got {value!r}")
    core = factory(num, **kwargs)
    if not options["fast"]:
        core.fast = None
    if options["observe_time"]:
        core.observe_time()
    if conditions is not None:
        core.set_conditions(conditions)
    return core
