r"""The drives' commands and responses, written once: scalar functions the compiled steps
inline (every crane's, :mod:`crane_gym.fast`), and the same functions as numpy ufuncs
(:func:`numba.vectorize`) for the drives of :mod:`crane_gym.models.drives`.

A trolley (or girder, cart, head) drive, with the action :math:`u \in [-1, 1]`, the
coordinate's rate :math:`\dot q` and the control period :math:`\Delta t`:

* ``acceleration``: the command :math:`u\,a_{max}`, clipped so that the speed limit holds at
  the end of the period, :math:`(\pm v_{max} - \dot q) / \Delta t`, widened to include 0 (a
  crane above its speed limit may always coast); holding, the hardest brake
  :math:`\mathrm{clip}(-\dot q / \Delta t, \pm a_{max})`;
* ``velocity``: the servo's reference :math:`u\,v_{max}` (0 holding), the acceleration
  :math:`(c - \dot q) / \tau`;
* ``force`` (or ``torque``): :math:`u` times the drive's scale, the plant gives the motion.

The hoist's command is clipped to the speed window of
:func:`crane_gym.models.drives.hoist_speed_window`: no faster than it can brake to a stop at
:math:`a_{max}` before the end of its range, :math:`|\dot l| \le \sqrt{2 a_{max} d}`.
"""

from __future__ import annotations

import math

from numba import njit, vectorize

from crane_gym.fast.elementwise import elementwise

#: Drive codes of the kernels' parameter rows.
ACCELERATION, VELOCITY, FORCE = 0.0, 1.0, 2.0
CODES = {"acceleration": ACCELERATION, "velocity": VELOCITY, "force": FORCE, "torque": FORCE}


@njit(cache=True, inline="always", error_model="numpy")
def trolley_command(
    code: float, u: float, qd: float, hold: bool, dt: float, amax: float, vmax: float, scale: float
) -> float:
    """A trolley drive's held command for the action ``u`` at the rate ``qd`` (``scale``
    the force or torque drive's), or its brake while ``hold`` (a force drive has none)."""
    if code == ACCELERATION:
        if hold:
            return min(max(-qd / dt, -amax), amax)
        lo = (-vmax - qd) / dt
        hi = (vmax - qd) / dt
        return min(max(u * amax, min(lo, 0.0)), max(hi, 0.0))
    if code == VELOCITY:
        return 0.0 if hold else u * vmax
    return u * scale


@njit(cache=True, inline="always", error_model="numpy")
def hoist_window(q: float, vmax: float, amax: float, lmin: float, lmax: float) -> tuple[float, float]:
    """The hoist's lowest and highest speed at the rope length ``q`` [m/s]."""
    up = min(vmax, math.sqrt(2.0 * amax * max(lmax - q, 0.0)))
    down = min(vmax, math.sqrt(2.0 * amax * max(q - lmin, 0.0)))
    return -down, up


@njit(cache=True, inline="always", error_model="numpy")
def hoist_command(
    code: float, u: float, q: float, qd: float, dt: float, amax: float, vmax: float, lmin: float, lmax: float
) -> float:
    """The hoist's held command at the rope length ``q`` and rate ``qd``."""
    lo, up = hoist_window(q, vmax, amax, lmin, lmax)
    if code == ACCELERATION:
        return min(max(u * amax, (lo - qd) / dt), (up - qd) / dt)
    return min(max(u * vmax, lo), up)


@njit(cache=True, inline="always", error_model="numpy")
def drive_acceleration(code: float, cmd: float, qd: float, tau: float) -> float:
    """A kinematic drive's acceleration under its held command: the command, or the
    servo's ``(command - q') / tau``."""
    if code == ACCELERATION:
        return cmd
    return (cmd - qd) / tau


_F8 = "float64"


@vectorize([f"{_F8}({', '.join([_F8] * 8)})"], cache=True)
def trolley_command_np(code, u, qd, hold, dt, amax, vmax, scale):  # noqa: D103 (ufunc of trolley_command)
    return trolley_command(code, u, qd, hold != 0.0, dt, amax, vmax, scale)


@vectorize([f"{_F8}({', '.join([_F8] * 5)})"], cache=True)
def hoist_low_np(q, vmax, amax, lmin, lmax):  # noqa: D103 (ufunc of hoist_window's first)
    return hoist_window(q, vmax, amax, lmin, lmax)[0]


@vectorize([f"{_F8}({', '.join([_F8] * 5)})"], cache=True)
def hoist_high_np(q, vmax, amax, lmin, lmax):  # noqa: D103 (ufunc of hoist_window's second)
    return hoist_window(q, vmax, amax, lmin, lmax)[1]


@vectorize([f"{_F8}({', '.join([_F8] * 9)})"], cache=True)
def hoist_command_np(code, u, q, qd, dt, amax, vmax, lmin, lmax):  # noqa: D103 (ufunc of hoist_command)
    return hoist_command(code, u, q, qd, dt, amax, vmax, lmin, lmax)


@vectorize([f"{_F8}({', '.join([_F8] * 4)})"], cache=True)
def acceleration_np(code, cmd, qd, tau):  # noqa: D103 (ufunc of drive_acceleration)
    return drive_acceleration(code, cmd, qd, tau)


def _trolley_command_f(code, u, qd, hold, dt, amax, vmax, scale):  # noqa: D103 (hold as a number)
    return trolley_command.py_func(code, u, qd, hold != 0.0, dt, amax, vmax, scale)


#: The drives' functions for the models: compiled on plain numbers, their ufuncs on arrays
#: (:func:`crane_gym.fast.elementwise.elementwise`).
trolley_command_any = elementwise(_trolley_command_f, trolley_command_np)
hoist_window_any = elementwise(hoist_window, hoist_low_np, hoist_high_np)
hoist_command_any = elementwise(hoist_command, hoist_command_np)
drive_acceleration_any = elementwise(drive_acceleration, acceleration_np)
