#!/usr/bin/env bash
# Set everything up, then run the main job: every classical controller and every shipped
# agent on each crane's fixed task set (crane-gym benchmark), written to docs/benchmark/,
# and on a full run the Crane1D sweep over distances x rope lengths, to docs/sweep/.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
. scripts/setup.sh
crane-gym benchmark --out docs/benchmark "$@"
if [ "$#" -eq 0 ]; then
  crane-gym sweep --out docs/sweep
fi
