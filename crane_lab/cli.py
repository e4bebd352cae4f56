"""``crane-gym`` command line: thin shims over importable functions."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from typing import Any

#: The task set of the default evaluation: the paper-000 transfers and a spread around them.
DEFAULT_DISTANCES = (1.8, 2.2, 0.5, 1.0, -1.5, 2.5)


def _json_dict(text: str) -> dict[str, Any]:
    try:
        value = json.loads(text)
    except json.JSONDecodeError as exc:
        raise argparse.ArgumentTypeError(f"not valid JSON ({exc}): {text!r}") from None
    if not isinstance(value, dict):
        raise argparse.ArgumentTypeError(f"expected a JSON object, got {text!r}")
    return value


def distance_options(env_id: str, env_kwargs: dict[str, Any], distances: Sequence[float]) -> list[dict]:
    """Reset options of a transfer over each distance: ``distance`` on the 1D and the hoisting
    crane (whose rope lengths are then drawn from the seed), ``target = (d, 0)`` on the 2D
    crane; the path pendulum's path is fixed, so it takes none."""
    import gymnasium as gym

    from crane_gym.envs.transfer_core import crane_kind

    kind = crane_kind(gym.make(env_id, **env_kwargs))
    if kind == "2d":
        return [{"target": (float(d), 0.0)} for d in distances]
    if kind == "path":
        return [{} for _ in distances]
    return [{"distance": float(d)} for d in distances]


def task_label(episode: dict[str, Any]) -> str:
    """The task of an episode's metrics, as the per-episode listing shows it."""
    if "task_distance" in episode:
        return f"d={episode['task_distance']:+.2f} m"
    if "task_target" in episode:
        x, y = episode["task_target"]
        return f"target=({x:+.2f}, {y:+.2f}) m"
    return f"seed {episode['seed']}"


def evaluate_policies(
    env_id: str,
    policies: Sequence[str],
    distances: Sequence[float],
    env_kwargs: dict[str, Any],
    seed: int = 0,
    progress: bool = True,
    agents: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """Evaluate the named baseline policies, and the trained ``agents`` (policies by name),
    on one task set; returns each one's :class:`~crane_gym.evaluation.Evaluation` by name."""
    import gymnasium as gym

    import baselines
    import crane_gym

    options = distance_options(env_id, env_kwargs, distances)
    rows = {}
    for name in [*policies, *(agents or {})]:
        env = gym.make(env_id, **env_kwargs)
        policy = (agents or {})[name] if name not in policies else baselines.make(name, env)
        if callable(getattr(policy, "for_env", None)):
            policy = policy.for_env(env)  # a residual agent's controller, designed for this crane
        result = crane_gym.evaluate(
            policy, env, n_episodes=len(options), seed=seed, options=options, progress=progress
        )
        rows[name] = result
        env.close()
    return rows


def applicable_policies(env_id: str, env_kwargs: dict[str, Any]) -> list[str]:
    """The registered baselines that accept this env (each refuses others with ValueError)."""
    import gymnasium as gym

    import baselines

    env = gym.make(env_id, **env_kwargs)
    names = []
    for name in baselines.REGISTRY:
        try:
            baselines.make(name, env)
        except ValueError:
            continue
        names.append(name)
    env.close()
    return names


def _cmd_evaluate(args: argparse.Namespace) -> int:
    from crane_gym.evaluation import format_table
    from crane_gym.registration import ENV_IDS

    if args.env not in ENV_IDS:
        raise ValueError(f"unknown --env {args.env!r}; crane-gym's envs are: {', '.join(ENV_IDS)}")
    env_kwargs = dict(args.env_kwargs or {})
    for key in ("preset", "actuator", "dt"):
        if getattr(args, key) is not None:
            env_kwargs[key] = getattr(args, key)
    if args.distances is not None and args.env == "CraneGym/PathPendulum-v0":
        raise ValueError(
            "--distances does not apply to CraneGym/PathPendulum-v0: its path is fixed by the rig's "
            "parameters (set them with --env-kwargs); use --episodes for the number of episodes"
        )
    distances = list(args.distances if args.distances is not None else DEFAULT_DISTANCES)
    if args.env == "CraneGym/PathPendulum-v0":
        distances = distances[: args.episodes] if args.episodes else distances
    agents = {}
    if args.agent or args.pretrained:
        import agents as zoo

        if args.agent:
            agents[f"agent {args.agent}"] = zoo.load_run(args.agent, args.algo)
        if args.pretrained:
            agents[f"{args.pretrained} (pretrained)"] = zoo.load_pretrained(args.env, args.pretrained)
    if args.policies:
        policies = args.policies
    elif agents:
        policies = []
    else:
        policies = applicable_policies(args.env, env_kwargs)
    results = evaluate_policies(
        args.env, policies, distances, env_kwargs, args.seed, not args.no_progress, agents
    )
    tasks = "seeded episodes" if args.env == "CraneGym/PathPendulum-v0" else f"distances {distances} m"
    print(f"\n{args.env} {json.dumps(env_kwargs)}; tasks: {tasks}\n")
    print(format_table({name: r.summary for name, r in results.items()}))
    if args.plot:
        from crane_gym.render.plots import plot_trajectories

        first = {name: r.trajectories[0] for name, r in results.items()}
        path = plot_trajectories(first, args.plot, f"{args.env}, first task")
        print(f"\nplot of the first task written to {path}")
    if args.per_episode:
        for name, r in results.items():
            print(f"\n{name}:")
            for ep in r.episodes:
                print(
                    f"  {task_label(ep)}  transport {ep['transport_time']:.2f} s  "
                    f"residual {ep['residual_swing']:.3f} deg  max {ep['max_swing']:.2f} deg  "
                    f"error {ep['position_error'] * 100:.2f} cm  success {ep['success']}  "
                    f"return {ep['return']:.3f}"
                )
    return 0


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from crane_lab.reproduce import reproduce

    reports = reproduce(args.papers or None, args.out, progress=not args.no_progress)
    text = "\n".join(r.to_markdown() for r in reports)
    print(text)
    if args.out:
        from pathlib import Path

        path = Path(args.out) / "REPORT.md"
        path.write_text(text)
        print(f"report and figures written to {path.parent}")
    return 0


def _cmd_train(args: argparse.Namespace) -> int:
    from agents.train import train

    options = {
        "n_timesteps": args.n_timesteps,
        "env_kwargs": args.env_kwargs,
        "log_folder": args.log_folder,
        "progress": not args.no_progress,
        "hyperparams": args.hyperparams,
    }
    if args.seeds is None:
        if args.executor != "local" or args.ray_address:
            raise ValueError("--executor and --ray-address run several seeds: give them with --seeds")
        run_dir = train(args.algo, args.env, seed=args.seed, **options)
        print(f"model, config and logs written to {run_dir} (a new folder: earlier runs are kept)")
        return 0
    from crane_lab.experiments import seeds_table, train_seeds

    if args.executor == "ray":
        options["progress"] = False  # the workers' bars would interleave
    summary = train_seeds(args.algo, args.env, args.seeds, args.executor, args.ray_address, **options)
    print(seeds_table(summary))
    print(f"one run folder per seed; the summary is {summary['path']}")
    return 0


def _executor_arguments(parser: argparse.ArgumentParser, what: str, note: str = "") -> None:
    from crane_lab.executors import EXECUTORS, INSTALL_RAY

    parser.add_argument(
        "--executor",
        choices=EXECUTORS,
        default="local",
        help=f"who runs {what}: this process, or Ray ({INSTALL_RAY}){note}",
    )
    parser.add_argument(
        "--ray-address",
        metavar="ADDR",
        help="a Ray cluster to run on (HOST:PORT of `ray start --head`, or auto); default: a local Ray",
    )


def _cmd_tune(args: argparse.Namespace) -> int:
    from crane_lab.tune import tune

    result = tune(
        args.algo,
        args.env,
        args.trials,
        args.search_space,
        storage=args.storage,
        executor=args.executor,
        address=args.ray_address,
        seed=args.seed,
        n_timesteps=args.n_timesteps,
        env_kwargs=args.env_kwargs,
        hyperparams=args.hyperparams,
    )
    print(result["entry"])
    resumed = f"; {result['interrupted']} interrupted trial(s) run again" if result["interrupted"] else ""
    print(
        f"{result['finished']} trials finished ({result['ran']} by this call{resumed}); best evaluation "
        f"return {result['best_value']:.3f}; the entry is in {result['path']}"
    )
    return 0


def _cmd_benchmark(args: argparse.Namespace) -> int:
    from crane_lab.benchmark import benchmark

    text = benchmark(
        args.envs or None,
        out=args.out,
        quick=args.quick,
        baselines_only=args.baselines_only,
        progress=not args.no_progress,
        sensitivity=args.sensitivity,
        executor=args.executor,
        address=args.ray_address,
    )
    print(text)
    if args.out:
        print(f"table, results and plots written to {args.out}")
    return 0


def _cmd_animate(args: argparse.Namespace) -> int:
    from pathlib import Path

    from crane_lab.animation import animate_all

    for path in animate_all(Path(args.results), Path(args.out), args.envs or None):
        print(f"wrote {path} ({path.stat().st_size / 1024:.0f} KiB)")
    return 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    from crane_lab.range_sweep import BASELINES, DISTANCES, ROPE_LENGTHS, sweep

    text = sweep(
        out=args.out,
        distances=DISTANCES if args.distances is None else args.distances,
        rope_lengths=ROPE_LENGTHS if args.rope_lengths is None else args.rope_lengths,
        baselines=BASELINES if args.baselines is None else args.baselines,
        algos=[] if args.no_agents else args.algos,
        progress=not args.no_progress,
        executor=args.executor,
        address=args.ray_address,
    )
    print(text)
    if args.out:
        print(f"table, results and heat maps written to {args.out}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The ``crane-gym`` command's parser, one sub-command per function it calls."""
    import crane_gym

    parser = argparse.ArgumentParser(prog="crane-gym", description=__doc__)
    parser.add_argument("--version", action="version", version=f"%(prog)s {crane_gym.__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    ev = sub.add_parser("evaluate", help="score classical policies on a fixed task set and print a table")
    ev.add_argument("--env", default="CraneGym/Crane1D-v0", help="environment id")
    ev.add_argument("--policies", nargs="+", help="baseline names (default: all)")
    ev.add_argument(
        "--agent",
        metavar="PATH",
        help="also score a trained agent: a run folder or model zip (pickles: load only files you trust)",
    )
    ev.add_argument("--algo", help="the --agent's algorithm where its folder has no config.yml")
    ev.add_argument("--pretrained", metavar="ALGO", help="also score the shipped agent of this algorithm")
    ev.add_argument("--episodes", type=int, help="episodes on PathPendulum (default: 6)")
    ev.add_argument(
        "--distances",
        nargs="+",
        type=float,
        default=None,
        help=f"transfer distances [m] (default: {' '.join(map(str, DEFAULT_DISTANCES))})",
    )
    ev.add_argument("--preset", help="parameter preset, e.g. paper000")
    ev.add_argument("--actuator", choices=["acceleration", "velocity", "force"])
    ev.add_argument("--dt", type=float, help="control period [s]")
    ev.add_argument(
        "--env-kwargs",
        type=_json_dict,
        help='extra gym.make kwargs as JSON, e.g. \'{"params": {"rope_length": 2.0}}\'',
    )
    ev.add_argument("--seed", type=int, default=0)
    ev.add_argument("--per-episode", action="store_true", help="also print every episode")
    ev.add_argument("--plot", metavar="FILE", help="save a trajectory plot of the first task (e.g. plot.png)")
    ev.add_argument("--no-progress", action="store_true", help="hide the progress bars")
    ev.set_defaults(func=_cmd_evaluate)
    rp = sub.add_parser("reproduce", help="the papers' reported numbers beside ours, with their figures")
    rp.add_argument("papers", nargs="*", help="paper ids, e.g. paper000 (default: all)")
    rp.add_argument("--out", default="reproduction", help="folder for the figures and REPORT.md")
    rp.add_argument("--no-progress", action="store_true", help="hide the progress bars")
    rp.set_defaults(func=_cmd_reproduce)
    tr = sub.add_parser("train", help="train a Stable-Baselines3 agent from the shipped hyperparameters")
    tr.add_argument(
        "--algo",
        required=True,
        help="ppo, sac, td3, ppo_lstm (a recurrent policy); "
        "ppo_residual for PPO correcting a classical controller",
    )
    tr.add_argument("--env", default="CraneGym/Crane1D-v0", help="environment id")
    seeds = tr.add_mutually_exclusive_group()
    seeds.add_argument("--seed", type=int, default=0)
    seeds.add_argument(
        "--seeds", type=int, nargs="+", metavar="N", help="one run per seed, and their statistics"
    )
    tr.add_argument("--n-timesteps", type=int, help="override the config's training budget")
    tr.add_argument("--env-kwargs", type=_json_dict, help="gym.make kwargs as JSON, merged over the config's")
    tr.add_argument("--log-folder", default="logs", help="root folder of the run folders")
    tr.add_argument(
        "--hyperparams",
        type=_json_dict,
        help="JSON object of entries replacing the config's, e.g. '{\"learning_starts\": 100}'",
    )
    tr.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    _executor_arguments(tr, "the --seeds runs")
    tr.set_defaults(func=_cmd_train)
    tu = sub.add_parser("tune", help="a resumable hyperparameter sweep over a zoo config's keys (Optuna)")
    tu.add_argument("--algo", required=True, help="ppo, sac, td3, ppo_lstm or ppo_residual")
    tu.add_argument("--env", default="CraneGym/Crane1D-v0", help="environment id")
    tu.add_argument("--trials", type=int, required=True, help="trials to have finished (a rerun resumes)")
    tu.add_argument(
        "--search-space", required=True, metavar="FILE", help="yml of the config's keys and ranges"
    )
    tu.add_argument("--storage", default="tune", metavar="DIR", help="the study, the trials' runs, best.yml")
    tu.add_argument("--seed", type=int, default=0, help="seed of the sampler and of every trial's run")
    tu.add_argument("--n-timesteps", type=int, help="each trial's budget (default: the config's)")
    tu.add_argument("--env-kwargs", type=_json_dict, help="gym.make kwargs as JSON, merged over the config's")
    tu.add_argument(
        "--hyperparams", type=_json_dict, help="JSON entries replacing the config's in every trial"
    )
    _executor_arguments(tu, "the trials", ", as Ray Tune trials through OptunaSearch, several at a time")
    tu.set_defaults(func=_cmd_tune)
    bm = sub.add_parser("benchmark", help="every baseline and shipped agent on each env's fixed task set")
    bm.add_argument("envs", nargs="*", help="env ids (default: every env with a task set)")
    bm.add_argument("--out", default="benchmark", help="folder for BENCHMARK.md, results.json and the plots")
    bm.add_argument("--quick", action="store_true", help="only the first two tasks of each set")
    bm.add_argument("--baselines-only", action="store_true", help="leave the shipped agents out")
    bm.add_argument("--no-progress", action="store_true", help="hide the progress bars")
    bm.add_argument(
        "--sensitivity",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="draw the sensitivity curves (default: on a full run of every env)",
    )
    _executor_arguments(bm, "the episodes", "; the results are the same")
    bm.set_defaults(func=_cmd_benchmark)
    sw = sub.add_parser(
        "sweep",
        help="Crane1D: each policy's transport time / time-optimal bound over distances x rope lengths",
    )
    sw.add_argument("--out", default="sweep", help="folder for SWEEP.md, sweep.json and sweep.png")
    sw.add_argument(
        "--distances", type=float, nargs="+", help="transfer distances [m] (default: 0.5-2.5 m both ways)"
    )
    sw.add_argument("--rope-lengths", type=float, nargs="+", help="rope lengths [m] (default: 1.0-2.5 m)")
    sw.add_argument(
        "--baselines", nargs="*", help="classical controllers beside the agents (default: time_optimal zv)"
    )
    sw.add_argument("--algos", nargs="+", help="only the shipped agents of these algorithms (default: all)")
    sw.add_argument("--no-agents", action="store_true", help="leave the shipped agents out")
    sw.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    _executor_arguments(sw, "the episodes", "; the results are the same")
    sw.set_defaults(func=_cmd_sweep)
    an = sub.add_parser(
        "animate", help="a GIF per crane: its best controller beside its best agent on one task (MuJoCo)"
    )
    an.add_argument("envs", nargs="*", help="env ids (default: every crane of the results)")
    an.add_argument("--results", default="docs/benchmark/results.json", help="results.json of a benchmark")
    an.add_argument("--out", default="docs/benchmark/animations", help="folder for the GIFs")
    an.set_defaults(func=_cmd_animate)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``crane-gym`` command."""
    import gymnasium as gym

    from crane_gym.extras import MissingExtra, require

    args = build_parser().parse_args(argv)
    try:
        require("lab", "the crane-gym command")
        return args.func(args)
    except (ValueError, TypeError, MissingExtra, gym.error.Error) as exc:
        print(f"crane-gym: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
