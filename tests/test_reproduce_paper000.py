"""Paper 000's reproduction: its reported numbers pinned, with the reasons for the differences
in crane_lab.reproduce.paper000."""

import math

import pytest

from crane_gym.models import make_params
from crane_lab.reproduce import PAPERS, paper000

P = make_params("paper000")


def test_free_period_and_the_papers_inconsistent_computed_value():
    # Measured 2.57 s in the paper; small-angle 2 pi sqrt(l/g) = 2.560 s, 10 deg adds
    # theta0^2/16 = 0.19 %. The paper's "computed 2.60 s" does not follow from l = 1.628 m.
    assert paper000.free_period() == pytest.approx(2.565, abs=0.003)
    assert P.period == pytest.approx(2.560, abs=0.001)
    assert abs(P.period - 2.60) > 0.03
    assert paper000.free_period() == pytest.approx(2.57, abs=0.01)


def test_gain_sweep_fig6():
    ideal = paper000.gain_sweep(paper000.GAINS)
    sensor = paper000.gain_sweep(paper000.GAINS, hysteresis=paper000.SENSOR_HYSTERESIS)
    amp = [ideal[k]["amp_period"] for k in paper000.GAINS]
    # Undamped at K = 0; faster decay with K.
    assert amp == pytest.approx([10.0, 4.05, 1.21, 0.34], abs=0.1)
    # The command returns to zero at K = 2.5 but not at K >= 5: the first sample saturates
    # (the paper's analysis of Fig. 6).
    assert abs(ideal[2.5]["final_command"]) < 0.005
    assert ideal[5.0]["final_command"] == pytest.approx(0.089, abs=0.01)
    assert ideal[10.0]["final_command"] == pytest.approx(-0.122, abs=0.015)
    # With an ideal sensor the largest gain settles fastest; with the assumed 0.6 deg jump
    # at zero K = 10 keeps oscillating and K = 5 is best, as the paper found.
    assert min(paper000.GAINS, key=lambda k: ideal[k]["settle"]) == 10.0
    assert min(paper000.GAINS, key=lambda k: sensor[k]["settle"]) == 5.0
    assert sensor[5.0]["settle"] == pytest.approx(3.0, abs=0.3)
    assert math.isinf(sensor[10.0]["settle"]) and sensor[10.0]["late_amp"] > 0.5
    # The turning point: a 0.4 deg jump still lets K = 10 settle first, 0.5 deg does not.
    small = paper000.gain_sweep((5.0, 10.0), hysteresis=0.4)
    large = paper000.gain_sweep((5.0, 10.0), hysteresis=0.5)
    assert small[10.0]["settle"] < small[5.0]["settle"]
    assert large[5.0]["settle"] < large[10.0]["settle"]


def test_uncontrolled_move_fig7():
    run = paper000.uncontrolled_move()
    # A 20 cm/s step through the servo leaves v / sqrt(g l) / sqrt(1 + (omega tau)^2).
    wt = P.omega * P.servo_time_constant
    expected = math.degrees(0.2 / math.sqrt(P.gravity * P.rope_length) / math.sqrt(1 + wt**2))
    assert run["cruise_amp"] == pytest.approx(expected, rel=0.01)
    assert run["stop_amp"] > run["cruise_amp"]  # "larger after the stop"
    assert run["distance"] == pytest.approx(1.8, abs=0.01)


@pytest.mark.parametrize(
    ("distance", "rest", "residual"),
    [(1.8, 9.90, 0.62), (2.2, 11.85, 0.54)],
)
def test_transfers_figs8_9(distance, rest, residual):
    run = paper000.anti_swing_transfer(distance)
    # Paper: at rest at about 10.5 s (1.8 m) and 11.7 s (2.2 m).
    assert run["rest"] == pytest.approx(rest, abs=0.2)
    assert run["rest"] == pytest.approx(paper000.PAPER_TIMES[distance]["rest"], abs=0.7)
    assert run["final_error"] < 1e-3  # paper: zero final error
    assert run["swing_at_T2"] < 0.1  # paper: swing ~0 before the deceleration
    # Paper: no residual swing; eq. 10 leaves about a/g (module docstring of the reproduction).
    assert run["residual_swing"] == pytest.approx(residual, abs=0.08)
    assert run["events"]["T1"] == pytest.approx(0.75)


def test_controller_table_and_bound():
    table = paper000.controller_table(
        (1.8,), ("zvd", "anti_swing"), {"nominal": {}, "rope +20 %": {"rope_length": 1.2}}
    )
    zvd = table[("nominal", "zvd", 1.8)]
    assert zvd["success"] and zvd["transport_time"] == pytest.approx(9.15, abs=0.01)
    assert table[("rope +20 %", "zvd", 1.8)]["success"]
    assert not table[("nominal", "anti_swing", 1.8)]["success"]
    force = paper000.controller_table((1.8,), ("anti_swing", "zv"), {"nominal": {}}, actuator="force")
    assert ("nominal", "anti_swing", 1.8) not in force  # refuses the force drive
    assert force[("nominal", "zv", 1.8)]["success"]


def test_run_writes_the_figures_and_the_tables(tmp_path, monkeypatch):
    monkeypatch.setattr(paper000, "GAINS", (0.0, 5.0))
    monkeypatch.setattr(paper000, "CONTROLLERS", ("zv", "lqr"))
    monkeypatch.setattr(paper000, "MISMATCH", {"rope +20 %": {"rope_length": 1.2}})
    monkeypatch.setattr(paper000, "MASS_MISMATCH", {})
    monkeypatch.setattr(paper000, "SENSOR_JUMPS", (0.0, 0.6))
    report = paper000.run(tmp_path, progress=False)
    assert "paper000" in PAPERS
    assert len(report.figures) == 4 and all(f.exists() for f in report.figures)
    md = report.to_markdown()
    assert "| 1.8 m: trolley at rest | about 10.5 |" in md
    assert "| lqr | rope +20 % |" in md
    assert "| time-optimal bound | 7.35 | 8.10 |" in md
    assert "| best K (first to stay within 0.5 deg), sensor jump 0.6 deg | 5 | 5 |" in md
