"""``CraneGym/Crane1DFlexible-v0``: the 1D crane with a flexible rope, a hook and a sling
(the plant: :mod:`crane_gym.models.flexible`)."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from crane_gym.envs import factories
from crane_gym.envs.shell import TransferEnv, TransferVectorEnv
from crane_gym.models.flexible import FlexibleRope
from crane_gym.registration import limited


class Crane1DFlexibleEnv(TransferEnv):
    """
    ## Description

    The 1D crane's rest-to-rest transfer (``CraneGym/Crane1D-v0``) on a crane whose payload
    hangs from a flexible rope, a hook and a sling -- a multiple pendulum, simulated by
    MuJoCo (:mod:`crane_gym.models.flexible`). The pivot-to-payload distance at rest is
    ``rope_length``; with a light hook and rope the first swing mode is the rigid
    pendulum's, ``2 pi sqrt(l / g)``, and a heavier hook adds a faster second mode.

    ## Action Space

    As ``CraneGym/Crane1D-v0``: ``Box(-1, 1, (1,), float32)``, ``"acceleration"``,
    ``"velocity"`` or ``"force"`` drive.

    ## Observation Space

    As ``CraneGym/Crane1D-v0``, ``Box(-high, high, (5,), float32)``:
    ``[x - x_t, x', theta, theta', l]`` with ``theta`` the angle of the chord from the pivot
    to the payload (positive when the payload hangs behind, towards ``-x``).

    ## Rewards

    The one reward of :mod:`crane_gym.reward`, the swing amplitude counting the energy of
    every swing mode (module docstring).

    ## Starting State

    As ``CraneGym/Crane1D-v0``; an initial swing turns the straight, hanging chain as one.

    ## Episode End

    As ``CraneGym/Crane1D-v0``, the swing and travel limits included. A step out of the
    model (swing amplitude of 90 deg or more, the payload at or above the pivot's height,
    or the chord shorter than half the rope: a real rope would be slack), or one MuJoCo
    reports unstable, raises :class:`crane_gym.errors.SimulationDivergedError`.

    ## Arguments

    ```python
    gym.make("CraneGym/Crane1DFlexible-v0", preset="paper000", params=None, actuator=None,
             dt=0.05, substeps=None, task=None,
             rope={"links": 4, "hook_mass_ratio": 0.1, "rope_mass_ratio": 0.02, "sling_fraction": 0.2})
    ```

    The ``Crane1D-v0`` arguments plus ``rope`` (:class:`FlexibleRope`): the rope's rods,
    hook and rope mass over payload mass, sling length over ``rope_length``. ``substeps``
    defaults to enough MuJoCo steps for the fastest swing mode. ``backend`` can only be
    ``"mujoco"``. The unwrapped env exposes ``mode_frequencies`` (the linearized swing
    modes with the trolley held [rad/s]) besides the 1D crane's attributes.

    ``conditions``: unknown loads, wind, pushes, an imperfect sensor and drive, the observed
    quantities, or ``"robust"``: as every crane env
    (:class:`~crane_gym.envs.shell.TransferEnv`, :mod:`crane_gym.conditions`).

    ## Vectorized environment

    ``gym.make_vec("CraneGym/Crane1DFlexible-v0", num_envs=N, vectorization_mode="vector_entry_point")``.

    ## Version History

    * v0: initial version.
    """

    core_factory = factories.crane1d_flexible

    def __init__(self, render_mode: str | None = None, backend: str = "mujoco", **kwargs: Any) -> None:
        super().__init__(render_mode=render_mode, backend=backend, **kwargs)

    @property
    def mode_frequencies(self) -> NDArray[np.float64]:
        """Swing mode frequencies with the trolley held, ascending [rad/s]."""
        return self.plant.mode_frequencies

    @property
    def rope(self) -> FlexibleRope:
        """The rope, hook and sling."""
        return self.plant.rope


class Crane1DFlexibleVectorEnv(TransferVectorEnv):
    """``num_envs`` copies of :class:`Crane1DFlexibleEnv` simulated as one batch."""

    core_factory = factories.crane1d_flexible

    def __init__(self, num_envs: int = 1, render_mode: str | None = None, backend: str = "mujoco", **kwargs):
        super().__init__(num_envs=num_envs, render_mode=render_mode, backend=backend, **kwargs)


#: ``gym.make``'s entry point of the ids of :class:`Crane1DFlexibleEnv`.
make_env = limited(Crane1DFlexibleEnv)
