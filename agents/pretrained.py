"""The shipped pretrained agents: ``agents/pretrained/<Env>_<algo>.zip``.

Beside each SB3 model zip lie ``<Env>_<algo>_vecnormalize.pkl`` (its observation
statistics, where the config normalizes) and ``<Env>_<algo>.json``: the resolved config,
the measured training time and timesteps, and the score the agent reached on its recorded
task set (per-episode metrics, reproducible deterministically).

That agent is the one served (:func:`load_pretrained`), the best seed of its config. The
other seeds trained with the same config ship beside it as ``<Env>_<algo>_seed<k>.*``
(:func:`seeds`), so the benchmark can report every seed and their statistics.
"""

from __future__ import annotations

import json
import pickle
import re
import shutil
from importlib import resources
from pathlib import Path
from typing import Any

import gymnasium as gym
import yaml

from agents.config import check_algo
from agents.train import LOGGED_METRICS, algo_class, evaluate_options, run_name, trained_agent

#: Folder of the shipped agents inside the package.
PRETRAINED_DIR = Path(str(resources.files("agents").joinpath("pretrained")))


#: What a shipped agent's json keeps of its run's ``training.json`` (``evaluations``: the
#: periodic evaluations, its learning curve; :mod:`crane_lab.learning_curves`).
TRAINING_KEYS = (
    "timesteps",
    "train_seconds",
    "torch_threads",
    "machine",
    "best_timesteps",
    "demonstrations",
    "evaluations",
)


#: Ending of the stem of a seed shipped beside the served agent.
SEED_STEM = re.compile(r"_seed(\d+)$")


def _stem(env_id: str, algo: str, seed: int | None = None) -> str:
    stem = f"{env_id.split('/')[-1]}_{algo}"
    return stem if seed is None else f"{stem}_seed{seed}"


def _same_config(a: dict[str, Any], b: dict[str, Any]) -> bool:
    """Whether two resolved configs are the same apart from their seed."""
    return {k: v for k, v in a.items() if k != "seed"} == {k: v for k, v in b.items() if k != "seed"}


def available(folder: str | Path | None = None) -> list[tuple[str, str]]:
    """The ``(env_id, algo)`` pairs with a served agent.

    Parameters
    ----------
    folder : path, optional
        Where to look (default: the package's ``pretrained/``).

    Returns
    -------
    list of (str, str)
        The pairs, sorted by file name.
    """
    folder = Path(folder) if folder is not None else PRETRAINED_DIR
    pairs = []
    for path in sorted(folder.glob("*.json")):
        if SEED_STEM.search(path.stem):
            continue
        meta = json.loads(path.read_text())
        if (path.with_suffix(".zip")).exists():
            pairs.append((meta["env_id"], meta["algo"]))
    return pairs


def _record(env_id: str, algo: str, folder: Path, seed: int | None) -> Path:
    """The json of the served agent of ``(env_id, algo)``, or of the given seed of its config."""
    algo = check_algo(algo)
    path = folder / f"{_stem(env_id, algo)}.json"
    if not path.exists() or (env_id, algo) not in available(folder):
        pairs = ", ".join(f"({e}, {a})" for e, a in available(folder)) or "none"
        raise ValueError(f"no pretrained agent for ({env_id}, {algo}); available: {pairs}")
    if seed is None or seed == json.loads(path.read_text())["config"]["seed"]:
        return path
    sibling = folder / f"{_stem(env_id, algo, seed)}.json"
    if not sibling.exists() or not sibling.with_suffix(".zip").exists():
        shipped = ", ".join(str(k) for k in seeds(env_id, algo, folder))
        raise ValueError(f"no seed {seed!r} of the pretrained ({env_id}, {algo}); shipped seeds: {shipped}")
    return sibling


def metadata(
    env_id: str, algo: str, folder: str | Path | None = None, seed: int | None = None
) -> dict[str, Any]:
    """The json record of a shipped agent (config, training time, recorded score).

    Parameters
    ----------
    env_id : str
        The env id.
    algo : str
        The agent's name (``"ppo"``, ``"ppo_residual"``...).
    folder : path, optional
        Where to look (default: the package's ``pretrained/``).
    seed : int, optional
        A shipped seed of the served agent's config (default: the served agent).

    Returns
    -------
    dict
        The record: ``env_id``, ``algo``, ``config``, the training's time and the score.

    Raises
    ------
    ValueError
        For no such agent or seed (the message lists what is shipped).
    """
    folder = Path(folder) if folder is not None else PRETRAINED_DIR
    return json.loads(_record(env_id, algo, folder, seed).read_text())


def seeds(env_id: str, algo: str, folder: str | Path | None = None) -> list[int]:
    """Every shipped seed of the served agent's config.

    Parameters
    ----------
    env_id : str
        The env id.
    algo : str
        The agent's name.
    folder : path, optional
        Where to look (default: the package's ``pretrained/``).

    Returns
    -------
    list of int
        The served agent's seed first, then the others in ascending order.
    """
    folder = Path(folder) if folder is not None else PRETRAINED_DIR
    served = metadata(env_id, algo, folder)
    others = set()
    for path in folder.glob(f"{_stem(env_id, served['algo'])}_seed*.json"):
        match = SEED_STEM.search(path.stem)
        if match and path.with_suffix(".zip").exists():
            others.add(int(match.group(1)))
    first = int(served["config"]["seed"])
    return [first] + sorted(others - {first})


def agent_name(algo: str, config: dict[str, Any], seed: int | None = None) -> str:
    """How reports name an agent: ``ppo (agent)``, a residual agent with its controller
    (``ppo_residual on zv (agent)``), a given seed as ``ppo (agent, seed 2)``."""
    spec = config.get("residual")
    base = f"{algo} on {spec['base']}" if spec else algo
    return f"{base} (agent)" if seed is None else f"{base} (agent, seed {seed})"


def _agent(algo: str, model_path: Path, norm_path: Path, config: dict[str, Any]) -> Any:
    """The :func:`~agents.train.trained_agent` of the model zip at ``model_path`` with the
    frozen ``VecNormalize`` statistics at ``norm_path`` (where there are any)."""
    normalizer = None
    if norm_path.exists():
        with norm_path.open("rb") as fh:
            normalizer = pickle.load(fh)
        normalizer.training = False
    return trained_agent(algo_class(algo).load(model_path, device="cpu"), normalizer, config)


def load_pretrained(env_id: str, algo: str, folder: str | Path | None = None, seed: int | None = None) -> Any:
    """A shipped agent as a policy whose ``predict()`` takes raw observations: a
    :class:`~agents.train.NormalizedPolicy`, or for a residual agent (``<algo>_residual``)
    an :class:`~agents.residual.ResidualPolicy` on its controller designed for the env's
    default crane (``.for_env(env)`` designs it for another).

    Parameters
    ----------
    env_id : str
        E.g. ``"CraneGym/Crane1D-v0"``.
    algo : str
        An agent name of :data:`agents.config.AGENTS` (``"ppo"``, ``"sac"``, ``"ppo_residual"``...).
    folder : path, optional
        Where to look (default: the package's ``pretrained/``).
    seed : int, optional
        One of :func:`seeds` (default: the served agent, the best seed).

    Raises
    ------
    ValueError
        When there is no such agent (the message lists the available ``(env_id, algo)``
        pairs) or no such seed (it lists the shipped seeds).

    Returns
    -------
    NormalizedPolicy or ResidualPolicy
        The agent, with SB3's ``predict`` on raw observations.
    """
    folder = Path(folder) if folder is not None else PRETRAINED_DIR
    record = _record(env_id, algo, folder, seed)
    meta = json.loads(record.read_text())
    norm_path = folder / f"{record.stem}_vecnormalize.pkl"
    return _agent(meta["algo"], record.with_suffix(".zip"), norm_path, meta["config"])


def load_run(path: str | Path, algo: str | None = None) -> Any:
    """A trained agent from a run folder of ``crane-gym train`` (its ``best_model.zip``, or
    ``model.zip``) or from a model zip, with the ``vecnormalize.pkl`` statistics saved beside
    it; the algorithm is read from the run's ``config.yml`` unless ``algo`` names it. A
    residual agent's run gives its :class:`~agents.residual.ResidualPolicy`.

    Parameters
    ----------
    path : path
        A run folder or a model zip.
    algo : str, optional
        The agent's name, where no ``config.yml`` sits beside the model.

    Returns
    -------
    NormalizedPolicy or ResidualPolicy
        The agent, with SB3's ``predict`` on raw observations.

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
    config_path = folder / "config.yml"
    config = yaml.safe_load(config_path.read_text()) if config_path.exists() else {}
    if algo is None:
        if not config:
            raise ValueError(
                f"no config.yml beside {model_path.name} to tell the algorithm: pass it (--algo)"
            )
        algo = config["algo"]
    prefix = "best_" if model_path.name.startswith("best_") else ""
    return _agent(check_algo(algo), model_path, folder / f"{prefix}vecnormalize.pkl", config)


def recorded_tasks(meta: dict[str, Any]) -> tuple[dict[str, Any], list[dict[str, Any]], int]:
    """The env kwargs, reset options and base seed of a shipped agent's recorded score."""
    score = meta["score"]
    return score["env_kwargs"], score["options"], score["seed"]


def score(policy: Any, env_id: str, env_kwargs: dict, options: list[dict], seed: int) -> list[dict]:
    """Per-episode metrics of ``policy`` on the given task set (what the json records): one
    episode per entry of ``options``, episode ``k`` seeded ``seed + k``, the policy made for
    that env (``policy.for_env``, where it has one: a residual agent's controller)."""
    env = gym.make(env_id, **env_kwargs)
    try:
        if callable(getattr(policy, "for_env", None)):
            policy = policy.for_env(env)
        result = evaluate_options(policy, env, options, seed)
    finally:
        env.close()
    return [{k: ep[k] for k in LOGGED_METRICS} for ep in result.episodes]


def _move(folder: Path, stem: str, to: str | None) -> None:
    """Move (``to`` a stem) or remove (``to=None``) the files of a shipped agent."""
    for suffix in (".zip", "_vecnormalize.pkl", ".json"):
        path = folder / f"{stem}{suffix}"
        if path.exists():
            if to is None:
                path.unlink()
            else:
                path.replace(folder / f"{to}{suffix}")


def export(
    run_dir: str | Path, folder: str | Path | None = None, which: str = "best", serve: bool = True
) -> Path:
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
    serve : bool
        Make it the served agent of its ``(env, algo)``. A served agent of the same config
        and another seed then ships on as a seed beside it; the seeds of another config are
        removed with the agent they belonged to. ``False``: ship it as one more seed of the
        served agent's config (which it must have).

    Returns
    -------
    Path
        The copied zip.

    Raises
    ------
    ValueError
        For a bad ``which``, a folder that is not a run, or (``serve=False``) a run whose
        config is not the served agent's.
    """
    if which not in ("best", "final"):
        raise ValueError(f"which must be 'best' or 'final', got {which!r}")
    run_dir = Path(run_dir)
    folder = Path(folder) if folder is not None else PRETRAINED_DIR
    folder.mkdir(parents=True, exist_ok=True)
    config = yaml.safe_load((run_dir / "config.yml").read_text())
    training = json.loads((run_dir / "training.json").read_text())
    env_id, algo, seed = config["env_id"], config["algo"], int(config["seed"])
    if run_dir.name != run_name(env_id, seed):
        raise ValueError(f"{run_dir} is not a run folder of {env_id} seed {seed}")
    base = _stem(env_id, algo)
    served = json.loads((folder / f"{base}.json").read_text()) if (folder / f"{base}.json").exists() else None
    if serve:
        if served is not None and _same_config(served["config"], config):
            if int(served["config"]["seed"]) != seed:
                _move(folder, base, _stem(env_id, algo, int(served["config"]["seed"])))
            _move(folder, _stem(env_id, algo, seed), None)
        elif served is not None:
            for other in seeds(env_id, algo, folder):
                if other != int(served["config"]["seed"]):
                    _move(folder, _stem(env_id, algo, other), None)
        stem = base
    else:
        if served is None or not _same_config(served["config"], config):
            raise ValueError(
                f"{run_dir} does not have the config of the served ({env_id}, {algo}) agent: "
                "ship its seeds with the config it was trained with (export it with serve=True first)"
            )
        if int(served["config"]["seed"]) == seed:
            raise ValueError(f"seed {seed} is the served ({env_id}, {algo}) agent already")
        stem = _stem(env_id, algo, seed)
    prefix = "best_" if which == "best" else ""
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
    policy = load_pretrained(env_id, algo, folder, seed=None if serve else seed)
    meta["score"]["episodes"] = score(policy, env_id, config["env_kwargs"], options, 0)
    (folder / f"{stem}.json").write_text(json.dumps(meta, indent=2))
    return folder / f"{stem}.zip"
