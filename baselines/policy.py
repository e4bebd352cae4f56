"""The policy interface every classical controller shares: Stable-Baselines3's ``predict``."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from crane_gym.envs.transfer_core import crane_kind
from crane_gym.models.crane1d import X_DOT, Crane1DPlant
from crane_gym.models.drives import Drive


class Policy:
    """A controller of one crane with SB3's ``predict``; subclasses implement :meth:`act`.

    :func:`crane_gym.evaluate` (like SB3's own evaluation) calls ``predict`` with
    ``episode_start`` true on an episode's first observation, which is when planning
    controllers read the task from the observation and plan the move.
    """

    def predict(
        self,
        observation: NDArray,
        state: Any = None,
        episode_start: NDArray | None = None,
        deterministic: bool = True,
    ) -> tuple[NDArray, Any]:
        """Action for one env's ``observation``, as an SB3 model gives it.

        Parameters
        ----------
        observation : ndarray
            The env's observation.
        state : object, optional
            Passed through unchanged (the controllers keep their own state).
        episode_start : ndarray of bool, optional
            True on an episode's first observation: the controller reads the task and
            plans.
        deterministic : bool
            Ignored: the controllers are deterministic.

        Returns
        -------
        action : ndarray of float32
            The normalized action in ``[-1, 1]``.
        state : object
            ``state``, unchanged.
        """
        obs = np.asarray(observation, dtype=float).reshape(-1)
        starting = episode_start is not None and bool(np.asarray(episode_start).ravel()[0])
        return np.asarray(self.act(obs, starting), dtype=np.float32), state

    def act(self, obs: NDArray, starting: bool) -> NDArray:
        """The controller's law: what subclasses implement.

        Parameters
        ----------
        obs : ndarray
            The flat observation.
        starting : bool
            True on an episode's first step.

        Returns
        -------
        ndarray
            The normalized action.
        """
        raise NotImplementedError


class Wrapped:
    """A policy around a controller (``controller``) whose attributes -- its plan, gains,
    design -- stay readable through it."""

    controller: Any

    def __getattr__(self, name: str) -> Any:
        try:
            controller = self.__dict__["controller"]
        except KeyError:  # not built yet (e.g. while unpickling)
            raise AttributeError(name) from None
        return getattr(controller, name)


def axis_layout(env: Any, who: str, cranes: str) -> tuple[str, bool, int]:
    """Drive name, whether the crane hoists, and the number of trolley axes of a Crane2D or
    HoistCrane env, for the multi-axis controllers; ``ValueError`` naming ``who`` and the
    ``cranes`` it needs for any other env or drive."""
    base = env.unwrapped
    kind = crane_kind(env)
    if kind not in ("2d", "hoist"):
        raise ValueError(f"{who} needs a {cranes} env, got {base!r}")
    drive = base.actuator
    if drive not in ("acceleration", "velocity", "force"):
        raise ValueError(f"{who} supports the acceleration, velocity and force drives, got {drive!r}")
    hoisting = kind == "hoist"
    return drive, hoisting, base.action_space.shape[0] - hoisting


def crane1d_action_for(
    drive: Drive, plant: Crane1DPlant, state: NDArray, accel: Any, speed_next: Any, dt: float
) -> NDArray:
    """Normalized action (not clipped) that realizes a planned trolley motion over one period
    on a 1D crane: ``accel`` the planned mean acceleration, ``speed_next`` the speed at the
    period's end. A kinematic drive's own inverse
    (:meth:`~crane_gym.models.drives.Drive.action_for`); for the force drive the force that
    gives ``accel`` in the present ``state`` (the plant's inverse dynamics,
    :meth:`~crane_gym.models.crane1d.Crane1DPlant.force_for`)."""
    if drive.kind == "force":
        return plant.force_for(state, accel) / drive.scale
    return drive.action_for(state[..., X_DOT], accel, speed_next, dt)


class ComputedForce:
    """A force drive's inverse, as a drive engineer closes it: the force that gives the
    driven coordinates the wanted accelerations, from the design model's inverse dynamics
    (:meth:`~crane_gym.models.forced.PointPayloadForces.force_for`) in the state the
    observation shows -- each state entry the observation carries under the state's own name
    (speeds, swing angles and rates, the rope length and its rate), zero for the rest (the
    positions, which the inverse does not need).

    Parameters
    ----------
    env : gymnasium.Env
        A point-payload crane env on the ``"force"`` actuator.
    design : parameters
        The design model's parameters (nominal, or measured).
    """

    def __init__(self, env: Any, design: Any) -> None:
        base = env.unwrapped
        self.plant = type(base.plant)(design)
        self.drives = self.plant.make_drives("force")
        layout = tuple(base.observation_names)
        names = base.plant.state_names
        pairs = [(k, layout.index(n)) for k, n in enumerate(names) if n in layout]
        self.size = len(names)
        self._entries, self._obs = (np.array(i, dtype=np.intp) for i in zip(*pairs))

    def state(self, obs: NDArray) -> NDArray:
        """The state (1, states) of the flat observation ``obs``."""
        state = np.zeros((1, self.size))
        state[0, self._entries] = obs[self._obs]
        return state

    def __call__(self, obs: NDArray, accel: NDArray) -> NDArray:
        """Normalized actions (not clipped) of the force-driven axes that give every driven
        coordinate the accelerations ``accel`` (axes,) [m/s^2] in the observed state."""
        force = self.plant.force_for(self.state(obs), np.asarray(accel, dtype=float)[None, :], self.drives)[0]
        return force / self.drives[0].scale


def observation_index(env: Any, *names: str) -> list[int]:
    """Indices of the named entries of the env's observation
    (``env.unwrapped.observation_names``), so controllers read observations by name.

    Raises
    ------
    ValueError
        For a name the env does not observe.
    """
    layout = tuple(env.unwrapped.observation_names)
    missing = [n for n in names if n not in layout]
    if missing:
        raise ValueError(f"the env does not observe {missing}; it observes {list(layout)}")
    return [layout.index(n) for n in names]


def trolley_index(env: Any) -> NDArray[np.intp]:
    """Indices, shape ``(axes, 4)``, of each trolley axis's position error, speed, swing
    angle and swing rate in the env's observation (the plant's ``trolley_observations``).

    Raises
    ------
    ValueError
        For an env whose crane has no trolley, or that does not observe those entries.
    """
    axes = env.unwrapped.plant.trolley_observations
    if not axes:
        raise ValueError(f"{env.unwrapped!r} has no trolley axis to control")
    return np.array([observation_index(env, *names) for names in axes], dtype=np.intp)


def hoist_index(env: Any, hoisting: bool) -> tuple[int, int, int] | tuple[int]:
    """Indices of the observed rope length and, on a crane that ``hoisting``, its rate and
    the length error to the target."""
    names = ("rope_length", "rope_length_dot", "length_error") if hoisting else ("rope_length",)
    return tuple(observation_index(env, *names))
