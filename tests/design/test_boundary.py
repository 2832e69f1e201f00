"""The academic stability boundary in gbar (design/boundary.py): the bisection
against closed forms, Theorem 1's bracket against sqrt(5) - 2, and the
simulated verdicts against a separate plain NumPy Euler loop written here."""
import math

import numpy as np
import pytest

from mgsta_cosim.design import boundary as bd
from mgsta_cosim.design.bounds import Sampling
from mgsta_cosim.design.examples import AcademicPlant

K1, K2 = 12.395891827470876, 12.454474577011137
"""Algorithm 1's gains for gbar = 0.2 (`design academic`, 64 directions)."""
SIMULATED = (0.9529638671875, 0.953744140625)
"""The simulated bracket `design academic --simulated-boundary` reports for K1, K2
(docs/design.md: [0.9530, 0.9537])."""


def test_bisect_bracket_contains_a_closed_form_threshold():
    c = 1.0 / math.pi
    b = bd.bisect_bracket(lambda u: u < c, 0.0, 1.0, 1e-4)
    assert b.lo < c <= b.hi and b.hi - b.lo <= 1e-4
    assert len(b.evaluations) <= 2 + math.ceil(math.log2(1.0 / 1e-4))


def test_bisect_bracket_ends():
    with pytest.raises(ValueError, match="lower end"):
        bd.bisect_bracket(lambda u: False, 0.0, 1.0, 1e-3)
    b = bd.bisect_bracket(lambda u: True, 0.0, 1.0, 1e-3)
    assert b.lo == 1.0 and math.isnan(b.hi)


def test_verdict_and_bisection_on_a_scalar_switched_system():
    """x' = (g(t) - a) x, |g| <= gbar, from x0: the greedy switching (the g
    that maximises d|x|/dt) is g = gbar, so x = x0 exp((gbar - a) t). The
    verdict |x| <= thr over [T - hold, T] holds iff gbar <= a - ln(x0/thr)/(T - hold)
    (for gbar < a the window's max is at T - hold): the bisection of the
    verdict on these runs has to bracket that closed form."""
    a, x0, thr, T, hold = 2.0, 3.0, 1e-3, 10.0, 1.0
    t = np.linspace(0.0, T, 2001)

    def ok(gbar):
        return bd.converged(x0 * np.exp((gbar - a) * t), t, hold, thr)

    b = bd.bisect_bracket(ok, 0.0, 5.0, 1e-4)
    exact = a - math.log(x0 / thr) / (T - hold)
    assert b.lo <= exact <= b.hi + 1e-12 and b.hi - b.lo <= 1e-4
    assert not bd.converged(np.array([0.0, np.nan]), np.array([0.0, 1.0]), 2.0, 1.0)


def test_theorem_bracket_is_within_1e3_of_sqrt5_minus_2():
    """The bisection of (eq:FeasibCond) on sampled constants against the closed
    form: the margin is 4(1 - 4g - g^2) (docs/design.md section 5), root sqrt(5) - 2."""
    b = bd.theorem_bracket(Sampling(directions=24, per_decade=1))
    exact = math.sqrt(5.0) - 2.0
    assert b.hi - b.lo <= 1e-4
    assert abs(b.lo - exact) <= 1e-3 and abs(b.hi - exact) <= 1e-3
    assert 1 - 4 * b.lo - b.lo ** 2 > 0 > 1 - 4 * (b.hi + 1e-4) - (b.hi + 1e-4) ** 2


def _phi(x, p=0.5):
    """phi1 and phi2 of (eq:ST1)-(eq:ST2), alpha = beta = 1, written out here."""
    r = np.linalg.norm(x, axis=1, keepdims=True)
    rp = np.where(r > 0, r, 1.0) ** -p * (r > 0)
    return (rp + 1.0) * x, ((1 - p) * rp + 1.0) * (rp + 1.0) * x


def _plain_loop(gbar, k1, k2, T=6.0, h=2e-4, hold=1.0):
    """The academic loop x' = (I + g K)(u + h(t)) + 0.5 R(t) phi1(x),
    u = -k1 phi1 + v, v' = -k2 phi2, by explicit Euler from the 8 states on the
    circle ||x|| = 2 under the 6 switchings of the family. Returns the max
    ||x|| over [T - hold, T] (inf if a run exceeds 1e3)."""
    ang = 2 * np.pi * np.arange(8) / 8
    x0 = 2.0 * np.stack([np.cos(ang), np.sin(ang)], 1)
    laws = ["greedy", (1.0, 0.0), (5.0, 0.0), (25.0, 0.0), (0.0, np.pi / 2), (0.0, -np.pi / 2)]
    x = np.concatenate([x0] * len(laws))
    v = np.zeros_like(x)
    K = np.array([[0.0, 1.0], [1.0, 0.0]])
    n = int(round(T / h))
    sup = 0.0
    for j in range(n):
        t = j * h
        f1, f2 = _phi(x)
        w = -k1 * f1 + v + 0.25 * np.array([np.sin(t), np.cos(t)])
        g = np.empty(len(x))
        for i, law in enumerate(laws):
            rows = slice(8 * i, 8 * i + 8)
            if law == "greedy":   # the sign of d||x||^2/dt's g-term x^T K w
                xkw = np.einsum("ni,ij,nj->n", x[rows], K, w[rows])
                g[rows] = gbar * np.where(xkw >= 0, 1, -1)
            else:
                g[rows] = gbar * np.sign(np.sin(law[0] * t + law[1]))
        R = np.array([[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]])
        dx = w + g[:, None] * (w @ K.T) + 0.5 * f1 @ R.T
        v = v - h * k2 * f2
        x = x + h * dx
        r = np.linalg.norm(x, axis=1).max()
        if not r < 1e3:
            return math.inf
        if j + 1 >= (T - hold) / h - 1e-9:
            sup = max(sup, r)
    return sup


@pytest.mark.slow
@pytest.mark.parametrize("gbar, inside", [(SIMULATED[0] - 0.01, True), (SIMULATED[1] + 0.01, False)])
def test_plain_loop_agrees_with_the_verdict_either_side_of_the_boundary(gbar, inside):
    """Just inside the reported bracket both loops converge (||x|| <= 1e-3 over
    the last second), just outside neither does; their sup ||x|| agree."""
    v = bd.run(AcademicPlant(gbar=gbar), K1, K2, stop_early=False)
    sup = _plain_loop(gbar, K1, K2)
    assert v.converged is inside and bool(sup <= 1e-3) is inside
    assert v.tail_sup == pytest.approx(sup, rel=0.1)   # 4.2e-5 vs 4.1e-5, 0.2044 vs 0.2044


@pytest.mark.slow
def test_module_verdicts_at_the_reported_bracket():
    """The reported bracket's ends: the lower converges, the upper does not."""
    lo, hi = (bd.run(AcademicPlant(gbar=g), K1, K2) for g in SIMULATED)
    assert lo.converged and not hi.converged and not hi.diverged
