"""The comparison a reproduction returns: the paper's numbers beside ours."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path


@dataclass(frozen=True)
class Row:
    """One reproduced quantity.

    Parameters
    ----------
    quantity : str
        What is compared, e.g. ``"1.8 m transfer, time at rest"``.
    paper : str
        The paper's value as printed (a string: papers print ranges and approximations).
    ours : float
        Our simulated value.
    unit : str
        Unit of both.
    note : str
        Why they differ, where they do.
    """

    quantity: str
    paper: str
    ours: float
    unit: str = ""
    note: str = ""


@dataclass
class Report:
    """A paper's reproduction: the comparison table, the figures written and a discussion."""

    paper: str
    title: str
    rows: list[Row] = field(default_factory=list)
    figures: list[Path] = field(default_factory=list)
    text: str = ""

    def to_markdown(self) -> str:
        """The report as Markdown: a heading, the table, the figures and the discussion."""
        lines = [
            f"## {self.paper}: {self.title}",
            "",
            "| quantity | paper | ours | unit | note |",
            "|---|---|---|---|---|",
        ]
        for r in self.rows:
            lines.append(f"| {r.quantity} | {r.paper} | {r.ours:.4g} | {r.unit} | {r.note} |")
        if self.figures:
            lines += ["", "Figures: " + ", ".join(f"`{Path(f).name}`" for f in self.figures)]
        if self.text:
            lines += ["", self.text.strip()]
        return "\n".join(lines) + "\n"
