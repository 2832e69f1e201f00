"""Robot constants against closed forms: M is diagonal (E E^T is), so
G + G^T = 2 (k_a r_e / r_a) diag(cos(theta)/M11, cos(theta)/M11, 1/M33) and
Delta_M = kappa M^-1 M_n - I is constant, kappa = k_a r_e r_an / (r_a k_an r_en)."""
import math

import numpy as np
import pytest

from mgsta_cosim.design.algorithm import feasibility_margin
from mgsta_cosim.design.bounds import Sampling, estimate_constants
from mgsta_cosim.design.examples import RobotBox, robot_controller, robot_model
from mgsta_cosim.equations.robot import RobotParameters

FAST = Sampling(directions=12, decades=(-6, 6), per_decade=1)
BOX = RobotBox(grid=3)
P = RobotParameters()


def _hand_inertia():
    """Diagonal of M from the section's formulas, typed from Table I."""
    k = P.J2 + P.Jm * P.re ** 2
    m11 = P.m1 + 4 * P.m2 + 4 * k / P.r ** 2
    m33 = 4 * P.m2 * (P.l1 ** 2 + P.l2 ** 2) + P.J1 + 4 * P.J3 + 4 * P.L ** 2 * k / P.r ** 2
    return np.array([m11, m11, m33])


@pytest.fixture(scope="module")
def paper_nominal():
    return estimate_constants(robot_model(BOX), FAST)


def test_input_matrix_bounds(paper_nominal):
    m = _hand_inertia()
    gain = P.ka * P.re / P.ra
    assert paper_nominal["g_m"] == pytest.approx(2 * gain * math.cos(BOX.theta_max) / m[0])
    assert paper_nominal["g_M"] == pytest.approx(2 * gain / m[2])


def test_gamma5_is_the_inertia_mismatch(paper_nominal):
    kappa = P.ka * P.re * 1.9 / (P.ra * 0.0130 * 57)
    dm = kappa * 7.7341 / _hand_inertia() - 1
    assert paper_nominal["gamma5"] == pytest.approx(np.max(dm ** 2))
    assert feasibility_margin(paper_nominal) < 0


@pytest.mark.slow
def test_matched_nominal_is_feasible():
    """Delta_M = 0 (M_n = M, r_en = r_e): gamma4 = gamma5 = 0, (eq:FeasibCond) holds."""
    c = estimate_constants(robot_model(BOX, ctrl=robot_controller("matched")), FAST)
    assert abs(c["gamma4"]) < 1e-12 and c["gamma5"] < 1e-24
    assert feasibility_margin(c) > 0


@pytest.mark.slow
def test_delta1_at_rest_is_theta():
    """Delta_1 = Theta - M^-1 (C + f_v); at theta' = 0 its norm is 2 - 1e-4/M11 < 2,
    and the Coriolis term makes the sup larger than 2 for |theta'| <= 2."""
    c = estimate_constants(robot_model(RobotBox(omega_max=1e-9, grid=3)), FAST)
    assert c["delta1"] == pytest.approx(2 - 1e-4 / _hand_inertia()[0], rel=1e-9)
    c2 = estimate_constants(robot_model(BOX), FAST)
    assert c2["delta1"] > 2
