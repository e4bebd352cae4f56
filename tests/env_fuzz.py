"""Random cranes and random action sequences for the contract's property test
(``tests/test_contract_property.py``) and its long run (``benchmarks/fuzz_contract.py``).

A case is an env id, its ``gym.make`` arguments (a drive, a backend, parameters drawn across
:data:`PARAM_RANGES`) and an action sequence mixing uniform noise, bang-bang and held
extremes. :func:`run_case` steps it and checks the Gymnasium contract on every step.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np

import crane_gym  # noqa: F401
from crane_gym.errors import SimulationDivergedError

#: The documented parameter ranges the contract holds over (SI units), for the trolley
#: cranes: every value in these ranges either builds an env that steps without an exception
#: or is refused when the env is made, with a ValueError that says why (:data:`REFUSALS`).
PARAM_RANGES: dict[str, tuple[float, float]] = {
    "rope_length": (0.2, 5.0),
    "payload_mass": (1.0, 2000.0),
    "trolley_mass": (10.0, 5000.0),
    "max_speed": (0.05, 2.0),
    "max_accel": (0.05, 3.0),
    "max_force": (10.0, 5000.0),
    "servo_time_constant": (0.01, 1.0),
    "trolley_friction": (0.0, 500.0),
    "pivot_damping": (0.0, 50.0),
    "girder_mass": (10.0, 20000.0),
}

#: (env id, fixed gym.make arguments, drives, whether the parameters are drawn, backends).
FAMILIES: list[tuple[str, dict[str, Any], tuple[str, ...], bool, tuple[str, ...]]] = [
    ("CraneGym/Crane1D-v0", {}, ("acceleration", "velocity", "force"), True, ("analytic", "mujoco")),
    # paper001's light rig with the velocity servo is refused (test_contract_input.py).
    ("CraneGym/Crane1D-v0", {"preset": "paper001"}, ("acceleration", "force"), False, ("analytic",)),
    ("CraneGym/Crane2D-v0", {}, ("acceleration", "velocity", "force"), True, ("analytic", "mujoco")),
    ("CraneGym/Crane2D-v0", {"preset": "paper002"}, ("torque", "acceleration"), False, ("analytic",)),
    ("CraneGym/HoistCrane-v0", {}, ("acceleration", "velocity", "force"), False, ("analytic", "mujoco")),
    ("CraneGym/HoistCrane-v0", {"axes": 2}, ("acceleration", "velocity", "force"), False, ("analytic",)),
    ("CraneGym/PathPendulum-v0", {}, (None,), False, ("analytic", "mujoco")),
]
FLEXIBLE = ("CraneGym/Crane1DFlexible-v0", {}, ("acceleration", "velocity", "force"), True, ("mujoco",))
#: What a refusal at ``gym.make`` says: a drive that can swing the payload from below the
#: swing limit past the model's range within one control period, or damping MuJoCo cannot
#: integrate stably within the substep limit.
REFUSALS = ("within one control period", "substeps per dt")
#: Parameters a hoisting crane's task does not constrain (its rope length is the hoist's).
HOIST_FREE = (
    "payload_mass",
    "max_speed",
    "max_accel",
    "servo_time_constant",
    "pivot_damping",
    "trolley_mass",
    "max_force",
    "trolley_friction",
    "girder_mass",
)


def draw_case(rng: np.random.Generator, flexible: bool = False) -> dict[str, Any]:
    """A random env and action sequence from ``rng``."""
    families = FAMILIES + ([FLEXIBLE] if flexible else [])
    env_id, fixed, drives, draw_params, backends = families[rng.integers(len(families))]
    kwargs: dict[str, Any] = dict(fixed)
    drive = drives[rng.integers(len(drives))]
    if drive is not None:
        kwargs["actuator"] = drive
    kwargs["backend"] = backends[rng.integers(len(backends))]
    if draw_params or env_id == "CraneGym/HoistCrane-v0":
        names = list(PARAM_RANGES) if draw_params else list(HOIST_FREE)
        chosen = rng.choice(names, size=rng.integers(1, len(names) + 1), replace=False)
        params = {}
        for name in chosen:
            lo, hi = PARAM_RANGES[name]
            # Log-uniform where the range spans decades (0 as a value of its own).
            if lo > 0 and hi / lo > 20:
                params[name] = float(math.exp(rng.uniform(math.log(lo), math.log(hi))))
            else:
                params[name] = float(rng.choice([lo, hi, rng.uniform(lo, hi)]))
        kwargs["params"] = params
    if env_id != "CraneGym/PathPendulum-v0" and rng.random() < 1 / 3:
        kwargs["conditions"] = "robust"  # unknown mass and rope, wind, pushes, sensor, drive lag
    return {
        "env_id": env_id,
        "kwargs": kwargs,
        "actions": draw_actions(rng),
        "seed": int(rng.integers(2**31)),
    }


def draw_actions(rng: np.random.Generator, steps: int = 300) -> np.ndarray:
    """A unit-box action sequence (later cut to the action shape): uniform noise, bang-bang
    of a random period, held extremes, and values beyond [-1, 1] (which saturate)."""
    kind = rng.integers(4)
    if kind == 0:
        return rng.uniform(-1.0, 1.0, (steps, 3))
    if kind == 1:
        period = int(rng.integers(2, 60))
        signs = np.where((np.arange(steps) // period) % 2 == 0, 1.0, -1.0)
        return signs[:, None] * np.ones((1, 3))
    if kind == 2:
        return np.repeat(rng.choice([-1.0, 1.0], (steps // 25 + 1, 3)), 25, axis=0)[:steps]
    return rng.uniform(-3.0, 3.0, (steps, 3))


def run_case(case: dict[str, Any]) -> dict[str, Any]:
    """Step one case and check the contract on every step; returns what happened.

    Raises
    ------
    AssertionError
        When the contract is broken: a NaN or out-of-space observation, a non-finite
        reward, a jump of the driven coordinates, or a divergence under the default
        substeps.
    """
    try:
        env = gym.make(case["env_id"], **case["kwargs"])
    except ValueError as exc:
        if not any(reason in str(exc) for reason in REFUSALS):
            raise
        return {"steps": 0, "endings": [], "refused": str(exc)}
    base = env.unwrapped
    core = base.core
    shape = env.action_space.shape
    obs, _ = env.reset(seed=case["seed"])
    assert env.observation_space.contains(obs), ("reset", obs)
    steps, endings = 0, []
    for raw in case["actions"]:
        action = raw[: shape[0]].astype(np.float32)
        q0, v0 = (a.copy() for a in base.plant.driven(core.state))
        try:
            obs, reward, terminated, truncated, info = env.step(action)
        except SimulationDivergedError as exc:  # pragma: no cover - the contract's failure
            raise AssertionError(f"diverged under the default substeps: {case}: {exc}") from exc
        steps += 1
        assert np.all(np.isfinite(obs)), ("NaN observation", case, obs)
        assert env.observation_space.contains(obs), (
            "observation outside its space",
            case,
            obs,
            base.observation_names,
        )
        assert math.isfinite(reward), ("reward", case, reward)
        q1, v1 = base.plant.driven(core.state)
        # No jump: the driven coordinates move at most what their speeds allow in a period.
        reach = base.dt * np.maximum(np.maximum(np.abs(v0), np.abs(v1)), core.speed_bound()) * 1.5 + 1e-9
        if not (terminated or truncated):
            assert np.all(np.abs(q1 - q0) <= reach), ("state jump", case, q0, q1)
        if terminated or truncated:
            endings.append(info["termination"] or "truncated")
            obs, _ = env.reset()
            assert env.observation_space.contains(obs), ("reset", obs)
    env.close()
    return {"steps": steps, "endings": endings, "refused": None}
