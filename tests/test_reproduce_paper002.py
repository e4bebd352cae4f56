"""Paper 002's reproduction: the numbers the report prints, pinned."""

import numpy as np
import pytest

from crane_lab.reproduce import PAPERS, paper002


@pytest.fixture(scope="module")
def runs():
    return {
        "open": paper002.simulate(feedback=False),
        "A": paper002.simulate(**paper002.CASES["A"]),
        "B": paper002.simulate(**paper002.CASES["B"]),
    }


def test_registered():
    assert PAPERS["paper002"] == "crane_lab.reproduce.paper002"


def test_open_loop_transfer(runs):
    r = runs["open"]
    theta = np.degrees(r["theta"])
    # 2 theta_e of a step in acceleration, theta_e = a_t/g ~ 0.87 deg, plus the torque drive's coupling.
    assert theta.max() == pytest.approx(1.951, abs=2e-3)
    assert theta[r["time"] > 20.0].max() == pytest.approx(1.453, abs=2e-3)
    # The carts follow the plan: 7.875 m on both axes (swing recoil aside).
    np.testing.assert_allclose([r["x"][199], r["y"][199]], paper002.TARGET, atol=0.05)
    paper = paper002.simulate_paper_model()
    assert np.degrees(paper["theta"]).max() == pytest.approx(1.763, abs=2e-3)


def test_controlled_cases(runs):
    a, b = (np.degrees(runs[k]["theta"]) for k in "AB")
    # Paper: 14.1 deg (A) and 11.1 deg (B); ours far below (see the report), A above B.
    assert a.max() == pytest.approx(1.523, abs=2e-3)
    assert b.max() == pytest.approx(1.422, abs=2e-3)
    assert a.max() > b.max()
    assert a.max() < np.degrees(runs["open"]["theta"]).max()
    # Theta converges at constant speed and stays at rest after the move.
    assert a[-50:].max() < 0.01 and b[-50:].max() < 0.01
    # Positions are not fed back: the carts end past the target, at rest; at the start the
    # feedback pulls the girder back by a few millimetres (the paper reports y decreasing).
    for r in (runs["A"], runs["B"]):
        assert min(r["x"].min(), r["y"].min()) > -0.01
        assert np.all(np.array([r["x"][-1], r["y"][-1]]) > paper002.TARGET)
        assert abs(r["x"][-1] - r["x"][-2]) < 1e-6


def test_the_papers_scheme_on_its_own_model_swings_far_more():
    """The paper's spherical-angle feedback on the paper's equations: theta_max several
    times the open-loop 1.76 deg, and (zeta 0.5) the girder travelling backwards."""
    r = paper002.simulate_paper_scheme(0.5)
    assert np.degrees(r["theta"].max()) == pytest.approx(3.309, abs=0.01)
    assert r["y"][-1] == pytest.approx(-3.28, abs=0.01)
    r = paper002.simulate_paper_scheme(0.2)
    assert np.degrees(r["theta"].max()) == pytest.approx(7.675, abs=0.01)
    assert r["y"].min() > -0.01


def test_run_writes_the_figure_and_report(tmp_path, monkeypatch, runs):
    monkeypatch.setattr(paper002, "PAPER_SCHEME_ZETAS", (0.5,))
    monkeypatch.setattr(
        paper002,
        "simulate",
        lambda feedback=True, substeps=None, **o: runs[
            "open" if not feedback else ("A" if o.get("zeta_accel") == 0.2 else "B")
        ],
    )
    report = paper002.run(tmp_path, progress=False)
    assert (tmp_path / "paper002_fig3.png").stat().st_size > 10_000
    md = report.to_markdown()
    assert "14.1" in md and "11.1" in md
    assert [r.ours for r in report.rows if r.quantity.startswith("case A: partial")] == pytest.approx(
        [1.523], abs=2e-3
    )
