r"""The operating conditions' arithmetic of one period, compiled: what
:class:`~crane_gym.conditions.layer.ConditionsLayer` does around a crane's step.

:func:`before` runs ahead of the plant's kernel: it takes the period's normals from each
crane's block (drawn by the crane's own generator in Python, :data:`NEED_BLOCK` when a crane
has used its block up), saturates the action, delays and rate-limits it through the drive's
queue, advances the gust process and sets the external force (wind drag at the payload's
velocity, Poisson pushes). :func:`after` runs behind it: the sensor reads the true
observation (noise, rope-length error, jump, dead band with hysteresis, quantization, the
observation's bounds, delay) and publishes what the policy sees.

Every operation is the numpy layer's, in its order, on the same draws, so the random
stream is the one the layer always drew. The payload's velocity is
:mod:`crane_gym.fast.kinematics`', the models' own.

Layouts: ``settings`` holds the entries of :data:`SETTINGS`; ``pushes`` (n, BLOCK, 3) holds,
per period, the normal's probability of the push draw and the push's direction (planar:
``+-1`` and 0; else its cosine and sine), computed with the block.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from crane_gym.fast.kinematics import pendulum_velocity, spherical_velocity

#: The scalar settings :func:`before` reads, in order.
SETTINGS = (
    "has_drive",  # 1: the drive's delay and rate limit apply
    "tick",  # periods the queue has taken (its slot: tick modulo its depth)
    "delay",  # the drive's delay in periods
    "rate_step",  # the drive's rate limit times the period [1/period]; inf without one
    "wind",  # 1: wind drag
    "gust_on",  # 1: gusts (their normal is column 0)
    "gust_decay",
    "gust_scale",  # the gust's standard deviation times sqrt(1 - decay^2)
    "wind_speed",
    "wind_cos",
    "wind_sin",  # 0 on a planar crane
    "planar",
    "drag",  # 0.5 rho C_d A
    "push",  # 1: pushes (their two normals follow the gust's)
    "push_chance",  # the probability of a push in one period
    "push_force",  # the push's impulse over the period [N]
    "velocity",  # which payload velocity: one of VELOCITY_KINDS
    "forces",  # 1: set the external force (wind or pushes)
)
(
    HAS_DRIVE,
    TICK,
    DELAY,
    RATE_STEP,
    WIND,
    GUST_ON,
    GUST_DECAY,
    GUST_SCALE,
    WIND_SPEED,
    WIND_COS,
    WIND_SIN,
    PLANAR,
    DRAG,
    PUSH,
    PUSH_CHANCE,
    PUSH_FORCE,
    VELOCITY,
    FORCES,
) = range(len(SETTINGS))

#: The payload velocities :func:`before` computes, by the plant's state layout: given (the
#: caller filled ``velocity``), a pendulum on a trolley (``x, x', theta, theta'``) with the
#: rope length per crane, the same with the hoist's rope length and rate in the state, the
#: spherical pendulum on trolley and girder (``x, x', y, y', alpha, alpha', beta, beta'``)
#: with the rope length per crane, and the same hoisting.
VELOCITY_KINDS = ("given", "pendulum", "hoist", "spherical", "hoist2d")

#: Return codes of :func:`before`: done, an action not finite, a crane's block used up.
DONE = 0
BAD_ACTION = 1
NEED_BLOCK = 2


@njit(cache=True, error_model="numpy")
def before(
    u: np.ndarray,
    active: np.ndarray,
    used: np.ndarray,
    block: np.ndarray,
    pushes: np.ndarray,
    z: np.ndarray,
    settings: np.ndarray,
    actions: np.ndarray,
    applied: np.ndarray,
    out_u: np.ndarray,
    gust: np.ndarray,
    state: np.ndarray,
    lengths: np.ndarray,
    velocity: np.ndarray,
    force: np.ndarray,
) -> int:
    """One period's conditions ahead of the plant's step (module docstring): ``out_u`` the
    actions the drives get, ``force`` the external force, ``z`` the period's normals (the
    sensor's after the force's). Returns :data:`DONE`, :data:`BAD_ACTION` (nothing changed)
    or :data:`NEED_BLOCK` (nothing changed; refill the used-up blocks and call again)."""
    n, m = u.shape
    count = z.shape[1]
    for i in range(n):
        for j in range(m):
            if not math.isfinite(u[i, j]):
                return BAD_ACTION
    for i in range(n):
        if count and active[i] and used[i] >= block.shape[1]:
            return NEED_BLOCK
    has_drive = settings[HAS_DRIVE] != 0.0
    depth = actions.shape[0]
    tick = int(settings[TICK]) + 1
    delay, rate_step = settings[DELAY], settings[RATE_STEP]
    slot, delayed_slot = tick % depth, (tick - int(delay)) % depth  # Python's modulo: >= 0
    limited = math.isfinite(rate_step)
    wind, gust_on, planar = settings[WIND] != 0.0, settings[GUST_ON] != 0.0, settings[PLANAR] != 0.0
    push = settings[PUSH] != 0.0
    kind = int(settings[VELOCITY])
    forces = settings[FORCES] != 0.0
    for i in range(n):
        on = active[i]
        row = -1
        if count and on:
            row = used[i]
            used[i] = row + 1
        for k in range(count):
            z[i, k] = block[i, row, k] if row >= 0 else 0.0
        # The drive: saturation, the queue's delay, the rate limit.
        for j in range(m):
            v = min(max(u[i, j], -1.0), 1.0)
            if has_drive:
                if on:
                    actions[slot, i, j] = v
                delayed = actions[delayed_slot, i, j] if delay > 0 else v
                if limited:
                    new = applied[i, j] + min(max(delayed - applied[i, j], -rate_step), rate_step)
                else:
                    new = delayed
                if on:
                    applied[i, j] = new
                out_u[i, j] = applied[i, j]
            else:
                out_u[i, j] = v
        # The external force: wind drag at the payload's velocity, pushes.
        fx = fy = fz = 0.0
        if wind:
            if gust_on and on:
                gust[i] = settings[GUST_DECAY] * gust[i] + settings[GUST_SCALE] * z[i, 0]
            speed = settings[WIND_SPEED] + gust[i]
            s = state[i]
            if kind == 1:
                vx, vz = pendulum_velocity(s[1], s[2], s[3], lengths[i], 0.0)
                vy = 0.0
            elif kind == 2:
                vx, vz = pendulum_velocity(s[1], s[2], s[3], s[4], s[5])
                vy = 0.0
            elif kind == 3:
                vx, vy, vz = spherical_velocity(s[1], s[3], s[4], s[5], s[6], s[7], lengths[i], 0.0)
            elif kind == 4:
                vx, vy, vz = spherical_velocity(s[1], s[3], s[4], s[5], s[6], s[7], s[8], s[9])
            else:
                vx, vy, vz = velocity[i, 0], velocity[i, 1], velocity[i, 2]
            rx = speed * settings[WIND_COS] - vx
            ry = 0.0 if planar else speed * settings[WIND_SIN] - vy
            rz = 0.0 - vz
            scale = settings[DRAG] * math.sqrt(rx * rx + ry * ry + rz * rz)
            fx, fy, fz = 0.0 + scale * rx, 0.0 + scale * ry, 0.0 + scale * rz
        if push:
            hit = on and row >= 0 and pushes[i, row, 0] < settings[PUSH_CHANCE]
            size = settings[PUSH_FORCE] if hit else 0.0
            if planar:
                fx += size * pushes[i, row, 1] if hit else 0.0
            else:
                fx += size * pushes[i, row, 1] if row >= 0 else 0.0
                fy += size * pushes[i, row, 2] if row >= 0 else 0.0
        if forces:
            if on:
                force[i, 0], force[i, 1], force[i, 2] = fx, fy, fz
            else:
                force[i, 0] = force[i, 1] = force[i, 2] = 0.0
    if has_drive:
        settings[TICK] = tick
    return DONE


@njit(cache=True, error_model="numpy")
def after(
    true_obs: np.ndarray,
    active: np.ndarray,
    z: np.ndarray,
    first_noise: int,
    noise_cols: np.ndarray,
    noise_sigma: np.ndarray,
    length_cols: np.ndarray,
    bias: np.ndarray,
    angle_cols: np.ndarray,
    half_jump: float,
    half_band: float,
    held: np.ndarray,
    quantum: float,
    high: np.ndarray,
    readings: np.ndarray,
    select: np.ndarray,
    measured: np.ndarray,
    reading: np.ndarray,
) -> None:
    """The sensor reads the active cranes' true observations ``true_obs`` (n, full layout)
    after the step, with the period's noise ``z[:, first_noise:]`` (module docstring);
    ``reading`` is a work row of the full layout."""
    n, width = true_obs.shape
    depth = readings.shape[0]
    for i in range(n):
        if not active[i]:
            continue
        for c in range(width):
            reading[c] = np.float64(true_obs[i, c])
        for k in range(noise_cols.size):
            reading[noise_cols[k]] += noise_sigma[k] * z[i, first_noise + k]
        for c in length_cols:
            reading[c] += bias[i]
        for k in range(angle_cols.size):
            c = angle_cols[k]
            if half_jump > 0.0:
                reading[c] = reading[c] + half_jump * np.sign(reading[c])
            if half_band > 0.0:
                held[i, k] = min(max(held[i, k], reading[c] - half_band), reading[c] + half_band)
                reading[c] = held[i, k]
            if quantum > 0.0:
                reading[c] = np.rint(reading[c] / quantum) * quantum
        for c in range(width):
            reading[c] = min(max(reading[c], -high[c]), high[c])
        for d in range(depth - 1, 0, -1):
            for c in range(width):
                readings[d, i, c] = readings[d - 1, i, c]
        for c in range(width):
            readings[0, i, c] = reading[c]
        for k in range(select.size):
            measured[i, k] = np.float32(readings[depth - 1, i, select[k]])
