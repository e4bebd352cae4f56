"""``CraneGym/PathPendulum-v0``: paper 003's rig, a pendulum carried along a semicircle
while its string length follows the head's travel."""

from __future__ import annotations

from crane_gym.envs import factories
from crane_gym.envs.shell import TransferEnv, TransferVectorEnv
from crane_gym.registration import limited


class PathPendulumEnv(TransferEnv):
    """
    ## Description

    Paper 003's rig (Pang & Park, "Input design to reduce residual vibration for a
    nonlinear time-varying system"): a suspension head moves along a prescribed planar
    path -- by default a semicircle of radius 7.5 cm from ``(0, 0)`` to ``(15 cm, 0)`` --
    and the string runs over the head, so its free length follows the head's travel,
    ``l = l0 + (r_x + r_y)`` (or ``l0 - (r_x + r_y)``), with ``r_x = R (1 - cos(zeta))``,
    ``r_y = R sin(zeta)`` the head's position at path angle ``zeta``. The payload is a point
    mass, a spherical pendulum on the moving, length-changing string, fully nonlinear
    (:mod:`crane_gym.models.path`, whose swing equations are
    :func:`crane_gym.models.crane2d.swing_accelerations` with the string-rate terms).

    The task: reach the path's end in the move time ``t_f`` (2 s by default) and be at rest
    there, with as little residual vibration as possible. The drive obeys the action only
    until ``t_f``; then it brakes the head to a stop and holds it, and the swing left keeps
    its amplitude (the string length is fixed once the head stops).

    Swing angles as for ``CraneGym/Crane2D-v0``: ``alpha`` in the x-z plane, positive when
    the payload hangs towards ``-x`` of the head; ``beta`` out of it, positive towards
    ``-y``. The payload is at ``head + l (-sin(alpha) cos(beta), -sin(beta),
    -cos(alpha) cos(beta))``, ``z`` up. Paper 003's coordinates are the payload's horizontal
    offsets ``l_x = -l sin(alpha) cos(beta)``, ``l_y = -l sin(beta)``.

    ## Action Space

    ``Box(-1, 1, (1,), float32)``: the path acceleration, ``zeta'' = a / R`` with the
    tangential head acceleration ``a = u * max_accel`` (5 m/s^2), clipped so that the head
    speed ``|R zeta'|`` stays within ``max_speed`` (0.5 m/s) at the end of each period.
    Values beyond [-1, 1] saturate. Ignored from ``t_f`` on.

    ## Observation Space

    ``Box(-high, high, (9,), float32)``, ``high`` the model's own limits:

    | index | observation                                        | unit       |
    |-------|----------------------------------------------------|------------|
    | 0     | path arc position minus the path's end, ``R (zeta - zeta_f)`` | m |
    | 1     | head speed along the path, ``R zeta'``             | m/s        |
    | 2, 3  | swing angle ``alpha`` and its rate                 | rad, rad/s |
    | 4, 5  | swing angle ``beta`` and its rate                  | rad, rad/s |
    | 6, 7  | string length ``l`` and its rate                   | m, m/s     |
    | 8     | time left until ``t_f`` (0 afterwards)             | s          |

    ## Rewards

    The one reward of :mod:`crane_gym.reward`, with ``|e|`` the path arc length still to
    go, ``A`` the swing amplitude over both axes and ``l`` the present string length.

    ## Starting State

    The head at rest at the path's start, the payload hanging still (``reset(options=...)``
    accepts ``initial_swing`` ``(alpha, beta)`` [rad] and ``initial_swing_rate``
    [rad/s]); the move time drawn uniformly from ``task["move_time_range"]`` (default
    exactly 2 s; option ``move_time`` [s]).

    ## Episode End

    Termination when settled (arc error <= 2 mm, head speed <= 5 mm/s, swing amplitude
    <= 0.5 deg, held 1 s); truncation at ``task["time_limit"]`` (10 s). A swing amplitude reaching
    ``task["swing_limit"]`` (60 deg) or a head farther than ``task["max_distance"]`` from
    the target terminates the episode at the terminal cost of :mod:`crane_gym.reward`
    (``info["termination"]`` says which). A failed integration -- a non-finite state, or a
    step past the model's range: a swing amplitude of 90 deg or
    ``|beta| >= 80 deg`` -- raises
    :class:`crane_gym.errors.SimulationDivergedError`.

    ## Arguments

    ```python
    gym.make("CraneGym/PathPendulum-v0", params=None, dt=0.02, substeps=None, task=None)
    ```

    * ``params``: overrides of :class:`crane_gym.models.path.PathPendulumParams`
      (``radius`` 0.075 m, ``path_angle`` pi, ``base_length`` l0 = 0.5 m (assumed; the paper
      does not print it), ``length_sign`` +1 or -1, ``max_speed``, ``max_accel``, ...).
    * ``dt``: control period [s]; ``substeps``: RK4 steps per period (default from the
      fastest swing frequency on the path).
    * ``task``: overrides of :class:`crane_gym.path_task.PathTask`.

    ``backend`` (``"analytic"``, the default, or ``"mujoco"``: the same crane simulated by
    MuJoCo), ``render_mode`` (``"rgb_array"``; ``"human"`` where a display exists),
    ``width`` and ``height``: as every crane env (:class:`~crane_gym.envs.shell.TransferEnv`).

    ``conditions``: unknown loads, wind, pushes, an imperfect sensor and drive, the observed
    quantities, or ``"robust"``: as every crane env
    (:class:`~crane_gym.envs.shell.TransferEnv`, :mod:`crane_gym.conditions`).

    ## Vectorized environment

    ``gym.make_vec("CraneGym/PathPendulum-v0", num_envs=N, vectorization_mode="vector_entry_point")``.

    ## Version History

    * v0: initial version.
    """

    core_factory = factories.path_pendulum


class PathPendulumVectorEnv(TransferVectorEnv):
    """``num_envs`` copies of :class:`PathPendulumEnv` simulated as one batch."""

    core_factory = factories.path_pendulum


#: ``gym.make``'s entry point of the ids of :class:`PathPendulumEnv`.
make_env = limited(PathPendulumEnv)
