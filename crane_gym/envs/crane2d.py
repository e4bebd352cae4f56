"""``CraneGym/Crane2D-v0``: trolley and girder moving together, the payload a spherical
pendulum."""

from __future__ import annotations

from crane_gym.envs import factories
from crane_gym.envs.shell import TransferEnv, TransferVectorEnv
from crane_gym.registration import limited


class Crane2DEnv(TransferEnv):
    """
    ## Description

    An overhead crane whose trolley (``x``, along the girder) and girder (``y``, along the
    runway) move at the same time. The payload is a point mass on a rigid rope of constant
    length, a spherical pendulum on a pivot moving in the plane, fully nonlinear
    (:mod:`crane_gym.models.crane2d`). The task is a rest-to-rest transfer to a target in
    the plane.

    Swing angles, singularity-free at the hanging position: ``alpha`` swings in the x-z
    plane, positive when the payload hangs behind the trolley towards ``-x`` (the 1D
    crane's ``theta``); ``beta`` swings out of it, positive towards ``-y``. The payload is at
    ``(x - l sin(alpha) cos(beta), y - l sin(beta), -l cos(alpha) cos(beta))``, ``z`` up.

    ``preset="paper002"`` is paper 002's gantry crane (:mod:`crane_gym.models.gantry`):
    trolley ``m1`` on a girder ``m2``, a rigid-body payload (inertias ``I_t``, ``I_a``) with
    rope torsion (stiffness ``p``, torsion angle ``phi``, ``phi' = -alpha' sin(beta)``, the
    payload's angular velocity about the rope), driven through drums by motor torques.

    ## Action Space

    ``Box(-1, 1, (2,), float32)``: the x and y drive commands, each mapped as the 1D
    crane's (``"acceleration"``: ``a = u * max_accel`` with the speed clip;
    ``"velocity"``: servo to ``u * max_speed``; ``"force"``: ``F = u * max_force`` [N] on
    the trolley along x and on the girder, which carries the trolley, along y -- the motion
    follows from ``trolley_mass``, ``girder_mass``, the friction and the payload's reaction,
    :mod:`crane_gym.models.forced`, so the payload's mass changes it). Values beyond [-1, 1]
    saturate. With
    ``preset="paper002"`` the default is ``"torque"``: motor torques
    ``T1 = u[0] * max_torque_x`` (trolley), ``T2 = u[1] * max_torque_y`` (girder), the carts
    otherwise free (no speed clip); the stiff drives are available too.

    ## Observation Space

    ``Box(-high, high, (9,), float32)``, ``high`` the model's own limits as for the 1D crane:

    | index | observation                             | unit  |
    |-------|-----------------------------------------|-------|
    | 0, 1  | trolley position minus target (x, y)     | m     |
    | 2, 3  | trolley velocity (x, y)                  | m/s   |
    | 4, 5  | swing angle ``alpha`` and its rate       | rad, rad/s |
    | 6, 7  | swing angle ``beta`` and its rate        | rad, rad/s |
    | 8     | rope length                              | m     |

    With ``"torque"`` or ``"force"`` the speed bound is what the drive's limits can reach
    within the time limit. The torsion angle is not observed; ``state_dict()`` holds it (``torsion``,
    ``torsion_dot``) and paper 002's spherical angles ``theta``, ``psi`` beside the fields
    of the point-mass crane.

    ## Rewards

    The one reward of :mod:`crane_gym.reward` with ``|e|`` the distance to the target and
    ``A`` the swing amplitude over both axes (the angle from the vertical at which the
    swing energy would be all potential; for the rigid-body payload that of the compound
    pendulum, length ``l m_t``).

    ## Starting State

    At rest at the origin; the target drawn at a distance uniform in
    ``task["distance_range"]`` (default 0.5-2.5 m) in a uniformly random direction.
    ``reset(options=...)`` accepts ``target`` ``(dx, dy)`` [m], ``initial_swing``
    ``(alpha, beta)`` [rad] and ``initial_swing_rate`` [rad/s].

    ## Episode End

    Termination when settled (distance <= 1 cm, speed <= 1 cm/s, swing amplitude
    <= 0.5 deg, held 1 s); truncation at ``task["time_limit"]`` (40 s). A swing amplitude reaching
    ``task["swing_limit"]`` (60 deg) or a trolley farther than ``task["max_distance"]`` from
    the target terminates the episode at the terminal cost of :mod:`crane_gym.reward`
    (``info["termination"]`` says which). A failed integration -- a non-finite state, or a
    step past the model's range: a swing amplitude of 90 deg or
    ``|beta| >= 80 deg`` -- raises
    :class:`crane_gym.errors.SimulationDivergedError`.

    ## Arguments

    ```python
    gym.make("CraneGym/Crane2D-v0", preset="paper000", params=None,
             actuator=None, dt=0.05, substeps=None, task=None)
    ```

    As for ``CraneGym/Crane1D-v0``; the limits apply per axis. ``preset``: ``"paper000"``,
    ``"paper001"`` (point mass; actuators ``"acceleration"`` (default), ``"velocity"``,
    ``"force"``) or
    ``"paper002"`` (actuators ``"torque"`` (default), ``"acceleration"``, ``"velocity"``;
    ``params`` overrides :class:`crane_gym.models.gantry.GantryCraneParams` fields).

    ``backend`` (``"analytic"``, the default, or ``"mujoco"``: the same crane simulated by
    MuJoCo), ``render_mode`` (``"rgb_array"``; ``"human"`` where a display exists),
    ``width`` and ``height``: as every crane env (:class:`~crane_gym.envs.shell.TransferEnv`).

    ``conditions``: unknown loads, wind, pushes, an imperfect sensor and drive, the observed
    quantities, or ``"robust"``: as every crane env
    (:class:`~crane_gym.envs.shell.TransferEnv`, :mod:`crane_gym.conditions`).

    ``CraneGym/Crane2DRobust-v0`` is this env with ``actuator="force"`` and
    ``conditions="robust"`` (:mod:`crane_gym.conditions.robust`).

    ## Vectorized environment

    ``gym.make_vec("CraneGym/Crane2D-v0", num_envs=N, vectorization_mode="vector_entry_point")``.

    ## Version History

    * v0: initial version (point-mass payload; acceleration, velocity and force drives;
      paper 002's gantry preset with the torque drive).
    """

    core_factory = factories.crane2d


class Crane2DVectorEnv(TransferVectorEnv):
    """``num_envs`` copies of :class:`Crane2DEnv` simulated as one batch."""

    core_factory = factories.crane2d


#: ``gym.make``'s entry point of the ids of :class:`Crane2DEnv`.
make_env = limited(Crane2DEnv)
