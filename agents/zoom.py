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

An entry ``[i, s, j]`` measures ``o_i`` in the distance covered at the speed ``s`` over one
period of a pendulum as long as observation ``j`` (the rope length):
``tanh(o_i / (s T))`` with ``T = 2 pi sqrt(|o_j| / g)``. On a crane moving at its speed
limit ``s``, a transfer that coasts for a whole number of swing periods cancels the swing
its start excited; the move that is fastest changes its form where the distance passes a
whole number of ``s T``, a curve over distance and rope length that this feature turns
into fixed values of one input.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper

from crane_gym.models import CraneParams

#: Gravity [m/s^2] for the pendulum period of the ``[i, s, j]`` entries: the crane models'
#: default.
GRAVITY = CraneParams.gravity


def check_zoom(spec: Any) -> list[tuple]:
    """``spec`` as ``[(index, scale), ...]``, with ``(index, scale, period_index)`` for the
    entries given as ``[index, scale, period_index]``: a non-empty list of such entries,
    integer indices >= 0 and finite scales > 0 [the observation's unit, or that unit per
    second for a period entry], no entry listed twice (one observation may be listed at several
    scales: a coarse and a fine view); ValueError naming the bad entry otherwise."""
    if not isinstance(spec, (list, tuple)) or not spec:
        raise ValueError(f"obs_zoom must be a non-empty list of [index, scale] pairs, got {spec!r}")
    out: list[tuple] = []
    for entry in spec:
        ok = isinstance(entry, (list, tuple)) and len(entry) in (2, 3)
        index, scale, *period = entry if ok else (None, None)
        indices = [index, *period]
        if not ok or any(isinstance(i, bool) or not isinstance(i, int) or i < 0 for i in indices):
            raise ValueError(
                f"obs_zoom entries are [index >= 0, scale > 0] or [index, scale, period index >= 0], "
                f"got {entry!r}"
            )
        if (
            isinstance(scale, bool)
            or not isinstance(scale, (int, float))
            or not math.isfinite(scale)
            or scale <= 0
        ):
            raise ValueError(f"obs_zoom scale must be a finite number > 0, got {scale!r} in {entry!r}")
        item = (index, float(scale), *period)
        if item in out:
            raise ValueError(f"obs_zoom lists observation {index} at scale {float(scale)} twice")
        out.append(item)
    return out


def zoom(observation: np.ndarray, spec: list[tuple]) -> np.ndarray:
    """The observation (last axis) with ``tanh(o_i / s_i)`` appended for each ``(i, s_i)``,
    and ``tanh(o_i / (s_i T))``, ``T = 2 pi sqrt(|o_j| / g)``, for each ``(i, s_i, j)``."""
    obs = np.asarray(observation, dtype=np.float32)
    extra = []
    for i, scale, *period in spec:
        if period:
            # A zero length would make a zero period: floored, so the feature saturates
            # (or is 0 with o_i) rather than becoming NaN.
            length = np.maximum(np.abs(obs[..., period[0] : period[0] + 1]), 1e-9)
            scale = scale * 2.0 * np.pi * np.sqrt(length / GRAVITY)
        extra.append(np.tanh(obs[..., i : i + 1] / scale))
    return np.concatenate([obs, *extra], axis=-1).astype(np.float32)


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
        bad = [i for index, _, *period in self.spec for i in (index, *period) if i >= n]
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
