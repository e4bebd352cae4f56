"""The benchmark's headline: on each crane the best classical controller beside the best
shipped agent, from the ``results.json`` that ``crane-gym benchmark`` writes.

``python -m crane_lab.headline docs/benchmark/results.json`` prints the table the README
shows (a test holds the README to it), and ``scripts/main.sh`` prints it after the benchmark.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

from crane_lab.benchmark import worst_ratio


def _mean(record: dict[str, Any], key: str) -> float:
    return float(np.mean([float(ep[key]) for ep in record["episodes"]]))


def _cell(name: str, record: dict[str, Any], bounds: list[float | None], best: bool) -> str:
    value = f"{_mean(record, 'return'):.3f}"
    text = f"`{name.removesuffix(' (agent)')}` " + (f"**{value}**" if best else value)
    if record["kind"] != "baseline" and bounds and None not in bounds:
        text += f", worst task {worst_ratio([record['episodes']], bounds):.3f}x"
    success = _mean(record, "success")
    return text if success == 1.0 else f"{text} ({success:.0%} settled)"


def best_policies(record: dict[str, Any]) -> dict[str, tuple[str, dict[str, Any]] | None]:
    """The classical controller and the served agent with the highest mean return.

    Parameters
    ----------
    record : dict
        A crane's entry of ``results.json``.

    Returns
    -------
    dict
        ``{"baseline": (name, policy_record), "agent": (name, policy_record)}``, ``None``
        for a kind the crane has none of.
    """
    best: dict[str, tuple[str, dict[str, Any]] | None] = {}
    for kind in ("baseline", "agent"):
        mine = {n: p for n, p in record["policies"].items() if p["kind"] == kind}
        best[kind] = max(mine.items(), key=lambda item: _mean(item[1], "return")) if mine else None
    return best


def headline(results: dict[str, Any]) -> str:
    """The markdown table: per crane, the classical controller and the served agent with the
    highest mean return (the higher of the two in bold); an agent's worst task as its
    transport time over the bound, where the crane has bounds.

    Parameters
    ----------
    results : dict
        The benchmark's ``results.json``: per crane id, its policies' episodes and its
        tasks' bounds.

    Returns
    -------
    str
        The table, a row per crane.

    Examples
    --------
    >>> episode = {"return": -2.0, "success": 1.0, "transport_time": 5.5}
    >>> results = {"CraneGym/Crane1D-v0": {"bounds": [5.0], "policies": {
    ...     "zv": {"kind": "baseline", "episodes": [episode]},
    ...     "ppo (agent)": {"kind": "agent", "episodes": [{**episode, "return": -1.5}]}}}}
    >>> print(headline(results).splitlines()[-1])
    | Crane1D | `zv` -2.000 | `ppo` **-1.500**, worst task 1.100x |
    """
    rows = ["| crane | best controller | best agent |", "|---|---|---|"]
    for env_id, record in results.items():
        bounds = record.get("bounds") or []
        best = best_policies(record)
        scores = {k: _mean(v[1], "return") for k, v in best.items() if v is not None}
        top = max(scores, key=scores.get) if len(scores) == 2 else None
        cells = [
            _cell(v[0], v[1], bounds, k == top) if v is not None else "none shipped" for k, v in best.items()
        ]
        rows.append(f"| {env_id.split('/')[-1].removesuffix('-v0')} | {cells[0]} | {cells[1]} |")
    return "\n".join(rows)


def main(argv: list[str] | None = None) -> int:
    """``python -m crane_lab.headline RESULTS``: print the headline table."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("results", type=Path, help="results.json of crane-gym benchmark")
    args = parser.parse_args(argv)
    print(headline(json.loads(args.results.read_text())))
    return 0


if __name__ == "__main__":
    sys.exit(main())
