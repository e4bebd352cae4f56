#!/usr/bin/env bash
# Set everything up, then run the main job: every classical controller and every shipped
# agent on each crane's fixed task set (crane-gym benchmark), written to docs/benchmark/,
# and on a full run the Crane1D sweep over distances x rope lengths, to docs/sweep/, and
# the PPO agents' sweep on a finer grid of rope lengths, to docs/sweep_fine/, and on a
# dense grid of distances and rope lengths (every 0.05 m of each), to docs/sweep_dense/.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
. scripts/setup.sh
crane-gym benchmark --out docs/benchmark "$@"
if [ "$#" -eq 0 ]; then
  crane-gym sweep --out docs/sweep
  crane-gym sweep --out docs/sweep_fine --distances 0.5 0.8 1.1 1.4 1.7 2.0 2.3 2.5 \
    --rope-lengths $(seq -f %.2f 1 0.05 2.5) --algos ppo --baselines time_optimal
  crane-gym sweep --out docs/sweep_dense --distances $(seq -f %.2f 0.5 0.05 2.5) \
    --rope-lengths $(seq -f %.2f 1 0.05 2.5) --algos ppo --baselines
fi
