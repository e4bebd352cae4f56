"""Every controller name on every crane: it builds, or it says plainly that it does not fit."""

import gymnasium as gym
import pytest

import baselines
import crane_gym

ENVS = [
    ("CraneGym/Crane1D-v0", {}),
    ("CraneGym/Crane1D-v0", {"actuator": "velocity"}),
    ("CraneGym/Crane2D-v0", {}),
    ("CraneGym/Crane2D-v0", {"preset": "paper002"}),
    ("CraneGym/HoistCrane-v0", {}),
    ("CraneGym/HoistCrane-v0", {"axes": 2}),
    ("CraneGym/PathPendulum-v0", {}),
]
#: What must build where (the rest must refuse with a ValueError).
FITS = {
    ("CraneGym/Crane1D-v0", ""): {
        "uncontrolled",
        "zv",
        "zvd",
        "ei",
        "time_optimal",
        "lqr",
        "lqr_digital_redesign",
        "mpc",
    },
    ("CraneGym/Crane1D-v0", "velocity"): {
        *("uncontrolled", "zv", "zvd", "ei", "time_optimal", "lqr", "lqr_digital_redesign", "mpc"),
        "anti_swing",
    },
    ("CraneGym/Crane2D-v0", ""): {"uncontrolled", "zv", "zvd", "ei", "lqr", "time_optimal", "mpc"},
    ("CraneGym/Crane2D-v0", "paper002"): {"partial_state_feedback"},
    ("CraneGym/HoistCrane-v0", ""): {
        *("uncontrolled", "zv", "zvd", "ei", "lqr", "residual_vibration_input", "time_optimal", "mpc"),
    },
    ("CraneGym/HoistCrane-v0", "2"): {"uncontrolled", "zv", "zvd", "ei", "lqr", "time_optimal", "mpc"},
    ("CraneGym/PathPendulum-v0", ""): {"residual_vibration_input"},
}


@pytest.mark.parametrize(("env_id", "kwargs"), ENVS)
def test_each_controller_builds_or_refuses_clearly(env_id, kwargs):
    env = gym.make(env_id, **kwargs)
    built = set()
    for name in baselines.REGISTRY:
        try:
            policy = baselines.make(name, env)
        except ValueError as exc:
            assert name in str(exc) or "actuator" in str(exc) or "drive" in str(exc), str(exc)
            continue
        assert hasattr(policy, "predict")
        built.add(name)
    key = (env_id, "".join(str(v) for v in kwargs.values()))
    assert built == FITS[key]


def test_unknown_names_and_options_are_refused():
    env = gym.make("CraneGym/Crane1D-v0")
    with pytest.raises(ValueError, match="unknown controller 'zvv'; allowed: uncontrolled, zv"):
        baselines.make("zvv", env)
    with pytest.raises(ValueError, match="bad options for controller 'zv'"):
        baselines.make("zv", env, colour="red")
    with pytest.raises(ValueError, match="expected a crane-gym env"):
        baselines.make("zv", gym.make("CartPole-v1"))
    assert crane_gym  # the ids are registered on import
