"""Thin Gymnasium faces of a :class:`~crane_gym.envs.transfer_core.TransferCore`: one for
the single env, one for the native vector env. Each crane's env sets ``core_factory`` (a
function of :mod:`crane_gym.envs.factories`) and writes the docstring.

The public face controllers and trainers use, on the unwrapped env: ``plant`` (the crane's
equations, :mod:`crane_gym.models`), ``drives`` (one :class:`~crane_gym.models.drives.Drive`
per driven coordinate), ``observation_names`` (the observation's layout, to index it by
name), ``params`` and ``nominal_params`` (the parameters; the same today), ``dt``,
``substeps``, ``actuator`` (the drive's name), ``task``, ``backend`` and ``core`` (the batched
core itself).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from crane_gym.envs.transfer_core import TransferCore, check_actions
from crane_gym.render.gl import has_display

#: Physics backends: the analytic equations (RK4) or MuJoCo (:mod:`crane_gym.envs.mujoco_integrator`).
BACKENDS = ("analytic", "mujoco")


def _spaces(core: TransferCore) -> tuple[spaces.Box, spaces.Box]:
    high = core.observation_bounds().astype(np.float32)
    obs = spaces.Box(-high, high, dtype=np.float32)
    act = spaces.Box(-1.0, 1.0, shape=(core.action_dim,), dtype=np.float32)
    return obs, act


def _check_render_mode(render_mode: str | None, allowed: tuple[str, ...] = ()) -> None:
    if render_mode is not None and render_mode not in allowed:
        raise ValueError(
            f"render_mode {render_mode!r} is not supported; allowed: {', '.join(('None',) + allowed)}"
        )


def _make_core(
    factory: Callable[..., TransferCore], backend: str, n: int, kwargs: dict[str, Any]
) -> TransferCore:
    if backend not in BACKENDS:
        raise ValueError(f"unknown backend {backend!r}; allowed: {', '.join(BACKENDS)}")
    return factory(n, backend=backend, **kwargs)


class CoreFace:
    """The public face of a core-backed env (single or vector): read-only views of the
    core's plant, drives and settings."""

    _core: TransferCore

    @property
    def core(self) -> TransferCore:
        """The batched transfer core this env is a face of."""
        return self._core

    @property
    def plant(self):
        """The crane's equations (:class:`~crane_gym.models.plant.Plant`)."""
        return self._core.plant

    @property
    def drives(self):
        """One drive per driven coordinate (:mod:`crane_gym.models.drives`)."""
        return self._core.drives

    @property
    def observation_names(self) -> tuple[str, ...]:
        """Names of the observation's entries, in order."""
        return self._core.observation_names

    @property
    def params(self):
        """The crane's physical parameters."""
        return self._core.params

    @property
    def nominal_params(self):
        """The parameters a designer knows (what controllers are designed on)."""
        return self._core.params

    @property
    def dt(self) -> float:
        """Control period [s]."""
        return self._core.dt

    @property
    def substeps(self) -> int:
        """Integrator steps per control period."""
        return self._core.substeps

    @property
    def actuator(self) -> str:
        """The drives' actuator name (``"acceleration"``, ``"velocity"``, ``"force"``,
        ``"torque"``)."""
        return self._core.actuator

    @property
    def task(self):
        """The task settings."""
        return self._core.task

    @property
    def backend(self) -> str:
        """The physics backend: ``"analytic"`` or ``"mujoco"``."""
        return self._core.backend


class TransferEnv(CoreFace, gym.Env[np.ndarray, np.ndarray]):
    """A single crane env; subclasses set ``core_factory`` and write the docstring.

    ``backend`` picks the physics (:data:`BACKENDS`): ``"analytic"`` (default) integrates
    the crane's equations with RK4; ``"mujoco"`` simulates the same crane as an MJCF model
    built from the parameters (:mod:`crane_gym.envs.mujoco_integrator`), with the same spaces,
    reward and ``state_dict()`` -- an independent check of the physics. ``render_mode``
    ``"rgb_array"`` returns ``(height, width, 3)`` frames (default 400 x 640) drawn by
    MuJoCo, headless through EGL when there is no display; ``"human"`` opens a window and
    draws every step (:mod:`crane_gym.render.viewer`).
    """

    # "human" is listed only where a window can be opened, so checkers try what works here.
    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": ["human", "rgb_array"] if has_display() else ["rgb_array"],
        "render_fps": 20,
    }
    core_factory: ClassVar[Callable[..., TransferCore]]

    def __init__(
        self,
        render_mode: str | None = None,
        backend: str = "analytic",
        width: int = 640,
        height: int = 400,
        **kwargs: Any,
    ) -> None:
        _check_render_mode(render_mode, ("human", "rgb_array"))
        if render_mode == "human":
            from crane_gym.render.viewer import check_human_display

            check_human_display()
        self._core = _make_core(type(self).core_factory, backend, 1, kwargs)
        self.observation_space, self.action_space = _spaces(self._core)
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "render_fps": 1.0 / self._core.dt}
        self._render_size = (width, height)
        self._renderer: Any = None
        self._needs_reset = True

    def state_dict(self) -> dict[str, float]:
        """Physical state by name in SI units, ``z`` up from the pivot."""
        return self._core.state_dict(0)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        task = self._core.reset_one(0, self.np_random, options)
        self._needs_reset = False
        info = {"task": task, **{k: v[0].item() for k, v in self._core.signals().items()}}
        if self.render_mode == "human":
            self.render()
        return self._core.observe()[0], info

    def step(self, action):
        if self._needs_reset:
            raise RuntimeError("call reset() before step(), and again after an episode ends")
        u = check_actions(action, self.action_space.shape)
        reward, terminated, truncated, info = self._core.step(u[None, :])
        self._needs_reset = bool(terminated[0] or truncated[0])
        info = {k: (v[0].item() if isinstance(v[0], np.generic) else v[0]) for k, v in info.items()}
        if self.render_mode == "human":
            self.render()
        return self._core.observe()[0], float(reward[0]), bool(terminated[0]), bool(truncated[0]), info

    def render(self):
        """The present frame (``"rgb_array"``), or draw it in the window (``"human"``)."""
        if self.render_mode is None:
            gym.logger.warn("render() needs a render_mode, e.g. gym.make(..., render_mode='rgb_array')")
            return None
        if self._renderer is None:
            from crane_gym.render.viewer import make_renderer

            self._renderer = make_renderer(self.render_mode, self, *self._render_size)
        return self._renderer.render(self.state_dict())

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        super().close()


class TransferVectorEnv(CoreFace, VectorEnv):
    """``num_envs`` cranes simulated as one batch; subclasses set ``core_factory``.

    Sub-env ``i`` reset with seed ``s`` draws exactly what a single env reset with seed
    ``s + i`` draws, so a vector env and ``num_envs`` single envs give identical
    trajectories. Autoreset is ``AutoresetMode.NEXT_STEP``: the step after an episode ends
    returns the reset observation, reward 0 and no termination for that sub-env. Reset
    options apply to every sub-env. Info values are arrays with ``_key`` masks; the reset
    info holds the drawn task's entries (e.g. ``distance``) as arrays.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}
    core_factory: ClassVar[Callable[..., TransferCore]]

    def __init__(
        self, num_envs: int = 1, render_mode: str | None = None, backend: str = "analytic", **kwargs: Any
    ) -> None:
        if not (isinstance(num_envs, (int, np.integer)) and num_envs >= 1):
            raise ValueError(f"num_envs must be an integer >= 1, got {num_envs!r}")
        _check_render_mode(render_mode)
        self.num_envs = int(num_envs)
        self._core = _make_core(type(self).core_factory, backend, self.num_envs, kwargs)
        self.single_observation_space, self.single_action_space = _spaces(self._core)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.render_mode = render_mode
        self._rngs: list[np.random.Generator] | None = None
        self._autoreset = np.zeros(self.num_envs, dtype=bool)

    def state_dict(self, index: int = 0) -> dict[str, float]:
        """Physical state of sub-env ``index``."""
        return self._core.state_dict(index)

    def reset(self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None):
        if seed is None or isinstance(seed, (int, np.integer)):
            seeds = [None if seed is None else int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed list must have num_envs={self.num_envs} entries, got {len(seeds)}")
        self._rngs = [seeding.np_random(s)[0] for s in seeds]
        self._np_random, self._np_random_seed = seeding.np_random(seeds[0])
        tasks = [self._core.reset_one(i, rng, options) for i, rng in enumerate(self._rngs)]
        self._autoreset[:] = False
        info = {**{k: np.array([t[k] for t in tasks]) for k in tasks[0]}, **self._core.signals()}
        return self._core.observe(), info

    def step(self, actions):
        if self._rngs is None:
            raise RuntimeError("call reset() before step()")
        u = check_actions(actions, self.action_space.shape)
        reward, terminated, truncated, info = self._core.step(u)
        resetting = self._autoreset
        for i in np.flatnonzero(resetting):
            self._core.reset_one(int(i), self._rngs[i], None)
        reward[resetting] = 0.0
        terminated[resetting] = False
        truncated[resetting] = False
        self._autoreset = terminated | truncated
        # Sub-envs that were reset this step report no step info.
        info = {**info, **{f"_{k}": ~resetting for k in info}}
        return self._core.observe(), reward, terminated, truncated, info
