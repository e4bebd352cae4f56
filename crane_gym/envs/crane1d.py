"""``CraneGym/Crane1D-v0``: the planar overhead crane doing a rest-to-rest transfer."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from crane_gym.envs.planar_core import PlanarTransferCore, check_actions


def _spaces() -> tuple[spaces.Box, spaces.Box]:
    obs = spaces.Box(-np.inf, np.inf, shape=(5,), dtype=np.float32)
    act = spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)
    return obs, act


class Crane1DEnv(gym.Env[np.ndarray, np.ndarray]):
    """
    ## Description

    An overhead crane: a trolley on a straight rail carries a point payload on a rigid,
    massless rope of constant length. The task is a rest-to-rest transfer: carry the
    payload over a distance and bring it to rest at the target, swing-free, as fast as
    possible. The dynamics are the full nonlinear pendulum on a moving pivot (paper 000,
    eq. 1; paper 001, eqs. 32-33), integrated with fixed-step RK4.

    Sign convention: ``x`` positive to the right; ``theta`` is the rope's angle from the
    downward vertical, **positive when the payload hangs behind the trolley** (towards
    ``-x``), so accelerating to the right swings it positive. The payload is at
    ``(x - l sin(theta), -l cos(theta))``, ``z`` up from the pivot.

    ## Action Space

    ``Box(-1, 1, (1,), float32)``; values beyond [-1, 1] saturate. The physical command
    depends on ``actuator``:

    | actuator         | command                     | trolley dynamics                              |
    |------------------|-----------------------------|-----------------------------------------------|
    | `"acceleration"` | `a = u * max_accel` [m/s^2] | `x'' = a`, clipped so `|x'| <= max_speed`     |
    | `"velocity"`     | `v_c = u * max_speed` [m/s] | `x'' = (v_c - x') / servo_time_constant`      |
    | `"force"`        | `F = u * max_force` [N]     | trolley mass, friction and payload reaction   |

    The command is held over the control period ``dt``.

    ## Observation Space

    ``Box(-inf, inf, (5,), float32)``:

    | index | observation                                 | unit  |
    |-------|---------------------------------------------|-------|
    | 0     | trolley position minus target `x - x_t`     | m     |
    | 1     | trolley speed `x'`                          | m/s   |
    | 2     | rope angle `theta` (sign above)             | rad   |
    | 3     | rope angle rate `theta'`                    | rad/s |
    | 4     | rope length `l`                             | m     |

    ## Rewards

    One reward for every policy (:mod:`crane_gym.reward`):
    ``r = -dt + Phi(s') - Phi(s)`` with ``Phi = -(|x - x_t| + l A) / max_speed``, ``A`` the
    swing amplitude (the angle the payload would keep swinging to if the trolley stopped,
    exact energy form of ``sqrt(theta^2 + (theta'/omega)^2)``). The return is therefore
    ``(|d| + l A_0)/max_speed - t_end - (|e_end| + l A_end)/max_speed``: minus the
    episode's duration, plus the potential drop. ``info`` carries ``reward_time``,
    ``reward_progress``, ``position_error``, ``swing_amplitude``, ``settled``, ``time``
    and ``is_success``.

    ## Starting State

    Trolley at rest at ``x = 0``, target at ``x_t = d``; ``d`` drawn with magnitude uniform
    in ``task["distance_range"]`` (default 0.5-2.5 m) and a random direction. The rope
    hangs still unless the reset options say otherwise. ``reset(options=...)`` accepts
    ``distance`` [m], ``initial_swing`` [rad] and ``initial_swing_rate`` [rad/s].

    ## Episode End

    * Termination: the payload is settled -- ``|x - x_t| <= 0.01 m``, ``|x'| <= 0.01 m/s``
      and swing amplitude ``<= 0.5 deg`` -- at every step over a hold of 1 s.
    * Truncation: at ``task["time_limit"]`` (default 40 s).
    * A non-finite state raises :class:`crane_gym.errors.SimulationDivergedError`.

    ## Arguments

    ```python
    gym.make("CraneGym/Crane1D-v0", preset="paper000", params=None, actuator=None,
             dt=0.05, substeps=5, task=None)
    ```

    * ``preset``: ``"paper000"`` (default: 1.628 m chain, 60 kg, 0.30 m/s, acceleration
      drive; pass ``dt=0.15`` for the paper's 150 ms period) or ``"paper001"`` (0.3 m rope,
      force drive); see :data:`crane_gym.models.parameters.PRESETS`.
    * ``params``: dict of overrides of :class:`crane_gym.models.PlanarCraneParams` fields.
    * ``actuator``: ``"acceleration"``, ``"velocity"`` or ``"force"``; default the preset's.
    * ``dt``: control period [s]; ``substeps``: RK4 steps per period.
    * ``task``: dict of overrides of :class:`crane_gym.tasks.TransferTask` fields.

    The unwrapped env exposes ``params``, ``dt``, ``actuator``, ``task`` and
    ``state_dict()``, the physical state by name in SI units.

    ## Vectorized environment

    ``gym.make_vec("CraneGym/Crane1D-v0", num_envs=N, vectorization_mode="vector_entry_point")``
    gives :class:`Crane1DVectorEnv`, the same equations batched, with next-step autoreset.

    ## Version History

    * v0: initial version.
    """

    metadata = {"render_modes": [], "render_fps": 20}

    def __init__(
        self,
        preset: str = "paper000",
        params: dict[str, Any] | None = None,
        actuator: str | None = None,
        dt: float = 0.05,
        substeps: int = 5,
        task: dict[str, Any] | None = None,
        render_mode: str | None = None,
    ) -> None:
        if render_mode is not None:
            raise ValueError(f"render_mode {render_mode!r} is not supported; allowed: None")
        self._core = PlanarTransferCore(1, preset, params, actuator, dt, substeps, task)
        self.observation_space, self.action_space = _spaces()
        self.render_mode = render_mode
        self._needs_reset = True

    @property
    def params(self):
        """The crane's :class:`~crane_gym.models.PlanarCraneParams`."""
        return self._core.params

    @property
    def dt(self) -> float:
        """Control period [s]."""
        return self._core.dt

    @property
    def actuator(self):
        """The :class:`~crane_gym.models.Actuator` in use."""
        return self._core.actuator

    @property
    def task(self):
        """The :class:`~crane_gym.tasks.TransferTask` settings."""
        return self._core.task

    def state_dict(self) -> dict[str, float]:
        """Physical state by name in SI units (see :meth:`PlanarTransferCore.state_dict`)."""
        return self._core.state_dict(0)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        task = self._core.reset_one(0, self.np_random, options)
        self._needs_reset = False
        info = {"task": task, **{k: v[0].item() for k, v in self._core.signals().items()}}
        return self._core.observe()[0], info

    def step(self, action):
        if self._needs_reset:
            raise RuntimeError("call reset() before step(), and again after an episode ends")
        u = check_actions(action, self.action_space.shape)
        reward, terminated, truncated, info = self._core.step(u.reshape(1))
        done = bool(terminated[0] or truncated[0])
        self._needs_reset = done
        info = {k: (v[0].item() if isinstance(v[0], np.generic) else v[0]) for k, v in info.items()}
        return self._core.observe()[0], float(reward[0]), bool(terminated[0]), bool(truncated[0]), info


class Crane1DVectorEnv(VectorEnv):
    """``num_envs`` copies of :class:`Crane1DEnv` simulated as one batch.

    Same arguments as :class:`Crane1DEnv` plus ``num_envs``. Sub-env ``i`` reset with seed
    ``s`` draws exactly what a single env reset with seed ``s + i`` draws, so a vector env
    and ``num_envs`` single envs give identical trajectories. Autoreset is
    ``AutoresetMode.NEXT_STEP``: the step after an episode ends returns the reset
    observation, reward 0 and no termination for that sub-env. Reset options apply to every
    sub-env. Info values are arrays with ``_key`` masks, as Gymnasium's vector envs do.
    """

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int = 1, render_mode: str | None = None, **kwargs: Any) -> None:
        if not (isinstance(num_envs, (int, np.integer)) and num_envs >= 1):
            raise ValueError(f"num_envs must be an integer >= 1, got {num_envs!r}")
        if render_mode is not None:
            raise ValueError(f"render_mode {render_mode!r} is not supported; allowed: None")
        self.num_envs = int(num_envs)
        self._core = PlanarTransferCore(self.num_envs, **kwargs)
        self.single_observation_space, self.single_action_space = _spaces()
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.render_mode = render_mode
        self._rngs: list[np.random.Generator] | None = None
        self._autoreset = np.zeros(self.num_envs, dtype=bool)

    params = Crane1DEnv.params
    dt = Crane1DEnv.dt
    actuator = Crane1DEnv.actuator
    task = Crane1DEnv.task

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
        info = {"distance": np.array([t["distance"] for t in tasks]), **self._core.signals()}
        return self._core.observe(), info

    def step(self, actions):
        if self._rngs is None:
            raise RuntimeError("call reset() before step()")
        u = check_actions(actions, self.action_space.shape)
        reward, terminated, truncated, info = self._core.step(u[:, 0])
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
