"""``crane-gym reproduce``: runs the registered reproductions and writes their report."""

import sys
import types

import pytest

from crane_lab import reproduce
from crane_lab.cli import main
from crane_lab.reproduce.report import Report, Row


@pytest.fixture
def fake_paper(monkeypatch, tmp_path):
    module = types.ModuleType("fake_reproduction")

    def run(out_dir, progress=True):
        figure = out_dir / "fake_fig1.png"
        figure.write_bytes(b"png")
        return Report(
            "paper999", "a fake paper", [Row("period", "2.60", 2.56, "s", "rounding")], [figure], "Text."
        )

    module.run = run
    monkeypatch.setitem(sys.modules, "fake_reproduction", module)
    monkeypatch.setitem(reproduce.PAPERS, "paper999", "fake_reproduction")
    return tmp_path


def test_every_paper_is_registered():
    assert set(reproduce.PAPERS) >= {"paper000", "paper001", "paper002", "paper003"}


def test_cli_prints_and_writes_the_report(fake_paper, capsys):
    assert main(["reproduce", "paper999", "--out", str(fake_paper), "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert "| period | 2.60 | 2.56 | s | rounding |" in out
    text = (fake_paper / "REPORT.md").read_text()
    assert text.startswith("## paper999: a fake paper") and "`fake_fig1.png`" in text and "Text." in text


def test_unknown_paper_is_refused(capsys):
    assert main(["reproduce", "paper42", "--no-progress"]) == 2
    assert "unknown paper 'paper42'; allowed: paper000" in capsys.readouterr().err
