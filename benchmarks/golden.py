"""Golden trajectories: what every crane x drive x backend x condition does on fixed seeds
and fixed actions, recorded once, so that a refactor of the physics or the step can be shown
to keep behaviour (``tests/test_golden.py`` replays them).

Each case is an env (an id and its keyword arguments) and two episodes on fixed seeds. The
first episode's actions are drawn from a seeded generator as a smooth random signal (a
first-order filter of uniform noise, so the cranes move and swing rather than chatter), the
second's are those of a classical controller that settles the crane (``lqr``; paper 002's
feedback on its gantry, paper 003's input on the path pendulum), so both endings are
covered. Both are stored with the trajectory and the replay feeds the stored actions, so
the golden file depends on the env alone. Per step it keeps the observation, the reward, the two flags, every
numeric info field and every ``state_dict()`` entry, in float64.

Usage::

    python benchmarks/golden.py --out tests/golden/trajectories.npz   # record
    python benchmarks/golden.py --check tests/golden/trajectories.npz # compare, print the worst
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import crane_gym  # noqa: F401  (registers the ids)

#: Steps of each episode at most.
STEPS = 300
#: The seeds of each case's two episodes: random actions, then a controller's.
SEEDS = (3, 4)
#: The controllers the second episode's actions come from, the first that covers the env.
CONTROLLERS = ("lqr", "partial_state_feedback", "residual_vibration_input")

DRIVES = ("acceleration", "velocity", "force")
#: (name, env id, keyword arguments) of every case.
CASES: list[tuple[str, str, dict[str, Any]]] = [
    *[
        (f"crane1d-{a}", "CraneGym/Crane1D-v0", {"actuator": a})
        for a in ("acceleration", "velocity", "force")
    ],
    ("crane1d-force-mujoco", "CraneGym/Crane1D-v0", {"actuator": "force", "backend": "mujoco"}),
    ("crane1d-acceleration-mujoco", "CraneGym/Crane1D-v0", {"backend": "mujoco"}),
    *[
        (f"crane2d-{a}", "CraneGym/Crane2D-v0", {"actuator": a})
        for a in ("acceleration", "velocity", "force")
    ],
    ("crane2d-force-mujoco", "CraneGym/Crane2D-v0", {"actuator": "force", "backend": "mujoco"}),
    ("gantry-torque", "CraneGym/Crane2D-v0", {"preset": "paper002"}),
    ("gantry-torque-mujoco", "CraneGym/Crane2D-v0", {"preset": "paper002", "backend": "mujoco"}),
    *[
        (f"hoist-{a}", "CraneGym/HoistCrane-v0", {"actuator": a})
        for a in ("acceleration", "velocity", "force")
    ],
    ("hoist-acceleration-mujoco", "CraneGym/HoistCrane-v0", {"backend": "mujoco"}),
    ("hoist2d-acceleration", "CraneGym/HoistCrane-v0", {"axes": 2}),
    ("hoist2d-force", "CraneGym/HoistCrane-v0", {"axes": 2, "actuator": "force"}),
    ("path", "CraneGym/PathPendulum-v0", {}),
    ("flexible", "CraneGym/Crane1DFlexible-v0", {}),
    ("crane1d-robust", "CraneGym/Crane1DRobust-v0", {}),
    ("crane2d-robust", "CraneGym/Crane2DRobust-v0", {}),
    ("hoist-robust", "CraneGym/HoistCraneRobust-v0", {}),
    ("crane1d-robust-acceleration", "CraneGym/Crane1D-v0", {"conditions": "robust"}),
]


def actions_for(space: gym.spaces.Box, seed: int, steps: int = STEPS) -> np.ndarray:
    """A smooth random action signal in ``space`` (steps, dim), from ``seed`` alone."""
    rng = np.random.default_rng(seed)
    noise = rng.uniform(-1.0, 1.0, size=(steps, space.shape[0]))
    out = np.empty_like(noise)
    value = np.zeros(space.shape[0])
    for k in range(steps):
        value = 0.9 * value + 0.35 * noise[k]
        out[k] = value
    return np.clip(out, space.low, space.high).astype(np.float32)


def _controller(env: gym.Env) -> Any:
    import baselines

    for name in CONTROLLERS:
        try:
            return baselines.make(name, env)
        except ValueError:
            continue
    raise ValueError(f"no controller of {CONTROLLERS} covers {env.unwrapped!r}")


def _numeric(info: dict[str, Any]) -> dict[str, float]:
    return {
        k: float(v)
        for k, v in info.items()
        if isinstance(v, (int, float, bool, np.integer, np.floating)) and not isinstance(v, str)
    }


def run_case(
    env_id: str, kwargs: dict[str, Any], actions: dict[int, np.ndarray] | None = None
) -> dict[str, Any]:
    """Both episodes of a case: ``{seed: {"actions", "obs", "reward", "terminated",
    "truncated", "info": {field: array}, "state": {field: array}}}``; with ``actions``
    (by seed) those are fed, else :func:`actions_for` draws them."""
    env = gym.make(env_id, **kwargs)
    out = {}
    try:
        for seed in SEEDS:
            policy = None
            if actions is not None:
                acts = actions[seed]
            elif seed == SEEDS[0]:
                acts = actions_for(env.action_space, seed)
            else:
                policy = _controller(env)
                acts = np.zeros((STEPS, env.action_space.shape[0]), dtype=np.float32)
            obs, info = env.reset(seed=seed)
            rec: dict[str, Any] = {"obs": [obs], "reward": [], "terminated": [], "truncated": []}
            infos, states = [_numeric(info)], [env.unwrapped.state_dict()]
            used = 0
            for a in acts:
                if policy is not None:
                    a[:] = policy.predict(obs, episode_start=np.array([used == 0]))[0]
                obs, reward, terminated, truncated, info = env.step(a)
                used += 1
                rec["obs"].append(obs)
                rec["reward"].append(reward)
                rec["terminated"].append(terminated)
                rec["truncated"].append(truncated)
                infos.append(_numeric(info))
                states.append(env.unwrapped.state_dict())
                if terminated or truncated:
                    break
            rec = {k: np.asarray(v, dtype=np.float64) for k, v in rec.items()}
            rec["actions"] = np.asarray(acts[:used])
            keys = sorted(set().union(*infos))
            rec["info"] = {k: np.array([i.get(k, np.nan) for i in infos]) for k in keys}
            rec["state"] = {k: np.array([s[k] for s in states]) for k in states[0]}
            out[seed] = rec
    finally:
        env.close()
    return out


def _flatten(name: str, result: dict[str, Any]) -> dict[str, np.ndarray]:
    flat = {}
    for seed, rec in result.items():
        for key, value in rec.items():
            if isinstance(value, dict):
                for field, arr in value.items():
                    flat[f"{name}/{seed}/{key}/{field}"] = arr
            else:
                flat[f"{name}/{seed}/{key}"] = value
    return flat


def record(path: Path) -> None:
    """Run every case and write the archive (and the case list beside it, as JSON)."""
    from tqdm.auto import tqdm

    arrays = {}
    for name, env_id, kwargs in tqdm(CASES, desc="golden trajectories", unit="case"):
        arrays.update(_flatten(name, run_case(env_id, kwargs)))
    arrays["cases"] = np.array(json.dumps(CASES))
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(path, **arrays)
    print(f"wrote {len(CASES)} cases, {len(arrays)} arrays to {path}")


def load(path: Path) -> tuple[list, dict[str, np.ndarray]]:
    """The recorded cases and the archive's arrays."""
    with np.load(path) as data:
        arrays = {k: data[k] for k in data.files}
    return json.loads(str(arrays.pop("cases"))), arrays


def compare(
    name: str, env_id: str, kwargs: dict[str, Any], arrays: dict[str, np.ndarray]
) -> dict[str, float]:
    """Replay a case on the recorded actions; the largest absolute difference of each kind
    of signal (``inf`` where the lengths or the fields differ). The payload's velocity among
    the ``state_dict()`` entries is its own kind, ``payload_velocity``: it comes from
    :mod:`crane_gym.fast.kinematics` (the polynomial sine and cosine) on every crane."""
    actions = {seed: arrays[f"{name}/{seed}/actions"] for seed in SEEDS}
    fresh = _flatten(name, run_case(env_id, kwargs, actions))
    mine = {k: v for k, v in arrays.items() if k.startswith(f"{name}/")}
    worst: dict[str, float] = {}
    for key in sorted(set(mine) | set(fresh)):
        kind, field = key.split("/")[2], key.split("/")[-1]
        if kind == "state" and field.startswith("payload_") and field.endswith("_dot"):
            kind = "payload_velocity"
        a, b = mine.get(key), fresh.get(key)
        if a is None or b is None or a.shape != b.shape:
            diff = np.inf
        else:
            both_nan = np.isnan(a) & np.isnan(b)
            diff = float(np.max(np.where(both_nan, 0.0, np.abs(a - b)), initial=0.0))
            if np.isnan(diff):
                diff = np.inf
        worst[kind] = max(worst.get(kind, 0.0), diff)
    return worst


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--out", type=Path, help="record the golden trajectories to this .npz")
    group.add_argument("--check", type=Path, help="replay the golden trajectories of this .npz")
    args = parser.parse_args(argv)
    if args.out is not None:
        record(args.out)
        return 0
    cases, arrays = load(args.check)
    bad = 0
    for name, env_id, kwargs in cases:
        worst = compare(name, env_id, kwargs, arrays)
        flag = "" if all(v == 0.0 for v in worst.values()) else "  <- differs"
        bad += bool(flag)
        print(f"{name:32s} " + " ".join(f"{k}={v:.1e}" for k, v in worst.items()) + flag)
    print(f"{len(cases) - bad} of {len(cases)} cases bit-identical")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
