"""The implicit MGSTA discretizations (issue 12, item 4): the scalar solve
of step 3, the prediction identity, O(h) agreement with the explicit law
and the steady states under a constant matched disturbance."""
import math

import numpy as np
import pytest

from mgsta_cosim.equations import implicit as im
from mgsta_cosim.equations import mgsta

PAR = mgsta.ControllerParameters()


def g0(theta, par=PAR):
    return mgsta.nominal_input_matrix(theta, par.Mn, par.kan, par.ran, par.ren)


def step3_residual(sol, w, G0, h, par):
    """|| y + h k1 G0 phi1(y) + h^2 b k2 phi2(y) - w || / ||w|| with the returned phi's."""
    res = sol.y + h * par.k1 * G0 @ sol.phi1 + h * h * par.b * par.k2 * sol.phi2 - w
    return np.linalg.norm(res) / np.linalg.norm(w)


@pytest.mark.parametrize("p", [0.1, 0.25, 0.4, 0.5])
def test_scalar_solve_residual_and_iteration_bound(p):
    par = mgsta.ControllerParameters(p=p)
    rng = np.random.default_rng(12)
    for _ in range(600):
        theta = rng.uniform(-1.55, 1.55)
        w = rng.normal(size=3)
        w *= 10.0 ** rng.uniform(-14, 4) / np.linalg.norm(w)     # 18 decades of ||w||
        h = 10.0 ** rng.uniform(-4, -2)
        G0 = g0(theta, par)
        sol = im.solve_radius(w, G0, h, par)
        assert sol.status == im.OK
        assert sol.iterations <= 12
        assert step3_residual(sol, w, G0, h, par) <= 5e-15
        if np.any(sol.y):   # the returned phi's are phi1(y), phi2(y) of the y returned
            np.testing.assert_allclose(sol.phi1, mgsta.phi1(sol.y, par.alpha, par.beta, p), rtol=1e-13)
            np.testing.assert_allclose(sol.phi2, mgsta.phi2(sol.y, par.alpha, par.beta, p), rtol=1e-13)


def test_zero_right_hand_side_gives_zero():
    sol = im.solve_radius(np.zeros(3), g0(0.2), 1e-3, PAR)
    assert sol.status == im.OK and sol.iterations == 0
    assert not np.any(sol.y) and not np.any(sol.phi1) and not np.any(sol.phi2)


def test_p_one_half_set_valued_phi2_at_zero():
    par = mgsta.ControllerParameters(p=0.5)
    h = 1e-3
    c0 = h * h * par.b * par.k2 * par.alpha ** 2 * 0.5
    G0 = g0(0.4, par)
    direction = np.array([0.6, -0.0, 0.8])
    for scale in (0.3, 0.999999):       # inside the set-valued ball: y = 0
        w = scale * c0 * direction
        sol = im.solve_radius(w, G0, h, par)
        assert sol.status == im.OK and not np.any(sol.y)
        np.testing.assert_allclose(h * h * par.b * par.k2 * sol.phi2, w, rtol=1e-15)
        assert np.linalg.norm(sol.phi2) <= par.alpha ** 2 * 0.5 * (1 + 1e-12)
    for scale in (1.0 + 1e-6, 1.5, 10.0):   # outside: y != 0 solves it
        w = scale * c0 * direction
        sol = im.solve_radius(w, G0, h, par)
        assert sol.status == im.OK and np.linalg.norm(sol.y) > 0
        assert step3_residual(sol, w, G0, h, par) <= 1e-12


@pytest.mark.parametrize("theta", [math.pi, -math.pi, 3.0])
def test_heading_beyond_half_pi_reports_bracket_failure(theta):
    # Sym(G0) = k Mn^-1 cos(theta) < 0 in the xy block: no bracket, no silent answer
    G0 = g0(theta)
    w = np.array([1e-3, 0.0, 0.0])
    sol = im.solve_radius(w, G0, 1e-3, PAR)
    assert sol.status == im.BRACKET_FAILED
    assert np.all(np.isnan(sol.y))


@pytest.mark.parametrize("variant", [im.IMPLICIT, im.IMPLICIT_D])
def test_prediction_identity(variant):
    rng = np.random.default_rng(3)
    for _ in range(200):
        s, v, pk = rng.normal(size=(3, 3)) * 10.0 ** rng.uniform(-6, 0)
        theta, h = rng.uniform(-1.5, 1.5), 10.0 ** rng.uniform(-4, -2)
        out = im.implicit_step(s, v, pk, theta, h, PAR, variant)
        assert out.status == im.OK
        expected = s + h * g0(theta) @ out.u     # p_{k+1} = s_k + h G0k u_k
        np.testing.assert_allclose(out.p_next, expected, rtol=0, atol=1e-13 * (1 + np.abs(s).max()))


@pytest.mark.parametrize("variant", [im.IMPLICIT, im.IMPLICIT_D])
def test_first_order_agreement_with_explicit_law(variant):
    s = np.array([0.02, -0.01, 0.03])
    v = np.array([0.1, 0.05, -0.2])
    theta = 0.3
    G0inv = mgsta.nominal_input_matrix_inv(theta, PAR.Mn, PAR.kan, PAR.ran, PAR.ren)
    u_explicit = -PAR.k1 * mgsta.phi1(s, PAR.alpha, PAR.beta, PAR.p) + PAR.b * G0inv @ v
    rate = mgsta.integrator_rate(s, PAR)                       # v' of the explicit law
    errors = []
    for h in (1e-4, 1e-5, 1e-6):
        out = im.implicit_step(s, v, s, theta, h, PAR, variant)   # prediction = s: e = 0
        errors.append(np.linalg.norm(out.u - u_explicit))
        assert np.linalg.norm((out.v_next - v) / h - rate) <= 1e-2 * np.linalg.norm(rate)
    ratios = [errors[i + 1] / errors[i] for i in range(2)]
    for ratio in ratios:          # O(h): a tenth of h, a tenth of the difference
        assert 0.08 < ratio < 0.12
    assert errors[0] / 1e-4 < 1e6 * np.linalg.norm(u_explicit)


def simulate_matched_disturbance(variant, f, h, steps, theta=0.3):
    """s_{k+1} = s_k + h (G0 u_k + f): s' = G0 u + f exactly over a step with
    u held and the true input matrix equal to the nominal one."""
    G0 = g0(theta)
    s, v, pk = np.array([0.05, -0.04, 0.1]), np.zeros(3), None
    for _ in range(steps):
        out = im.implicit_step(s, v, pk, theta, h, PAR, variant)
        assert out.status == im.OK
        s = s + h * (G0 @ out.u + f)
        v, pk = out.v_next, out.p_next
    return s, v


F = np.array([0.5, -0.3, 0.2])


@pytest.mark.slow
def test_implicit_d_removes_a_constant_matched_disturbance():
    s, v = simulate_matched_disturbance(im.IMPLICIT_D, F, 1e-3, 20000)
    assert np.linalg.norm(s) <= 1e-12
    np.testing.assert_allclose(v, -F / PAR.b, rtol=1e-9)


@pytest.mark.slow
def test_implicit_leaves_h_times_the_disturbance():
    h = 1e-3
    s, v = simulate_matched_disturbance(im.IMPLICIT, F, h, 20000)
    np.testing.assert_allclose(s, h * F, rtol=1e-9)
    np.testing.assert_allclose(v, -F / PAR.b, rtol=1e-9)
