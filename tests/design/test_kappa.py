"""kappa, the true/nominal input-gain ratio per channel, against its closed
form kappa_i = (k_a r_e r_an / (r_a k_an r_en)) M_n,i / M_ii (M diagonal,
typed from Table I's formulas), and the discretizations each admits."""
import numpy as np
import pytest

from mgsta_cosim.design.examples import robot_controller
from mgsta_cosim.design.kappa import admitted, channel_gain_ratios
from mgsta_cosim.equations.mgsta import ControllerParameters
from mgsta_cosim.equations.robot import RobotParameters

P = RobotParameters()


def hand_inertia():
    k = P.J2 + P.Jm * P.re ** 2
    m11 = P.m1 + 4 * P.m2 + 4 * k / P.r ** 2
    m33 = 4 * P.m2 * (P.l1 ** 2 + P.l2 ** 2) + P.J1 + 4 * P.J3 + 4 * P.L ** 2 * k / P.r ** 2
    return np.array([m11, m11, m33])


@pytest.mark.parametrize("nominal", ["paper", "table", "matched"])
def test_kappa_is_the_closed_form(nominal):
    c = robot_controller(nominal)
    expected = (P.ka * P.re * c.ran / (P.ra * c.kan * c.ren)) * np.array(c.Mn) / hand_inertia()
    assert channel_gain_ratios(P, c) == pytest.approx(expected, rel=1e-12)


def test_the_papers_nominal_is_40_times_the_rotation():
    kappa = channel_gain_ratios(P, ControllerParameters())
    assert kappa[2] == pytest.approx(40.6, abs=0.05) and kappa[0] == pytest.approx(0.837, abs=1e-3)
    assert admitted(kappa) == ["explicit"]


def test_table_and_matched_nominals_admit_every_law():
    assert channel_gain_ratios(P, robot_controller("table")) == pytest.approx([58 / 57] * 3, rel=1e-12)
    assert channel_gain_ratios(P, robot_controller("matched")) == pytest.approx([1.0] * 3, rel=1e-12)
    assert admitted([1.0, 1.0, 1.0]) == ["explicit", "implicit", "implicit-d"]


def test_admitted_ranges_are_open():
    assert admitted([1.5, 1.0, 1.0]) == ["explicit", "implicit"]      # 4/3 < 1.5 < 2
    assert admitted([2.0, 1.0, 1.0]) == ["explicit"]
    assert admitted([4 / 3, 1.0, 1.0]) == ["explicit", "implicit"]
    assert admitted([0.0, 1.0, 1.0]) == []
