"""Compiled fast paths of the cranes' step: the same physics, task, reward, settling and
info as the numpy reference (:class:`~crane_gym.envs.transfer_core.TransferCore` with
``fast=False``), one crane at a time in registers, compiled by numba and cached on disk.

Each module holds one plant's kernels (``step`` and ``observe``) and ``params_vector``;
:mod:`crane_gym.fast.transfer` holds the task's bookkeeping they share. The reference stays
the definition: ``tests/test_fast_path.py`` steps both side by side on every crane, drive
and backend and requires identical observations, rewards, flags and info.
"""

from __future__ import annotations

import importlib
from types import ModuleType
from typing import Any

import numpy as np

from crane_gym.fast import transfer
from crane_gym.fast.transfer import BAD_ACTION, OK, OUT_FIELDS, TASK_FIELDS

#: The kernel module of each plant class (:mod:`crane_gym.models`), by module name.
KERNEL_MODULES = {
    "Crane1DPlant": "crane1d",
    "Crane2DPlant": "crane2d",
    "GantryPlant": "gantry",
    "HoistPlant": "hoist",
    "Hoist2DPlant": "hoist2d",
    "PathPlant": "path",
}


def kernel_module(core: Any) -> ModuleType | None:
    """The module of compiled kernels for a core's plant and drives, or ``None`` where
    there is none (the core then steps the numpy reference). The table is keyed by the
    plant's own class (a subclass does not inherit its parent's kernels)."""
    name = KERNEL_MODULES.get(type(core.plant).__name__)
    if name is None:
        return None
    try:
        module = importlib.import_module(f"crane_gym.fast.{name}")
    except ModuleNotFoundError as exc:
        if exc.name != f"crane_gym.fast.{name}":
            raise
        return None
    return module if module.supports(core) else None


class FastStep:
    """A core's compiled step: the kernels, their parameter and task vectors, and the
    buffers they write (``out``, one row per :data:`~crane_gym.fast.transfer.OUT_FIELDS`
    entry; ``obs``, the float32 observations)."""

    def __init__(self, core: Any, module: ModuleType) -> None:
        self.module = module
        self.kernel = module.step
        self.observe_kernel = module.observe
        self.params = module.params_vector(core)
        self.task = np.zeros(len(TASK_FIELDS))
        self.out = np.zeros((len(OUT_FIELDS), core.n))
        self.bad = np.zeros(len(core.state_names))
        self.resize_obs(core)
        task = core.task
        values = {
            "dt": core.dt,
            "position_tolerance": task.position_tolerance,
            "speed_tolerance": task.speed_tolerance,
            "swing_tolerance": task.swing_tolerance,
            "hold_steps": core.hold_steps,
            "max_steps": core.max_steps,
            "swing_limit": task.swing_limit,
            "max_distance": task.max_distance,
            "potential_floor": core.potential_floor,
            "max_speed": core.params.max_speed,
            "observe_time": 0.0,
        }
        self.task[:] = [values[k] for k in TASK_FIELDS]

    def resize_obs(self, core: Any) -> None:
        """(Re)allocate the observation buffer for the core's observation layout."""
        self.obs = np.zeros((core.n, len(core.observation_names)), dtype=np.float32)
        self.task[transfer.OBSERVE_TIME] = float(core.observes_time)

    def __call__(self, core: Any, u: np.ndarray) -> int:
        """Step every crane of ``core`` under the actions ``u`` (n, axes), in place; the
        kernel's return code."""
        return self.kernel(
            core.state,
            core.target,
            u,
            core.external_force,
            core.counts,
            core.episode,
            self.params,
            self.task,
            self.out,
            self.obs,
            self.bad,
        )

    def observe(self, core: Any) -> np.ndarray:
        """Observations of every crane, float32 (the buffer, rewritten in place)."""
        self.observe_kernel(
            core.state, core.target, core.counts, core.episode, self.params, self.task, self.obs
        )
        return self.obs


__all__ = ["BAD_ACTION", "OK", "FastStep", "kernel_module"]
