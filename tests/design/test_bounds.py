"""Sampled constants against analytic values (docs/design.md derives them)."""
import math

import numpy as np
import pytest
from scipy.optimize import minimize

from mgsta_cosim.design.bounds import Sampling, UncertaintyModel, estimate_constants
from mgsta_cosim.design.examples import AcademicPlant, academic_model

FAST = Sampling(directions=24, per_decade=1)
K = np.array([[0.0, 1.0], [1.0, 0.0]])


def _fixed_model(G0, DG, p=0.4, D=None):
    zero = np.zeros_like(G0)
    D = zero if D is None else D
    return UncertaintyModel(
        n=len(G0), G0=lambda t, x, w: G0, DG=lambda t, x, w: DG, D1=lambda t, x, w: D,
        D2=lambda t, x, w: D, D3=lambda t, x, w: D, contexts=lambda rng: (np.zeros(1), {}),
        alpha=1.0, beta=1.0, p=p, b=1.0)


@pytest.mark.parametrize("n", [2, 3])
def test_nominal_identity_has_analytic_bounds(n):
    """G0 = I, Delta_G = 0: g_m = g_M = 2, gamma1 = 2, gamma2 -> 2/(1-p),
    gamma3 -> 1/(1-p)^2 (Remark 1: eig J in [1, 1/(1-p)))."""
    p = 0.4
    c = estimate_constants(_fixed_model(np.eye(n), np.zeros((n, n)), p), FAST)
    assert c["g_m"] == pytest.approx(2.0) and c["g_M"] == pytest.approx(2.0)
    assert c["gamma1"] == pytest.approx(2.0, rel=1e-9)
    assert 2.0 / (1 - p) * (1 - 1e-3) < c["gamma2"] < 2.0 / (1 - p)
    assert 1.0 / (1 - p) ** 2 * (1 - 1e-3) < c["gamma3"] < 1.0 / (1 - p) ** 2


def test_zero_delta_g_gives_zero_gamma4_gamma5():
    """Delta_G = 0 with a non-symmetric G0 (symmetric part I): gamma4 = gamma5 = 0."""
    G0 = np.array([[1.0, 0.7, 0.0], [-0.7, 1.0, 0.2], [0.0, -0.2, 1.0]])
    c = estimate_constants(_fixed_model(G0, np.zeros((3, 3))), FAST)
    assert c["gamma4"] == 0.0 and c["gamma5"] == 0.0
    assert c["g_m"] == pytest.approx(2.0)


def test_delta_norms_and_signed_bounds():
    """Delta_i = d R (orthogonal times d): ||Delta_i|| = d, 2Sym{Delta_1} <= mu1 I
    with mu1 = 2 d cos(angle), and A = Delta_3/c gives mu4 -> 2 d cos / beta."""
    a, d = 0.3, 0.7
    R = d * np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    c = estimate_constants(_fixed_model(np.eye(2), np.zeros((2, 2)), D=R), FAST)
    for name in ("delta1", "delta2", "delta3"):
        assert c[name] == pytest.approx(d)
    assert c["mu1"] == pytest.approx(2 * d * math.cos(a))
    # 1/c(x) -> 1/beta = 1 as ||x|| -> inf, with 1/c = 1/(1 + 0.6 ||x||^-0.4) at 1e12
    assert c["mu4"] == pytest.approx(2 * d * math.cos(a), rel=1e-4)
    assert c["mu4"] < 2 * d * math.cos(a)


@pytest.mark.parametrize("gbar", [0.1, 0.23])
def test_academic_constants_match_analysis(gbar):
    """Paper: g_m = 2(1-gbar), gamma5 = gbar^2. Derived in docs/design.md:
    gamma3 = (1+gbar)^2/(1-p)^2, gamma4 = 2 gbar (1+gbar)/(1-p) (sup, not attained)."""
    pl = AcademicPlant(gbar=gbar)
    c = estimate_constants(academic_model(pl, n_t=4), FAST)
    p = pl.p
    assert c["g_m"] == pytest.approx(2 * (1 - gbar))
    assert c["gamma5"] == pytest.approx(gbar ** 2)
    for name, sup in (("gamma3", (1 + gbar) ** 2 / (1 - p) ** 2),
                      ("gamma4", 2 * gbar * (1 + gbar) / (1 - p))):
        assert sup * (1 - 1e-4) < c[name] <= sup
    # delta2: ||Delta_2|| = h0/||phi2(x)|| -> h0/(alpha^2 (1-p)) as x -> 0
    assert c["delta2"] == pytest.approx(pl.h0 / (1 - p), rel=1e-4)
    assert c["delta2"] <= pl.h0 / (1 - p)


def _gamma1_by_optimizer(gbar, p):
    """inf over direction, J eigenvalue lam in [1, 1/(1-p)], g = +-gbar of
    lambda_min(2Sym{J (I + g K)}), by L-BFGS-B from many starts."""
    def f(z, g):
        u = np.array([math.cos(z[0]), math.sin(z[0])])
        J = np.outer(u, u) + z[1] * (np.eye(2) - np.outer(u, u))
        M = J @ (np.eye(2) + g * K)
        return np.linalg.eigvalsh(M + M.T)[0]
    return min(minimize(f, [a, lam], args=(s * gbar,), bounds=[(-4, 4), (1, 1 / (1 - p))]).fun
               for a in np.linspace(0, 3, 7) for lam in (1, 1 / (1 - p)) for s in (1, -1))


def test_academic_gamma1_agrees_with_an_optimizer():
    gbar = 0.2
    c = estimate_constants(academic_model(AcademicPlant(gbar=gbar), n_t=1), FAST)
    ref = _gamma1_by_optimizer(gbar, 0.5)
    assert c["gamma1"] == pytest.approx(ref, abs=1e-6)
