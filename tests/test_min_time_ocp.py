"""The nonlinear minimum-time hoisting move (CasADi, IPOPT): its model against the project's,
its solution against an independent integrator, and its time against the linear bounds."""

import gymnasium as gym
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import crane_gym  # noqa: F401  (registers the envs)
from baselines.profiles import trapezoid
from baselines.time_optimal import time_optimal_bound
from crane_gym.models.hoisting import state_derivative
from crane_lab.benchmark import task_set
from crane_lab.min_time_ocp import (
    MinTimeResult,
    fastest_hoist,
    hoist_min_periods,
    hoist_min_time,
    hoist_rhs,
)

ENV_ID = "CraneGym/HoistCrane-v0"
P = gym.make(ENV_ID).unwrapped.nominal_params
DT = 0.05
TASKS = [t for t in task_set(ENV_ID) if not t.params]
HOISTING = [t for t in TASKS if t.options["initial_length"] != t.options["target_length"]]


def _args(task):
    o = task.options
    return P, float(o["distance"]), float(o["initial_length"]), float(o["target_length"])


def _solve(task, hoist="joint"):
    key = (task.name, hoist)
    if key not in _CACHE:
        _CACHE[key] = hoist_min_time(*_args(task), hoist=hoist)
    return _CACHE[key]


_CACHE: dict = {}


def test_casadi_rhs_equals_the_projects_state_derivative():
    rng = np.random.default_rng(0)
    f = hoist_rhs(P.replace(pivot_damping=3.0))  # a damped pivot, so beta(l) is exercised
    n = 200
    states = np.column_stack(
        (
            rng.uniform(-3, 3, n),
            rng.uniform(-0.5, 0.5, n),
            rng.uniform(-1.4, 1.4, n),
            rng.uniform(-3, 3, n),
            rng.uniform(P.min_rope_length, P.max_rope_length, n),
            rng.uniform(-0.3, 0.3, n),
        )
    )
    accels = rng.uniform(-1, 1, (n, 2))
    ours = np.array([np.asarray(f(s, u)).ravel() for s, u in zip(states, accels)])
    theirs = state_derivative(states, accels[:, 0], accels[:, 1], P.replace(pivot_damping=3.0))
    np.testing.assert_allclose(ours, theirs, rtol=1e-12, atol=1e-12)


def test_fastest_hoist_profile_is_the_hoists_trapezoid():
    for l0, lt in ((2.0, 1.2), (1.5, 2.2), (1.0, 1.02)):
        prof = fastest_hoist(P, l0, lt)
        ref = trapezoid(lt - l0, P.hoist_max_speed, P.hoist_max_accel)
        assert prof.duration == pytest.approx(ref.duration, abs=1e-12)
        t = np.linspace(0.0, prof.duration + 1.0, 2001)
        length, rate, accel = prof(t)
        assert length[0] == l0 and length[-1] == pytest.approx(lt, abs=1e-12)
        assert np.all(np.abs(rate) <= P.hoist_max_speed + 1e-12)
        assert np.all(np.abs(accel) <= P.hoist_max_accel + 1e-12)
        # The rate is the length's derivative, the acceleration the rate's.
        np.testing.assert_allclose(np.gradient(length, t), rate, atol=2e-3)


def _resimulate(res: MinTimeResult) -> tuple[np.ndarray, np.ndarray]:
    """The nonlinear plant (the project's state_derivative) integrated by solve_ivp under
    the solution's own accelerations, piece by piece between the control switches."""
    cuts = set(res.times.tolist())
    if res.hoist == "fastest":
        pr = res.profile
        cuts |= {t for t in (pr.t_accel, pr.t_accel + pr.t_cruise, pr.duration) if t < res.time}
    cuts = np.array(sorted(cuts))
    y = res.states[0].copy()
    ts, ys = [0.0], [y]
    for a, b in zip(cuts[:-1], cuts[1:]):
        u = res.accelerations(np.array([0.5 * (a + b)]))[0]

        def rhs(t, s, u=u):
            return state_derivative(s, u[0], u[1], P)

        sol = solve_ivp(rhs, (a, b), y, method="DOP853", rtol=1e-11, atol=1e-12, dense_output=True)
        tt = np.linspace(a, b, 5)[1:]
        ts += tt.tolist()
        ys += list(sol.sol(tt).T)
        y = sol.y[:, -1]
    return np.array(ts), np.array(ys)


@pytest.mark.parametrize("hoist", ["joint", "fastest"])
@pytest.mark.parametrize("task", HOISTING, ids=lambda t: t.name)
def test_solution_ends_at_rest_on_an_independent_integrator_within_every_limit(task, hoist):
    res = _solve(task, hoist)
    assert res.success, res.status
    _, d, l0, lt = _args(task)
    t, s = _resimulate(res)
    np.testing.assert_allclose(s[-1], [d, 0.0, 0.0, 0.0, lt, 0.0], atol=1e-6)
    u = res.controls
    tol = 1e-9
    assert np.all(np.abs(u[:, 0]) <= P.max_accel + tol)
    assert np.all(np.abs(u[:, 1]) <= P.hoist_max_accel + tol)
    assert np.all(np.abs(s[:, 1]) <= P.max_speed + tol)
    assert np.all(np.abs(s[:, 5]) <= P.hoist_max_speed + tol)
    assert np.all((s[:, 4] >= P.min_rope_length - tol) & (s[:, 4] <= P.max_rope_length + tol))
    # No trolley move can beat the rigid body's fastest, nor the hoist its own.
    rigid = trapezoid(d, P.max_speed, P.max_accel).duration
    assert res.time >= max(rigid, fastest_hoist(P, l0, lt).duration) - 1e-6


def test_the_joint_hoist_is_never_slower_than_the_fastest_hoist():
    for task in HOISTING:
        assert _solve(task, "joint").time <= _solve(task, "fastest").time + 1e-3


def test_pure_trolley_move_is_within_a_period_of_the_1d_bound():
    task = next(t for t in TASKS if t.options["initial_length"] == t.options["target_length"])
    _, d, l0, _ = _args(task)
    bound = time_optimal_bound(P.replace(rope_length=l0), d, DT)
    res = _solve(task, "fastest")  # the hoist at rest: the 1D crane on its rope
    assert res.success
    assert np.all(res.states[:, 4] == l0)
    # Continuous time: at most the sampled bound, and less by under a period.
    assert bound - DT < res.time <= bound + 1e-6
    # The controls held on the dt grid need exactly the bound's number of periods.
    k, held = hoist_min_periods(*_args(task), DT, hoist="fastest", guess=res)
    assert held.success and k == round(bound / DT)


def test_least_periods_bracket_the_continuous_time():
    task = HOISTING[0]
    res = _solve(task, "joint")
    k, held = hoist_min_periods(*_args(task), DT, guess=res)
    assert held.success and held.intervals == k
    assert held.time == pytest.approx(k * DT)
    assert res.time - 1e-3 <= k * DT < res.time + 2 * DT


def _hoist_bound():
    try:
        from baselines.time_optimal import hoist_time_optimal_bound
    except ImportError:
        return None
    return hoist_time_optimal_bound


@pytest.mark.skipif(
    _hoist_bound() is None, reason="baselines.time_optimal.hoist_time_optimal_bound not there yet"
)
@pytest.mark.parametrize("task", TASKS, ids=lambda t: t.name)
def test_linear_hoist_bound_agrees_with_the_nonlinear_solve(task):
    bound = _hoist_bound()(*_args(task), DT)
    fastest = _solve(task, "fastest")
    # The bound's own problem (the hoist on its fastest profile) on the nonlinear plant: in
    # continuous time at most the bound and within a period of it ...
    assert bound - DT < fastest.time <= bound + 1e-6
    # ... and with the controls held on the dt grid exactly the bound's number of periods:
    # linearizing about the hanging payload costs nothing at these swings.
    k, held = hoist_min_periods(*_args(task), DT, hoist="fastest", guess=fastest)
    assert held.success and k == round(bound / DT)
    # Choosing the hoist jointly with the trolley only helps (up to the N-interval grid's
    # resolution of the hoist's switching times).
    assert _solve(task, "joint").time <= bound + 1e-3
