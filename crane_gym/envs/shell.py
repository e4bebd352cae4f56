"""Thin Gymnasium faces of a :class:`~crane_gym.envs.transfer_core.TransferCore`: one for
the single env, one for the native vector env. Each crane's env sets ``core_factory`` (a
function of :mod:`crane_gym.envs.factories`) and writes the docstring.

The public face controllers and trainers use, on the unwrapped env: ``plant`` (the crane's
equations, :mod:`crane_gym.models`), ``drives`` (one :class:`~crane_gym.models.drives.Drive`
per driven coordinate), ``observation_names`` (the observation's layout, to index it by
name), ``params`` (the true parameters, drawn per episode under ``conditions``) and
``nominal_params`` (what a designer knows), ``conditions``, ``dt``,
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
from numpy.typing import NDArray

from crane_gym.checks import as_integer
from crane_gym.envs.factories import build_core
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
    return build_core(factory, n, {**kwargs, "backend": backend})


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
        return self._core.observed_names

    @property
    def params(self):
        """The crane's true physical parameters: with ``conditions`` that randomize them, the
        present episode's draw (a vector env: a tuple, one per sub-env)."""
        return self._core.true_params

    @property
    def nominal_params(self):
        """The parameters a designer knows (what controllers are designed on)."""
        return self._core.params

    @property
    def conditions(self):
        """The operating conditions (:class:`crane_gym.conditions.Conditions`), or ``None``."""
        layer = self._core.conditions
        return None if layer is None else layer.spec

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

    ``conditions`` sets the operating conditions (:mod:`crane_gym.conditions`), a dict or
    the name of a documented set (``"robust"``): parameters drawn per episode (``params``
    is then the draw, ``nominal_params`` what a designer knows, ``info["task"]`` carries
    it), wind and pushes on the payload, a sensor with noise, dead band, quantization and
    delay on what the observation shows, a drive with a delay and a rate limit, and the
    observed quantities by name (the observation space follows). The state, the reward and
    the settling test use the truth. Default: none, the nominal, noise-free crane.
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
        for name, value in (("width", width), ("height", height)):
            if not (as_integer(value) is not None and 1 <= value <= 8192):
                raise ValueError(
                    f"{name} (of rendered frames, pixels) must be an integer in [1, 8192], got {value!r}"
                )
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
        core = self._core
        if core.fast is not None and type(action) is np.ndarray and action.dtype.kind == "f":
            # The compiled step checks finiteness and saturates; only the shape is left.
            if action.shape != self.action_space.shape:
                check_actions(action, self.action_space.shape)
            u = action.astype(np.float64).reshape(1, -1)
        else:
            u = check_actions(action, self.action_space.shape)[None, :]
        obs, reward, terminated, truncated, info = core.step_one(u)
        self._needs_reset = terminated or truncated
        if self.render_mode == "human":
            self.render()
        return obs, reward, terminated, truncated, info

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
    trajectories; a later ``reset()`` without a seed continues each sub-env's seeded
    generator, as :class:`~gymnasium.vector.SyncVectorEnv` does. ``autoreset_mode`` is
    Gymnasium's ``AutoresetMode.NEXT_STEP`` (default: the step after an episode ends
    returns the reset observation, reward 0, no termination, and the reset info for that
    sub-env) or ``AutoresetMode.SAME_STEP`` (the ending step returns the reset observation
    and the reset info, with the last observation and step info under ``final_obs`` and
    ``final_info``). Reset options apply to every sub-env. Info values are arrays with
    ``_key`` masks; a reset info holds the drawn task's entries (e.g. ``distance``) as
    arrays beside the signals.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}
    core_factory: ClassVar[Callable[..., TransferCore]]

    def __init__(
        self,
        num_envs: int = 1,
        render_mode: str | None = None,
        backend: str = "analytic",
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        **kwargs: Any,
    ) -> None:
        if not (isinstance(num_envs, (int, np.integer)) and not isinstance(num_envs, bool) and num_envs >= 1):
            raise ValueError(f"num_envs must be an integer >= 1, got {num_envs!r}")
        _check_render_mode(render_mode)
        modes = (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP)
        try:
            mode = AutoresetMode(autoreset_mode)
        except ValueError:
            mode = None
        if mode not in modes:
            raise ValueError(
                f"autoreset_mode must be one of {[m.value for m in modes]}, got {autoreset_mode!r}"
            )
        self.autoreset_mode = mode
        self.metadata = {**self.metadata, "autoreset_mode": mode}
        self.num_envs = int(num_envs)
        self._core = _make_core(type(self).core_factory, backend, self.num_envs, kwargs)
        self.single_observation_space, self.single_action_space = _spaces(self._core)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.render_mode = render_mode
        self._rngs: list[np.random.Generator | None] = [None] * self.num_envs
        self._started = False
        self._autoreset = np.zeros(self.num_envs, dtype=bool)

    def state_dict(self, index: int = 0) -> dict[str, float]:
        """Physical state of sub-env ``index``."""
        return self._core.state_dict(index)

    def _reset_rows(self, rows: NDArray, options: dict[str, Any] | None) -> dict[str, Any]:
        """Reset the sub-envs ``rows`` (each from its own generator); their reset info."""
        core = self._core
        tasks = core.reset_rows(rows, [self._rngs[i] for i in rows], options)
        info: dict[str, Any] = {"task": tasks} if tasks else {}
        info.update(core.signals_of(core.state[rows], core.target[rows], core.steps[rows], rows=rows))
        return info

    def reset(self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None):
        if seed is None or isinstance(seed, (int, np.integer)):
            seeds = [None if seed is None else int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed list must have num_envs={self.num_envs} entries, got {len(seeds)}")
        for i, s in enumerate(seeds):
            # An unseeded reset continues the sub-env's generator (fresh entropy only the first time).
            if s is not None or self._rngs[i] is None:
                self._rngs[i] = seeding.np_random(s)[0]
        if seeds[0] is not None or not self._started:
            self._np_random, self._np_random_seed = seeding.np_random(seeds[0])
        self._started = True
        rows = np.arange(self.num_envs)
        info = _merge({}, np.zeros(self.num_envs, dtype=bool), self._reset_rows(rows, options), rows >= 0)
        self._autoreset[:] = False
        return self._core.observe(), info

    def step(self, actions):
        if not self._started:
            raise RuntimeError("call reset() before step()")
        u = check_actions(actions, self.action_space.shape)
        core = self._core
        if self.autoreset_mode == AutoresetMode.NEXT_STEP:
            rows = np.flatnonzero(self._autoreset)
            reset_info = self._reset_rows(rows, None) if rows.size else {}
            # The reset sub-envs sit out this step: their fresh start is what they return.
            held = (core.state[rows].copy(), core.settled_steps[rows].copy(), core.phi[rows].copy())
            if core.conditions is not None:
                core.conditions.idle = rows
            try:
                reward, terminated, truncated, info = core.step(u)
            finally:
                if core.conditions is not None:
                    core.conditions.idle = rows[:0]
            if rows.size:
                core.state[rows], core.settled_steps[rows], core.phi[rows] = held
                core.steps[rows] = 0
                reward[rows] = 0.0
                terminated[rows] = False
                truncated[rows] = False
            obs = core.observe()
            self._autoreset = terminated | truncated
            stepped = ~self._autoreset_mask(rows)
            return obs, reward, terminated, truncated, _merge(info, stepped, reset_info, ~stepped)
        reward, terminated, truncated, info = core.step(u)
        done = terminated | truncated
        rows = np.flatnonzero(done)
        if not rows.size:
            return core.observe(), reward, terminated, truncated, _merge(info, ~done, {}, done)
        final_obs = core.observe()  # before the reset below
        final_info = _merge(info, done, {}, ~done)  # the ending step's info, where it ended
        reset_info = self._reset_rows(rows, None)
        out = _merge(info, ~done, reset_info, done)
        final = np.empty(self.num_envs, dtype=object)
        for i in rows:
            final[i] = final_obs[i]
        out.update({"final_obs": final, "_final_obs": done.copy(), "final_info": final_info})
        out["_final_info"] = done.copy()
        return core.observe(), reward, terminated, truncated, out

    def _autoreset_mask(self, rows: NDArray) -> NDArray[np.bool_]:
        mask = np.zeros(self.num_envs, dtype=bool)
        mask[rows] = True
        return mask


def _merge(
    step_info: dict[str, Any], stepped: NDArray, reset_info: dict[str, Any], reset: NDArray
) -> dict[str, Any]:
    """One vector info from the step's (valid where ``stepped``) and a reset's (valid where
    ``reset``, given for those rows only; a nested dict such as ``task`` stays nested), with
    Gymnasium's ``_key`` masks, as :class:`~gymnasium.vector.SyncVectorEnv` builds them."""
    out: dict[str, Any] = {}
    for k, v in step_info.items():
        out[k] = v
        out[f"_{k}"] = stepped.copy()
    rows = np.flatnonzero(reset)
    for k, v in reset_info.items():
        if isinstance(v, dict):
            out[k] = _merge({}, np.zeros_like(reset), v, reset)
            out[f"_{k}"] = reset.copy()
            continue
        v = np.asarray(v)
        if k in out and out[k].shape[1:] == v.shape[1:] and out[k].dtype == v.dtype:
            full = out[k].copy()
            mask = stepped | reset
        else:
            full = np.zeros((len(reset), *v.shape[1:]), dtype=v.dtype)
            mask = reset.copy()
        full[rows] = v
        out[k] = full
        out[f"_{k}"] = mask
    return out
