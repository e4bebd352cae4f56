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
import os
from concurrent.futures import ThreadPoolExecutor
from types import ModuleType
from typing import Any

import numpy as np

from crane_gym.fast import transfer
from crane_gym.fast.transfer import BAD_ACTION, OK, OUT_FIELDS, TASK_FIELDS


def kernel_module(core: Any) -> ModuleType | None:
    """The module of compiled kernels for a core's plant and drives, or ``None`` where
    there is none (the core then steps the numpy reference): the plant's class declares it
    (:attr:`~crane_gym.models.plant.Plant.kernel`, read from the class itself, so a subclass
    does not inherit its parent's kernels)."""
    name = type(core.plant).__dict__.get("kernel")
    if name is None:
        return None
    try:
        module = importlib.import_module(f"crane_gym.fast.{name}")
    except ModuleNotFoundError as exc:
        if exc.name != f"crane_gym.fast.{name}":
            raise
        return None
    return module if module.supports(core) else None


def _thread_count() -> int:
    value = os.environ.get("CRANE_GYM_NUM_THREADS")
    if value is not None:
        if not value.isdigit() or int(value) < 1:
            raise ValueError(f"CRANE_GYM_NUM_THREADS must be a positive integer, got {value!r}")
        return int(value)
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


#: Threads a large batch is split over (the kernels release the GIL and every crane's row
#: is independent, so the results do not depend on it): every CPU this process may use, or
#: the environment variable ``CRANE_GYM_NUM_THREADS`` (set it to 1 where many processes
#: step envs side by side, e.g. under ``SubprocVecEnv``).
THREADS = _thread_count()
#: Cranes per thread below which a batch is stepped in the calling thread.
MIN_ROWS_PER_THREAD = 256
_pool: ThreadPoolExecutor | None = None


def _executor() -> ThreadPoolExecutor:
    global _pool
    if _pool is None:
        _pool = ThreadPoolExecutor(max_workers=THREADS, thread_name_prefix="crane-gym")
    return _pool


class FastStep:
    """A core's compiled step: the kernels, their parameter and task vectors, and the
    buffers they write (``out``, one row per :data:`~crane_gym.fast.transfer.OUT_FIELDS`
    entry; ``obs``, the float32 observations)."""

    def __init__(self, core: Any, module: ModuleType) -> None:
        self.module = module
        self.kernel = module.step
        self.observe_kernel = module.observe
        #: The parameter table the kernels read: one row shared by every crane, or one row
        #: per crane (:meth:`vary`) where each has its own parameters.
        self.params = module.params_vector(core)[None, :]
        self.task = np.zeros(len(TASK_FIELDS))
        self.out = np.zeros((len(OUT_FIELDS), core.n))
        self.bad = np.zeros(len(core.state_names))
        self.resize_obs(core)
        self.read_task(core)

    def read_task(self, core: Any) -> None:
        """Read the core's task (and the period's counts derived from it) into the kernels'
        task vector, as at construction: after ``core.task`` was replaced."""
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

    def __getstate__(self) -> dict[str, Any]:
        # Modules and compiled functions are not pickled: the module is imported again.
        state = dict(self.__dict__)
        state["module"] = self.module.__name__
        del state["kernel"], state["observe_kernel"]
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self.module = importlib.import_module(state["module"])
        self.kernel, self.observe_kernel = self.module.step, self.module.observe

    def vary(self, core: Any, rows: np.ndarray, cores: list[Any]) -> None:
        """Give the cranes ``rows`` the parameters of the one-crane ``cores`` (one each, the
        same plant with other parameters): the table grows to one row per crane."""
        if self.params.shape[0] != core.n:
            self.params = np.repeat(self.params, core.n, axis=0)
        for row, one in zip(rows.tolist(), cores):
            self.params[row] = self.module.params_vector(one)

    def resize_obs(self, core: Any) -> None:
        """(Re)allocate the observation buffer for the core's observation layout."""
        self.obs = np.zeros((core.n, len(core.observation_names)), dtype=np.float32)
        self.task[transfer.OBSERVE_TIME] = float(core.observes_time)

    def __call__(self, core: Any, u: np.ndarray) -> int:
        """Step every crane of ``core`` under the actions ``u`` (n, axes), in place; the
        kernel's return code."""
        c = core
        n = c.n
        chunks = min(THREADS, n // MIN_ROWS_PER_THREAD)
        if chunks <= 1:
            return self.kernel(
                c.state,
                c.target,
                u,
                c.external_force,
                c.counts,
                c.episode,
                self.params,
                self.task,
                self.out,
                self.obs,
                self.bad,
            )
        edges = [n * k // chunks for k in range(chunks + 1)]
        bads = [self.bad.copy() for _ in range(chunks)]
        table = self.params
        per_row = table.shape[0] > 1
        jobs = [
            _executor().submit(
                self.kernel,
                c.state[lo:hi],
                c.target[lo:hi],
                u[lo:hi],
                c.external_force[lo:hi],
                c.counts[:, lo:hi],
                c.episode[:, lo:hi],
                table[lo:hi] if per_row else table,
                self.task,
                self.out[:, lo:hi],
                self.obs[lo:hi],
                bad,
            )
            for lo, hi, bad in zip(edges[:-1], edges[1:], bads)
        ]
        codes = [job.result() for job in jobs]
        if BAD_ACTION in codes:
            return BAD_ACTION
        for lo, code, bad in zip(edges, codes, bads):
            if code != OK:  # the first crane that diverged
                self.bad[:] = bad
                return lo + code
        return OK

    def observe(self, core: Any) -> np.ndarray:
        """Observations of every crane, float32 (the buffer, rewritten in place)."""
        self.observe_kernel(
            core.state, core.target, core.counts, core.episode, self.params, self.task, self.obs
        )
        return self.obs


__all__ = ["BAD_ACTION", "OK", "FastStep", "kernel_module"]
