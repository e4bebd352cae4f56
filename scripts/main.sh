#!/usr/bin/env bash
# Set everything up, then run the main job: every classical controller and every shipped
# agent on each crane's fixed task set (crane-gym benchmark), written to docs/benchmark/, and
# its headline table printed at the end. With --full first (bash scripts/main.sh --full) also
# the sensitivity curves of the 1D controllers (docs/benchmark/sensitivity.png), the Crane1D
# sweep over distances x rope lengths (docs/sweep/), the PPO agent's sweep on a finer grid of
# rope lengths (docs/sweep_fine/) and on a dense grid of distances and rope lengths, every
# 0.05 m of each (docs/sweep_dense/). Other arguments go to crane-gym benchmark.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
full=0
if [ "${1:-}" = "--full" ]; then
  full=1
  shift
fi
. scripts/setup.sh
out=docs/benchmark
args=("$@")
for ((i = 0; i < ${#args[@]}; i++)); do
  if [ "${args[$i]}" = "--out" ] && [ $((i + 1)) -lt ${#args[@]} ]; then out="${args[$((i + 1))]}"; fi
done
if [ "$full" -eq 1 ]; then
  crane-gym benchmark --out docs/benchmark "$@"
else
  crane-gym benchmark --out docs/benchmark --no-sensitivity "$@"
fi
if [ "$full" -eq 1 ]; then
  crane-gym sweep --out docs/sweep
  crane-gym sweep --out docs/sweep_fine --distances 0.5 0.8 1.1 1.4 1.7 2.0 2.3 2.5 \
    --rope-lengths $(seq -f %.2f 1 0.05 2.5) --algos ppo --baselines time_optimal
  crane-gym sweep --out docs/sweep_dense --distances $(seq -f %.2f 0.5 0.05 2.5) \
    --rope-lengths $(seq -f %.2f 1 0.05 2.5) --algos ppo --baselines
fi
echo
echo "Headline (mean return; the best controller beside the best shipped agent):"
python -m crane_lab.headline "$out/results.json"
