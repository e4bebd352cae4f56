#!/usr/bin/env bash
# Create the project's virtual environment (if missing) and install crane-gym into it.
# Sourced by scripts/main.sh and scripts/test.sh; nothing needs to be installed by hand.
#   CRANE_GYM_VENV   where the environment lives (default: .venv in the repository)
#   CRANE_GYM_TORCH  the torch requirement installed first (default: torch==2.13.0)
#   TORCH_INDEX_URL  an index to take torch from, e.g. PyTorch's CPU-only wheel index
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
venv="${CRANE_GYM_VENV:-.venv}"
if [ ! -x "$venv/bin/python" ]; then
    "${PYTHON:-python3}" -m venv "$venv"
fi
# shellcheck disable=SC1091
. "$venv/bin/activate"
export PIP_DISABLE_PIP_VERSION_CHECK=1
# torch first and pinned, so that the package's "torch>=2.1" never pulls a multi-GB CUDA build.
if ! python -c "import torch" >/dev/null 2>&1; then
    python -m pip install -q ${TORCH_INDEX_URL:+--index-url "$TORCH_INDEX_URL"} "${CRANE_GYM_TORCH:-torch==2.13.0}"
fi
python -m pip install -q -e ".[all,test,docs]"
