"""The shipped pretrained agents: ``agents/pretrained/<Env>_<algo>.zip``.

Beside each SB3 model zip lie ``<Env>_<algo>_vecnormalize.pkl`` (its observation
statistics, where the config normalizes) and ``<Env>_<algo>.json``: the resolved config,
the measured training time and timesteps, and the score the agent reached on its recorded
task set (per-episode metrics, reproducible deterministically).
"""

from __future__ import annotations

import json
import pickle
import shutil
from importlib import resources
from pathlib import Path
from typing import Any

import gymnasium as gym
import yaml

from agents.config import check_algo
from agents.train import NormalizedPolicy, algo_class, run_name

#: Folder of the shipped agents inside the package.
PRETRAINED_DIR = Path(str(resources.files("agents").joinpath("pretrained")))


#: What a shipped agent's json keeps of its run's ``training.json``.
TRAINING_KEYS = ("timesteps", "train_seconds", "torch_threads", "machine", "best_timesteps", "demonstrations")


def _stem(env_id: str, algo: str) -> str:
    return f"{env_id.split('/')[-1]}_{algo}"


def available(folder: str | Path | None = None) -> list[tuple[str, str]]:
    """The ``(env_id, algo)`` pairs with a shipped agent."""
    folder = Path(folder) if folder is not None else PRETRAINED_DIR
    pairs = []
    for path in sorted(folder.glob("*.json")):
        meta = json.loads(path.read_text())
        if (path.with_suffix(".zip")).exists():
            pairs.append((meta["env_id"], meta["algo"]))
    return pairs


def metadata(env_id: str, algo: str, folder: str | Path | None = None) -> dict[str, Any]:
    """The json record of a shipped agent (config, training time, recorded score)."""
    folder = Path(folder) if folder is not None else PRETRAINED_DIR
    algo = check_algo(algo)
    path = folder / f"{_stem(env_id, algo)}.json"
    if not path.exists() or (env_id, algo) not in available(folder):
        pairs = ", ".join(f"({e}, {a})" for e, a in available(folder)) or "none"
        raise ValueError(f"no pretrained agent for ({env_id}, {algo}); available: {pairs}")
    return json.loads(path.read_text())


def _load_normalizer(path: Path) -> Any:
    """The frozen ``VecNormalize`` statistics saved at ``path``, or ``None`` where there are none."""
    if not path.exists():
        return None
    with path.open("rb") as fh:
        normalizer = pickle.load(fh)
    normalizer.training = False
    return normalizer


def load_pretrained(env_id: str, algo: str, folder: str | Path | None = None) -> NormalizedPolicy:
    """A shipped agent as a policy whose ``predict()`` takes raw observations.

    Parameters
    ----------
    env_id : str
        E.g. ``"CraneGym/Crane1D-v0"``.
    algo : {"ppo", "sac", "td3"}
    folder : path, optional
        Where to look (default: the package's ``pretrained/``).

    Raises
    ------
    ValueError
        When there is no such agent; the message lists the available ``(env_id, algo)`` pairs.
    """
    folder = Path(folder) if folder is not None else PRETRAINED_DIR
    meta = metadata(env_id, algo, folder)
    stem = _stem(env_id, meta["algo"])
    model = algo_class(meta["algo"]).load(folder / f"{stem}.zip", device="cpu")
    norm_path = folder / f"{stem}_vecnormalize.pkl"
    return NormalizedPolicy(model, _load_normalizer(norm_path))


def load_run(path: str | Path, algo: str | None = None) -> NormalizedPolicy:
    """A trained agent from a run folder of ``crane-gym train`` (its ``best_model.zip``, or
    ``model.zip``) or from a model zip, with the ``vecnormalize.pkl`` statistics saved beside
    it; the algorithm is read from the run's ``config.yml`` unless ``algo`` names it.

    Raises
    ------
    ValueError
        For a path with no model, or an unknown algorithm.
    """
    path = Path(path)
    if path.is_dir():
        zips = [path / n for n in ("best_model.zip", "model.zip") if (path / n).exists()]
        if not zips:
            raise ValueError(f"no best_model.zip or model.zip in the run folder {path}")
        model_path = zips[0]
    elif path.suffix == ".zip" and path.exists():
        model_path = path
    else:
        raise ValueError(f"agent path must be a run folder or a model .zip, got {str(path)!r}")
    folder = model_path.parent
    if algo is None:
        config = folder / "config.yml"
        if not config.exists():
            raise ValueError(
                f"no config.yml beside {model_path.name} to tell the algorithm: pass it (--algo)"
            )
        algo = yaml.safe_load(config.read_text())["algo"]
    algo = check_algo(algo)
    model = algo_class(algo).load(model_path, device="cpu")
    prefix = "best_" if model_path.name.startswith("best_") else ""
    norm_path = folder / f"{prefix}vecnormalize.pkl"
    return NormalizedPolicy(model, _load_normalizer(norm_path))


def recorded_tasks(meta: dict[str, Any]) -> tuple[dict[str, Any], list[dict[str, Any]], int]:
    """The env kwargs, reset options and base seed of a shipped agent's recorded score."""
    score = meta["score"]
    return score["env_kwargs"], score["options"], score["seed"]


def score(policy: Any, env_id: str, env_kwargs: dict, options: list[dict], seed: int) -> list[dict]:
    """Per-episode metrics of ``policy`` on the given task set (what the json records)."""
    import crane_gym

    env = gym.make(env_id, **env_kwargs)
    result = crane_gym.evaluate(policy, env, n_episodes=len(options), seed=seed, options=options)
    env.close()
    keys = ("transport_time", "residual_swing", "max_swing", "position_error", "success", "return")
    return [{k: ep[k] for k in keys} for ep in result.episodes]


def export(run_dir: str | Path, folder: str | Path | None = None, which: str = "best") -> Path:
    """Copy a training run's model into the shipped set and record its score.

    The score is the agent's per-episode metrics on the config's ``eval_options`` at the
    config's env kwargs, seed 0, loaded back from the copied files.

    Parameters
    ----------
    run_dir : path
        A folder written by :func:`agents.train.train`.
    folder : path, optional
        Destination (default: the package's ``pretrained/``).
    which : {"best", "final"}
        ``best_model.zip`` or ``model.zip``.

    Returns
    -------
    Path
        The copied zip.
    """
    if which not in ("best", "final"):
        raise ValueError(f"which must be 'best' or 'final', got {which!r}")
    run_dir = Path(run_dir)
    folder = Path(folder) if folder is not None else PRETRAINED_DIR
    folder.mkdir(parents=True, exist_ok=True)
    config = yaml.safe_load((run_dir / "config.yml").read_text())
    training = json.loads((run_dir / "training.json").read_text())
    env_id, algo = config["env_id"], config["algo"]
    if run_dir.name != run_name(env_id, config["seed"]):
        raise ValueError(f"{run_dir} is not a run folder of {env_id} seed {config['seed']}")
    prefix = "best_" if which == "best" else ""
    stem = _stem(env_id, algo)
    # Re-saved rather than copied: the same weights, without the run's log folder path.
    model = algo_class(algo).load(run_dir / f"{prefix}model.zip", device="cpu")
    model.tensorboard_log = None
    model.save(folder / f"{stem}.zip")
    norm = run_dir / f"{prefix}vecnormalize.pkl"
    if norm.exists():
        shutil.copyfile(norm, folder / f"{stem}_vecnormalize.pkl")
    options = config.get("eval_options") or [{}]
    meta = {
        "env_id": env_id,
        "algo": algo,
        "model": which,
        "config": config,
        "training": {k: training[k] for k in TRAINING_KEYS if k in training},
        "score": {"env_kwargs": config["env_kwargs"], "options": options, "seed": 0, "episodes": []},
    }
    (folder / f"{stem}.json").write_text(json.dumps(meta, indent=2))
    policy = load_pretrained(env_id, algo, folder)
    meta["score"]["episodes"] = score(policy, env_id, config["env_kwargs"], options, 0)
    (folder / f"{stem}.json").write_text(json.dumps(meta, indent=2))
    return folder / f"{stem}.zip"
