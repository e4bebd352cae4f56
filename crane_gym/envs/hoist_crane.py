"""``CraneGym/HoistCrane-v0``: the 1D crane with a hoist, the rope length changing during
the transfer."""

from __future__ import annotations

from crane_gym.envs import factories
from crane_gym.envs.shell import TransferEnv, TransferVectorEnv
from crane_gym.registration import limited


class HoistCraneEnv(TransferEnv):
    """
    ## Description

    An overhead crane whose trolley runs on a rail while a hoist reels the rope in or out:
    the rope length ``l`` changes during the transfer, and with it the swing's natural
    frequency ``sqrt(g / l)``. The swing obeys the nonlinear pendulum on a moving, hoisting
    pivot, with the Coriolis coupling ``2 l' theta'`` that hoisting brings (reeling in pumps
    the swing up, paying out damps it; :mod:`crane_gym.models.hoisting`, paper 000 eq. 1).
    The task: carry the payload to a target position and height -- lift, traverse, lower --
    and bring it to rest there, swing-free, as fast as possible.

    Sign conventions as ``CraneGym/Crane1D-v0``: ``theta`` positive when the payload hangs
    behind the trolley (towards ``-x``); the payload is at ``(x - l sin(theta),
    -l cos(theta))``, ``z`` up from the pivot, so a longer rope is a lower payload.

    ## Action Space

    ``Box(-1, 1, (2,), float32)``: trolley and hoist commands, values beyond [-1, 1]
    saturate, held over the control period.

    ``"acceleration"``: ``x'' = u[0] * max_accel`` with ``|x'| <= max_speed`` and
    ``l'' = u[1] * hoist_max_accel`` with ``|l'| <= hoist_max_speed`` (each clipped so that
    the speed limit holds at the period's end). ``"velocity"``: first-order servos to
    ``u[0] * max_speed`` and ``u[1] * hoist_max_speed`` (time constant
    ``servo_time_constant``). ``"force"``: a drive force ``F = u[0] * max_force`` [N] on the
    trolley, whose motion then follows from the trolley's mass, its friction and the
    payload's reaction (:mod:`crane_gym.models.forced`), so the payload's mass changes it;
    the hoist stays a stiff winch, ``l'' = u[1] * hoist_max_accel`` as above (and the
    girder, with ``axes=2``, is force-driven too, moving ``girder_mass`` more).

    Positive hoist commands pay rope out (lower the payload). Near the ends of the rope
    range ``[min_rope_length, max_rope_length]`` the hoist speed is further limited to what
    it can brake from at ``hoist_max_accel``, so the range holds (to within one period's
    travel).

    ## Observation Space

    ``Box(-high, high, (7,), float32)``, ``high`` the model's own limits:

    | index | observation                          | unit  |
    |-------|--------------------------------------|-------|
    | 0     | trolley position minus target `x - x_t` | m  |
    | 1     | trolley speed `x'`                   | m/s   |
    | 2     | rope angle `theta`                   | rad   |
    | 3     | rope angle rate `theta'`             | rad/s |
    | 4     | rope length `l`                      | m     |
    | 5     | hoist speed `l'`                     | m/s   |
    | 6     | rope length minus target `l - l_t`   | m     |

    ## Rewards

    The one reward of :mod:`crane_gym.reward`, ``r = -dt + Phi(s') - Phi(s)`` with
    ``Phi = -(|e| + l A) / max_speed``, ``|e| = hypot(x - x_t, l - l_t)`` and ``A`` the swing
    amplitude at the present rope length.

    ## Starting State

    Trolley at rest at ``x = 0`` with the rope at rest at length ``l_0``; target ``x_t = d``
    and ``l_t``. ``d`` is drawn as for Crane1D, ``l_0`` uniform in
    ``task["initial_length_range"]`` (default 1.5-2.5 m), ``l_t`` in
    ``task["target_length_range"]`` (1.0-2.5 m). ``reset(options=...)`` accepts
    ``distance``, ``initial_length``, ``target_length`` [m], ``initial_swing`` [rad] and
    ``initial_swing_rate`` [rad/s].

    ## Episode End

    Termination when settled -- ``hypot(x - x_t, l - l_t) <= 0.01 m``,
    ``hypot(x', l') <= 0.01 m/s``, swing amplitude ``<= 0.5 deg`` -- held for 1 s;
    truncation at ``task["time_limit"]`` (40 s). A swing amplitude reaching
    ``task["swing_limit"]`` (60 deg) or a trolley farther than ``task["max_distance"]`` from
    the target terminates the episode at the terminal cost of :mod:`crane_gym.reward`
    (``info["termination"]`` says which). A failed integration -- a non-finite state, or a
    step past the model's range: a swing amplitude of 90 deg or a rope length beyond its
    range by more than one period's hoist travel -- raises
    :class:`crane_gym.errors.SimulationDivergedError`.

    ## Arguments

    ```python
    gym.make("CraneGym/HoistCrane-v0", axes=1, preset="paper000", params=None,
             actuator="acceleration", dt=0.05, substeps=None, task=None)
    ```

    ``axes=2`` gives the two-axis variant: trolley (x) and girder (y) move together as in
    ``CraneGym/Crane2D-v0`` (swing angles ``alpha``, ``beta``) while the hoist changes the
    rope length. Its action is ``(x, y, hoist)`` commands, its observation the 11 entries
    ``[x - x_t, y - y_t, x', y', alpha, alpha', beta, beta', l, l', l - l_t]``, its reset
    options ``target`` ``(dx, dy)``, ``initial_swing`` and ``initial_swing_rate`` as pairs,
    ``initial_length`` and ``target_length``; ``|beta| >= 80 deg`` is outside the model.

    As for ``CraneGym/Crane1D-v0``; the hoist's limits are the parameters
    ``hoist_max_speed`` (0.2 m/s), ``hoist_max_accel`` (0.5 m/s^2), ``min_rope_length``
    (0.5 m) and ``max_rope_length`` (3.0 m). The default ``substeps`` resolve the swing at
    the shortest rope. ``state_dict()`` adds ``rope_length``, ``rope_length_dot``,
    ``target_rope_length`` and ``target_z``.

    ``backend`` (``"analytic"``, the default, or ``"mujoco"``: the same crane simulated by
    MuJoCo), ``render_mode`` (``"rgb_array"``; ``"human"`` where a display exists),
    ``width`` and ``height``: as every crane env (:class:`~crane_gym.envs.shell.TransferEnv`).

    ``conditions``: unknown loads, wind, pushes, an imperfect sensor and drive, the observed
    quantities, or ``"robust"``: as every crane env
    (:class:`~crane_gym.envs.shell.TransferEnv`, :mod:`crane_gym.conditions`).

    ``CraneGym/HoistCraneRobust-v0`` is this env with ``actuator="force"`` and
    ``conditions="robust"`` (:mod:`crane_gym.conditions.robust`).

    ## Vectorized environment

    ``gym.make_vec("CraneGym/HoistCrane-v0", num_envs=N, vectorization_mode="vector_entry_point")``.

    ## Version History

    * v0: initial version (one axis or two; acceleration and velocity drives; the force
      drive on the trolley and girder beside a stiff winch).
    """

    core_factory = factories.hoist_crane


class HoistCraneVectorEnv(TransferVectorEnv):
    """``num_envs`` copies of :class:`HoistCraneEnv` simulated as one batch."""

    core_factory = factories.hoist_crane


#: ``gym.make``'s entry point of the ids of :class:`HoistCraneEnv`.
make_env = limited(HoistCraneEnv)
