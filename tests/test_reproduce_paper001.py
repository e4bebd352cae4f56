"""Paper 001's reproduction: the report's design numbers, and the simulated experiments at
10 ms against the linear closed loop computed independently here."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.signal import StateSpace, step

from crane_lab.reproduce import PAPERS, paper001
from crane_lab.reproduce.report import Report


@pytest.fixture(scope="module")
def report(tmp_path_factory) -> Report:
    return paper001.run(tmp_path_factory.mktemp("paper001"), progress=False, sample_times=(0.010,))


def rows(report: Report, text: str) -> list:
    found = [r for r in report.rows if text in r.quantity]
    assert found, f"no row with {text!r}"
    return found


def linear_step() -> tuple[float, float]:
    """2 % settling time [s] and peak swing [deg/m] of the continuous LQR loop (eq. 34)."""
    g_over_l, inv_l = 32.67, 1 / 0.3
    A = np.zeros((4, 4))
    A[0, 2] = A[1, 3] = 1.0
    A[3, 1] = -g_over_l
    B = np.array([[0.0], [0.0], [1.0], [inv_l]])
    F = np.array([paper001.PAPER_F])
    t = np.linspace(0, 12, 12001)
    _, y = step(StateSpace(A - B @ F, B * F[0, 0], np.eye(4), np.zeros((4, 1))), T=t)
    outside = np.abs(y[:, 0] - 1) > 0.02
    return float(t[np.flatnonzero(outside)[-1] + 1]), math.degrees(np.max(np.abs(y[:, 1])))


def test_registered():
    assert PAPERS["paper001"] == "crane_lab.reproduce.paper001"


def test_design_numbers(report):
    assert rows(report, "F (eq. 35)")[0].ours < 1e-8
    for r in rows(report, "closed-loop pole"):
        paper = float(r.paper)
        # one misprinted digit (1e-4) in the slow pair's real part, the rest to all digits
        assert abs(r.ours - paper) < 1e-8 or abs(abs(r.ours - paper) - 1e-4) < 1e-8
    assert rows(report, "Fbar, T = 5 ms")[0].ours < 1e-8
    assert rows(report, "Fbar, T = 7 ms")[0].ours < 1e-8
    assert rows(report, "Fbar, T = 10 ms")[0].ours < 1e-4  # printed truncated
    assert rows(report, "Fbar, T = 3 ms")[0].ours > 1e-3  # the misprinted digits


def test_step_settling_and_swing_follow_the_linear_loop(report):
    settling, swing_per_m = linear_step()
    assert settling == pytest.approx(3.71, abs=0.02)
    step_m = paper001.STEP_VOLTS * paper001.METRES_PER_VOLT
    for r in rows(report, "settling time, 1.5 V step"):
        assert abs(r.ours - settling) < 0.25, r
    for r in rows(report, "initial swing, 1.5 V step"):
        assert r.ours == pytest.approx(swing_per_m * step_m, rel=0.05), r


def test_push_recovery(report):
    found = rows(report, "deg push")
    assert len(found) == 2
    for r in found:
        # Table 1's experiments: 2.7-4.4 s; the simulation recovers in about 2.7 s
        assert 2.3 < r.ours < 3.3, r


def test_reference_changes_leave_no_error(report):
    found = rows(report, "end of a reference segment")
    step_settling = {r.quantity.split(":")[0]: r.ours for r in rows(report, "settling time, 1.5 V step")}
    for r in found:
        assert r.unit == "mm" and r.ours < 0.5, r
        each = [float(s) for s in r.note.split(":")[1].split(",")]
        assert len(each) == 5
        # the loop is linear up to saturation: every change settles like the first step
        assert np.allclose(each, step_settling[r.quantity.split(":")[0]], atol=0.1), r


def test_figure_and_text(report):
    assert [p.name for p in report.figures] == ["paper001_fig5_T10ms.png"]
    assert report.figures[0].stat().st_size > 10_000
    assert "A + B F" in report.text


def test_bad_sample_times(tmp_path):
    with pytest.raises(ValueError, match="sample_times"):
        paper001.run(tmp_path, progress=False, sample_times=(0.004,))
