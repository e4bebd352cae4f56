"""The documented sets of conditions: ``conditions="robust"``, and the ids registered with
it (``CraneGym/Crane1DRobust-v0``, ``CraneGym/Crane2DRobust-v0``,
``CraneGym/HoistCraneRobust-v0``).

Every number of the robust set, and where it comes from:

======================  ==================================  =========================================
part                    value                               why
======================  ==================================  =========================================
payload mass            0.5 - 2 x nominal (30 - 120 kg on   a hook carries loads of unknown mass; a
                        paper 000's rig)                    factor 4 spans paper 000's own 16-100 kg
rope length             the crane's range, ``min_rope_      the hook is wherever the last lift left
                        length`` - ``max_rope_length``      it (0.5 - 3.0 m); the hoisting crane's
                        (1D and 2D cranes)                  task draws its lengths already
wind                    3 m/s steady, 1 m/s gusts with a    a light breeze at the load; with the
                        3 s correlation time, drag area     drag area of a compact 60 kg load
                        ``C_d A`` = 0.1 m^2                 (a 0.3 m block, C_d ~ 1.05) the steady
                                                            tilt is 0.05 deg on 60 kg, 0.1 deg on
                                                            30 kg: inside the 0.5 deg settling
                                                            tolerance, so every task stays feasible.
                                                            (In-service wind limits of industrial
                                                            cranes are about 20 m/s, EN 13001-2.)
pushes                  one per 50 s on average, 4 N s      a bump by the load's surroundings; 4 N s
                                                            swings the nominal payload by 1 deg
angle sensor            0.05 deg noise, 0.2 deg dead band   an encoder or inclinometer of 0.05 deg
                        with hysteresis, 0.05 deg steps,    repeatability and 13-bit resolution; the
                        one period (50 ms) old              dead band is paper 000's potentiometer
                                                            sensor's play near zero (the paper gives
                                                            no size; its reproduction uses 0.5 deg);
                                                            the delay is one sampling period
swing rate              0.2 deg/s noise                     a rate differentiated from that angle
position, speed         2 mm, 2 mm/s noise                  a laser distance meter (+-2 mm) and the
                                                            drive's encoder
rope length reading     2 cm error, drawn per episode       a drum encoder's calibration offset; on
                        (2 mm on the hoisting crane)        the hoisting crane the length is the
                                                            hoist's own position, read as exactly as
                                                            the trolley's (a 2 cm offset there would
                                                            put the 1 cm target out of reach)
drive                   one period delay, the action        a drive's bus and ramp: full reverse in
                        changes at most 5 /s                0.4 s
actuator                the force drive on trolley and      with a force drive the mass changes the
                        girder; the hoist a stiff winch     motion (with the acceleration drive it
                        (its acceleration drive)            does not): 400 N per axis moves the
                                                            trolley and a 120 kg load at 1.25 m/s^2,
                                                            girder, trolley and load at 0.56 m/s^2
======================  ==================================  =========================================

The ids ``CraneGym/{Crane1D,Crane2D,HoistCrane}Robust-v0`` are the cranes with
``actuator="force"`` and ``conditions="robust"``; ``conditions="robust"`` on another drive
keeps that drive.
"""

from __future__ import annotations

import math
from typing import Any

#: Steady wind, its gusts, their correlation time and the payload's drag area.
WIND = {"speed": 3.0, "gust": 1.0, "gust_time": 3.0, "direction": 0.0, "drag_area": 0.1}
#: Pushes per second and each one's impulse [N s].
PUSH = {"rate": 0.02, "impulse": 4.0}
SENSOR = {
    "angle_noise": 0.05,
    "angle_deadband": 0.2,
    "angle_quantization": 0.05,
    "rate_noise": 0.2,
    "position_noise": 0.002,
    "speed_noise": 0.002,
    "rope_length_error": 0.02,
    "delay": 1,
}
DRIVE = {"delay": 1, "rate_limit": 5.0}
#: The payload's mass range as factors of the nominal mass.
MASS_RANGE = (0.5, 2.0)
#: The hoisting crane's rope-length reading error [m]: its hoist's position sensor.
HOIST_LENGTH_ERROR = 0.002
#: The 2D wind's direction: across both axes [rad].
WIND_DIRECTION_2D = math.radians(30.0)


def robust(plant: Any) -> dict[str, Any]:
    """The robust set for a plant (its nominal parameters give the ranges)."""
    p = plant.params
    spec: dict[str, Any] = {
        "randomize": {"payload_mass": (MASS_RANGE[0] * p.payload_mass, MASS_RANGE[1] * p.payload_mass)},
        "wind": dict(WIND),
        "push": dict(PUSH),
        "sensor": dict(SENSOR),
        "drive": dict(DRIVE),
    }
    if plant.kind in ("1d", "2d") and "rope_length" in type(p).__dataclass_fields__:
        spec["randomize"]["rope_length"] = (p.min_rope_length, p.max_rope_length)
    if "y" in plant.axes:
        spec["wind"]["direction"] = WIND_DIRECTION_2D
    if "l" in plant.axes:
        spec["sensor"]["rope_length_error"] = HOIST_LENGTH_ERROR
    return spec


#: Names of the documented sets.
NAMED = ("robust",)


def named_conditions(plant: Any) -> dict[str, dict[str, Any]]:
    """Each documented set, as a spec for ``plant`` (``None``: the names alone)."""
    if plant is None:
        return dict.fromkeys(NAMED, {})
    return {"robust": robust(plant)}
