"""What a classical controller may know of the crane it drives: the nominal parameters and
what a real crane measures at the start of a transfer.

A controller is designed on ``env.unwrapped.nominal_params`` (never on the true,
randomized parameters of :mod:`crane_gym.conditions`) and reads only the observation.
On a crane whose rope length is a parameter (the 1D and 2D cranes), an operator's drive
knows the hook's height from its hoist encoder when a transfer starts:
:class:`MeasuredRopeLength` redesigns the controller on the rope length the observation
shows at each episode's first step (with the sensor's error, if it has one).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from baselines.policy import Wrapped, observation_index

#: Relative change of the measured rope length below which the design is kept (the
#: observation is float32: a nominal length reads back within 1e-7 of itself).
RELATIVE_TOLERANCE = 1e-6


class MeasuredRopeLength(Wrapped):
    """A controller redesigned on the rope length measured at each episode's start.

    Parameters
    ----------
    build : callable
        ``build(env, nominal=..., **options)``, the controller's factory.
    env : gymnasium.Env
        The env, observing ``rope_length``.
    nominal : dict, optional
        The user's design overrides; the measured length replaces only the rope length.
    **options
        The controller's options.

    Attributes
    ----------
    controller : Policy
        The controller of the present episode.
    design_length : float
        The rope length it is designed on [m].
    """

    def __init__(
        self, build: Callable[..., Any], env: Any, nominal: dict[str, Any] | None = None, **options: Any
    ) -> None:
        self.build, self.env, self.options = build, env, options
        self.nominal = dict(nominal or {})
        (self.index,) = observation_index(env, "rope_length")
        self.design_length = float(self.nominal.get("rope_length", env.unwrapped.nominal_params.rope_length))
        self.controller = build(env, nominal=self.nominal or None, **options)

    def predict(
        self,
        observation: NDArray,
        state: Any = None,
        episode_start: NDArray | None = None,
        deterministic: bool = True,
    ) -> tuple[NDArray, Any]:
        """The controller's action; at an episode's start, first a redesign on the rope
        length the observation shows, where it differs from the design's."""
        if episode_start is not None and bool(np.asarray(episode_start).ravel()[0]):
            measured = float(np.asarray(observation, dtype=float).reshape(-1)[self.index])
            if abs(measured - self.design_length) > RELATIVE_TOLERANCE * self.design_length:
                self.design_length = measured
                self.controller = self.build(
                    self.env, nominal={**self.nominal, "rope_length": measured}, **self.options
                )
        return self.controller.predict(observation, state, episode_start, deterministic)
