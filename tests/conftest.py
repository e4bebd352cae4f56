import sys
from pathlib import Path

import crane_gym  # noqa: F401  (registers the env ids)

# The benchmark scripts' functions are tested on their short settings.
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
