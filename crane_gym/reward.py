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
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


def potential(
    position_error: ArrayLike, swing_amplitude: ArrayLike, rope_length: ArrayLike, max_speed: float
) -> NDArray[np.float64]:
    """:math:`\\Phi(s) = -(|e| + l A) / v_{max}` [s]."""
    return -(np.abs(position_error) + np.asarray(rope_length) * np.asarray(swing_amplitude)) / max_speed


def expected_return(initial_potential: float, final_potential: float, end_time: float) -> float:
    """The closed-form return :math:`\\Phi(s_{end}) - \\Phi(s_0) - t_{end}`."""
    return final_potential - initial_potential - end_time
