"""Sphinx configuration of the crane-gym documentation (MyST markdown, furo).

Build: ``sphinx-build -W --keep-going docs docs/_build/html``. The pages of the registered
environments and of the controllers are generated from their docstrings when the build
starts (``docs/_ext/generated_pages.py``), so they cannot drift from the code.
"""

from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).parent
sys.path.insert(0, str(HERE / "_ext"))
sys.path.insert(0, str(HERE.parent))

project = "crane-gym"
author = "the crane-gym authors"
copyright = "2026, the crane-gym authors"

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "numpydoc",
    "generated_pages",
]
myst_enable_extensions = ["dollarmath", "colon_fence", "deflist"]
myst_heading_anchors = 3
source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
exclude_patterns = [
    "_build",
    "benchmark/BENCHMARK.md",
    "reproduction/REPORT.md",
    "sweep/SWEEP.md",
    "sweep_dense/SWEEP.md",
    "sweep_fine/SWEEP.md",
    "benchmark/hoist_bound_check.md",
]
html_theme = "furo"
html_title = "crane-gym"
autodoc_member_order = "bysource"
autodoc_typehints = "none"
numpydoc_show_class_members = False
numpydoc_validation_checks = {"GL08", "PR01", "PR02", "RT01"}
# The docstrings' cross references name classes across packages; what autodoc has not
# documented stays plain text rather than failing the build.
nitpicky = False
suppress_warnings = ["myst.xref_missing"]
