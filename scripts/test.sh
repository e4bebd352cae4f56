#!/usr/bin/env bash
# Set everything up, then lint and run the test suite.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
. scripts/setup.sh
ruff check .
ruff format --check .
python -m pytest "$@"
