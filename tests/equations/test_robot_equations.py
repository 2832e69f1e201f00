"""The robot plant's equations (eq:rob): the Table I inertia by hand."""
import numpy as np
import pytest

from mgsta_cosim.equations import robot

PAR = robot.RobotParameters()


def test_inertia_matrix_from_table_one():
    wheel = 3.24e-4 + 5.7e-7 * 58 ** 2
    m12 = 2.8 + 4 * 0.38 + 4 * wheel / 0.042 ** 2
    m3 = 4 * 0.38 * (0.1524 ** 2 + 0.1505 ** 2) + 0.0608 + 4 * 4.69e-4 + 4 * 0.11 ** 2 * wheel / 0.042 ** 2
    assert robot.inertia_matrix(PAR) == pytest.approx(np.diag([m12, m12, m3]), rel=1e-13, abs=1e-15)
