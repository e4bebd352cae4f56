"""``crane-gym tune``: a hyperparameter sweep over a zoo config's keys.

Each trial is one training run of :func:`agents.train.train` with the sampled values
replacing the config's, scored by the run's best evaluation return (the crane metrics'
evaluation, :class:`agents.train.CraneEvalCallback`). Optuna's TPE sampler proposes the
values; its study lives in ``<storage>/study.db``, so a sweep stopped at any point resumes
where it was: finished trials are kept, a trial cut off mid-run is marked failed and run
again, and only the trials still missing are run. With ``executor="ray"`` the trials run as
Ray Tune trials through Tune's ``OptunaSearch`` on the same study.

The search space is a yml file of the config's keys (a nested key is dotted), each either
``{choices: [...]}`` or ``{low: a, high: b}`` with optional ``type: int`` and ``log: true``::

    learning_rate: {low: 1.0e-5, high: 1.0e-3, log: true}
    n_epochs: {low: 5, high: 20, type: int}
    gamma: {choices: [0.99, 0.995, 0.999]}
    policy_kwargs.log_std_init: {low: -2.0, high: 0.0}

The best trial's values are written as a yml entry (``<storage>/best.yml``), ready to paste
into ``agents/hyperparams/<algo>.yml``.
"""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path
from typing import Any

import yaml

#: What the sweep maximizes: the run's best evaluation return (``training.json``).
METRIC = "best_return"


def load_space(path: str | Path, algo: str, env_id: str) -> dict[str, dict[str, Any]]:
    """The checked search space of the yml file at ``path`` for ``(algo, env_id)``'s config.

    Raises
    ------
    ValueError
        For a key that is not the config's, or a range that is not one of the forms above.
    """
    from agents.config import resolve_config

    space = yaml.safe_load(Path(path).read_text())
    if not isinstance(space, dict) or not space:
        raise ValueError(f"the search space {path} must map config keys to ranges, got {space!r}")
    config = resolve_config(algo, env_id)
    for key, spec in space.items():
        head, *rest = str(key).split(".")
        if head not in config or (rest and not isinstance(config[head], dict)):
            raise ValueError(
                f"search space key {key!r} is not a key of the {algo} config of {env_id}; "
                f"its keys: {', '.join(config)}"
            )
        if not isinstance(spec, dict):
            raise ValueError(f"search space {key!r} must be a dict, got {spec!r}")
        if "choices" in spec:
            if set(spec) != {"choices"} or not isinstance(spec["choices"], list) or not spec["choices"]:
                raise ValueError(
                    f"search space {key!r}: choices must be a non-empty list alone, got {spec!r}"
                )
            continue
        allowed = {"low", "high", "type", "log"}
        low, high = spec.get("low"), spec.get("high")
        numbers = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in (low, high))
        if not set(spec) <= allowed or not numbers or not (math.isfinite(low) and math.isfinite(high)):
            raise ValueError(
                f"search space {key!r} must be {{choices: [...]}} or {{low, high[, type: int][, log: true]}} "
                f"with finite numbers, got {spec!r}"
            )
        if not low < high or (spec.get("log") and low <= 0):
            raise ValueError(f"search space {key!r} needs low < high (and low > 0 with log), got {spec!r}")
        if spec.get("type", "float") not in ("float", "int"):
            raise ValueError(f"search space {key!r}: type must be float or int, got {spec['type']!r}")
    return space


def sample(trial: Any, space: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """Values of every key of ``space`` drawn by an Optuna ``trial``."""
    values = {}
    for key, spec in space.items():
        if "choices" in spec:
            values[key] = trial.suggest_categorical(key, spec["choices"])
        elif spec.get("type") == "int":
            values[key] = trial.suggest_int(
                key, int(spec["low"]), int(spec["high"]), log=bool(spec.get("log"))
            )
        else:
            values[key] = trial.suggest_float(
                key, float(spec["low"]), float(spec["high"]), log=bool(spec.get("log"))
            )
    return values


class _DefineByRun:
    """The search space as Optuna's define-by-run function (Tune's searcher pickles it)."""

    def __init__(self, space: dict[str, dict[str, Any]]) -> None:
        self.space = space

    def __call__(self, trial: Any) -> None:
        sample(trial, self.space)


def apply(config: dict[str, Any], values: dict[str, Any]) -> dict[str, Any]:
    """``config`` with each (dotted) key of ``values`` replaced."""
    out = copy.deepcopy(config)
    for key, value in values.items():
        *parents, leaf = key.split(".")
        node = out
        for name in parents:
            node = node.setdefault(name, {})
        node[leaf] = value
    return out


def run_trial(
    algo: str, env_id: str, values: dict[str, Any], run_root: str, options: dict[str, Any]
) -> float:
    """One trial: train with ``values`` over the config, return its best evaluation return."""
    from agents.config import resolve_config
    from agents.train import train

    overrides = dict(options.get("hyperparams") or {})
    changed = apply(resolve_config(algo, env_id, hyperparams=overrides or None), values)
    hyperparams = {**overrides, **{key.split(".")[0]: changed[key.split(".")[0]] for key in values}}
    run = train(
        algo,
        env_id,
        seed=options.get("seed", 0),
        n_timesteps=options.get("n_timesteps"),
        env_kwargs=options.get("env_kwargs"),
        log_folder=run_root,
        progress=False,
        hyperparams=hyperparams,
    )
    return float(json.loads((run / "training.json").read_text())[METRIC])


def _storage(storage: Path) -> Any:
    import optuna

    return optuna.storages.RDBStorage(f"sqlite:///{storage / 'study.db'}")


def _study(storage: Path, algo: str, env_id: str, seed: int) -> Any:
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    return optuna.create_study(
        study_name=f"{algo}-{env_id}",
        storage=_storage(storage),
        direction="maximize",
        sampler=optuna.samplers.TPESampler(seed=seed),
        load_if_exists=True,
    )


def _close_interrupted(study: Any) -> int:
    """Mark the trials a stopped sweep left running as failed; their number."""
    from optuna.trial import TrialState

    stale = study.get_trials(deepcopy=False, states=(TrialState.RUNNING,))
    for t in stale:
        study.tell(t.number, state=TrialState.FAIL)
    return len(stale)


def tune(
    algo: str,
    env_id: str,
    trials: int,
    search_space: str | Path,
    storage: str | Path = "tune",
    executor: str = "local",
    address: str | None = None,
    seed: int = 0,
    n_timesteps: int | None = None,
    env_kwargs: dict[str, Any] | None = None,
    hyperparams: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """Run (or resume) a sweep of ``trials`` finished trials; see the module's docs.

    Returns
    -------
    dict
        ``best_value``, ``best_values`` (the sampled keys), ``entry`` (the yml entry text),
        ``finished`` (trials finished in all), ``ran`` (trials run by this call),
        ``interrupted`` (trials of a stopped sweep marked failed).
    """
    from crane_lab.executors import check_executor, init_ray

    check_executor(executor)
    if not isinstance(trials, int) or trials < 1:
        raise ValueError(f"trials must be an integer >= 1, got {trials!r}")
    space = load_space(search_space, algo, env_id)
    storage = Path(storage).resolve()
    storage.mkdir(parents=True, exist_ok=True)
    options = {
        "seed": seed,
        "n_timesteps": n_timesteps,
        "env_kwargs": env_kwargs,
        "hyperparams": hyperparams or {},
    }
    study = _study(storage, algo, env_id, seed)
    interrupted = _close_interrupted(study)
    from optuna.trial import TrialState

    finished = len(study.get_trials(states=(TrialState.COMPLETE,)))
    remaining = max(0, trials - finished)
    runs = storage / "runs"
    if remaining and executor == "local":

        def objective(trial: Any) -> float:
            return run_trial(algo, env_id, sample(trial, space), str(runs / f"trial_{trial.number}"), options)

        study.optimize(objective, n_trials=remaining)
    elif remaining:
        init_ray(address)
        from ray import tune as ray_tune
        from ray.tune.search.optuna import OptunaSearch

        def trainable(config: dict[str, Any]) -> None:
            name = ray_tune.get_context().get_trial_name()
            ray_tune.report({"value": run_trial(algo, env_id, config, str(runs / name), options)})

        search = OptunaSearch(
            space=_DefineByRun(space),
            metric="value",
            mode="max",
            study_name=study.study_name,
            storage=_storage(storage),
            seed=seed,
        )
        session = len(list((storage / "ray").glob("session_*"))) if (storage / "ray").exists() else 0
        tuner = ray_tune.Tuner(
            trainable,
            tune_config=ray_tune.TuneConfig(
                search_alg=search, num_samples=remaining, max_concurrent_trials=None
            ),
            run_config=ray_tune.RunConfig(
                storage_path=str(storage / "ray"), name=f"session_{session}", verbose=0
            ),
        )
        tuner.fit()
        study = _study(storage, algo, env_id, seed)
    done = study.get_trials(states=(TrialState.COMPLETE,))
    if not done:
        raise ValueError(f"no trial of the sweep in {storage} finished; see the run folders in {runs}")
    best = max(done, key=lambda t: t.value)
    entry = best_entry(algo, env_id, best.params, hyperparams)
    (storage / "best.yml").write_text(entry)
    return {
        "best_value": float(best.value),
        "best_values": dict(best.params),
        "entry": entry,
        "finished": len(done),
        "ran": len(done) - finished,
        "interrupted": interrupted,
        "path": str(storage / "best.yml"),
    }


def best_entry(
    algo: str, env_id: str, values: dict[str, Any], hyperparams: dict[str, Any] | None = None
) -> str:
    """The yml entry of ``env_id``'s config with ``values`` applied (the file's own budget and
    env arguments, not a sweep's shorter ones)."""
    from agents.config import resolve_config

    config = apply(resolve_config(algo, env_id, hyperparams=hyperparams or None), values)
    swept = ", ".join(sorted(values))
    header = f"# The best trial of a crane-gym tune sweep over {swept}; paste into hyperparams/{algo}.yml\n"
    return header + yaml.safe_dump({env_id: config}, sort_keys=False)
