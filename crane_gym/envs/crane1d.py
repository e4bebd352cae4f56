"""``CraneGym/Crane1D-v0``: the 1D overhead crane doing a rest-to-rest transfer."""

from __future__ import annotations

from crane_gym.envs import factories
from crane_gym.envs.shell import TransferEnv, TransferVectorEnv
from crane_gym.registration import limited


class Crane1DEnv(TransferEnv):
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

    ``Box(-high, high, (5,), float32)``, ``high`` the model's own limits (travel within the
    time limit, the speed limit, 90 deg of swing and the rate that swing allows):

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
    * Truncation: at ``task["time_limit"]`` (default 40 s), by the env and by the
      ``TimeLimit`` that ``gym.make`` wraps it in at the same step.
    * Termination at a limit: the swing amplitude reaches ``task["swing_limit"]`` (60 deg),
      or the trolley runs farther than ``task["max_distance"]`` (10 m, the rail) from the
      target; the last reward charges the rest of the time limit and the potential's floor
      (:mod:`crane_gym.reward`), so this is the worst way an episode can end.
      ``info["termination"]`` is ``"settled"``, ``"swing_limit"`` or ``"travel_limit"``.
    * A failed integration -- a non-finite state, or a step past the model's range (a
      swing amplitude of 90 deg, where the rope would go slack) -- raises
      :class:`crane_gym.errors.SimulationDivergedError`.

    ## Arguments

    ```python
    gym.make("CraneGym/Crane1D-v0", preset="paper000", params=None, actuator=None,
             dt=0.05, substeps=None, task=None)
    ```

    * ``preset``: ``"paper000"`` (default: 1.628 m chain, 60 kg, 0.30 m/s, acceleration
      drive; pass ``dt=0.15`` for the paper's 150 ms period) or ``"paper001"`` (0.3 m rope,
      force drive); see :data:`crane_gym.models.parameters.PRESETS`.
    * ``params``: dict of overrides of :class:`crane_gym.models.CraneParams` fields.
    * ``actuator``: ``"acceleration"``, ``"velocity"`` or ``"force"``; default the preset's.
    * ``dt``: control period [s]; ``substeps``: RK4 steps per period (default: enough
      that one step spans at most 0.025 rad of swing phase, ``h sqrt(g/l) <= 0.025``).
    * ``task``: dict of overrides of :class:`crane_gym.tasks.TransferTask` fields.

    The unwrapped env exposes ``params``, ``dt``, ``substeps``, ``actuator``, ``task`` and
    ``state_dict()``, the physical state by name in SI units.

    ``backend`` (``"analytic"``, the default, or ``"mujoco"``: the same crane simulated by
    MuJoCo), ``render_mode`` (``"rgb_array"``; ``"human"`` where a display exists),
    ``width`` and ``height``: as every crane env (:class:`~crane_gym.envs.shell.TransferEnv`).

    ``conditions``: unknown loads, wind, pushes, an imperfect sensor and drive, the observed
    quantities, or ``"robust"``: as every crane env
    (:class:`~crane_gym.envs.shell.TransferEnv`, :mod:`crane_gym.conditions`).

    ``CraneGym/Crane1DRobust-v0`` is this env with ``actuator="force"`` and
    ``conditions="robust"`` (:mod:`crane_gym.conditions.robust`).

    ## Vectorized environment

    ``gym.make_vec("CraneGym/Crane1D-v0", num_envs=N, vectorization_mode="vector_entry_point")``
    gives :class:`Crane1DVectorEnv`, the same equations batched, with next-step autoreset.

    ## Version History

    * v0: initial version.
    """

    core_factory = factories.crane1d


class Crane1DVectorEnv(TransferVectorEnv):
    """``num_envs`` copies of :class:`Crane1DEnv` simulated as one batch; same arguments plus
    ``num_envs``. See :class:`~crane_gym.envs.shell.TransferVectorEnv` for seeding and
    autoreset."""

    core_factory = factories.crane1d


#: ``gym.make``'s entry point of the ids of :class:`Crane1DEnv`.
make_env = limited(Crane1DEnv)
