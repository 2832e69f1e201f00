"""The correction of the paper's d/dt fbar_2 (issue 21, item 3), against a
separate simple simulation: the robot (eq:rob) integrated by RK4 under
constant voltages, fbar_2 = (I + Delta_M)^-1 f2 evaluated along it from the
section's f2 (w = 0), its derivative by central differences. The paper's
Delta_2 s + Delta_3 s' misses a term that does not shrink with h; with the
corrected Delta_2 of `robot_model` the residual falls as h^2. Also the
refusal of p < 1/2 and kappa with a payload and a weak wheel."""
import numpy as np
import pytest

from mgsta_cosim.design.algorithm import assumption_1_2_problem
from mgsta_cosim.design.examples import (PLANT, RobotBox, loaded_plant, robot_controller,
                                         robot_model)
from mgsta_cosim.design.kappa import channel_gain_ratios
from mgsta_cosim.equations.mgsta import ControllerParameters
from mgsta_cosim.equations.robot import acceleration, constants, wheel_matrix

K = constants(PLANT)
QD0 = np.array([0.1, -0.2, np.pi / 4])
QD_DOT = np.array([0.5, 0.5, 0.0])
NU = np.array([1.0, -0.5, 2.0, 0.3])
TH = np.diag([2.0, 2.0, 2.0])
# alpha = 0, beta = 1: phi2(s) = s, so Delta_2 phi2 is Delta_2 s exactly
CTRL = ControllerParameters(alpha=0.0, beta=1.0)


def _rk4(q, dq, h):
    def f(x):
        return np.concatenate([x[3:], acceleration(x[:3], x[3:], NU, np.zeros(3), K)])
    x = np.concatenate([q, dq])
    k1 = f(x)
    k2 = f(x + 0.5 * h * k1)
    k3 = f(x + 0.5 * h * k2)
    k4 = f(x + h * k3)
    x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x[:3], x[3:]


def _fbar2(q, dq, t, ig_inv):
    """(I + Delta_M)^-1 f2 of the section, with w = 0 and q_d'' = 0."""
    qerr = q - (QD0 + QD_DOT * t)
    C = K.coriolis * np.tanh(dq[2]) * np.array([[0, 1, 0], [-1, 0, 0], [0, 0, 0]])
    fv = np.diag(K.fv)
    f2 = (K.Minv @ (C @ TH + fv - K.M @ TH @ TH) @ qerr - K.Minv @ (C + fv) @ QD_DOT
          - K.Minv @ (K.fd * np.tanh(dq)))
    return ig_inv @ f2


def _residuals(exact, h, nominal="paper"):
    """max over a few points of ||d fbar2/dt - (Delta_2 phi2 + Delta_3 s')||."""
    ctrl = robot_controller(nominal)
    from dataclasses import replace
    ctrl = replace(ctrl, alpha=0.0, beta=1.0)
    model = robot_model(RobotBox(), ctrl=ctrl, exact=exact)
    q, dq, t = QD0 + np.array([0.3, -0.2, 0.1]), np.array([0.2, -0.1, 0.8]), 0.0
    worst = 0.0
    for _ in range(5):
        for _ in range(50):
            q, dq = _rk4(q, dq, 2e-3)
            t += 2e-3
        w = {"theta": np.array([q[2]]), "omega": np.array([dq[2]]),
             "qerr": (q - (QD0 + QD_DOT * t))[None], "dq": dq[None]}
        ig_inv = np.linalg.inv(np.eye(3) + model.DG(np.zeros(1), None, w)[0])
        s = TH @ (q - QD0 - QD_DOT * t) + dq - QD_DOT
        qp, dqp = _rk4(q, dq, h)
        qm, dqm = _rk4(q, dq, -h)
        deriv = (_fbar2(qp, dqp, t + h, ig_inv) - _fbar2(qm, dqm, t - h, ig_inv)) / (2 * h)
        sdot = TH @ (dq - QD_DOT) + acceleration(q, dq, NU, np.zeros(3), K)
        D2 = model.D2(np.zeros(1), s[None], w)[0]
        D3 = model.D3(np.zeros(1), s[None], w)[0]
        worst = max(worst, float(np.linalg.norm(deriv - D2 @ s - D3 @ sdot)))
    return worst


def test_the_papers_df2_misses_a_term_that_does_not_shrink_with_h():
    coarse, fine = _residuals(False, 1e-3), _residuals(False, 2.5e-4)
    assert coarse > 1e-2 and fine == pytest.approx(coarse, rel=1e-3)


def test_the_corrected_df2_is_the_derivative():
    coarse, fine = _residuals(True, 1e-3), _residuals(True, 2.5e-4)
    assert coarse < 1e-5 and fine < coarse / 10   # O(h^2) of the central difference
    assert _residuals(True, 2.5e-4, "matched") < 1e-6


def test_p_below_one_half_is_refused_with_a_nonvanishing_derivative():
    ctrl = ControllerParameters()
    assert "Assumption 1.2 fails at p = 0.4" in assumption_1_2_problem(robot_model(RobotBox(), ctrl=ctrl))
    disturbed = RobotBox(err_max=1e-9, w_amp=(0.5, 0.5, 0.05))
    why = assumption_1_2_problem(robot_model(disturbed, ctrl=ctrl, exact=False))
    assert "w'(t)" in why and "\n" not in why
    # the paper's (uncorrected) model without a disturbance: nothing is refused
    assert assumption_1_2_problem(robot_model(RobotBox(), ctrl=ctrl, exact=False)) == ""
    # p = 1/2: ||phi2|| >= alpha^2/2, Delta_2 stays bounded, nothing is refused
    from dataclasses import replace
    assert assumption_1_2_problem(robot_model(disturbed, ctrl=replace(ctrl, p=0.5))) == ""


def _hand_inertia(par):
    k = par.J2 + par.Jm * par.re ** 2
    m11 = par.m1 + 4 * par.m2 + 4 * k / par.r ** 2
    m33 = 4 * par.m2 * (par.l1 ** 2 + par.l2 ** 2) + par.J1 + 4 * par.J3 + 4 * par.L ** 2 * k / par.r ** 2
    return np.array([m11, m11, m33])


def test_kappa_with_a_payload_is_the_closed_form():
    plant = loaded_plant(0.7, 0.01)
    assert plant.m1 == pytest.approx(PLANT.m1 + 0.7) and plant.J1 == pytest.approx(PLANT.J1 + 0.01)
    c = robot_controller("matched")
    expected = np.diag(_hand_inertia(PLANT)) @ np.diag(1 / _hand_inertia(plant))
    assert channel_gain_ratios(plant, c) == pytest.approx(np.diag(expected), rel=1e-12)


def test_kappa_with_a_weak_wheel_is_the_eigenvalues_of_the_closed_form():
    """W = E diag(e) E^+ = I - (1 - e1) E_1 E_1^T (E E^T)^-1 with E_1 = (1, 1, L)/r and
    E E^T = diag(4, 4, 4 L^2)/r^2: W = I - (1 - e1)/4 [[1, 1, 1/L], [1, 1, 1/L], [L, L, 1]]."""
    e1, L = 0.6, PLANT.L
    W = np.eye(3) - (1 - e1) / 4 * np.array([[1, 1, 1 / L], [1, 1, 1 / L], [L, L, 1]])
    E = wheel_matrix(PLANT.L, PLANT.r)
    assert E @ np.diag([e1, 1, 1, 1]) @ np.linalg.pinv(E) == pytest.approx(W, abs=1e-12)
    c = robot_controller("matched")
    m = _hand_inertia(PLANT)
    expected = np.sort(np.linalg.eigvals(np.diag(1 / m) @ W @ np.diag(m)).real)
    assert channel_gain_ratios(PLANT, c, (e1, 1, 1, 1)) == pytest.approx(expected, rel=1e-10)
    # W - I is rank one, u v^T with u = (1, 1, L), v = (1, 1, 1/L), v^T u = 3
    assert sorted(np.linalg.eigvals(W).real) == pytest.approx([(1 + 3 * e1) / 4, 1, 1], abs=1e-12)
