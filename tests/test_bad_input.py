import math

import gymnasium as gym
import numpy as np
import pytest

import baselines
import crane_gym
from crane_gym.errors import SimulationDivergedError
from crane_gym.models import CraneParams, make_params

ENV_ID = "CraneGym/Crane1D-v0"


@pytest.mark.parametrize(
    "field, value",
    [
        ("rope_length", 0.0),
        ("rope_length", -1.0),
        ("payload_mass", -5.0),
        ("max_speed", 0.0),
        ("gravity", math.nan),
        ("max_accel", math.inf),
        ("trolley_friction", -0.1),
    ],
)
def test_non_physical_parameters_are_refused_with_name_and_value(field, value):
    with pytest.raises(ValueError, match=field) as err:
        CraneParams(**{field: value})
    assert repr(value) in str(err.value)
    with pytest.raises(ValueError, match=field):
        gym.make(ENV_ID, params={field: value})


def test_unknown_parameter_preset_and_actuator():
    with pytest.raises(ValueError, match="unknown parameter.*rope_lenght"):
        make_params("paper000", {"rope_lenght": 2.0})
    with pytest.raises(ValueError, match="unknown preset 'paper999'.*paper000"):
        gym.make(ENV_ID, preset="paper999")
    with pytest.raises(ValueError, match="unknown actuator 'torque'.*acceleration, velocity, force"):
        gym.make(ENV_ID, actuator="torque")
    with pytest.raises(ValueError, match="dt"):
        gym.make(ENV_ID, dt=-0.1)
    with pytest.raises(ValueError, match="substeps"):
        gym.make(ENV_ID, substeps=0)
    with pytest.raises(ValueError, match="bad task settings"):
        gym.make(ENV_ID, task={"tolerance": 1})
    with pytest.raises(ValueError, match="hold_time"):
        gym.make(ENV_ID, task={"hold_time": -1.0})


@pytest.mark.parametrize("action", [[math.nan], [math.inf], [-math.inf]])
def test_non_finite_actions_are_refused(action):
    env = gym.make(ENV_ID).unwrapped
    env.reset(seed=0)
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array(action, dtype=np.float32))


@pytest.mark.parametrize("action", [[0.1, 0.2], 0.5, [[0.3]]])
def test_wrong_shape_actions_are_refused(action):
    env = gym.make(ENV_ID).unwrapped
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(1,\)"):
        env.step(np.asarray(action, dtype=np.float32))


def test_vector_env_refuses_bad_actions():
    env = gym.make_vec(ENV_ID, num_envs=3, vectorization_mode="vector_entry_point")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(3, 1\)"):
        env.step(np.zeros((2, 1)))
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([[0.0], [np.nan], [0.0]]))


def test_out_of_range_actions_saturate():
    a = gym.make(ENV_ID).unwrapped
    b = gym.make(ENV_ID).unwrapped
    a.reset(seed=3)
    b.reset(seed=3)
    oa = a.step(np.array([7.0], dtype=np.float32))[0]
    ob = b.step(np.array([1.0], dtype=np.float32))[0]
    np.testing.assert_array_equal(oa, ob)


@pytest.mark.parametrize(
    "options, match",
    [
        ({"distanse": 1.0}, "unknown reset option.*distanse.*allowed: distance"),
        ({"distance": math.nan}, "'distance' must be finite"),
        ({"distance": "far"}, "'distance' must be a number"),
        ({"distance": 1e6}, "within"),
        ({"initial_swing": 2.0}, "initial_swing"),
    ],
)
def test_bad_reset_options(options, match):
    env = gym.make(ENV_ID)
    with pytest.raises(ValueError, match=match):
        env.reset(seed=0, options=options)


def test_step_before_reset_is_an_error():
    env = gym.make(ENV_ID).unwrapped
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(1, dtype=np.float32))


def test_diverging_simulation_is_reported_not_returned_as_nan():
    # One RK4 step per 1 s period on a 1 mm rope is far outside the integrator's stability
    # (a weak drive, so that the env is not refused for swinging the payload in one period).
    env = gym.make(ENV_ID, params={"rope_length": 1e-3, "max_accel": 1e-4}, dt=1.0, substeps=1).unwrapped
    env.reset(seed=0, options={"initial_swing": 1.0})
    with pytest.raises(SimulationDivergedError, match="diverged.*substeps"):
        for _ in range(200):
            obs, *_ = env.step(np.array([1.0], dtype=np.float32))
            assert np.all(np.isfinite(obs))


def test_unknown_controller_and_bad_evaluate_arguments():
    env = gym.make(ENV_ID)
    with pytest.raises(ValueError, match="unknown controller 'pid'.*uncontrolled, zv"):
        baselines.make("pid", env)
    with pytest.raises(ValueError, match="bad options for controller 'zv'"):
        baselines.make("zv", env, gain=3)
    with pytest.raises(ValueError, match="cruise_speed"):
        baselines.make("zv", env, cruise_speed=5.0)
    with pytest.raises(ValueError, match="n_episodes"):
        crane_gym.evaluate(baselines.make("zv", env), env, n_episodes=0)
    with pytest.raises(TypeError, match="predict"):
        crane_gym.evaluate(object(), env)
    with pytest.raises(ValueError, match="options list"):
        crane_gym.evaluate(baselines.make("zv", env), env, n_episodes=2, options=[{}])
