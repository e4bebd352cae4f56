"""Who runs the independent pieces of an experiment: this process (``"local"``, the
default), or Ray (``"ray"``: a local Ray instance, or a cluster at ``address``).

The pieces are calls of a module-level function on picklable arguments (a benchmark
episode, a training seed). Results come back in the order of the calls, whichever worker
ran them, so a run's output is the same under every executor. Under Ray a call whose
worker dies (a killed process, a lost node) is run again, up to :data:`RETRIES` times;
each call's result is kept once, by its place in the list, so nothing is lost or counted
twice.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from crane_gym.extras import MissingExtra

#: The executors.
EXECUTORS = ("local", "ray")

#: Times Ray runs a call again after its worker died.
RETRIES = 3

#: How to get Ray, for the error that says so.
INSTALL_RAY = "pip install 'crane-gym[distributed]'"


def check_executor(executor: str) -> str:
    """``executor`` if it is one of :data:`EXECUTORS`, else ValueError naming them."""
    if executor not in EXECUTORS:
        raise ValueError(f"executor must be one of {', '.join(EXECUTORS)}, got {executor!r}")
    return executor


def require_ray() -> Any:
    """The ``ray`` module, or :class:`MissingExtra` saying how to install it."""
    try:
        import ray
    except ImportError as exc:
        raise MissingExtra(f"--executor ray needs Ray, an optional extra: {INSTALL_RAY}") from exc
    return ray


def init_ray(address: str | None = None) -> Any:
    """Connect to Ray: the cluster at ``address`` (``"auto"``, ``"HOST:PORT"``), or a local
    instance started here. An instance already connected in this process is kept."""
    ray = require_ray()
    if not ray.is_initialized():
        ray.init(address=address, include_dashboard=False, log_to_driver=False)
    return ray


def run_calls(
    fn: Callable[..., Any],
    calls: Sequence[tuple],
    executor: str = "local",
    address: str | None = None,
    progress: bool = True,
    desc: str = "",
) -> list[Any]:
    """``[fn(*args) for args in calls]``, run by ``executor``.

    Parameters
    ----------
    fn : callable
        A module-level function (Ray workers import it by name).
    calls : sequence of tuple
        The arguments of each call.
    executor : {"local", "ray"}
    address : str, optional
        Ray's cluster address (default: a local Ray instance); only with ``"ray"``.
    progress : bool
        A progress bar over the calls.
    desc : str
        The progress bar's label.

    Returns
    -------
    list
        The results, in the order of ``calls``.
    """
    check_executor(executor)
    if address is not None and executor != "ray":
        raise ValueError(f"a Ray address ({address!r}) needs executor 'ray', got {executor!r}")
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(calls), desc=desc or None, unit="call")
    try:
        if executor == "local":
            results = []
            for args in calls:
                results.append(fn(*args))
                if bar is not None:
                    bar.update(1)
            return results
        ray = init_ray(address)
        remote = ray.remote(max_retries=RETRIES)(fn)
        refs = [remote.remote(*args) for args in calls]
        pending = list(refs)
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            if bar is not None:
                bar.update(len(done))
        return ray.get(refs)
    finally:
        if bar is not None:
            bar.close()
