"""A policy that is exactly mirror-symmetric: the config's ``mirror``.

A crane on a straight rail has a mirror symmetry: reflect the rail (``x -> -x``) and the
trolley's position error, its speed, the rope angle and its rate change sign, the rope
length does not, and the reflected command drives the reflected crane exactly as the
command drives the crane. The time-optimal policy is therefore odd, ``pi(M s) = -pi(s)``,
and its value even, ``V(M s) = V(s)``. A plain network learns the two directions apart,
from separate samples, and what it learns for a -1.4 m move can differ from what it learns
for +1.4 m. :class:`MirrorPolicy` builds the symmetry in instead (the symmetrization of
equivariant RL: the group average of an unconstrained network): the action's mean is
``(a(s) - a(M s)) / 2`` and the value ``(v(s) + v(M s)) / 2`` with ``a`` and ``v`` SB3's own
actor and critic, so every sample trains both directions. The exploration noise (gSDE's
or the diagonal Gaussian's) is not mirrored; only the policy's mean and the value are.

The config names the observation entries that change sign (``mirror: [0, 1, 2, 3]`` on
Crane1D); every action entry changes sign with them. Entries that ``obs_zoom`` appends for
a listed entry change sign too (``tanh`` is odd). The network sees the normalized
observation, ``(o - mean) / std``, which commutes with the reflection only where the
sign-changing entries' mean is zero: :class:`MirroredRunningMeanStd` keeps the running
statistics of the observations and of their reflections together (a mean of exactly zero on
those entries, their variance about zero), so the policy is odd on the raw observation too.
``tests/test_mirror.py`` checks the crane's symmetry on the physics itself and the policy's
on its outputs.
"""

from __future__ import annotations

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
from stable_baselines3.common.vec_env import VecEnv, VecNormalize


def check_mirror(spec: Any) -> list[int]:
    """``spec`` as a sorted list of observation indices: a non-empty list of distinct
    integers >= 0; ValueError naming the bad entry otherwise."""
    if not isinstance(spec, (list, tuple)) or not spec:
        raise ValueError(f"mirror must be a non-empty list of observation indices, got {spec!r}")
    for index in spec:
        if isinstance(index, bool) or not isinstance(index, int) or index < 0:
            raise ValueError(f"mirror indices are integers >= 0, got {index!r} in {spec!r}")
    if len(set(spec)) != len(spec):
        raise ValueError(f"mirror lists an observation twice: {spec!r}")
    return sorted(spec)


def mirror_signs(spec: Any, obs_dim: int, zoom: list[tuple[int, float]] | None = None) -> list[float]:
    """The reflection of the policy's input as one sign per entry: -1 on the listed
    observations and on the ``obs_zoom`` features of listed ones (appended after the
    ``obs_dim`` raw entries, in the zoom's order), +1 elsewhere.

    Raises
    ------
    ValueError
        For a bad ``spec`` or an index past the observation's ``obs_dim`` entries.
    """
    indices = check_mirror(spec)
    bad = [i for i in indices if i >= obs_dim]
    if bad:
        raise ValueError(
            f"mirror index {bad[0]} is past the observation's {obs_dim} entries (0-{obs_dim - 1})"
        )
    signs = [-1.0 if i in indices else 1.0 for i in range(obs_dim)]
    signs += [-1.0 if i in indices else 1.0 for i, _ in zoom or []]
    return signs


class MirrorPolicy(ActorCriticPolicy):
    """SB3's actor-critic MLP policy, symmetrized over one reflection of its input.

    Parameters
    ----------
    *args, **kwargs
        :class:`~stable_baselines3.common.policies.ActorCriticPolicy`'s.
    mirror_signs : list of float
        One sign (+1 or -1) per input entry: the reflection ``M`` (:func:`mirror_signs`).
        Every action entry changes sign under it.
    """

    def __init__(self, *args: Any, mirror_signs: list[float], **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        n = int(self.observation_space.shape[0])
        if len(mirror_signs) != n or any(s not in (-1.0, 1.0) for s in mirror_signs):
            raise ValueError(
                f"mirror_signs must be {n} entries of +1 or -1 (one per input), got {mirror_signs!r}"
            )
        if not isinstance(self.action_dist, (DiagGaussianDistribution, StateDependentNoiseDistribution)):
            raise ValueError(
                f"MirrorPolicy needs a continuous (Box) action, got {type(self.action_dist).__name__}"
            )
        self.mirror_signs = [float(s) for s in mirror_signs]
        self.register_buffer("_signs", th.tensor(self.mirror_signs, dtype=th.float32))

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data["mirror_signs"] = self.mirror_signs
        return data

    def _latents(self, obs: th.Tensor) -> tuple[th.Tensor, th.Tensor, th.Tensor, th.Tensor]:
        """The actor's and critic's latents of ``obs`` and of its reflection, in one batch."""
        n = obs.shape[0]
        both = th.cat([obs, obs * self._signs], dim=0)
        features = self.extract_features(both)
        if self.share_features_extractor:
            latent_pi, latent_vf = self.mlp_extractor(features)
        else:
            pi_features, vf_features = features
            latent_pi = self.mlp_extractor.forward_actor(pi_features)
            latent_vf = self.mlp_extractor.forward_critic(vf_features)
        return latent_pi[:n], latent_pi[n:], latent_vf[:n], latent_vf[n:]

    def _mirrored_distribution(self, latent_pi: th.Tensor, latent_pi_mirrored: th.Tensor) -> Distribution:
        """The action distribution whose mean is the odd part of the actor's output."""
        mean = 0.5 * (self.action_net(latent_pi) - self.action_net(latent_pi_mirrored))
        if isinstance(self.action_dist, StateDependentNoiseDistribution):
            return self.action_dist.proba_distribution(mean, self.log_std, latent_pi)
        return self.action_dist.proba_distribution(mean, self.log_std)

    def _mirrored_value(self, latent_vf: th.Tensor, latent_vf_mirrored: th.Tensor) -> th.Tensor:
        return 0.5 * (self.value_net(latent_vf) + self.value_net(latent_vf_mirrored))

    def forward(self, obs: th.Tensor, deterministic: bool = False) -> tuple[th.Tensor, th.Tensor, th.Tensor]:
        latent_pi, latent_pi_m, latent_vf, latent_vf_m = self._latents(obs)
        distribution = self._mirrored_distribution(latent_pi, latent_pi_m)
        actions = distribution.get_actions(deterministic=deterministic)
        log_prob = distribution.log_prob(actions)
        actions = actions.reshape((-1, *self.action_space.shape))
        return actions, self._mirrored_value(latent_vf, latent_vf_m), log_prob

    def evaluate_actions(
        self, obs: th.Tensor, actions: th.Tensor
    ) -> tuple[th.Tensor, th.Tensor, th.Tensor | None]:
        latent_pi, latent_pi_m, latent_vf, latent_vf_m = self._latents(obs)
        distribution = self._mirrored_distribution(latent_pi, latent_pi_m)
        return (
            self._mirrored_value(latent_vf, latent_vf_m),
            distribution.log_prob(actions),
            distribution.entropy(),
        )

    def get_distribution(self, obs: th.Tensor) -> Distribution:
        latent_pi, latent_pi_m, _, _ = self._latents(obs)
        return self._mirrored_distribution(latent_pi, latent_pi_m)

    def predict_values(self, obs: th.Tensor) -> th.Tensor:
        _, _, latent_vf, latent_vf_m = self._latents(obs)
        return self._mirrored_value(latent_vf, latent_vf_m)


class MirroredRunningMeanStd(RunningMeanStd):
    """SB3's running mean and variance, of each batch together with its reflection: the
    entries whose ``signs`` are -1 keep a mean of exactly zero and the variance about zero
    (their mean square), the others their own statistics.

    Parameters
    ----------
    signs : list of float
        One sign (+1 or -1) per observation entry (:func:`mirror_signs`).
    """

    def __init__(self, signs: list[float], epsilon: float = 1e-4) -> None:
        super().__init__(epsilon=epsilon, shape=(len(signs),))
        self.flipped = np.asarray(signs) < 0

    def update(self, arr: np.ndarray) -> None:
        batch = np.asarray(arr, dtype=np.float64)
        mean = batch.mean(axis=0)
        var = batch.var(axis=0)
        var[self.flipped] = np.mean(np.square(batch[:, self.flipped]), axis=0)
        mean[self.flipped] = 0.0
        self.update_from_moments(mean, var, batch.shape[0])


def mirror_normalizer(venv: VecEnv, signs: list[float]) -> None:
    """Give ``venv``'s observation normalization (if it has one, fresh) the statistics of
    :class:`MirroredRunningMeanStd`."""
    while not isinstance(venv, VecNormalize) and hasattr(venv, "venv"):
        venv = venv.venv
    if isinstance(venv, VecNormalize) and venv.norm_obs:
        if venv.obs_rms.count > 1:
            raise ValueError(
                "mirror_normalizer replaces a fresh normalizer's statistics, not ones already gathered"
            )
        venv.obs_rms = MirroredRunningMeanStd(signs)
