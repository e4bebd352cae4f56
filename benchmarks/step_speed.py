"""Steps per second and memory of every crane env beside Gymnasium's CartPole, in one run.

Run: ``python benchmarks/step_speed.py [--quick] [--no-sb3]`` (prints tables; not part of the
test suite). Every figure is a median of ``--repeats`` windows, and every crane's figure is
divided by CartPole's measured the same way in turns with it (a shared machine's speed
drifts by as much as 2x over minutes):

* **single env**: ``gym.make(id)`` with its wrappers, random actions, ``reset()`` when an
  episode ends (``CartPole-v1`` the same way);
* **vector env** at 64, 1024 and 4096 sub-envs: ``gym.make_vec(id, n,
  vectorization_mode="vector_entry_point")``; the timed window straddles the time limit, so
  every sub-env's episode ends and autoresets inside it (the worst case: all at once);
  CartPole's vector env (``CartPoleVectorEnv``) under random actions, which end its episodes
  every few dozen steps;
* **memory**: the peak of Python allocations (``tracemalloc``) of building the 4096-crane
  vector env and stepping it, per crane;
* the MuJoCo cases (the ``mujoco`` backend, the flexible rope) step one crane at a time, so
  their vector figures are of 64 sub-envs over the first 20 steps, and their memory of 64;
* **SB3 PPO**: env-steps per second of ``PPO.learn`` (n_steps 128, batch 2048, 1 epoch,
  16 envs) through the batched adapter (:class:`agents.core_vec_env.CoreVecEnv`) and
  through ``make_vec_env`` (16 single envs), beside CartPole through ``make_vec_env``;
* **beside a MuJoCo env**: the MuJoCo cases' single env paired, in turns, with Gymnasium's
  ``InvertedDoublePendulum-v5`` (a MuJoCo env of about the same size, stepped the same way);
* **first step**: the time of the first ``gym.make`` + ``reset`` + ``step`` of each crane in
  a fresh process (numba's compilation, or loading it from its on-disk cache).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
import tracemalloc

import gymnasium as gym
import numpy as np

import crane_gym  # noqa: F401

#: (env id, gym.make kwargs) measured.
CASES = [
    ("CraneGym/Crane1D-v0", {"actuator": "acceleration"}),
    ("CraneGym/Crane1D-v0", {"actuator": "velocity"}),
    ("CraneGym/Crane1D-v0", {"actuator": "force"}),
    ("CraneGym/Crane2D-v0", {}),
    ("CraneGym/Crane2D-v0", {"preset": "paper002"}),
    ("CraneGym/HoistCrane-v0", {}),
    ("CraneGym/HoistCrane-v0", {"axes": 2}),
    ("CraneGym/PathPendulum-v0", {}),
    # The robust suite: the same cranes under conditions="robust" (crane_gym.conditions).
    ("CraneGym/Crane1DRobust-v0", {}),
    ("CraneGym/Crane2DRobust-v0", {}),
    ("CraneGym/HoistCraneRobust-v0", {}),
    ("CraneGym/Crane1DFlexible-v0", {}),
    ("CraneGym/Crane1D-v0", {"backend": "mujoco"}),
]
CARTPOLE = "CartPole-v1"
#: The MuJoCo env the MuJoCo cases are set beside.
MUJOCO_REFERENCE = "InvertedDoublePendulum-v5"


def _label(env_id: str, kwargs: dict) -> str:
    extra = ", ".join(f"{k}={v}" for k, v in kwargs.items())
    return env_id.split("/")[-1] + (f" ({extra})" if extra else "")


def _random_actions(space: gym.Space, count: int, rng: np.random.Generator) -> list:
    if isinstance(space, gym.spaces.Discrete):
        return list(rng.integers(0, space.n, count))
    if isinstance(space, gym.spaces.MultiDiscrete):
        return list(rng.integers(0, space.nvec, (count, *space.shape)))
    return list(rng.uniform(space.low, space.high, (count, *space.shape)).astype(space.dtype))


def single_rate(env_id: str, kwargs: dict, steps: int) -> float:
    """Steps/s of ``gym.make(env_id)`` under random actions, resetting at episode ends."""
    env = gym.make(env_id, **kwargs)
    env.reset(seed=0)
    actions = _random_actions(env.action_space, steps, np.random.default_rng(0))
    env.step(actions[0])  # compiled or loaded before the clock starts
    start = time.perf_counter()
    for a in actions:
        _, _, terminated, truncated, _ = env.step(a)
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - start)


def uses_mujoco(env_id: str, kwargs: dict) -> bool:
    """Whether a case steps MuJoCo (its backend, or the flexible rope, which only MuJoCo has)."""
    return kwargs.get("backend") == "mujoco" or "Flexible" in env_id


def vector_rate(env_id: str, kwargs: dict, num_envs: int, window: int, straddle: bool = True) -> float:
    """Env-steps/s of the native vector env over ``window`` steps that straddle the end of
    every sub-env's episode (CartPole, and with ``straddle=False``: the first ``window``)."""
    env = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point", **kwargs)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    limit = getattr(env.unwrapped, "core", None)
    lead = limit.max_steps - window // 2 if limit is not None and straddle else 0
    for a in _random_actions(env.action_space, lead, rng):
        env.step(a)
    actions = _random_actions(env.action_space, window, rng)
    start = time.perf_counter()
    for a in actions:
        env.step(a)
    return window * num_envs / (time.perf_counter() - start)


def memory_per_env(env_id: str, kwargs: dict, num_envs: int = 4096) -> float:
    """Peak Python allocations [bytes] per sub-env of building and stepping the vector env."""
    tracemalloc.start()
    env = gym.make_vec(env_id, num_envs=num_envs, vectorization_mode="vector_entry_point", **kwargs)
    env.reset(seed=0)
    for a in _random_actions(env.action_space, 10, np.random.default_rng(0)):
        env.step(a)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return peak / num_envs


def first_step(env_id: str, kwargs: dict) -> float:
    """Seconds of the first make + reset + step in a fresh process."""
    code = (
        "import time; t = time.perf_counter(); import gymnasium as gym, crane_gym; "
        f"e = gym.make({env_id!r}, **{kwargs!r}); e.reset(seed=0); e.step(e.action_space.sample()); "
        "print(time.perf_counter() - t)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return float(out.stdout.strip().splitlines()[-1])


def ppo_rate(make_venv, steps: int, *args, **kwargs) -> float:
    """Env-steps/s of SB3 PPO learning on the vector env ``make_venv(*args, **kwargs)``."""
    from stable_baselines3 import PPO

    venv = make_venv(*args, **kwargs)
    model = PPO("MlpPolicy", venv, n_steps=128, batch_size=2048, n_epochs=1, device="cpu", seed=0)
    model.learn(2048)  # warm-up
    start = time.perf_counter()
    model.learn(steps, reset_num_timesteps=False)
    return steps / (time.perf_counter() - start)


def median(repeats: int, fn, *args) -> float:
    """Median of ``fn(*args)`` over ``repeats`` calls."""
    return statistics.median(fn(*args) for _ in range(repeats))


def paired(repeats: int, crane, cart) -> tuple[float, float]:
    """Medians of ``crane()`` and ``cart()`` measured in turns, so that a drift of the
    machine's speed (a shared virtual machine's is large) affects both alike."""
    pairs = [(crane(), cart()) for _ in range(repeats)]
    return statistics.median(p[0] for p in pairs), statistics.median(p[1] for p in pairs)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer steps and sizes (a smoke run)")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--no-sb3", action="store_true", help="skip the SB3 PPO figures")
    parser.add_argument("--no-first-step", action="store_true", help="skip the first-step times")
    args = parser.parse_args()
    steps = 1000 if args.quick else 5000
    sizes = (64, 1024) if args.quick else (64, 1024, 4096)
    window = {64: 400, 1024: 100, 4096: 50}
    reps = 1 if args.quick else args.repeats
    print(f"machine: {os.cpu_count()} CPUs, Python {sys.version.split()[0]}, numpy {np.__version__}")

    def cart_single() -> float:
        return single_rate(CARTPOLE, {}, steps * 4)

    def cart_vector(n: int) -> float:
        return vector_rate(CARTPOLE, {}, n, window[n])

    head = ["env", "single [steps/s]", "x CartPole"]
    for n in sizes:
        head += [f"vector {n} [env-steps/s]", "x CartPole"]
    head.append("memory [KiB/crane]")
    print("\n| " + " | ".join(head) + " |\n|" + "---|" * len(head))
    carts: dict[str, list[float]] = {"single": []}
    for env_id, kwargs in CASES:
        # MuJoCo steps one crane at a time: a short window from the start, 64 sub-envs only.
        mujoco = uses_mujoco(env_id, kwargs)
        rate, cart = paired(
            reps,
            lambda e=env_id, k=kwargs, m=mujoco: single_rate(e, k, steps // (10 if m else 1)),
            cart_single,
        )
        carts["single"].append(cart)
        cells = [_label(env_id, kwargs), f"{rate:,.0f}", f"{rate / cart:.2f}"]
        for n in sizes:
            if mujoco and n > 64:
                cells += ["-", "-"]
                continue
            v, cart = paired(
                reps,
                lambda e=env_id, k=kwargs, n=n, m=mujoco: vector_rate(e, k, n, 20 if m else window[n], not m),
                lambda n=n: cart_vector(n),
            )
            carts.setdefault(str(n), []).append(cart)
            cells += [f"{v:,.0f}", f"{v / cart:.3f}"]
        mem = f"{memory_per_env(env_id, kwargs, 64 if mujoco else 4096) / 1024:.2f}"
        print("| " + " | ".join(cells + [mem]) + " |", flush=True)
    print(
        "\nCartPole-v1 beside them (each crane's ratio is to the CartPole measured in turns with it): "
        + "; ".join(f"{k} {min(v):,.0f}-{max(v):,.0f}" for k, v in carts.items())
    )

    print(f"\n| env | single [steps/s] | {MUJOCO_REFERENCE} [steps/s] | x {MUJOCO_REFERENCE} |")
    print("|---|---|---|---|")
    for env_id, kwargs in CASES:
        if not uses_mujoco(env_id, kwargs):
            continue
        rate, reference = paired(
            reps,
            lambda e=env_id, k=kwargs: single_rate(e, k, steps // 2),
            lambda: single_rate(MUJOCO_REFERENCE, {}, steps),
        )
        cells = (_label(env_id, kwargs), f"{rate:,.0f}", f"{reference:,.0f}", f"{rate / reference:.2f}")
        print("| " + " | ".join(cells) + " |", flush=True)

    if not args.no_first_step:
        print("\n| env | first make + reset + step in a fresh process [s] |\n|---|---|")
        for env_id, kwargs in CASES:
            print(f"| {_label(env_id, kwargs)} | {first_step(env_id, kwargs):.2f} |", flush=True)

    if not args.no_sb3:
        from stable_baselines3.common.env_util import make_vec_env

        from agents.core_vec_env import CoreVecEnv

        learn = 8192 if args.quick else 32768
        cart = ppo_rate(make_vec_env, learn, CARTPOLE, n_envs=16, seed=0)
        print(f"\nSB3 PPO, 16 envs: CartPole-v1 through make_vec_env {cart:,.0f} env-steps/s")
        print("\n| env | PPO via CoreVecEnv [env-steps/s] | x CartPole | PPO via make_vec_env | x CartPole |")
        print("|---|---|---|---|---|")
        for env_id, kwargs in CASES[:1] + CASES[3:4] + CASES[5:6]:
            adapter = ppo_rate(CoreVecEnv, learn, env_id, 16, kwargs)
            plain = ppo_rate(make_vec_env, learn, env_id, n_envs=16, seed=0, env_kwargs=kwargs)
            print(
                f"| {_label(env_id, kwargs)} | {adapter:,.0f} | {adapter / cart:.2f} | {plain:,.0f} | "
                f"{plain / cart:.2f} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
