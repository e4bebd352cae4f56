"""Reproductions of the four source papers: each paper's reported numbers beside ours.

Each ``paperNNN`` module exposes ``run(out_dir, progress=True) -> Report``: it simulates the
paper's experiments, writes the plots that correspond to the paper's figures into ``out_dir``
and returns the comparison. ``crane-gym reproduce`` runs them and prints the tables.
"""

from __future__ import annotations

import importlib
import importlib.util
from collections.abc import Sequence
from pathlib import Path

from crane_lab.reproduce.report import Report, Row

#: Paper id -> module holding its ``run``.
PAPERS: dict[str, str] = {}


def register(paper: str, module: str) -> None:
    """Make ``module`` (with a ``run(out_dir, progress)``) the reproduction of ``paper``."""
    PAPERS[paper] = module


def reproduce(
    papers: Sequence[str] | None = None, out_dir: str | Path = "reproduction", progress: bool = True
) -> list[Report]:
    """Run the reproductions of ``papers`` (default: all) and return their reports.

    Raises
    ------
    ValueError
        For an unknown paper id (the message lists the known ones).
    """
    names = list(PAPERS) if papers is None else list(papers)
    unknown = [p for p in names if p not in PAPERS]
    if unknown:
        raise ValueError(f"unknown paper {unknown[0]!r}; allowed: {', '.join(PAPERS) or '(none)'}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    return [importlib.import_module(PAPERS[p]).run(out, progress=progress) for p in names]


for _paper in ("paper000", "paper001", "paper002", "paper003"):
    if importlib.util.find_spec(f"crane_lab.reproduce.{_paper}") is not None:
        register(_paper, f"crane_lab.reproduce.{_paper}")

__all__ = ["PAPERS", "Report", "Row", "register", "reproduce"]
