"""The robot plant's equations (eq:rob): the Table I inertia by hand; the
fixed-order 3x3 inverse (adjugate) is an inverse, checked against the
identity and NumPy's LAPACK inverse to a few ulp scaled by the condition
number (never bit for bit: LAPACK's rounding depends on the BLAS)."""
import numpy as np
import pytest

from mgsta_cosim.equations import robot

PAR = robot.RobotParameters()


def test_inertia_matrix_from_table_one():
    wheel = 3.24e-4 + 5.7e-7 * 58 ** 2
    m12 = 2.8 + 4 * 0.38 + 4 * wheel / 0.042 ** 2
    m3 = 4 * 0.38 * (0.1524 ** 2 + 0.1505 ** 2) + 0.0608 + 4 * 4.69e-4 + 4 * 0.11 ** 2 * wheel / 0.042 ** 2
    assert robot.inertia_matrix(PAR) == pytest.approx(np.diag([m12, m12, m3]), rel=1e-13, abs=1e-15)


EPS = np.finfo(float).eps


def _check_inverse(M):
    Minv, cond = robot.inverse3(M), np.linalg.cond(M)
    assert np.max(np.abs(M @ Minv - np.eye(3))) <= 4 * EPS * cond   # measured 2.0 eps cond
    assert np.max(np.abs(Minv - np.linalg.inv(M))) <= 8 * cond * np.spacing(np.max(np.abs(Minv)))


def test_inverse3_of_the_inertia_matrix():
    M = robot.inertia_matrix(PAR)
    _check_inverse(M)
    assert np.array_equal(robot.constants(PAR).Minv, robot.inverse3(M))


@pytest.mark.slow
def test_inverse3_of_full_matrices():
    """3000 random symmetric positive definite matrices (full, cond up to
    ~1e3) and 1000 general ones; measured 3 cond ulp from NumPy's inverse."""
    rng = np.random.default_rng(3)
    for _ in range(3000):
        A = rng.normal(size=(3, 3))
        _check_inverse(A @ A.T + np.diag(rng.uniform(0.5, 3, 3)) * rng.uniform(0.1, 100))
    for _ in range(1000):
        _check_inverse(rng.normal(size=(3, 3)) + 3 * np.eye(3))
