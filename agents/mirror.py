"""A policy that is exactly mirror-symmetric: the config's ``mirror``.

A crane on a straight rail has a mirror symmetry: reflect the rail (``x -> -x``) and the
trolley's position error, its speed, the rope angle and its rate change sign, the rope
length does not, and the reflected command drives the reflected crane exactly as the
command drives the crane. The time-optimal policy is therefore odd, ``pi(M s) = -pi(s)``,
and its value even, ``V(M s) = V(s)``. A plain network learns the two directions apart,
from separate samples, and what it learns for a -1.4 m move can differ from what it learns
for +1.4 m. :class:`MirrorPolicy` builds the symmetry in instead (the symmetrization of
equivariant RL: the average of an unconstrained network over the symmetry group): for one
reflection the action's mean is ``(a(s) + A a(M s)) / 2`` and the value
``(v(s) + v(M s)) / 2``, with ``a`` and ``v`` SB3's own actor and critic and ``A`` the
reflection of the action, so every sample trains both directions. Several reflections that
commute (a crane's two rails, say) give the average over all their combinations. The
exploration noise (gSDE's or the diagonal Gaussian's) is not mirrored; only the policy's
mean and the value are.

The config lists the reflections, each with the observation and action entries that change
sign under it (``mirror: [{obs: [0, 1, 2, 3], action: [0]}]`` on Crane1D). Entries that
``obs_zoom`` appends for a listed observation change sign too (``tanh`` is odd). The
network sees the normalized observation, ``(o - mean) / std``, which commutes with a
reflection only where the sign-changing entries' mean is zero:
:class:`MirroredRunningMeanStd` keeps the running statistics of the observations and of
their reflections together (a mean of exactly zero on those entries, their variance about
zero), so the policy is symmetric on the raw observation too. ``tests/test_mirror.py``
checks each crane's symmetry on its physics and the policy's on its outputs. A crane in the
robust suite's wind is not symmetric (the wind blows one way), and the trainer refuses
``mirror`` there.
"""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np
import torch as th
from stable_baselines3.common.distributions import (
    DiagGaussianDistribution,
    Distribution,
    StateDependentNoiseDistribution,
)
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.running_mean_std import RunningMeanStd
from stable_baselines3.common.vec_env import VecEnv, unwrap_vec_normalize

#: The most reflections one config may list (the policy evaluates 2**n copies of its input).
MAX_REFLECTIONS = 3


def _indices(value: Any, what: str, entry: Any) -> list[int]:
    if not isinstance(value, (list, tuple)):
        raise ValueError(f"mirror {what} must be a list of indices, got {value!r} in {entry!r}")
    for index in value:
        if isinstance(index, bool) or not isinstance(index, int) or index < 0:
            raise ValueError(f"mirror {what} indices are integers >= 0, got {index!r} in {entry!r}")
    if len(set(value)) != len(value):
        raise ValueError(f"mirror {what} lists an index twice: {entry!r}")
    return sorted(value)


def check_mirror(spec: Any) -> list[tuple[list[int], list[int]]]:
    """``spec`` as ``[(obs_indices, action_indices), ...]``: a non-empty list of at most
    :data:`MAX_REFLECTIONS` dicts ``{obs: [...], action: [...]}`` of distinct integers >= 0,
    each reflection changing the sign of some observation; ValueError naming the bad entry
    otherwise."""
    if not isinstance(spec, (list, tuple)) or not spec:
        raise ValueError(
            f"mirror must be a non-empty list of {{obs: [...], action: [...]}} reflections, got {spec!r}"
        )
    if len(spec) > MAX_REFLECTIONS:
        raise ValueError(f"mirror lists {len(spec)} reflections; at most {MAX_REFLECTIONS} are allowed")
    out = []
    for entry in spec:
        if not isinstance(entry, dict) or set(entry) != {"obs", "action"}:
            raise ValueError(f"mirror reflections are {{obs: [...], action: [...]}}, got {entry!r}")
        obs = _indices(entry["obs"], "obs", entry)
        if not obs:
            raise ValueError(f"a mirror reflection changes the sign of some observation, got {entry!r}")
        out.append((obs, _indices(entry["action"], "action", entry)))
    if len({(tuple(o), tuple(a)) for o, a in out}) != len(out):
        raise ValueError(f"mirror lists a reflection twice: {spec!r}")
    return out


def mirror_signs(
    spec: Any, obs_dim: int, action_dim: int, zoom: list[tuple] | None = None
) -> list[list[list[float]]]:
    """Each reflection as ``[obs_signs, action_signs]``, one sign per entry: -1 on the listed
    entries and on the ``obs_zoom`` features of listed observations (appended after the
    ``obs_dim`` raw entries, in the zoom's order), +1 elsewhere.

    Raises
    ------
    ValueError
        For a bad ``spec`` or an index past the observation's or the action's entries.
    """
    out = []
    for obs, action in check_mirror(spec):
        for what, indices, n in (("obs", obs, obs_dim), ("action", action, action_dim)):
            bad = [i for i in indices if i >= n]
            if bad:
                raise ValueError(f"mirror {what} index {bad[0]} is past the {what}'s {n} entries (0-{n - 1})")
        obs_signs = [-1.0 if i in obs else 1.0 for i in range(obs_dim)]
        obs_signs += [-1.0 if i in obs else 1.0 for i, _ in zoom or []]
        out.append([obs_signs, [-1.0 if i in action else 1.0 for i in range(action_dim)]])
    return out


def group(reflections: list[list[list[float]]]) -> tuple[np.ndarray, np.ndarray]:
    """The observation and action signs of every combination of the reflections (the
    identity first): arrays of ``2**k`` rows."""
    chosen = np.array(list(itertools.product((False, True), repeat=len(reflections))))[:, :, None]
    signs = []
    for part in (0, 1):
        flips = np.array([r[part] for r in reflections], dtype=np.float64)  # (k, entries)
        signs.append(np.prod(np.where(chosen, flips[None], 1.0), axis=1))
    return signs[0], signs[1]


class MirrorPolicy(ActorCriticPolicy):
    """SB3's actor-critic MLP policy, averaged over the group of its input's reflections.

    Parameters
    ----------
    *args, **kwargs
        :class:`~stable_baselines3.common.policies.ActorCriticPolicy`'s.
    mirror_signs : list
        The reflections, each ``[obs_signs, action_signs]`` of +1 and -1, one per input and
        one per action entry (:func:`mirror_signs`).
    """

    def __init__(self, *args: Any, mirror_signs: list[list[list[float]]], **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        n, m = int(self.observation_space.shape[0]), int(self.action_space.shape[0])
        ok = isinstance(mirror_signs, list) and 0 < len(mirror_signs) <= MAX_REFLECTIONS
        for reflection in mirror_signs if ok else []:
            ok = ok and len(reflection) == 2 and len(reflection[0]) == n and len(reflection[1]) == m
            ok = ok and all(s in (-1.0, 1.0) for s in [*reflection[0], *reflection[1]])
        if not ok:
            raise ValueError(
                f"mirror_signs must be 1-{MAX_REFLECTIONS} reflections [obs_signs, action_signs] of "
                f"+1 or -1, {n} and {m} of them, got {mirror_signs!r}"
            )
        if not isinstance(self.action_dist, (DiagGaussianDistribution, StateDependentNoiseDistribution)):
            raise ValueError(
                f"MirrorPolicy needs a continuous (Box) action, got {type(self.action_dist).__name__}"
            )
        self.mirror_signs = [[[float(s) for s in part] for part in r] for r in mirror_signs]
        obs, act = group(self.mirror_signs)
        self.register_buffer("_obs_signs", th.tensor(obs, dtype=th.float32))
        self.register_buffer("_action_signs", th.tensor(act, dtype=th.float32))

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data["mirror_signs"] = self.mirror_signs
        return data

    def _latents(self, obs: th.Tensor) -> tuple[th.Tensor, th.Tensor]:
        """The actor's and critic's latents of ``obs`` under every group element, shaped
        ``(elements, batch, features)``, in one pass."""
        g, n = self._obs_signs.shape[0], obs.shape[0]
        every = (obs.unsqueeze(0) * self._obs_signs.unsqueeze(1)).reshape(g * n, -1)
        features = self.extract_features(every)
        if self.share_features_extractor:
            latent_pi, latent_vf = self.mlp_extractor(features)
        else:
            pi_features, vf_features = features
            latent_pi = self.mlp_extractor.forward_actor(pi_features)
            latent_vf = self.mlp_extractor.forward_critic(vf_features)
        return latent_pi.reshape(g, n, -1), latent_vf.reshape(g, n, -1)

    def _distribution(self, latent_pi: th.Tensor) -> Distribution:
        """The action distribution whose mean is the actor's output averaged over the group
        (each element's action reflected back); the noise is the identity's."""
        mean = (self.action_net(latent_pi) * self._action_signs.unsqueeze(1)).mean(dim=0)
        if isinstance(self.action_dist, StateDependentNoiseDistribution):
            return self.action_dist.proba_distribution(mean, self.log_std, latent_pi[0])
        return self.action_dist.proba_distribution(mean, self.log_std)

    def _value(self, latent_vf: th.Tensor) -> th.Tensor:
        return self.value_net(latent_vf).mean(dim=0)

    def forward(self, obs: th.Tensor, deterministic: bool = False) -> tuple[th.Tensor, th.Tensor, th.Tensor]:
        latent_pi, latent_vf = self._latents(obs)
        distribution = self._distribution(latent_pi)
        actions = distribution.get_actions(deterministic=deterministic)
        log_prob = distribution.log_prob(actions)
        actions = actions.reshape((-1, *self.action_space.shape))
        return actions, self._value(latent_vf), log_prob

    def evaluate_actions(
        self, obs: th.Tensor, actions: th.Tensor
    ) -> tuple[th.Tensor, th.Tensor, th.Tensor | None]:
        latent_pi, latent_vf = self._latents(obs)
        distribution = self._distribution(latent_pi)
        return self._value(latent_vf), distribution.log_prob(actions), distribution.entropy()

    def get_distribution(self, obs: th.Tensor) -> Distribution:
        return self._distribution(self._latents(obs)[0])

    def predict_values(self, obs: th.Tensor) -> th.Tensor:
        return self._value(self._latents(obs)[1])


class MirroredRunningMeanStd(RunningMeanStd):
    """SB3's running mean and variance, of each batch together with its reflections: the
    entries whose sign some reflection changes keep a mean of exactly zero and the variance
    about zero (their mean square), the others their own statistics.

    Parameters
    ----------
    flipped : list of bool
        One per observation entry: whether some reflection changes its sign.
    """

    def __init__(self, flipped: list[bool], epsilon: float = 1e-4) -> None:
        super().__init__(epsilon=epsilon, shape=(len(flipped),))
        self.flipped = np.asarray(flipped, dtype=bool)

    def update(self, arr: np.ndarray) -> None:
        batch = np.asarray(arr, dtype=np.float64)
        mean = batch.mean(axis=0)
        var = batch.var(axis=0)
        var[self.flipped] = np.mean(np.square(batch[:, self.flipped]), axis=0)
        mean[self.flipped] = 0.0
        self.update_from_moments(mean, var, batch.shape[0])


def mirror_normalizer(venv: VecEnv, reflections: list[list[list[float]]]) -> None:
    """Give ``venv``'s observation normalization (if it has one; a fresh one) the statistics
    of :class:`MirroredRunningMeanStd` for these reflections (:func:`mirror_signs`)."""
    normalizer = unwrap_vec_normalize(venv)
    if normalizer is not None and normalizer.norm_obs:
        if normalizer.obs_rms.count > 1:
            raise ValueError(
                "mirror_normalizer replaces a fresh normalizer's statistics, not ones already gathered"
            )
        obs, _ = group(reflections)
        normalizer.obs_rms = MirroredRunningMeanStd(list((obs < 0).any(axis=0)))


def mirror_model(spec: Any, ctx: Any, kwargs: dict[str, Any]) -> type:
    """The ``mirror`` knob (:data:`agents.knobs.KNOBS`): :class:`MirrorPolicy`, with its
    reflections of the training env's observation (and its ``obs_zoom`` features) added to the
    constructor's ``policy_kwargs`` and the normalization's statistics kept symmetric
    (:func:`mirror_normalizer`). ValueError where the crane's conditions blow wind, whose fixed
    direction no reflection of the rail preserves."""
    from agents.obs_zoom import check_zoom

    conditions, config, venv = ctx.eval_env.unwrapped.conditions, ctx.config, ctx.venv
    wind = None if conditions is None else conditions.wind
    if wind is not None and (wind.speed or wind.gust):
        raise ValueError(
            f"mirror: {ctx.env_id}'s conditions blow wind ({wind.speed} m/s, gusts {wind.gust} m/s) along a "
            "fixed direction, so the crane is not symmetric under a reflection of its rail"
        )
    zoom = check_zoom(config["obs_zoom"]) if config.get("obs_zoom") else []
    raw = int(venv.observation_space.shape[0]) - len(zoom)
    signs = mirror_signs(spec, raw, int(venv.action_space.shape[0]), zoom)
    mirror_normalizer(venv, signs)
    kwargs["policy_kwargs"]["mirror_signs"] = signs
    return MirrorPolicy
