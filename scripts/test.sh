#!/usr/bin/env bash
# Set everything up, then lint and run the test suite.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
. scripts/setup.sh
ruff check .
ruff format --check .
# One worker per core (pytest-xdist), a test file per worker so module fixtures are built once.
python -m pytest -n "${CRANE_GYM_TEST_WORKERS:-auto}" --dist loadfile "$@"
