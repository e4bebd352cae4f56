"""``crane-gym benchmark``: every classical baseline and every shipped agent on a fixed,
seeded task set per env, through :func:`crane_gym.evaluate`, one reward and one set of
metrics.

A task is a crane (``params`` overrides of the preset: rope length, payload mass) and one
set of reset options (distance, target, rope lengths). Each policy is built for each
task's env -- a classical controller from that env's parameters, as its paper designs it;
an agent reads the rope length in its observation -- and scored on every task.
"""

from __future__ import annotations

import dataclasses
import functools
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import crane_gym
from crane_gym.metrics import METRIC_UNITS
from crane_gym.registration import ROBUST_IDS
from crane_gym.render.plots import save_figure

#: Columns of the benchmark tables.
TABLE_METRICS = ("transport_time", "residual_swing", "max_swing", "position_error", "success", "return")


@dataclass(frozen=True)
class Task:
    """One benchmark task: a crane and a transfer, and the episode's seed (``None``:
    :data:`SEED`; a robust task is its seed alone: the env draws the transfer, the crane's
    parameters and every disturbance from it).

    Parameters
    ----------
    name : str
        The task's label in the tables.
    params : dict of str to float
        Overrides of the crane's parameters (:class:`crane_gym.CraneParams` fields).
    options : dict
        The reset's options (the transfer).
    seed : int, optional
        The episode's seed.
    """

    name: str
    params: dict[str, float] = field(default_factory=dict)
    options: dict[str, Any] = field(default_factory=dict)
    seed: int | None = None


def _crane1d_tasks() -> list[Task]:
    tasks = [Task(f"d={d:+.1f} m", {}, {"distance": d}) for d in (0.5, 1.0, 1.8, 2.2, -1.5, 2.5)]
    for length in (1.3, 1.95):
        tasks.append(Task(f"d=+1.8 m, l={length} m", {"rope_length": length}, {"distance": 1.8}))
    for mass in (30.0, 120.0):
        tasks.append(Task(f"d=+2.2 m, m={mass:.0f} kg", {"payload_mass": mass}, {"distance": 2.2}))
    return tasks


def _crane2d_tasks() -> list[Task]:
    targets = ((1.8, 0.0), (0.0, 1.5), (1.2, 1.2), (-1.0, 0.6), (0.5, -2.0))
    tasks = [Task(f"target=({x:+.1f}, {y:+.1f}) m", {}, {"target": (x, y)}) for x, y in targets]
    for length in (1.3, 1.95):
        tasks.append(
            Task(f"target=(+1.2, +1.2) m, l={length} m", {"rope_length": length}, {"target": (1.2, 1.2)})
        )
    tasks.append(Task("target=(+1.8, +0.0) m, m=120 kg", {"payload_mass": 120.0}, {"target": (1.8, 0.0)}))
    return tasks


def _hoist_tasks() -> list[Task]:
    cases = ((1.8, 2.0, 1.2), (2.2, 1.5, 2.2), (1.0, 2.5, 1.5), (-1.5, 1.8, 1.0), (2.5, 2.0, 2.0))
    tasks = [
        Task(
            f"d={d:+.1f} m, l {l0:.1f}->{lt:.1f} m",
            {},
            {"distance": d, "initial_length": l0, "target_length": lt},
        )
        for d, l0, lt in cases
    ]
    tasks.append(
        Task(
            "d=+1.8 m, l 2.0->1.2 m, m=120 kg",
            {"payload_mass": 120.0},
            {"distance": 1.8, "initial_length": 2.0, "target_length": 1.2},
        )
    )
    return tasks


#: Tasks of each robust suite (seeds 0 ... ROBUST_TASKS - 1).
ROBUST_TASKS = 12


def _robust_tasks() -> list[Task]:
    return [Task(f"seed {k}", seed=k) for k in range(ROBUST_TASKS)]


#: The fixed task set of each env: the nominal cranes' chosen transfers, and the robust
#: suite's seeded draws (:mod:`crane_gym.conditions.robust`).
TASK_SETS = {
    "CraneGym/Crane1D-v0": _crane1d_tasks,
    "CraneGym/Crane2D-v0": _crane2d_tasks,
    "CraneGym/HoistCrane-v0": _hoist_tasks,
    "CraneGym/Crane1DRobust-v0": _robust_tasks,
    "CraneGym/Crane2DRobust-v0": _robust_tasks,
    "CraneGym/HoistCraneRobust-v0": _robust_tasks,
}

#: The task whose trajectories are plotted: the paper-000 transfer of 1.8 m, a diagonal
#: move in the plane, a lift-traverse-lower.
SHOWCASE = {"CraneGym/Crane1D-v0": 2, "CraneGym/Crane2D-v0": 2, "CraneGym/HoistCrane-v0": 0}

#: Base seed of every benchmark episode (the tasks are fully given by their options, the
#: seed fixes everything else).
SEED = 0


def task_set(env_id: str) -> list[Task]:
    """The benchmark tasks of ``env_id``.

    Parameters
    ----------
    env_id : str
        A crane id with a task set.

    Returns
    -------
    list of Task
        The tasks, in the tables' order.

    Raises
    ------
    ValueError
        For an id without a task set (the message lists those with one).
    """
    if env_id not in TASK_SETS:
        raise ValueError(f"no benchmark task set for {env_id!r}; allowed: {', '.join(TASK_SETS)}")
    return TASK_SETS[env_id]()


def _canonical(value: Any) -> Any:
    """``value`` with tuples as lists and numbers as rounded floats, for comparing tasks."""
    if isinstance(value, dict):
        return {str(k): _canonical(v) for k, v in sorted(value.items())}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [_canonical(v) for v in value]
    if isinstance(value, (int, float, np.number)) and not isinstance(value, bool):
        return round(float(value), 9)
    return value


@functools.lru_cache(maxsize=16)
def _default_params(env_id: str) -> dict[str, Any]:
    env = gym.make(env_id)
    try:
        return _canonical(dataclasses.asdict(env.unwrapped.params))
    finally:
        env.close()


def _same_crane(env_id: str, a: dict[str, Any], b: dict[str, Any]) -> bool:
    """Whether two sets of parameter overrides give ``env_id`` the same crane (an override
    equal to the preset's value is no override)."""
    a, b, preset = _canonical(a), _canonical(b), _default_params(env_id)
    return all(a.get(k, preset.get(k)) == b.get(k, preset.get(k)) for k in set(a) | set(b))


def selection_overlap(env_id: str, config: dict[str, Any], tasks: list[Task] | None = None) -> list[str]:
    """The benchmark tasks of ``env_id`` that a training run's checkpoint selection also
    played: an evaluation episode of ``config`` (its ``eval_options`` on its env) on the
    same crane with the same options, and on a seeded task with the same seed
    (:func:`agents.config.evaluation_episodes`). Empty: the agent's benchmark figures are
    held out.

    Parameters
    ----------
    env_id : str
        A crane id with a task set.
    config : dict
        A resolved training config (``env_id``, ``seed``, ``env_kwargs``, ``eval_options``),
        as an agent's json records it.
    tasks : list of Task, optional
        The tasks to compare with (default: the task set of ``env_id``; e.g. a sweep's cells).

    Returns
    -------
    list of str
        The names of the shared tasks, in the task set's order.
    """
    from agents.config import evaluation_episodes

    tasks = task_set(env_id) if tasks is None else tasks
    env_kwargs = dict(config.get("env_kwargs") or {})
    params = env_kwargs.pop("params", None) or {}
    if config.get("env_id") != env_id or env_kwargs:
        return []  # another crane, or the same id on other arguments
    episodes = [(_canonical(option), seed) for option, seed in evaluation_episodes(config)]
    return [
        task.name
        for task in tasks
        if _same_crane(env_id, task.params, params)
        and any(
            _canonical(task.options) == option and (task.seed is None or task.seed == seed)
            for option, seed in episodes
        )
    ]


def selections(
    env_id: str, folder: Path | None = None, tasks: list[Task] | None = None
) -> dict[str, dict[int, list[str]]]:
    """Each shipped agent of ``env_id`` (by its name in the tables), and for each of its
    seeds the benchmark tasks its checkpoint selection played (:func:`selection_overlap`;
    empty: held out). Empty where ``env_id`` has no task set or no agent of its own.

    ``tasks`` are the tasks to compare with (default: the task set of ``env_id``; a run
    that scores fewer, as ``quick`` does, passes its own)."""
    if env_id not in TASK_SETS:
        return {}
    from agents.pretrained import agent_name, available, metadata, seeds

    found: dict[str, dict[int, list[str]]] = {}
    for pair_env, algo in available(folder):
        if pair_env != env_id:
            continue
        name = agent_name(algo, metadata(pair_env, algo, folder)["config"])
        for seed in sorted(seeds(pair_env, algo, folder)):
            config = metadata(pair_env, algo, folder, seed=seed)["config"]
            found.setdefault(name, {})[int(config["seed"])] = selection_overlap(env_id, config, tasks)
    return found


def selection_note(found: dict[str, dict[int, list[str]]], n_tasks: int) -> str | None:
    """A line on how each shipped agent chose its checkpoints, from :func:`selections`
    over the ``n_tasks`` tasks a table shows: on tasks disjoint from those (held out), or
    on which of them. None where there is none to say."""
    parts = []
    for name, by_seed in found.items():
        groups: dict[tuple[str, ...], list[str]] = {}
        for seed, overlap in by_seed.items():
            groups.setdefault(tuple(overlap), []).append(str(seed))
        for overlap, chosen in groups.items():
            who = f"{name}, seed{'s' if len(chosen) > 1 else ''} {', '.join(chosen)}"
            if overlap:
                shared = ", ".join(f"`{task}`" for task in overlap)
                parts.append(f"{who}: on {len(overlap)} of these {n_tasks} tasks ({shared}), not held out")
            else:
                parts.append(f"{who}: held out (on evaluation tasks that are none of these)")
    return "Checkpoint selection: " + "; ".join(parts) + "." if parts else None


def _make_env(env_id: str, env_kwargs: dict[str, Any], task: Task) -> gym.Env:
    kwargs = dict(env_kwargs)
    kwargs["params"] = {**(kwargs.get("params") or {}), **task.params}
    return gym.make(env_id, **kwargs)


#: What the bound column of each nominal crane's tables bounds.
BOUND_NOTES = {
    "CraneGym/Crane1D-v0": (
        "The bound is the least transport time of any swing-free rest-to-rest move sampled at the "
        "control period `dt` (acceleration held over each period) on the linear crane, with "
        "`|a| <= max_accel` and `|v| <= max_speed` (the LP of `baselines.time_optimal`)."
    ),
    "CraneGym/Crane2D-v0": (
        "The bound is the larger of the two axes' 1D bounds (each axis the linear crane with its "
        "own limits, sampled at `dt`): about the hanging payload the axes decouple, so neither can "
        "arrive sooner, and the faster one can wait at rest."
    ),
    "CraneGym/HoistCrane-v0": (
        "The bound is the least time of any move sampled at `dt` on the linear time-varying model "
        "with the hoist on its own fastest profile (`|l'| <= hoist_max_speed`, `|l''| <= "
        "hoist_max_accel`): the later of the hoist's arrival and the trolley's least swing-free "
        "arrival along that profile (`baselines.time_optimal.hoisting_plan`). A hoist profile chosen "
        "jointly with the trolley could be faster; [hoist_bound_check.md](hoist_bound_check.md) "
        "compares it with the nonlinear minimum-time optimal-control solve."
    ),
}


def time_optimal_bound(env: gym.Env, task: Task) -> float | None:
    """The minimum transport time of a swing-free transfer at the env's control period
    (:data:`BOUND_NOTES` says what each bounds): on Crane1D
    :func:`baselines.time_optimal.time_optimal_bound`; on Crane2D the larger of the two axes'
    bounds (about the hanging payload the axes decouple and have their own limits, so
    neither can finish sooner and the faster one can wait at rest); on HoistCrane
    :func:`baselines.time_optimal.hoist_time_optimal_bound`; None where no bound is known
    (other drives, the robust suites)."""
    try:
        from baselines.time_optimal import hoist_time_optimal_bound
        from baselines.time_optimal import time_optimal_bound as bound
    except ImportError:
        return None
    env_id = env.spec.id if env.spec is not None else None
    base = env.unwrapped
    opts = task.options
    try:
        if env_id == "CraneGym/Crane1D-v0" and "distance" in opts:
            value = bound(base.params, float(opts["distance"]), base.dt)
        elif env_id == "CraneGym/Crane2D-v0" and "target" in opts and base.actuator == "acceleration":
            value = max(bound(base.params, float(d), base.dt) for d in opts["target"])
        elif (
            env_id == "CraneGym/HoistCrane-v0"
            and base.actuator == "acceleration"
            and {"distance", "initial_length", "target_length"} <= set(opts)
        ):
            value = hoist_time_optimal_bound(
                base.params,
                float(opts["distance"]),
                float(opts["initial_length"]),
                float(opts["target_length"]),
                base.dt,
            )
        else:
            return None
    except (ValueError, NotImplementedError):
        return None
    return float(value) if math.isfinite(float(value)) else None


def task_bounds(env_id: str, env_kwargs: dict[str, Any], tasks: list[Task]) -> list[float | None]:
    """The time-optimal bound of each task (:func:`time_optimal_bound`; None where unknown)."""
    bounds = []
    for task in tasks:
        env = _make_env(env_id, env_kwargs, task)
        bounds.append(time_optimal_bound(env, task))
        env.close()
    return bounds


@dataclass
class PolicyResult:
    """One policy's episodes over a task set (one per task, in order).

    ``kind`` is ``"baseline"``, ``"agent"`` (a served agent) or ``"seed"`` (another seed of
    a served agent's config, reported in the seeds table only); an agent's ``group`` is the
    served agent's name and ``seed`` its training seed.
    """

    name: str
    kind: str
    episodes: list[dict[str, Any]]
    trajectories: list[dict[str, np.ndarray]] = field(repr=False)
    group: str | None = None
    seed: int | None = None

    def summary(self) -> dict[str, float]:
        return {k: float(np.mean([float(ep[k]) for ep in self.episodes])) for k in TABLE_METRICS}


@dataclass(frozen=True)
class PolicySpec:
    """A policy of the benchmark, as data, so that its episodes can run in any process.

    ``source`` is ``("baseline", name)`` or ``("agent", env_id, algo, folder, seed)``
    (:func:`agents.pretrained.load_pretrained`'s arguments); ``kind``, ``group`` and
    ``seed`` are those of :class:`PolicyResult`.

    Parameters
    ----------
    name : str
        The policy's name in the tables (``"mpc"``, ``"ppo (agent)"``).
    kind : str
        ``"baseline"`` or ``"agent"``.
    source : tuple
        Where it comes from (above).
    group : str, optional
        The served agent whose config it shares (a seed beside the served one).
    seed : int, optional
        Its training seed.
    """

    name: str
    kind: str
    source: tuple
    group: str | None = None
    seed: int | None = None


def policy_specs(
    env_id: str, agents: list[tuple[str, str]] | None, baselines_only: bool, folder: Path | None = None
) -> list[PolicySpec]:
    """Every baseline, and every shipped agent of ``env_id`` (``agents``: those pairs only)
    with each of its seeds."""
    import baselines

    specs = [PolicySpec(name, "baseline", ("baseline", name)) for name in baselines.REGISTRY]
    if baselines_only:
        return specs
    from agents.pretrained import agent_name, available, metadata, seeds

    pairs = [p for p in (agents if agents is not None else available(folder)) if p[0] == env_id]
    if agents is None and not pairs:
        # A robust suite without agents of its own scores the nominal crane's agents, where
        # they were trained on the drive the robust crane has (an action means the same).
        nominal = {robust: nom for nom, robust in ROBUST_IDS.items()}.get(env_id)
        drive = gym.spec(env_id).kwargs.get("actuator") if env_id in gym.registry else None
        for pair_env, algo in available(folder):
            trained = metadata(pair_env, algo, folder)["config"].get("env_kwargs", {}).get("actuator")
            if pair_env == nominal and trained == drive:
                pairs.append((pair_env, algo))
    where = None if folder is None else str(folder)
    for pair_env, algo in pairs:
        meta = metadata(pair_env, algo, folder)
        name, served = agent_name(algo, meta["config"]), meta["config"]["seed"]
        specs.append(PolicySpec(name, "agent", ("agent", pair_env, algo, where, None), name, served))
        for seed in seeds(pair_env, algo, folder)[1:]:
            source = ("agent", pair_env, algo, where, seed)
            specs.append(PolicySpec(agent_name(algo, meta["config"], seed), "seed", source, name, seed))
    return specs


@functools.lru_cache(maxsize=64)
def _load_agent(env_id: str, algo: str, folder: str | None, seed: int | None) -> Any:
    from agents.pretrained import load_pretrained

    return load_pretrained(env_id, algo, folder, seed)


def build_policy(spec: PolicySpec, env: gym.Env) -> Any:
    """The policy of ``spec`` for a task's env: a classical controller designed for that
    env's crane, as its paper designs it; a shipped agent (loaded once per process), a
    residual agent's controller designed for that crane like every classical baseline."""
    if spec.source[0] == "baseline":
        import baselines

        return baselines.make(spec.source[1], env)
    agent = _load_agent(*spec.source[1:])
    return agent.for_env(env) if callable(getattr(agent, "for_env", None)) else agent


def run_episode(env_id: str, env_kwargs: dict[str, Any], task: Task, spec: PolicySpec) -> dict[str, Any]:
    """One benchmark episode: ``spec``'s policy on ``task``, from a fresh env (the task's
    seed fixes everything).

    Parameters
    ----------
    env_id : str
        The crane's id.
    env_kwargs : dict
        The env's arguments, besides the task's parameters.
    task : Task
        The task.
    spec : PolicySpec
        The policy.

    Returns
    -------
    dict
        ``{"episode": metrics, "trajectory": arrays}``, or ``{"skipped": reason}`` where
        the controller refuses the crane (a ``ValueError``).
    """
    env = _make_env(env_id, env_kwargs, task)
    try:
        policy = build_policy(spec, env)
        seed = SEED if task.seed is None else task.seed
        result = crane_gym.evaluate(policy, env, n_episodes=1, seed=seed, options=task.options or None)
    except ValueError as exc:
        # A controller refuses an env or actuator its method does not cover.
        return {"skipped": str(exc)}
    finally:
        env.close()
    return {"episode": {"task": task.name, **result.episodes[0]}, "trajectory": result.trajectories[0]}


def run_env(
    env_id: str,
    tasks: list[Task] | None = None,
    env_kwargs: dict[str, Any] | None = None,
    agents: list[tuple[str, str]] | None = None,
    baselines_only: bool = False,
    progress: bool = True,
    folder: str | Path | None = None,
    executor: str = "local",
    address: str | None = None,
) -> tuple[list[Task], list[PolicyResult], list[float | None], list[str]]:
    """Score every applicable baseline and every shipped agent of ``env_id`` on ``tasks``
    (the agents of ``folder``, if given, instead of the package's; see
    :mod:`agents.pretrained`). Each episode is one call of :func:`run_episode`, run by
    ``executor`` (:mod:`crane_lab.executors`: ``"local"``, or ``"ray"`` at ``address``);
    the results are the same whichever runs them.

    Returns
    -------
    tasks, results, bounds, skipped
        The tasks, one :class:`PolicyResult` per policy, the time-optimal bound of each task
        (None where unknown), and the reasons baselines were skipped.
    """
    from crane_lab.executors import run_calls

    tasks = task_set(env_id) if tasks is None else tasks
    env_kwargs = dict(env_kwargs or {})
    bounds = task_bounds(env_id, env_kwargs, tasks)
    specs = policy_specs(env_id, agents, baselines_only, None if folder is None else Path(folder))
    calls = [(env_id, env_kwargs, task, spec) for spec in specs for task in tasks]
    outcomes = run_calls(
        run_episode, calls, executor=executor, address=address, progress=progress, desc=f"benchmark {env_id}"
    )
    results, skipped = [], []
    for k, spec in enumerate(specs):
        mine = outcomes[k * len(tasks) : (k + 1) * len(tasks)]
        refused = [o["skipped"] for o in mine if "skipped" in o]
        if refused:
            skipped.append(f"{spec.name}: {refused[0]}")
            print(f"skipped {spec.name} on {env_id}: {refused[0]}")
            continue
        episodes = [o["episode"] for o in mine]
        trajectories = [o["trajectory"] for o in mine]
        results.append(PolicyResult(spec.name, spec.kind, episodes, trajectories, spec.group, spec.seed))
    return tasks, results, bounds, skipped


def _cell(metric: str, value: float) -> str:
    return f"{value:.0%}" if metric == "success" else f"{value:.3f}"


def compute_cells(result: PolicyResult) -> list[str]:
    """A policy's compute per control period over its episodes, ``median / max`` [ms] (the
    median of the episodes' medians, the largest maximum; where recorded), and the count of
    its fallbacks (where the policy reports them: :func:`crane_gym.evaluation.policy_episode_info`)."""
    eps = result.episodes
    timed = [ep for ep in eps if "compute_median_ms" in ep]
    compute = ""
    if timed:
        median = np.median([ep["compute_median_ms"] for ep in timed])
        compute = f"{median:.2f} / {max(ep['compute_max_ms'] for ep in timed):.1f}"
    counted = [int(ep["fallbacks"]) for ep in eps if "fallbacks" in ep]
    return [compute, str(sum(counted)) if counted else ""]


def summary_table(results: list[PolicyResult], bounds: list[float | None]) -> str:
    """Markdown table of the means over the task set, one row per policy, with the mean
    time-optimal bound and each policy's worst ratio of transport time to bound, its compute
    per control period and its fallbacks (:func:`compute_cells`)."""
    known = all(b is not None for b in bounds) and bounds
    head = ["policy", *[f"{m} [{METRIC_UNITS[m]}]" if METRIC_UNITS.get(m) else m for m in TABLE_METRICS]]
    if known:
        head += ["worst time / bound"]
    head += ["compute median / max [ms]", "fallbacks"]
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    if known:
        cells = ["time-optimal bound", f"{np.mean(bounds):.3f}", *["" for _ in TABLE_METRICS[1:]], "", "", ""]
        lines.append("| " + " | ".join(cells) + " |")
    for r in results:
        s = r.summary()
        cells = [r.name, *[_cell(m, s[m]) for m in TABLE_METRICS]]
        if known:
            cells.append(f"{worst_ratio([r.episodes], bounds):.3f}")
        cells += compute_cells(r)
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def task_table(tasks: list[Task], results: list[PolicyResult], bounds: list[float | None]) -> str:
    """Markdown table per task: each policy's transport time [s] / residual swing [deg],
    ``*`` marking an episode that did not settle."""
    head = ["task", "bound [s]", *[r.name for r in results]]
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    for i, task in enumerate(tasks):
        cells = [task.name, "" if bounds[i] is None else f"{bounds[i]:.2f}"]
        for r in results:
            ep = r.episodes[i]
            mark = "" if ep["success"] else "*"
            cells.append(f"{ep['transport_time']:.2f} / {ep['residual_swing']:.2f}{mark}")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _seed_groups(results: list[PolicyResult]) -> dict[str, list[PolicyResult]]:
    """The runs of each served agent with other seeds (by seed), and then the best classical
    controller's one run; empty where no agent has several seeds."""
    groups: dict[str, list[PolicyResult]] = {}
    for r in results:
        if r.kind in ("agent", "seed") and r.group is not None:
            groups.setdefault(r.group, []).append(r)
    groups = {g: sorted(rs, key=lambda r: r.seed) for g, rs in groups.items() if len(rs) > 1}
    classical = best(results, "baseline")
    if groups and classical is not None:
        groups[classical.name] = [classical]
    return groups


def worst_ratio(runs: list[list[dict[str, Any]]], bounds: list[float]) -> float:
    """The largest ratio of an episode's transport time to its task's time-optimal bound.

    Parameters
    ----------
    runs : list of list of dict
        Episodes' metrics, a list per run in the tasks' order (a run's ``episodes``).
    bounds : list of float
        Each task's bound [s].

    Returns
    -------
    float
        The worst ratio over the runs' episodes.
    """
    return max(float(ep["transport_time"]) / b for episodes in runs for ep, b in zip(episodes, bounds))


def seed_statistics(results: list[PolicyResult], reps: int | None = None) -> dict[str, dict[str, Any]]:
    """Every served agent with other seeds shipped, and the best classical controller: its
    seeds, each seed's mean return, and over seeds x tasks the IQM of the return with its
    95 % stratified bootstrap interval (:func:`crane_lab.statistics.iqm`), the success rate
    and the runs' count (``reps`` bootstrap replications, default
    :data:`crane_lab.statistics.REPS`); for an agent, its probability of improvement
    (:func:`crane_lab.statistics.probability_of_improvement`) over ``mpc`` and over the best
    of the other controllers, with their 95 % intervals. Empty where no agent has several
    seeds."""
    from crane_lab.statistics import POI_REPS, REPS, iqm, probability_of_improvement

    def returns_of(runs: list[PolicyResult]) -> np.ndarray:
        return np.array([[float(ep["return"]) for ep in r.episodes] for r in runs])

    rivals = [r for r in results if r.kind == "baseline" and r.name == "mpc"]
    best_other = best([r for r in results if r.name != "mpc"], "baseline")
    rivals += [best_other] if best_other is not None else []
    stats = {}
    for group, runs in _seed_groups(results).items():
        returns = returns_of(runs)
        point, low, high = iqm(returns, reps=REPS if reps is None else reps)
        stats[group] = {
            "kind": "baseline" if runs[0].kind == "baseline" else "agent",
            "seeds": [r.seed for r in runs],
            "mean_return": [float(np.mean(row)) for row in returns],
            "iqm_return": [point, low, high],
            "success": float(np.mean([float(ep["success"]) for r in runs for ep in r.episodes])),
            "runs": len(runs),
        }
        if runs[0].kind != "baseline":
            stats[group]["improvement"] = {
                rival.name: list(
                    probability_of_improvement(
                        returns, returns_of([rival]), reps=POI_REPS if reps is None else reps
                    )
                )
                for rival in rivals
            }
    return stats


def seeds_table(
    results: list[PolicyResult], bounds: list[float | None], stats: dict[str, dict[str, Any]]
) -> str:
    """Markdown table of each seed of the agents with several, and beside them the best
    classical controller: mean return, success and worst time / bound of every run, and
    over each group's runs x tasks the IQM of the return [95 % CI]. A classical controller
    is one deterministic run, so its interval is its point. Then each agent's probability
    of improvement over ``mpc`` and over the best other controller [95 % CI]."""
    known = bool(bounds) and all(b is not None for b in bounds)
    rivals = list(dict.fromkeys(name for s in stats.values() for name in s.get("improvement", {})))
    head = ["policy", "seed", "mean return", "IQM return [95 % CI]", "success"]
    head += ["worst time / bound"] if known else []
    head += [f"P(better than {name}) [95 % CI]" for name in rivals]
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]

    def worst(runs: list[PolicyResult]) -> list[str]:
        return [f"{worst_ratio([r.episodes for r in runs], bounds):.3f}"] if known else []

    groups = _seed_groups(results)
    for group, stat in stats.items():
        runs = groups[group]
        point, low, high = stat["iqm_return"]
        if stat["kind"] != "baseline":
            for r in runs:
                s = r.summary()
                label = f"{r.seed} (served)" if r.name == group else str(r.seed)
                cells = [group, label, f"{s['return']:.3f}", "", _cell("success", s["success"]), *worst([r])]
                lines.append("| " + " | ".join(cells + [""] * len(rivals)) + " |")
            label = f"all {stat['runs']}"
        else:
            label = "(classical, one run)"
        mean = float(np.mean(stat["mean_return"]))
        cells = [f"**{group}**", label, f"{mean:.3f}", f"{point:.3f} [{low:.3f}, {high:.3f}]"]
        cells += [_cell("success", stat["success"]), *worst(runs)]
        improvement = stat.get("improvement", {})
        for name in rivals:
            p = improvement.get(name)
            cells.append("" if p is None else f"{p[0]:.2f} [{p[1]:.2f}, {p[2]:.2f}]")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def best(results: list[PolicyResult], kind: str) -> PolicyResult | None:
    """The policy of ``kind`` with the highest mean return."""
    pool = [r for r in results if r.kind == kind]
    return max(pool, key=lambda r: r.summary()["return"]) if pool else None


def plot_tradeoff(results: list[PolicyResult], path: Path, title: str) -> Path:
    """Transport time against residual swing, every policy's episodes."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 5))
    for r in results:
        t = np.array([ep["transport_time"] for ep in r.episodes])
        s = np.array([max(ep["residual_swing"], 1e-3) for ep in r.episodes])
        ok = np.array([bool(ep["success"]) for ep in r.episodes])
        marker = "o" if r.kind == "baseline" else "^"
        dots = ax.scatter(t[ok], s[ok], label=r.name, marker=marker, s=40, alpha=0.8)
        # Unsettled episodes hollow, in the same colour.
        ax.scatter(t[~ok], s[~ok], marker=marker, s=40, facecolors="none", edgecolors=dots.get_facecolor())
    ax.axhline(0.5, color="r", lw=0.8, ls=":", label="settled tolerance")
    ax.set_xlabel("transport time [s]")
    ax.set_ylabel("residual swing [deg]")
    ax.set_yscale("log")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"{title} (hollow: did not settle)")
    return save_figure(fig, path)


def _slug(env_id: str) -> str:
    return env_id.split("/")[-1]


def benchmark(
    env_ids: list[str] | None = None,
    out: str | Path | None = "benchmark",
    quick: bool = False,
    baselines_only: bool = False,
    progress: bool = True,
    sensitivity: bool | None = None,
    executor: str = "local",
    address: str | None = None,
) -> str:
    """Run the benchmark on each env, write ``BENCHMARK.md``, ``results.json`` and the plots
    into ``out``; returns the Markdown text. Where a nominal crane and its robust suite are
    both run, a table sets them side by side; the sensitivity curves
    (:mod:`crane_lab.sensitivity`) go to ``sensitivity.png`` and ``sensitivity.json``.

    Parameters
    ----------
    env_ids : list of str, optional
        Default: every env with a task set that ``gym.make`` can build.
    out : path or None
        Output folder (None: write nothing).
    quick : bool
        Only the first two tasks of each set (a smoke run).
    baselines_only : bool
        Leave the shipped agents out.
    progress : bool
        Progress bars.
    sensitivity : bool, optional
        Draw the sensitivity curves (default: on a full run of every env, not ``quick``).
    executor : {"local", "ray"}
        Who runs the episodes (:mod:`crane_lab.executors`); the output is the same.
    address : str, optional
        The Ray cluster's address (default: a local Ray instance).

    Returns
    -------
    str
        The Markdown of ``BENCHMARK.md``.
    """
    from crane_lab.executors import check_executor

    check_executor(executor)
    if sensitivity is None:
        sensitivity = env_ids is None and not quick
    if env_ids is None:
        env_ids = [e for e in TASK_SETS if e in gym.registry]
    out_dir = Path(out) if out is not None else None
    sections, records = [], {}
    for env_id in env_ids:
        tasks = task_set(env_id)
        if quick:
            tasks = tasks[:2]
        tasks, everything, bounds, skipped = run_env(
            env_id,
            tasks,
            baselines_only=baselines_only,
            progress=progress,
            executor=executor,
            address=address,
        )
        # The other seeds of a served agent appear in the seeds table only.
        results = [r for r in everything if r.kind != "seed"]
        stats = seed_statistics(everything)
        text = [f"## {env_id}", ""]
        if env_id in BOUND_NOTES and any(b is not None for b in bounds):
            text += [BOUND_NOTES[env_id], ""]
        text += [summary_table(results, bounds), "", task_table(tasks, results, bounds)]
        text += ["", "Per task: transport time [s] / residual swing [deg]; * did not settle."]
        chosen = {} if baselines_only else selections(env_id, tasks=tasks)
        note = selection_note(chosen, len(tasks))
        if note is not None:
            text += ["", note]
        if stats:
            text += [
                "",
                "Every shipped seed of the agents' configs (the served agent is the best seed), and the "
                "best classical controller: the interquartile mean of the return over seeds x tasks with "
                "its 95 % stratified bootstrap confidence interval (rliable); for each agent, over its "
                "seeds, the probability of improvement over `mpc` and over the best other controller "
                "(the chance that it does better on a task drawn at random; 0.5: even).",
                "",
                seeds_table(everything, bounds, stats),
            ]
        if skipped:
            text += ["", "Skipped: " + "; ".join(skipped)]
        if out_dir is not None:
            slug = _slug(env_id)
            tradeoff = plot_tradeoff(results, out_dir / f"{slug}_tradeoff.png", f"{env_id}: every task")
            text += ["", f"![transport time vs residual swing]({tradeoff.name})"]
            agent, classical = best(results, "agent"), best(results, "baseline")
            shown = {r.name: r for r in (agent, classical) if r is not None}
            if shown:
                from crane_gym.render.plots import plot_trajectories

                i = min(SHOWCASE.get(env_id, 0), len(tasks) - 1)
                traj = {f"{name}": r.trajectories[i] for name, r in shown.items()}
                path = plot_trajectories(
                    traj,
                    out_dir / f"{slug}_trajectories.png",
                    f"{env_id}, {tasks[i].name}: best of each kind",
                )
                text += ["", f"![trajectories]({path.name})"]
        sections.append("\n".join(text))
        records[env_id] = {
            "tasks": [_task_record(t) for t in tasks],
            "bounds": bounds,
            "skipped": skipped,
            "policies": {r.name: _policy_record(r) for r in everything},
        }
        if stats:
            records[env_id]["seed_statistics"] = stats
        if chosen:
            records[env_id]["checkpoint_selection"] = chosen
    if any(r in records for r in ROBUST_IDS.values()):
        sections.append(
            "## Nominal and robust\n\nEach controller's mean over the nominal task set and over the robust "
            'suite\'s seeded tasks (`conditions="robust"`: unknown mass and rope length, wind, pushes, a '
            "realistic sensor and drive; controllers designed on the nominal crane, fed through the Kalman "
            "filter and delay predictor; an agent trained on the robust suite has its robust cells "
            "alone).\n\n" + suite_table(records)
        )
    if out_dir is not None and not baselines_only:
        from crane_lab import learning_curves

        picture = learning_curves.plot(learning_curves.curves(env_ids), out_dir / "learning_curves.png")
        if picture is not None:
            sections.append(
                "## Learning curves\n\nEach shipped agent's periodic evaluation during training (its "
                "config's evaluation tasks: the line 'Checkpoint selection' under each crane's table says "
                "whether any of them is a benchmark task), where its json keeps the history; the star "
                f"marks the model that ships.\n\n![learning curves]({picture.name})"
            )
    if sensitivity:
        from crane_lab import sensitivity as sens

        curves = sens.run_sweeps(progress)
        text = [
            "## Sensitivity",
            "",
            sens.__doc__.split("\n\n")[1].replace("\n", " ").replace("``", "`"),
            "",
            sens.table(curves),
        ]
        if out_dir is not None:
            picture = sens.plot(curves, out_dir / "sensitivity.png")
            text += ["", f"![sensitivity curves]({picture.name})"]
            out_dir.mkdir(parents=True, exist_ok=True)
            (out_dir / "sensitivity.json").write_text(json.dumps(curves, indent=2))
        sections.append("\n".join(text))
    markdown = "\n\n".join(sections) + "\n"
    if out_dir is not None:
        out_dir.mkdir(parents=True, exist_ok=True)
        (out_dir / "BENCHMARK.md").write_text(markdown)
        (out_dir / "results.json").write_text(json.dumps(records, indent=2, default=_json_default))
    return markdown


def _policy_record(result: PolicyResult) -> dict[str, Any]:
    record: dict[str, Any] = {"kind": result.kind}
    if result.seed is not None:
        record["seed"] = result.seed
    record["episodes"] = result.episodes
    return record


def _task_record(task: Task) -> dict[str, Any]:
    record: dict[str, Any] = {"name": task.name, "params": task.params, "options": task.options}
    if task.seed is not None:
        record["seed"] = task.seed
    return record


def suite_table(records: dict[str, Any]) -> str:
    """Markdown table of each controller's mean return and success on every crane's
    nominal task set beside its robust suite (:data:`crane_gym.registration.ROBUST_IDS`).

    Only a classical controller is the same policy on both (designed for each crane): an
    agent of the robust suite was trained there, so it gets its robust cells alone, even
    where a nominal agent has its name."""
    head = ["crane", "policy", "nominal return", "robust return", "nominal success", "robust success"]
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    for nominal, robust in ROBUST_IDS.items():
        if nominal not in records or robust not in records:
            continue
        pols_n, pols_r = (
            {n: p for n, p in records[e]["policies"].items() if p.get("kind") != "seed"}
            for e in (nominal, robust)
        )
        both = [n for n in pols_n if n in pols_r and pols_r[n].get("kind", "baseline") == "baseline"]
        rows = [(n, (pols_n[n], pols_r[n])) for n in both]
        rows += [(n, (None, p)) for n, p in pols_r.items() if n not in both]
        for name, runs in rows:
            cells = [_slug(nominal), name]
            for stat in ("return", "success"):
                for run in runs:
                    if run is None:
                        cells.append("")
                        continue
                    value = float(np.mean([float(ep[stat]) for ep in run["episodes"]]))
                    cells.append(_cell(stat, value))
            lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _json_default(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, (tuple, np.ndarray)):
        return list(value)
    raise TypeError(f"not JSON serializable: {type(value).__name__}")
