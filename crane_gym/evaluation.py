"""One evaluation path for every policy: RL agents and classical controllers alike."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Protocol

import gymnasium as gym
import numpy as np

from crane_gym.metrics import METRIC_NAMES, METRIC_UNITS, episode_metrics, summarize

SIGNALS = ("position_error", "trolley_speed", "swing_angle", "swing_amplitude")


class Policy(Protocol):
    """Anything with Stable-Baselines3's ``predict`` (its ``PolicyPredictor`` protocol)."""

    def predict(
        self,
        observation: np.ndarray,
        state: Any = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, Any]: ...


@dataclass
class Evaluation:
    """Result of :func:`evaluate`.

    Parameters
    ----------
    episodes : list of dict
        Per-episode metrics (:func:`crane_gym.metrics.episode_metrics`), the policy's compute
        per period (:func:`compute_metrics`) and what it reports of the episode
        (:func:`policy_episode_info`), plus ``seed`` and the task drawn at reset.
    summary : dict
        Means and standard deviations over the episodes.
    trajectories : list of dict of ndarray
        Per episode: ``time``, the info signals, every ``state_dict()`` entry, ``action``,
        ``reward`` and ``compute`` (seconds per ``predict`` call).
    """

    episodes: list[dict[str, Any]]
    summary: dict[str, float]
    trajectories: list[dict[str, np.ndarray]] = field(repr=False)


def _as_list(options: dict | list | None, n: int) -> list[dict | None]:
    if options is None or isinstance(options, dict):
        return [options] * n
    options = list(options)
    if len(options) != n:
        raise ValueError(f"options list must have n_episodes={n} entries, got {len(options)}")
    return options


class _Normalized:
    """``policy`` fed observations normalized by ``normalizer`` (its training statistics,
    frozen)."""

    def __init__(self, policy: Any, normalizer: Any) -> None:
        self.policy, self.normalizer = policy, normalizer

    def predict(self, observation: Any, **kwargs: Any) -> Any:
        obs = np.asarray(self.normalizer.normalize_obs(np.asarray(observation, dtype=np.float32)))
        return self.policy.predict(obs.astype(np.float32), **kwargs)


def run_episode(policy: Policy, env: gym.Env, seed: int | None, options: dict | None) -> tuple[dict, dict]:
    """Roll out one episode, deterministic actions.

    Parameters
    ----------
    policy : Policy
        Anything with SB3's ``predict(obs, state=, episode_start=, deterministic=)``.
    env : gymnasium.Env
        A crane env (its ``unwrapped`` has ``state_dict()``).
    seed : int or None
        The reset's seed.
    options : dict or None
        The reset's options (the task).

    Returns
    -------
    trajectory : dict of ndarray
        ``time`` and the info signals, every ``state_dict()`` entry, ``action``, ``reward``,
        ``compute`` (seconds per ``predict``), ``success`` and ``termination``.
    reset_info : dict
        The info of the reset (the task drawn under ``task``).
    """
    obs, reset_info = env.reset(seed=seed, options=options)
    base = env.unwrapped
    rec: dict[str, list] = {k: [v] for k, v in base.state_dict().items()}
    for name in SIGNALS:
        rec[name] = [float(reset_info[name])]
    rec["action"], rec["reward"], rec["compute"] = [], [], []
    state, start = None, np.ones((1,), dtype=bool)
    terminated = truncated = False
    while not (terminated or truncated):
        tic = time.perf_counter()
        action, state = policy.predict(obs, state=state, episode_start=start, deterministic=True)
        rec["compute"].append(time.perf_counter() - tic)
        start = np.zeros((1,), dtype=bool)
        obs, reward, terminated, truncated, info = env.step(action)
        for k, v in base.state_dict().items():
            rec[k].append(v)
        for name in SIGNALS:
            rec[name].append(float(info[name]))
        rec["action"].append(np.asarray(action, dtype=float).ravel())
        rec["reward"].append(float(reward))
    traj = {k: np.asarray(v) for k, v in rec.items()}
    # Success is settling: an episode ended at the swing or the travel limit terminated too.
    traj["success"] = np.asarray(bool(info.get("is_success", terminated)))
    traj["termination"] = np.asarray(str(info.get("termination", "")))
    return traj, reset_info


def policy_episode_info(policy: Any) -> dict[str, Any]:
    """What a policy reports of its last episode: the dict of its ``episode_info()``, where it
    has one (e.g. a model predictive controller's solves and fallbacks), else nothing."""
    report = getattr(policy, "episode_info", None)
    return dict(report()) if callable(report) else {}


#: The fields of an episode that are measurements of the machine, not results of the
#: episode: they differ from run to run (and :data:`TIMING_SIGNALS` in a trajectory).
TIMING_FIELDS = ("compute_median_ms", "compute_max_ms")
TIMING_SIGNALS = ("compute",)


def without_timing(record: dict[str, Any]) -> dict[str, Any]:
    """An episode's metrics or trajectory without its timing (:data:`TIMING_FIELDS`,
    :data:`TIMING_SIGNALS`): what two runs of the same episode must agree on."""
    return {k: v for k, v in record.items() if k not in TIMING_FIELDS + TIMING_SIGNALS}


def compute_metrics(seconds: np.ndarray) -> dict[str, float]:
    """``compute_median_ms`` and ``compute_max_ms``: the policy's wall-clock time per control
    period [ms] (one ``predict`` call each), what a crane's computer must fit in ``dt``."""
    ms = 1e3 * np.asarray(seconds, dtype=float)
    return {"compute_median_ms": float(np.median(ms)), "compute_max_ms": float(np.max(ms))}


def evaluate(
    policy: Policy,
    env: gym.Env | str,
    n_episodes: int = 10,
    seed: int = 0,
    options: dict[str, Any] | list[dict[str, Any]] | None = None,
    progress: bool = False,
    obs_normalizer: Any = None,
    **env_kwargs: Any,
) -> Evaluation:
    """Score ``policy`` on ``env`` with the crane metrics.

    Parameters
    ----------
    policy : Policy
        An SB3 model or a classical controller from :func:`baselines.make`.
    env : gymnasium.Env or str
        An env, or an id to ``gym.make`` with ``env_kwargs``.
    n_episodes : int
        Number of episodes; episode ``i`` resets with seed ``seed + i``.
    seed : int
        Base seed.
    options : dict or list of dict, optional
        Reset options for every episode, or one per episode (a fixed task set).
    progress : bool
        Show a progress bar over episodes.
    obs_normalizer : object, optional
        The observation statistics the policy was trained under (an SB3 ``VecNormalize``,
        or anything with ``normalize_obs``): the policy is fed normalized observations.
        An SB3 model whose training env was a ``VecNormalize`` uses that one; one trained
        under ``VecNormalize`` but loaded without it cannot be told apart from one trained
        on raw observations, so pass its saved statistics here (``agents.load_pretrained``
        and ``crane-gym evaluate --agent`` do).
    **env_kwargs
        Arguments of ``gym.make`` where ``env`` is an id.

    Returns
    -------
    Evaluation
        Each episode's metrics and trajectory and their summary.

    Raises
    ------
    ValueError
        For ``n_episodes`` below 1, ``env_kwargs`` with an env object, or a wrong number of
        per-episode options.
    TypeError
        For a policy without ``predict`` or a normalizer without ``normalize_obs``.
    """
    if not isinstance(n_episodes, (int, np.integer)) or n_episodes < 1:
        raise ValueError(f"n_episodes must be an integer >= 1, got {n_episodes!r}")
    if not callable(getattr(policy, "predict", None)):
        raise TypeError(f"policy must have a predict() method, got {type(policy).__name__}")
    if obs_normalizer is None and callable(getattr(policy, "get_vec_normalize_env", None)):
        obs_normalizer = policy.get_vec_normalize_env()  # the model's own training statistics
    if obs_normalizer is not None:
        if not callable(getattr(obs_normalizer, "normalize_obs", None)):
            raise TypeError(
                f"obs_normalizer must have normalize_obs() (e.g. an SB3 VecNormalize), got "
                f"{type(obs_normalizer).__name__}"
            )
        policy = _Normalized(policy, obs_normalizer)
    if isinstance(env, str):
        env = gym.make(env, **env_kwargs)
    elif env_kwargs:
        raise ValueError("env_kwargs are only used when env is an id string")
    per_episode = _as_list(options, int(n_episodes))
    iterator = range(int(n_episodes))
    if progress:
        from tqdm.auto import tqdm

        iterator = tqdm(iterator, desc=f"evaluate {type(policy).__name__}", unit="ep")
    episodes, trajectories = [], []
    task = env.unwrapped.task
    for i in iterator:
        traj, reset_info = run_episode(policy, env, seed + i, per_episode[i])
        metrics = episode_metrics(traj, task, bool(traj["success"]))
        metrics.update(compute_metrics(traj["compute"]))
        metrics.update(policy_episode_info(policy))
        metrics["seed"] = seed + i
        metrics.update({f"task_{k}": v for k, v in reset_info.get("task", {}).items()})
        episodes.append(metrics)
        trajectories.append(traj)
    return Evaluation(episodes, summarize(episodes), trajectories)


def format_table(rows: dict[str, dict[str, float]], extra: tuple[str, ...] = ()) -> str:
    """Markdown table of summaries, one row per policy name."""
    cols = [*METRIC_NAMES, *extra]
    head = ["policy", *[f"{c} [{METRIC_UNITS[c]}]" if METRIC_UNITS.get(c) else c for c in cols]]
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    for name, summary in rows.items():
        cells = [name]
        for c in cols:
            v = summary[c]
            cells.append(f"{v:.0%}" if c == "success" else f"{v:.3f}")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)
