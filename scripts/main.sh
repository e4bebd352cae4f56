#!/usr/bin/env bash
# Set everything up, then run the main job: the classical policies on the 1D crane.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
. scripts/setup.sh
crane-gym evaluate "$@"
