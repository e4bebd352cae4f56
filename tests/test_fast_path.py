"""The compiled step (crane_gym.fast) against the numpy reference, side by side.

Every crane, drive and backend is stepped by both paths over random actions (bang-bang
ones that reach the swing limit among them), explicit resets with options, autoresets and
external forces; observations, flags and states must be identical bit for bit (the kernels do the
reference's arithmetic in its order, and numba's sin, cos and sqrt are the C library's, as
numpy's are), rewards and the other real-valued info entries within 1e-12 (:data:`TOL`).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import crane_gym  # noqa: F401
from crane_gym.errors import SimulationDivergedError

#: (env id, kwargs): every crane and drive; ``True`` where a compiled kernel must exist.
CASES = [
    ("CraneGym/Crane1D-v0", {"actuator": "acceleration"}, True),
    ("CraneGym/Crane1D-v0", {"actuator": "velocity"}, True),
    ("CraneGym/Crane1D-v0", {"actuator": "force"}, True),
    ("CraneGym/Crane1D-v0", {"preset": "paper001"}, True),
    (
        "CraneGym/Crane1D-v0",
        {"params": {"pivot_damping": 5.0, "trolley_friction": 20.0}, "actuator": "force"},
        True,
    ),
    ("CraneGym/Crane1D-v0", {"observe_time": True, "task": {"time_limit": 4.0}}, True),
    ("CraneGym/Crane1D-v0", {"task": {"max_distance": 3.0, "distance_range": (0.5, 2.9)}}, True),
    ("CraneGym/Crane1D-v0", {"backend": "mujoco"}, False),
    ("CraneGym/Crane2D-v0", {}, True),
    ("CraneGym/Crane2D-v0", {"actuator": "velocity", "params": {"pivot_damping": 2.0}}, True),
    ("CraneGym/Crane2D-v0", {"preset": "paper001"}, True),
    ("CraneGym/Crane2D-v0", {"actuator": "force"}, True),
    (
        "CraneGym/Crane2D-v0",
        {"actuator": "force", "params": {"pivot_damping": 2.0, "trolley_friction": 30.0}},
        True,
    ),
    ("CraneGym/Crane2D-v0", {"preset": "paper002"}, True),
    ("CraneGym/Crane2D-v0", {"preset": "paper002", "actuator": "acceleration"}, True),
    ("CraneGym/Crane2D-v0", {"preset": "paper002", "actuator": "velocity"}, True),
    ("CraneGym/Crane2D-v0", {"backend": "mujoco"}, False),
    ("CraneGym/HoistCrane-v0", {}, True),
    ("CraneGym/HoistCrane-v0", {"actuator": "velocity"}, True),
    (
        "CraneGym/HoistCrane-v0",
        {"actuator": "force", "params": {"pivot_damping": 2.0, "trolley_friction": 30.0}},
        True,
    ),
    ("CraneGym/HoistCrane-v0", {"axes": 2}, True),
    ("CraneGym/HoistCrane-v0", {"axes": 2, "actuator": "velocity"}, True),
    ("CraneGym/HoistCrane-v0", {"backend": "mujoco"}, False),
    ("CraneGym/PathPendulum-v0", {}, True),
    ("CraneGym/PathPendulum-v0", {"backend": "mujoco"}, False),
    # The flexible rope steps the numpy reference: its kernels are not written yet.
    ("CraneGym/Crane1DFlexible-v0", {}, False),
    ("CraneGym/Crane1DFlexible-v0", {"actuator": "velocity"}, False),
]

N = 6
STEPS = 160
#: Absolute tolerance on rewards and real-valued info: numpy's vectorized arcsin and
#: arccos (the swing amplitude's and the 2D swing angle's) differ from the C library's,
#: which the kernels call, by up to 1 ulp. Those values never feed back into the motion,
#: so observations and states stay identical; the flags they decide could only differ for
#: a value within an ulp of its threshold.
TOL = 1e-12
#: Kernels whose sine and cosine are the branch-free polynomial (their module's ``SINCOS``,
#: within 1 ulp of the C library's the reference calls) agree with the reference to
#: rounding: states and real values within this, float32 observations within a few of
#: their ulps, flags and counts exactly.
POLY_TOL = 1e-10


def _loose(env) -> bool:
    fast = env.unwrapped.core.fast
    return fast is not None and getattr(fast.module, "SINCOS", "libm") == "polynomial"


def _ids(case):
    env_id, kwargs, _ = case
    return env_id.split("/")[1] + "-" + "-".join(f"{k}={v}" for k, v in kwargs.items())


def _assert_same(a, b, what, loose=False):
    if isinstance(a, tuple):
        assert len(a) == len(b), what
        for k, (x, y) in enumerate(zip(a, b)):
            _assert_same(x, y, f"{what}[{k}]", loose)
        return
    if isinstance(a, dict):
        assert a.keys() == b.keys(), what
        for k in a:
            _assert_same(a[k], b[k], f"{what}[{k!r}]", loose)
        return
    a, b = np.asarray(a), np.asarray(b)
    assert a.dtype == b.dtype and a.shape == b.shape, what
    if a.dtype == object:
        for i, (x, y) in enumerate(zip(a.ravel(), b.ravel())):
            _assert_same(x, y, f"{what}[{i}]", loose)
        return
    if a.dtype == np.float64:
        tol = POLY_TOL if loose else TOL
        assert np.allclose(a, b, rtol=0.0, atol=tol, equal_nan=True), f"{what}: {a - b}"
    elif loose and a.dtype == np.float32:
        assert np.allclose(a, b, rtol=4 * np.finfo(np.float32).eps, atol=1e-9, equal_nan=True), (
            f"{what}: {a - b}"
        )
    else:  # observations (float32), flags, counts, names: exact
        assert np.array_equal(a, b), f"{what}: {a} != {b}"


def _assert_same_state(a, b, what, loose):
    if loose:
        assert np.allclose(a, b, rtol=0.0, atol=POLY_TOL), f"{what}: {a - b}"
    else:
        assert np.array_equal(a, b), what


def _actions(rng, space, k):
    if k % 3 == 2:  # bang-bang: reaches the swing limit on the light presets
        return np.sign(rng.uniform(-1, 1, space.shape)).astype(np.float32)
    return rng.uniform(-1.2, 1.2, space.shape).astype(np.float32)


@pytest.mark.parametrize("case", CASES, ids=_ids)
def test_vector_env_fast_equals_reference(case):
    env_id, kwargs, compiled = case
    compiled = bool(compiled)
    envs = [
        gym.make_vec(env_id, num_envs=N, vectorization_mode="vector_entry_point", fast=fast, **kwargs)
        for fast in (True, False)
    ]
    assert (envs[0].unwrapped.core.fast is not None) == compiled
    assert envs[1].unwrapped.core.fast is None
    loose = _loose(envs[0])
    outs = [env.reset(seed=3) for env in envs]
    _assert_same(outs[0], outs[1], "reset", loose)
    rng = np.random.default_rng(0)
    for k in range(STEPS):
        actions = _actions(rng, envs[0].action_space, k)
        if k % 40 == 20:  # an external force on some payloads, held for a while
            p = envs[0].unwrapped.params
            weight = p.payload_mass * p.gravity
            force = rng.normal(0.0, 0.1 * weight, (N, 3)) * (rng.random((N, 1)) < 0.5)
            for env in envs:
                env.unwrapped.core.external_force[:] = force
        outs = [env.step(actions) for env in envs]
        _assert_same(outs[0], outs[1], f"step {k}", loose)
        _assert_same(*(env.unwrapped.core.state for env in envs), f"state after step {k}", loose)
        _assert_same_state(*(env.unwrapped.core.state for env in envs), f"state after step {k}", loose)
    outs = [env.reset(options=None) for env in envs]
    _assert_same(outs[0], outs[1], "second reset", loose)


@pytest.mark.parametrize("case", CASES, ids=_ids)
def test_single_env_fast_equals_reference(case):
    env_id, kwargs, _ = case
    envs = [gym.make(env_id, fast=fast, **kwargs) for fast in (True, False)]
    loose = _loose(envs[0])
    rng = np.random.default_rng(1)
    for episode in range(3):
        outs = [env.reset(seed=episode) for env in envs]
        _assert_same(outs[0], outs[1], f"reset {episode}", loose)
        for k in range(STEPS):
            actions = _actions(rng, envs[0].action_space, k + episode)
            outs = [env.step(actions) for env in envs]
            for a, b in zip(outs[0], outs[1]):
                assert type(a) is type(b)
            _assert_same(outs[0], outs[1], f"episode {episode} step {k}", loose)
            if outs[0][2] or outs[0][3]:
                break


def test_fast_single_env_refuses_bad_actions_as_the_reference_does():
    env = gym.make("CraneGym/Crane1D-v0").unwrapped
    env.reset(seed=0)
    for bad in (np.array([np.nan], dtype=np.float32), np.array([np.inf]), np.array([0.1, 0.2])):
        with pytest.raises(ValueError, match="action must"):
            env.step(bad)


def test_fast_divergence_raises_with_the_state():
    env = gym.make("CraneGym/Crane1D-v0").unwrapped
    env.reset(seed=0)
    env.core.state[0, 3] = np.inf  # a blown-up state: the next step cannot be finite
    with pytest.raises(SimulationDivergedError, match="diverged at step 1 of crane 0"):
        env.step(np.array([0.0], dtype=np.float32))


@pytest.mark.parametrize("env_id", ["CraneGym/Crane1D-v0", "CraneGym/HoistCrane-v0"])
def test_a_large_batch_split_over_threads_equals_the_reference(env_id, monkeypatch):
    import crane_gym.fast

    monkeypatch.setattr(crane_gym.fast, "THREADS", 3)
    n = 3 * crane_gym.fast.MIN_ROWS_PER_THREAD + 5  # three uneven chunks
    envs = [
        gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", fast=f)
        for f in (True, False)
    ]
    loose = _loose(envs[0])
    outs = [env.reset(seed=1) for env in envs]
    _assert_same(outs[0], outs[1], "reset", loose)
    rng = np.random.default_rng(2)
    for k in range(30):
        actions = _actions(rng, envs[0].action_space, k)
        outs = [env.step(actions) for env in envs]
        _assert_same(outs[0], outs[1], f"step {k}", loose)
    # A crane that diverges in the last chunk is the one the error names.
    for env in envs:
        env.unwrapped.core.state[n - 2, :] = np.inf
    for env in envs:
        with np.errstate(all="ignore"), pytest.raises(SimulationDivergedError, match=f"of crane {n - 2}:"):
            env.step(np.zeros(envs[0].action_space.shape, dtype=np.float32))


#: The cranes whose kernel integrates a large batch stage by stage (``STAGE_LOOPS``).
STAGED = [
    (env_id, {"actuator": drive})
    for env_id in ("CraneGym/Crane1D-v0", "CraneGym/Crane2D-v0", "CraneGym/HoistCrane-v0")
    for drive in ("acceleration", "velocity", "force")
]


@pytest.mark.parametrize(
    "env_id, kwargs", STAGED, ids=[f"{e.split('/')[1]}-{k['actuator']}" for e, k in STAGED]
)
def test_a_crane_steps_the_same_in_a_batch_of_any_size(env_id, kwargs):
    """The stage-by-stage integration of a large batch (the kernel's ``STAGE_LOOPS`` cranes
    or more, vectorized) and the crane-by-crane one of a small batch give every crane the
    same result bit for bit: sub-env i of a vector env equals a single env seeded s + i."""
    vec = gym.make_vec(env_id, num_envs=4, vectorization_mode="vector_entry_point", **kwargs)
    n = vec.unwrapped.core.fast.module.STAGE_LOOPS + 4
    vec = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", **kwargs)
    singles = [gym.make(env_id, **kwargs) for _ in range(n)]
    obs, _ = vec.reset(seed=11)
    for i, env in enumerate(singles):
        assert np.array_equal(env.reset(seed=11 + i)[0], obs[i])
    rng = np.random.default_rng(4)
    live = set(range(n))  # cranes whose episode has not ended (the vector env autoresets)
    for k in range(120):
        actions = _actions(rng, vec.action_space, k)
        obs, reward, terminated, truncated, _ = vec.step(actions)
        for i in sorted(live):
            o, r, te, tr, _ = singles[i].step(actions[i])
            assert np.array_equal(o, obs[i]) and r == reward[i], (k, i)
            assert (te, tr) == (terminated[i], truncated[i]), (k, i)
            if te or tr:
                live.discard(i)
    assert live, "every episode ended: nothing compared at the end"


@pytest.mark.parametrize("fast", [True, False])
def test_the_info_fields_are_one_list(fast):
    """The single env, the vector env and the numpy reference give the info fields of
    ``crane_gym.fast.transfer.INFO_FIELDS``, in its order (the compiled output's rows are
    named by the same list)."""
    from crane_gym.fast.transfer import INFO_FIELDS, OUT_FIELDS

    assert set(INFO_FIELDS) <= set(OUT_FIELDS)
    env = gym.make("CraneGym/HoistCrane-v0", fast=fast)
    env.reset(seed=0)
    info = env.step(np.zeros(2, np.float32))[4]
    assert tuple(info) == INFO_FIELDS
    assert isinstance(info["settled"], bool) and isinstance(info["termination"], str)
    vec = gym.make_vec("CraneGym/HoistCrane-v0", 3, vectorization_mode="vector_entry_point", fast=fast)
    vec.reset(seed=0)
    info = vec.step(np.zeros((3, 2), np.float32))[4]
    assert set(INFO_FIELDS) <= set(info)
