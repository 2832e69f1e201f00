"""(eq:FeasibCond), Algorithm 1 and the Q check."""
import math

import numpy as np
import pytest

from mgsta_cosim.design.algorithm import (bisect_feasible, check_q, design_gains,
                                          feasibility_margin, q_matrices)
from mgsta_cosim.design.bounds import (FEASIBILITY_TERMS, Sampling, estimate_constants,
                                       pair_blocks)
from mgsta_cosim.design.examples import AcademicPlant, academic_model
from mgsta_cosim.equations.mgsta import jacobian_phi1, phi1, phi2

FAST = Sampling(directions=24, per_decade=1)


def _design(gbar, **kw):
    m = academic_model(AcademicPlant(gbar=gbar, **kw), n_t=6)
    c = estimate_constants(m, FAST)
    return m, c, design_gains(c, m.b)


def test_paper_claim_gbar_023_is_feasible():
    """Section "An Academic Example": (eq:FeasibCond) still holds at gbar = 0.23."""
    c = estimate_constants(academic_model(AcademicPlant(gbar=0.23), n_t=1), FAST,
                           FEASIBILITY_TERMS)
    assert feasibility_margin(c) > 0


def test_max_gbar_matches_the_analytic_threshold():
    """With g_m = gamma1 = 2(1-g), gamma3 = 4(1+g)^2, gamma4 = 4g(1+g), gamma5 = g^2
    (p = 1/2, docs/design.md) the margin is 4(1 - 4g - g^2): root sqrt(5) - 2."""
    g = bisect_feasible(lambda u: academic_model(AcademicPlant(gbar=u), n_t=1), 0.0, 0.99,
                        FAST, tol=1e-5)
    assert 0.23 < g
    assert g == pytest.approx(math.sqrt(5) - 2, abs=1e-3)


def test_feasibility_is_monotone_in_gbar():
    """A larger gbar never turns an infeasible case feasible."""
    ok = [feasibility_margin(estimate_constants(academic_model(AcademicPlant(gbar=g), n_t=1),
                                                FAST, FEASIBILITY_TERMS)) > 0
          for g in np.linspace(0.0, 0.5, 21)]
    assert ok[0] and not ok[-1]
    assert all(a or not b for a, b in zip(ok, ok[1:]))


def test_infeasible_gbar_reports_step_3():
    _, c, d = _design(0.3)
    assert feasibility_margin(c) < 0
    assert not d.feasible and d.failed_step == 3 and "FeasibCond" in d.message


@pytest.mark.parametrize("gbar", [0.0, 0.2])
def test_returned_gains_make_q_positive_on_fresh_samples(gbar):
    m, c, d = _design(gbar)
    assert d.feasible and d.p1 * d.p2 > 1
    assert d.k2 == pytest.approx(m.b * d.p1 / d.p2)
    assert 0 < d.k1_low < d.k1 < d.k1_high
    q = check_q(m, d, Sampling(directions=20, per_decade=1, seed=7))
    assert q.min_eig_exact > 0


def test_q_matrix_reproduces_lyapunov_derivative():
    """V = 1/2 zeta^T P zeta, zeta = [phi1(x), z]; V' computed from (eq:m1)-(eq:m2)
    directly equals -(c/2) zeta^T (2Q) zeta for the matrix of q_matrices."""
    pl = AcademicPlant(gbar=0.2)
    m = academic_model(pl, n_t=3)
    k = next(pair_blocks(m, Sampling(directions=5, decades=(-3, 3), per_decade=1)))
    rng = np.random.default_rng(3)
    z = rng.standard_normal(k.x.shape)
    k1, k2, p1, p2, b = 3.0, 5.0, 2.0, 0.8, m.b
    a, be, p = m.alpha, m.beta, m.p
    xi = phi1(k.x, a, be, p)
    mv = lambda M, v: np.einsum("...ij,...j->...i", M, v)
    xdot = mv(k.D1, xi) + mv(k.IG, -k1 * xi + b * z)          # G0 = I
    zdot = -k2 * phi2(k.x, a, be, p) + mv(k.D2, phi2(k.x, a, be, p)) + mv(k.D3, xdot)
    xidot = mv(jacobian_phi1(k.x, a, be, p), xdot)
    vdot = np.sum(xi * (p1 * xidot - zdot) + z * (-xidot + p2 * zdot), -1)
    qe, _ = q_matrices(k, b, k1, k2, p1, p2)
    zeta = np.concatenate([xi, z], -1)
    expected = -0.5 * k.c * np.einsum("ni,nij,nj->n", zeta, qe, zeta)
    assert np.allclose(vdot, expected, rtol=1e-9, atol=1e-9 * np.abs(vdot).max())


@pytest.mark.slow
def test_best_q_certifies_designed_gains_but_not_tiny_ones():
    """2Q11 >= g_m p1 k1 - 2 k2 - ... needs k1 p1 large: k1 = k2 = 0.01 is never
    certified, the Algorithm-1 gains for gbar = 0.2 are."""
    from mgsta_cosim.design.algorithm import best_q_for_gains
    m, _, d = _design(0.2)
    s = Sampling(directions=12, per_decade=1, seed=5)
    assert best_q_for_gains(m, 0.01, 0.01, s, grid=6)[0] < 0
    q, p2 = best_q_for_gains(m, d.k1, d.k2, s, grid=12)
    assert q > 0
