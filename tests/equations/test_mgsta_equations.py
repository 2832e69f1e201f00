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


# --- the sampled controller (issue 20, item 3) -------------------------------

def test_sample_instants_are_every_nth_point_counted_from_the_start():
    assert [k for k in range(13) if mgsta.is_sample_instant(k, 4)] == [0, 4, 8, 12]
    assert all(mgsta.is_sample_instant(k, 1) for k in range(10))
    assert mgsta.MAX_SAMPLE_STEPS == 1_000_000


@pytest.mark.parametrize("h", [1e-3, 0.1, 3e-7, 1.0 / 3.0])
def test_sample_period_is_one_product_and_exact_for_n_one(h):
    assert mgsta.sample_period(1, h) == h            # N = 1: the communication step itself
    assert mgsta.sample_period(5, h) == 5.0 * h
    assert mgsta.sample_period(10, 1e-3) == pytest.approx(1e-2, rel=1e-15)


def test_sampled_integrator_step_is_explicit_euler_over_the_period():
    """v + T (-k2 phi2(s)) of (eq:ST2), written out here from the closed form
    phi2(s) = (alpha (1-p) |s|^-p + beta) (alpha |s|^-p + beta) s."""
    par = mgsta.ControllerParameters()
    rng = np.random.default_rng(20)
    for _ in range(50):
        s, v = rng.normal(size=3) * 10.0 ** rng.uniform(-6, 0), rng.normal(size=3)
        T = 4 * 1e-3
        r = np.sqrt(np.sum(s * s)) ** -par.p
        phi2 = (par.alpha * (1 - par.p) * r + par.beta) * (par.alpha * r + par.beta) * s
        np.testing.assert_allclose(mgsta.sampled_integrator_step(v, s, T, par),
                                   v - T * par.k2 * phi2, rtol=1e-13, atol=1e-15)
        # the same operations as the unsampled step over T: bit for bit
        assert np.array_equal(mgsta.sampled_integrator_step(v, s, T, par),
                              v + T * mgsta.integrator_rate(s, par))
    np.testing.assert_array_equal(mgsta.sampled_integrator_step(v, np.zeros(3), T, par), v)
