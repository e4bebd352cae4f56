"""The contract's property test at length: random cranes (parameters across their documented
ranges, every drive and backend, the flexible rope included) under random, bang-bang and
extreme action sequences, until at least ``--steps`` steps.

Run: ``python benchmarks/fuzz_contract.py [--steps 1000000] [--seed 0]``. Prints the steps,
episodes and cases run, how the episodes ended, and every case that broke the contract (an
exception, a NaN or out-of-space observation, a state jump, a non-finite reward), and the
cases refused at ``gym.make`` with a clear error (``env_fuzz.REFUSALS``).
"""

from __future__ import annotations

import argparse
import collections
import sys
import time
from pathlib import Path

import numpy as np
from tqdm.auto import tqdm

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from env_fuzz import draw_case, run_case  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=1_000_000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--no-progress", action="store_true")
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    steps = cases = 0
    endings: collections.Counter[str] = collections.Counter()
    per_env: collections.Counter[str] = collections.Counter()
    failures = []
    refused = []
    start = time.perf_counter()
    with tqdm(total=args.steps, unit="step", disable=args.no_progress) as bar:
        while steps < args.steps:
            case = draw_case(rng, flexible=rng.random() < 0.05)
            try:
                result = run_case(case)
            except Exception as exc:  # every failure is reported, none stops the run
                failures.append(
                    (case["env_id"], case["kwargs"], case["seed"], f"{type(exc).__name__}: {exc}"[:300])
                )
                print("broke the contract:", failures[-1], flush=True)
                continue
            if result["refused"]:
                refused.append((case["env_id"], case["kwargs"], result["refused"][:160]))
                continue
            cases += 1
            before, steps = steps, steps + result["steps"]
            per_env[case["env_id"]] += result["steps"]
            endings.update(result["endings"])
            bar.update(result["steps"])
            if steps // 100_000 > before // 100_000:  # a running account, should the run be cut short
                print(
                    f"... {steps:,} steps, {cases:,} cases, {len(refused)} refused, "
                    f"{len(failures)} broke the contract",
                    flush=True,
                )
    wall = time.perf_counter() - start
    print(f"steps {steps:,}, cases {cases:,}, episodes ended {sum(endings.values()):,}, wall {wall:.0f} s")
    print("steps per env: " + ", ".join(f"{k} {v:,}" for k, v in per_env.items()))
    print("episode endings: " + ", ".join(f"{k} {v:,}" for k, v in endings.most_common()))
    print(f"cases refused at gym.make with a clear error: {len(refused)}")
    for r in refused[:10]:
        print("  ", r)
    print(f"cases that broke the contract: {len(failures)}")
    for failure in failures:
        print("  ", failure)


if __name__ == "__main__":
    main()
