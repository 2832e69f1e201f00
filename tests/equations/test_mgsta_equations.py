"""The MGSTA's equations: phi1, phi2 at zero and phi1's Jacobian (eq:J)
against finite differences; E^+ is a right inverse of E."""
import numpy as np
import pytest

from mgsta_cosim.equations import mgsta, robot


def test_phi_functions_at_zero_and_jacobian():
    zero = np.zeros(3)
    assert np.all(mgsta.phi1(zero, 1.0, 1.0, 0.4) == 0) and np.all(mgsta.phi2(zero, 1, 1, 0.5) == 0)
    x = np.array([0.3, -0.2, 0.7])
    h = 1e-7
    numeric = np.column_stack([(mgsta.phi1(x + h * e, 1.0, 1.0, 0.4)
                                - mgsta.phi1(x - h * e, 1.0, 1.0, 0.4)) / (2 * h) for e in np.eye(3)])
    assert mgsta.jacobian_phi1(x, 1.0, 1.0, 0.4) == pytest.approx(numeric, rel=1e-6)
    # Remark 1: J/c has eigenvalue 1 along x, the others (a + b|x|^p)/(a(1-p) + b|x|^p)
    eig = np.sort(np.linalg.eigvalsh(mgsta.scaled_jacobian(x, 1.0, 1.0, 0.4)))
    n = np.linalg.norm(x) ** 0.4
    assert eig == pytest.approx([1.0, (1 + n) / (0.6 + n), (1 + n) / (0.6 + n)], rel=1e-12)


def test_pseudo_inverse_is_a_right_inverse():
    E = robot.wheel_matrix(0.11, 0.042)
    assert E @ robot.wheel_pinv(0.11, 0.042) == pytest.approx(np.eye(3), abs=1e-12)
