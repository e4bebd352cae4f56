"""ZV, ZVD and EI input shapers: their defining conditions, their insensitivity against the
closed forms, and the residual swing they leave on the nonlinear crane."""

import math

import gymnasium as gym
import numpy as np
import pytest
from scipy.optimize import brentq

import baselines
import crane_gym
from baselines.input_shaping import (
    SHAPERS,
    ei,
    ei_shaper,
    impulse_times,
    residual_vibration,
    zv_shaper,
    zvd_shaper,
)
from baselines.open_loop import PlannedTransfer
from baselines.profiles import trapezoid

ENV_ID = "CraneGym/Crane1D-v0"
SHAPER_OF = {"zv": zv_shaper, "zvd": zvd_shaper, "ei": ei_shaper}


@pytest.mark.parametrize("zeta", [0.0, 0.05, 0.2])
def test_defining_conditions(zeta):
    w = 1.7
    for name in ("zv", "zvd"):
        s = SHAPER_OF[name](zeta)
        assert s.amplitudes.sum() == pytest.approx(1.0)
        assert residual_vibration(s, w, zeta, w) < 1e-12
    # ZVD's vibration also has zero slope against frequency at the design point.
    s = zvd_shaper(zeta)
    h = 1e-4
    slope = (
        (residual_vibration(s, w * (1 + h), zeta, w) - residual_vibration(s, w * (1 - h), zeta, w)) / 2 / h
    )
    assert abs(slope) < 1e-6
    # EI: exactly V at the design point, a local maximum there (near it, when damped).
    s = ei_shaper(zeta, 0.05)
    assert s.amplitudes.sum() == pytest.approx(1.0)
    assert residual_vibration(s, w, zeta, w) == pytest.approx(0.05, abs=1e-9)
    limit = 0.05 if zeta <= 0.05 else 0.0505
    assert residual_vibration(s, w * 1.02, zeta, w) < limit
    assert residual_vibration(s, w * 0.98, zeta, w) < limit


def _band(shaper, limit=0.05):
    """Edges of the frequency-ratio band around 1 in which the residual vibration stays below
    ``limit`` (from the closed forms below, the edges lie in (0.6, 0.95) and (1.05, 1.4))."""

    def excess(r):
        return residual_vibration(shaper, r, 0.0, 1.0) - limit

    return brentq(excess, 0.6, 0.95, xtol=1e-12), brentq(excess, 1.05, 1.4, xtol=1e-12)


def test_insensitivity_matches_the_closed_forms():
    # Undamped: V_zv = |cos(pi r / 2)|, V_zvd = cos^2(pi r / 2),
    # V_ei = |(1+V)/2 cos(pi r) + (1-V)/2| (amplitudes [(1+V)/4, (1-V)/2, (1+V)/4]).
    lo, hi = _band(zvd_shaper())
    assert lo == pytest.approx(2 * math.acos(math.sqrt(0.05)) / math.pi, abs=1e-9)
    assert hi == pytest.approx(2 - lo, abs=1e-9)
    lo, hi = _band(ei_shaper(tolerance=0.05))
    assert lo == pytest.approx(math.acos((0.1 - 0.95) / 1.05) / math.pi, abs=1e-9)
    assert hi == pytest.approx(2 - lo, abs=1e-9)
    # The textbook widths: ZV about +-3 % (below), ZVD about +-14 %, EI about +-20 %.
    assert (lo, hi) == pytest.approx((0.80, 1.20), abs=0.002)
    r = 2 * math.acos(0.05) / math.pi
    assert residual_vibration(zv_shaper(), r, 0.0, 1.0) == pytest.approx(0.05, abs=1e-12)
    assert (
        residual_vibration(zv_shaper(), 0.99, 0.0, 1.0)
        < 0.05
        < residual_vibration(zv_shaper(), 0.96, 0.0, 1.0)
    )


def test_times_follow_the_damped_period():
    w, zeta = 2.0, 0.1
    _, t = SHAPERS["zvd"](w, zeta)
    wd = w * math.sqrt(1 - zeta**2)
    np.testing.assert_allclose(t, [0.0, math.pi / wd, 2 * math.pi / wd])
    np.testing.assert_allclose(impulse_times(zvd_shaper(zeta), w, zeta), t)


def test_bad_shaper_input():
    with pytest.raises(ValueError, match="zvd shaper needs omega > 0"):
        SHAPERS["zvd"](-1.0)
    with pytest.raises(ValueError, match="tolerance must be in"):
        ei(1.0, tolerance=1.5)
    with pytest.raises(ValueError, match="impulse_times shaper needs omega > 0"):
        impulse_times(zv_shaper(), 0.0)


def _after_move(policy, env, distance):
    result = crane_gym.evaluate(policy, env, n_episodes=1, options={"distance": distance})
    traj = result.trajectories[0]
    end = policy.plan(distance).duration
    return result.episodes[0], math.degrees(traj["swing_amplitude"][traj["time"] >= end].max())


@pytest.mark.parametrize("actuator", ["acceleration", "velocity", "force"])
@pytest.mark.parametrize("name", ["zv", "zvd"])
def test_zero_vibration_shapers_leave_under_a_tenth_of_a_degree(name, actuator):
    env = gym.make(ENV_ID, actuator=actuator)
    for distance in (1.8, -2.2):
        ep, residual = _after_move(baselines.make(name, env), env, distance)
        assert ep["success"] and ep["position_error"] < 0.01
        assert residual < 0.1, (name, actuator, distance, residual)


class _Shaped(PlannedTransfer):
    def __init__(self, env, tolerance):
        super().__init__(env)
        self.tolerance = tolerance

    def plan(self, distance):
        rigid = trapezoid(distance, self.cruise_speed, self.design.max_accel)
        return rigid.shaped(*ei(self.design.omega, tolerance=self.tolerance))


def test_ei_leaves_its_tolerance_times_the_unshaped_swing():
    env = gym.make(ENV_ID)
    # The unshaped top-speed trapezoid over 1.8 m leaves about 6.9 deg.
    _, raw = _after_move(PlannedTransfer(env), env, 1.8)
    assert raw == pytest.approx(6.92, abs=0.05)
    _, residual = _after_move(_Shaped(env, 0.05), env, 1.8)
    assert residual == pytest.approx(0.05 * raw, rel=0.03)
    # The default 1 % tolerance leaves under 0.1 deg on the design model, as ZV and ZVD do.
    for distance in (1.8, -2.2):
        ep, residual = _after_move(baselines.make("ei", env), env, distance)
        assert ep["success"] and residual < 0.1
        if distance == 1.8:
            assert residual == pytest.approx(0.01 * raw, rel=0.1)


def test_default_ei_still_tolerates_more_frequency_error_than_zvd():
    # V = 1 %: V(r) = 0.505 cos(pi r) + 0.495 reaches 5 % at r = 1 +- 0.157; ZVD at +-0.141.
    ei_lo, ei_hi = _band(ei_shaper())
    zvd_lo, zvd_hi = _band(zvd_shaper())
    assert ei_lo == pytest.approx(math.acos((0.05 - 0.495) / 0.505) / math.pi, abs=1e-9)
    assert ei_lo < zvd_lo and ei_hi > zvd_hi


@pytest.mark.parametrize("scale", [0.8, 1.2])
def test_robust_shapers_beat_zv_under_rope_length_error(scale):
    env = gym.make(ENV_ID, params={"rope_length": 1.628 * scale})
    nominal = {"rope_length": 1.628}
    residual = {
        name: _after_move(baselines.make(name, env, nominal=nominal), env, 1.8)[1]
        for name in ("zv", "zvd", "ei")
    }
    # Linear prediction: V(r) times the unshaped swing on that plant, r = sqrt(l_design / l_true).
    raw = _after_move(PlannedTransfer(env), env, 1.8)[1]
    r = math.sqrt(1 / scale)
    assert residual["zv"] == pytest.approx(abs(math.cos(math.pi * r / 2)) * raw, rel=0.15)
    assert residual["zvd"] < residual["zv"] / 3
    assert residual["ei"] < residual["zv"] / 3
