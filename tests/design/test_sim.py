"""Academic closed loop with the Algorithm-1 gains for gbar = 0.2."""
import numpy as np
import pytest

from mgsta_cosim.design.academic_sim import initial_ring, reaching, simulate
from mgsta_cosim.design.algorithm import design_gains
from mgsta_cosim.design.bounds import Sampling, estimate_constants
from mgsta_cosim.design.examples import AcademicPlant, academic_model
from mgsta_cosim.equations.mgsta import phi2

PLANT = AcademicPlant(gbar=0.2)


@pytest.fixture(scope="module")
def gains():
    c = estimate_constants(academic_model(PLANT, n_t=6), Sampling(directions=24, per_decade=1))
    d = design_gains(c, PLANT.b)
    assert d.feasible
    return d.k1, d.k2


def test_perturbation_satisfies_assumption_1():
    """d/dt[(I+Delta_G)^-1 f2] = h'(t) = Delta_2 phi2(x) with ||Delta_2|| <= h0/(1-p)."""
    rng = np.random.default_rng(0)
    x = rng.standard_normal((200, 2)) * np.logspace(-8, 3, 200)[:, None]
    t = rng.uniform(0, 10, 200)
    D2 = PLANT.delta2(t, x)
    recon = np.einsum("nij,nj->ni", D2, phi2(x, PLANT.alpha, PLANT.beta, PLANT.p))
    eps = 1e-6
    fd = (PLANT.h(t + eps) - PLANT.h(t - eps)) / (2 * eps)
    assert np.allclose(recon, fd, atol=1e-8)
    assert np.linalg.norm(D2, 2, axis=(1, 2)).max() <= PLANT.h0 / (1 - PLANT.p) + 1e-12


@pytest.mark.slow
def test_finite_time_to_discretization_floor(gains):
    """||x|| from 2 reaches a floor that scales ~ h^2 (a discretisation floor,
    not slow asymptotic decay) at a reaching time independent of h."""
    k1, k2 = gains
    runs = [reaching(simulate(PLANT, k1, k2, initial_ring(count=4), T=2.0, h=h)) for h in (4e-4, 2e-4)]
    (t1, f1), (t2, f2) = runs
    assert f1 < 1e-4 and f2 < f1 / 3
    assert 0 < t1 < 1.5 and t2 == pytest.approx(t1, rel=0.1)


@pytest.mark.slow
def test_without_control_the_state_does_not_converge():
    """Sanity for the test above: with k1 = k2 = 0 the perturbation keeps ||x|| large."""
    r = simulate(PLANT, 0.0, 0.0, initial_ring(count=4), T=2.0, h=4e-4)
    assert r.xnorm[-1].min() > 1.0
