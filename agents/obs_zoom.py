"""A magnified view of chosen observations near zero, for the policy: the config's
``obs_zoom``.

A settling task asks for precision at the target: the crane env settles within 0.01 m and
0.01 m/s, while the distances run to 3 m. Under the running normalization the last
centimetres are a few hundredths of an input's scale, so the policy's gain there has to be
learned from differences that its inputs barely show. ``obs_zoom`` appends, for each listed
observation ``o_i`` with a scale ``s_i``, the feature ``tanh(o_i / s_i)``: linear with a
slope of ``1 / s_i`` within about ``s_i`` of zero and saturating at +-1 beyond it. The
observation itself stays as it is; the env, its reward and its observation space are not
changed, and the same transform runs wherever the agent acts (training, evaluation,
:func:`agents.load_pretrained`).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper

from crane_gym.checks import in_range


def check_zoom(spec: Any) -> list[tuple]:
    """``spec`` as ``[(index, scale), ...]``: a non-empty list of ``[index, scale]`` pairs,
    integer indices >= 0 and finite scales > 0 [the observation's unit], no pair listed twice
    (one observation may be listed at several scales: a coarse and a fine view); ValueError
    naming the bad entry otherwise."""
    if not isinstance(spec, (list, tuple)) or not spec:
        raise ValueError(f"obs_zoom must be a non-empty list of [index, scale] pairs, got {spec!r}")
    out: list[tuple] = []
    for entry in spec:
        ok = isinstance(entry, (list, tuple)) and len(entry) == 2
        index, scale = entry if ok else (None, None)
        if not ok or isinstance(index, bool) or not isinstance(index, int) or index < 0:
            raise ValueError(f"obs_zoom entries are [index >= 0, scale > 0], got {entry!r}")
        in_range("obs_zoom scale", scale, 0, low_open=True, where=f" in {entry!r}")
        item = (index, float(scale))
        if item in out:
            raise ValueError(f"obs_zoom lists observation {index} at scale {float(scale)} twice")
        out.append(item)
    return out


def zoom(observation: np.ndarray, spec: list[tuple]) -> np.ndarray:
    """The observation (last axis) with ``tanh(o_i / s_i)`` appended for each ``(i, s_i)``."""
    obs = np.asarray(observation, dtype=np.float32)
    extra = [np.tanh(obs[..., i : i + 1] / scale) for i, scale in spec]
    return np.concatenate([obs, *extra], axis=-1).astype(np.float32)


def zoom_transform(spec: Any) -> Any:
    """The knob's observation transform (:data:`agents.knobs.KNOBS`): :func:`zoom` with ``spec``."""
    spec = check_zoom(spec)
    return lambda observation: zoom(observation, spec)


def zoom_env(venv: VecEnv, spec: Any, ctx: Any) -> VecZoom:
    """The knob's training env: ``venv`` under :class:`VecZoom`."""
    return VecZoom(venv, spec)


class VecZoom(VecEnvWrapper):
    """:func:`zoom` on a vector env's observations, the final ones of ended episodes
    (``infos[k]["terminal_observation"]``, which PPO bootstraps from) included.

    Raises
    ------
    ValueError
        For a bad ``spec``, or an index past the observation's length.
    """

    def __init__(self, venv: VecEnv, spec: Any) -> None:
        self.spec = check_zoom(spec)
        space = venv.observation_space
        if not isinstance(space, spaces.Box) or len(space.shape) != 1:
            raise ValueError(f"obs_zoom needs a flat Box observation, got {space}")
        n = space.shape[0]
        bad = [index for index, _ in self.spec if index >= n]
        if bad:
            raise ValueError(f"obs_zoom index {bad[0]} is past the observation's {n} entries (0-{n - 1})")
        k = len(self.spec)
        low = np.concatenate([space.low, -np.ones(k)]).astype(np.float32)
        high = np.concatenate([space.high, np.ones(k)]).astype(np.float32)
        super().__init__(venv, observation_space=spaces.Box(low, high, dtype=np.float32))

    def reset(self) -> np.ndarray:
        return zoom(self.venv.reset(), self.spec)

    def step_wait(self):
        obs, rewards, dones, infos = self.venv.step_wait()
        for info in infos:
            if "terminal_observation" in info:
                info["terminal_observation"] = zoom(info["terminal_observation"], self.spec)
        return zoom(obs, self.spec), rewards, dones, infos
