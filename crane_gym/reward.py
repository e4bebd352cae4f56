r"""The one reward of every crane task, for every policy.

Each control period costs its duration, and progress is paid through a potential
(Ng, Harada & Russell, 1999), so the optimal policy is that of pure minimum time and
the return is a closed-form function of how the episode ended:

.. math::

    r_k = -\Delta t + \Phi(s_{k+1}) - \Phi(s_k), \qquad
    \Phi(s) = -\frac{|e| + l\,A}{v_{\max}},

with :math:`e` the position error to the target, :math:`A` the swing amplitude
(:func:`crane_gym.models.crane1d.swing_amplitude`), :math:`l` the rope length and
:math:`v_{\max}` the trolley speed limit. :math:`\Phi` is the time, at full speed, to cover
the remaining error plus the payload's swing excursion. Summed over an episode that ends at
time :math:`t_{end}`,

.. math::

    G = \frac{|e_0| + l A_0}{v_{\max}} - t_{end} - \frac{|e_{end}| + l A_{end}}{v_{\max}} .

For a settled episode :math:`t_{end}` is the transport time plus the hold, and the last
term is at most the settled tolerances' worth; for a truncated one it prices the distance
and swing still left.

**A swing past the safety limit** (the task's ``swing_limit``) or a trolley farther from the
target than the rail's length (``max_distance``) ends the episode (terminated) and costs
what makes ending that way the worst outcome there is: the last step pays the rest of the
time limit :math:`T` and the potential falls to the floor :math:`\Phi_{min}`, below that of
every state an episode can reach (the rail's length as the position error, the longest
rope, a swing amplitude of :math:`\pi`):

.. math::

    r_{end} = -\Delta t + \Phi_{min} - \Phi(s_{end-1}) - (T - t_{end}), \qquad
    G_{crash} = \Phi_{min} - \Phi(s_0) - T .

Every episode that carries on instead ends settled or truncated at :math:`T` with
:math:`\Phi \ge \Phi_{min}`, so its return is at least :math:`G_{crash}`: ending early is
never better than carrying on, and the optimal policy (minimum time, which never reaches
the limit) is unchanged.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


def potential(
    position_error: ArrayLike, swing_amplitude: ArrayLike, rope_length: ArrayLike, max_speed: float
) -> NDArray[np.float64]:
    r"""The potential :math:`\Phi(s) = -(|e| + l A) / v_{max}` [s], elementwise.

    Parameters
    ----------
    position_error : array_like
        The payload's distance from the target, :math:`e` [m].
    swing_amplitude : array_like
        The swing's amplitude, :math:`A` [rad].
    rope_length : array_like
        The rope length :math:`l` [m].
    max_speed : float
        The trolley's speed limit :math:`v_{max}` [m/s].

    Returns
    -------
    ndarray
        The potential [s]: minus the time the remaining error and swing would cost at
        full speed.
    """
    return -(np.abs(position_error) + np.asarray(rope_length) * np.asarray(swing_amplitude)) / max_speed


def expected_return(initial_potential: float, final_potential: float, end_time: float) -> float:
    r"""The closed-form return :math:`\Phi(s_{end}) - \Phi(s_0) - t_{end}`.

    Parameters
    ----------
    initial_potential, final_potential : float
        The potential at the start and at the end of the episode [s].
    end_time : float
        The episode's duration [s].

    Returns
    -------
    float
        The episode's undiscounted return.
    """
    return final_potential - initial_potential - end_time


def potential_floor(error_bound: float, length_bound: float, max_speed: float) -> float:
    r"""The floor :math:`\Phi_{min}` [s], below the potential of every state an episode can
    reach.

    Parameters
    ----------
    error_bound : float
        The largest position error [m].
    length_bound : float
        The longest rope [m].
    max_speed : float
        The trolley's speed limit [m/s].

    Returns
    -------
    float
        The potential of ``error_bound`` on ``length_bound`` at a swing amplitude of pi.
    """
    return float(potential(error_bound, np.pi, length_bound, max_speed))


def crash_return(initial_potential: float, floor: float, time_limit: float) -> float:
    """The closed-form return of an episode ended by the swing limit, :math:`G_{crash}`.

    Parameters
    ----------
    initial_potential : float
        The potential at the start [s].
    floor : float
        The potential floor (:func:`potential_floor`) [s].
    time_limit : float
        The episode's time limit [s].

    Returns
    -------
    float
        The return: the floor reached at the time limit, below that of every episode that
        carries on.
    """
    return floor - initial_potential - time_limit
