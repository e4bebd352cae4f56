r"""Classical RK4 over a batch of cranes, stage by stage, for the compiled steps.

A crane's state is pairs of a coordinate and its rate, ``s = [q_0, q_0', q_1, q_1', ...]``
(rows of ``s`` (2 P, n)), and its derivative is ``[q_0', q_0'', ...]``: a stage only has to
keep the accelerations ``k[j, p, i]`` (stage ``j``, pair ``p``, crane ``i``); the rates a
stage reads are recomputed from them, which is what lets a plant's loop over cranes store
few arrays, so LLVM vectorizes it. With the stage steps :math:`h_0 = 0`,
:math:`h_1 = h_2 = h/2`, :math:`h_3 = h`, stage ``j`` reads

.. math::

    q'_j = q' + h_j\,k_{j-1}, \qquad q_j = q + h_j\,q'_{j-1},

the operations of :func:`crane_gym.models.integrators.rk4` on the full derivative, so a
crane's values are the same whether it is stepped alone or in a batch. A plant's kernel
loops over its cranes once for the first stage (the state itself), once for the second
(:func:`second_input`) and once for each later one (:func:`later_input`), so that no
branch sits in a loop body. :func:`combine` is
the step :math:`y + \tfrac{h}{6}(k_1 + 2 k_2 + 2 k_3 + k_4)` in the same order.
"""

from __future__ import annotations

from numba import njit


@njit(cache=True, inline="always", error_model="numpy")
def second_input(s, k, p: int, i: int, half: float) -> tuple[float, float]:
    """Crane ``i``'s pair ``p`` as the second stage reads it (the first reads the state)."""
    q, v = s[2 * p, i], s[2 * p + 1, i]
    return q + half * v, v + half * k[0, p, i]


@njit(cache=True, inline="always", error_model="numpy")
def later_input(s, k, j: int, p: int, i: int, half: float, step_h: float) -> tuple[float, float]:
    """Crane ``i``'s pair ``p`` as stage ``j`` (2 or 3, step ``step_h``) reads it."""
    q, v = s[2 * p, i], s[2 * p + 1, i]
    before = v + half * k[j - 2, p, i]  # stage j - 1's rate
    return q + step_h * before, v + step_h * k[j - 1, p, i]


@njit(cache=True, inline="always", error_model="numpy")
def combine(s, k, i: int, pairs: int, half: float, h: float) -> None:
    """Crane ``i``'s state after the substep, in place, from its stages' accelerations."""
    w = h / 6.0
    for p in range(pairs):
        v = s[2 * p + 1, i]
        v1 = v + half * k[0, p, i]
        v2 = v + half * k[1, p, i]
        v3 = v + h * k[2, p, i]
        s[2 * p, i] = s[2 * p, i] + w * (v + 2.0 * v1 + 2.0 * v2 + v3)
        s[2 * p + 1, i] = v + w * (k[0, p, i] + 2.0 * k[1, p, i] + 2.0 * k[2, p, i] + k[3, p, i])
