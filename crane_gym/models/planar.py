"""Equations of motion of the planar overhead crane (trolley, rigid massless rope, point payload).

Coordinates and sign convention (the papers' own):

* ``x`` trolley position along the rail [m], positive to the right;
* ``theta`` rope angle from the downward vertical [rad], **positive when the payload
  hangs behind the trolley** (towards ``-x``): the payload is at
  ``(x - l sin(theta), -l cos(theta))`` with ``z`` up and the pivot at ``z = 0``. A
  trolley accelerating in ``+x`` therefore swings the payload to ``theta > 0``, as in
  paper 000, eq. 1 and paper 001, eqs. 33-34.

The state vector is ``[x, x_dot, theta, theta_dot]`` with a leading batch axis: every
function takes arrays of shape ``(..., 4)``. The rope length ``l`` and its rates are
inputs, not states, so the hoisting crane reuses these equations with a prescribed
``l(t)``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from crane_gym.models.parameters import PlanarCraneParams

X, X_DOT, THETA, THETA_DOT = range(4)
STATE_NAMES = ("trolley_x", "trolley_x_dot", "theta", "theta_dot")


def swing_acceleration(
    theta: ArrayLike,
    theta_dot: ArrayLike,
    trolley_accel: ArrayLike,
    rope_length: ArrayLike,
    rope_length_dot: ArrayLike,
    gravity: float,
    damping_rate: ArrayLike = 0.0,
) -> NDArray[np.float64]:
    r"""Angular acceleration of the rope for a given trolley acceleration.

    The pendulum's Lagrange equation with a moving, hoisting pivot, the nonlinear form of
    paper 000, eq. 1:

    .. math:: l \ddot\theta + 2 \dot l \dot\theta + g \sin\theta = \ddot x \cos\theta
              - l \beta \dot\theta ,

    with the pivot damping rate :math:`\beta = c / (m l^2)`.

    Parameters
    ----------
    theta, theta_dot : array_like
        Rope angle [rad] and rate [rad/s].
    trolley_accel : array_like
        Trolley acceleration :math:`\ddot x` [m/s^2].
    rope_length, rope_length_dot : array_like
        :math:`l` [m] and :math:`\dot l` [m/s].
    gravity : float
        :math:`g` [m/s^2].
    damping_rate : array_like
        :math:`\beta` [1/s].

    Returns
    -------
    ndarray
        :math:`\ddot\theta` [rad/s^2], broadcast shape of the inputs.
    """
    return (
        trolley_accel * np.cos(theta) - gravity * np.sin(theta) - 2.0 * rope_length_dot * theta_dot
    ) / rope_length - damping_rate * theta_dot


def trolley_acceleration_under_force(
    state: ArrayLike,
    force: ArrayLike,
    params: PlanarCraneParams,
    rope_length: ArrayLike | None = None,
    rope_length_ddot: ArrayLike = 0.0,
) -> NDArray[np.float64]:
    r"""Trolley acceleration of the force-driven crane (paper 001, eqs. 32-33, re-derived).

    Lagrange's equation for the trolley,

    .. math:: (M + m)\ddot x + D \dot x - m \frac{d^2}{dt^2}(l \sin\theta) = F ,

    with :math:`\ddot\theta` eliminated through :func:`swing_acceleration`, gives

    .. math:: \ddot x = \frac{F - D\dot x + m \sin\theta (\ddot l - l\dot\theta^2
              - g\cos\theta) - m l \beta \dot\theta \cos\theta}{M + m \sin^2\theta} .

    (With :math:`\dot l = \ddot l = \beta = 0` this is paper 001's eq. 32 solved for
    :math:`\ddot r`; the paper's OCR drops the ``D``.) The :math:`\dot l` terms cancel.
    """
    state = np.asarray(state, dtype=float)
    l = params.rope_length if rope_length is None else np.asarray(rope_length)
    theta, theta_dot = state[..., THETA], state[..., THETA_DOT]
    s, c = np.sin(theta), np.cos(theta)
    m, M = params.payload_mass, params.trolley_mass
    num = (
        np.asarray(force)
        - params.trolley_friction * state[..., X_DOT]
        + m * s * (rope_length_ddot - l * theta_dot**2 - params.gravity * c)
        - m * l * params.damping_rate * theta_dot * c
    )
    return num / (M + m * s**2)


def force_for_trolley_acceleration(
    state: ArrayLike,
    trolley_accel: ArrayLike,
    params: PlanarCraneParams,
) -> NDArray[np.float64]:
    """Drive force that gives ``trolley_accel`` in ``state``: the inverse of
    :func:`trolley_acceleration_under_force` at constant rope length."""
    state = np.asarray(state, dtype=float)
    l = params.rope_length
    theta, theta_dot = state[..., THETA], state[..., THETA_DOT]
    s, c = np.sin(theta), np.cos(theta)
    m, M = params.payload_mass, params.trolley_mass
    return (
        (M + m * s**2) * np.asarray(trolley_accel)
        + params.trolley_friction * state[..., X_DOT]
        - m * s * (-l * theta_dot**2 - params.gravity * c)
        + m * l * params.damping_rate * theta_dot * c
    )


def state_derivative(
    state: ArrayLike, trolley_accel: ArrayLike, params: PlanarCraneParams
) -> NDArray[np.float64]:
    """Time derivative of ``[x, x_dot, theta, theta_dot]`` for a given trolley acceleration
    at constant rope length."""
    state = np.asarray(state, dtype=float)
    theta_ddot = swing_acceleration(
        state[..., THETA],
        state[..., THETA_DOT],
        trolley_accel,
        params.rope_length,
        0.0,
        params.gravity,
        params.damping_rate,
    )
    out = np.empty(state.shape)
    out[..., X] = state[..., X_DOT]
    out[..., X_DOT] = trolley_accel
    out[..., THETA] = state[..., THETA_DOT]
    out[..., THETA_DOT] = theta_ddot
    return out


def payload_position(state: ArrayLike, rope_length: ArrayLike) -> tuple[NDArray, NDArray]:
    """Payload ``(x, z)`` [m], ``z`` up from the pivot."""
    state = np.asarray(state, dtype=float)
    theta = state[..., THETA]
    return state[..., X] - rope_length * np.sin(theta), -rope_length * np.cos(theta)


def payload_velocity(
    state: ArrayLike, rope_length: ArrayLike, rope_length_dot: ArrayLike = 0.0
) -> tuple[NDArray, NDArray]:
    """Payload ``(x_dot, z_dot)`` [m/s]."""
    state = np.asarray(state, dtype=float)
    theta, theta_dot = state[..., THETA], state[..., THETA_DOT]
    s, c = np.sin(theta), np.cos(theta)
    x_dot = state[..., X_DOT] - rope_length_dot * s - rope_length * c * theta_dot
    z_dot = -rope_length_dot * c + rope_length * s * theta_dot
    return x_dot, z_dot


def total_energy(state: ArrayLike, params: PlanarCraneParams) -> NDArray[np.float64]:
    """Kinetic plus potential energy of trolley and payload [J] (constant rope length)."""
    state = np.asarray(state, dtype=float)
    vx, vz = payload_velocity(state, params.rope_length)
    _, z = payload_position(state, params.rope_length)
    m = params.payload_mass
    return (
        0.5 * params.trolley_mass * state[..., X_DOT] ** 2
        + 0.5 * m * (vx**2 + vz**2)
        + m * params.gravity * z
    )


def pendulum_energy(state: ArrayLike, params: PlanarCraneParams) -> NDArray[np.float64]:
    """Swing energy in the trolley's frame, ``m l^2 theta_dot^2 / 2 + m g l (1 - cos theta)``
    [J]; conserved while the trolley moves at constant speed without damping."""
    state = np.asarray(state, dtype=float)
    m, l, g = params.payload_mass, params.rope_length, params.gravity
    theta, theta_dot = state[..., THETA], state[..., THETA_DOT]
    return 0.5 * m * l**2 * theta_dot**2 + m * g * l * (1.0 - np.cos(theta))


def swing_amplitude(
    theta: ArrayLike, theta_dot: ArrayLike, rope_length: ArrayLike, gravity: float
) -> NDArray[np.float64]:
    r"""Amplitude the payload would keep swinging with if the pivot stopped now [rad].

    The exact energy equivalent of :math:`\sqrt{\theta^2 + (\dot\theta/\omega)^2}`: the
    angle :math:`A` at which the swing energy is all potential,
    :math:`\omega^2 (1 - \cos A) = \dot\theta^2/2 + \omega^2 (1 - \cos\theta)`, written
    with half-angle sines for accuracy near zero. Energies beyond the inverted position
    give :math:`\pi`.
    """
    theta = np.asarray(theta, dtype=float)
    omega2 = gravity / np.asarray(rope_length, dtype=float)
    half = np.sin(0.5 * theta) ** 2 + np.asarray(theta_dot) ** 2 / (4.0 * omega2)
    return 2.0 * np.arcsin(np.sqrt(np.minimum(half, 1.0)))
