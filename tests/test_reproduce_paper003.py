"""Paper 003's reproduction: the residual vibration after the nominal input and after each
improved input falls, on the paper's rig, on the env and on the hoisting crane."""

from __future__ import annotations

import numpy as np
import pytest

from crane_lab.reproduce import PAPERS, paper003
from crane_lab.reproduce.report import Report


@pytest.fixture(scope="module")
def report(tmp_path_factory) -> Report:
    return paper003.run(tmp_path_factory.mktemp("paper003"), progress=False)


def values(report: Report, text: str) -> np.ndarray:
    found = [r.ours for r in report.rows if r.quantity.startswith(text)]
    assert len(found) in (3, 4), f"rows starting {text!r}: {len(found)}"
    return np.array(found)


def test_registered():
    assert PAPERS["paper003"] == "crane_lab.reproduce.paper003"


def test_the_paper_method_reduces_the_residual_vibration_with_each_iteration(report):
    paper = values(report, "semicircle rig, ")
    np.testing.assert_allclose(paper, [12.387, 3.426, 1.532, 0.855], rtol=2e-3)
    assert np.all(np.diff(paper) < 0)
    env = values(report, "semicircle rig on the env")
    np.testing.assert_allclose(env, [12.384, 3.426, 1.530, 0.853], rtol=2e-3)
    assert np.all(np.diff(env) < 0)
    # Holding the input over 20 ms periods changes the result by a few thousandths of a degree.
    np.testing.assert_allclose(env, paper, atol=5e-3)
    newton = values(report, "re-linearized each iteration")
    np.testing.assert_allclose(newton[:2], [3.426, 0.358], rtol=1e-2)
    assert newton[2] < 0.01


def test_the_other_string_sign_and_the_hoisting_crane(report):
    short = values(report, "string shortening")
    np.testing.assert_allclose(short, [16.05, 2.00, 1.118, 0.382], rtol=3e-3)
    assert np.all(np.diff(short) < 0)
    hoist = values(report, "HoistCrane")
    assert hoist[0] == pytest.approx(0.609, rel=2e-3)
    assert hoist[1] == pytest.approx(9.5e-4, rel=3e-2)
    assert hoist[2] < 5e-5 and hoist[3] < 5e-5


def test_figures_and_text(report):
    names = sorted(p.name for p in report.figures)
    assert names == [
        "paper003_fig08_09_length_and_input.png",
        "paper003_fig10_response.png",
        "paper003_fig11_iterations.png",
    ]
    for f in report.figures:
        data = f.read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000
    md = report.to_markdown()
    assert "3rd improved input" in md and "l0" not in md.split("|")[0]
    assert "0.5 m string" in report.text
