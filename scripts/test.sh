#!/usr/bin/env bash
# Set everything up, then lint, build the docs and run the test suite.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
. scripts/setup.sh
ruff check .
ruff format --check .
# The documentation site, warnings as errors (its env and controller pages are generated).
sphinx-build -E -W --keep-going -q docs docs/_build/html
# One worker per core (pytest-xdist), a test file per worker so module fixtures are built once.
python -m pytest -n "${CRANE_GYM_TEST_WORKERS:-auto}" --dist loadfile "$@"
