#!/usr/bin/env bash
# Set everything up, then run the main job: every classical controller and every shipped
# agent on each crane's fixed task set (crane-gym benchmark), written to docs/benchmark/.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
. scripts/setup.sh
crane-gym benchmark --out docs/benchmark "$@"
