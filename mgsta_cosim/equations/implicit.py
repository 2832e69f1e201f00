"""Implicit discretizations of the MGSTA (issue 12): "implicit" and "implicit-d".

Per sampling step k (period h, s), with s_k measured, G0k = G0(theta_k):

    1. e_k = s_k - p_k ("implicit-d", p the one-step prediction, p_0 = s_0)
       or e_k = 0 ("implicit");
    2. w = s_k + e_k + h b v_k;
    3. solve  y + h k1 G0k phi1(y) + h^2 b k2 phi2(y) = w  for y;
    4. v_{k+1} = v_k - h k2 phi2(y);  u_k = -k1 phi1(y) + b G0k^-1 v_{k+1};
       p_{k+1} = y - e_k  (= s_k + h G0k u_k).

Step 3 is one scalar equation: phi_i(y) = psi_i(||y||) y, so y = M(r)^-1 w,
M(r) = a(r) I + c(r) G0k, a = 1 + h^2 b k2 psi2(r), c = h k1 psi1(r), and
r = ||y|| solves g(t) = log ||M(e^t)^-1 w|| - t = 0 in t = log r. While
Sym(G0k) >= 0, ||M^-1|| <= 1/a <= 1, so g(log ||w||) <= 0; g is strictly
decreasing and `solve_radius` runs Newton in t safeguarded by bisection on
a bracket [t_lo, t_hi] (t_lo from the monomial bound of `_lower_radius`).
Stopping rule: |g| <= 4 eps or a bracket narrower than 4 eps (1 + |t|), at
most MAX_ITERATIONS iterations. If g(log ||w||) > 0 (Sym(G0k) not >= 0,
e.g. |theta| >= pi/2 for the robot) the solve returns status
BRACKET_FAILED and y = NaN: the FMUs turn it into fmi2Error.

At p = 1/2, h^2 b k2 phi2(y) has norm -> C0 = h^2 b k2 alpha^2 (1 - p) as
y -> 0 (phi2 is set-valued at 0): y = 0 solves step 3 whenever ||w|| <= C0,
with phi2(0) := w / (h^2 b k2). w = 0 gives y = 0 for every p.
The G0-normalised structure (mgsta.G0_NORMALISED, u = G0^-1 (-k1 phi1(s) +
b v)): with G = G0 the sliding dynamics are s' = -k1 phi1(s) + b v, and
the implicit Euler step s_{k+1} = s_k + e_k + h (-k1 phi1(s_{k+1}) +
b v_{k+1}), v_{k+1} = v_k - h k2 phi2(s_{k+1}) gives step 3 with G0k
replaced by I (Sym(I) > 0: the bracket never fails) and
u_k = G0k^-1 (-k1 phi1(y) + b v_{k+1}); p_{k+1} = y - e_k = s_k + h G0k u_k
as before.
The 3x3 solves use the adjugate (Cramer's rule); like every operation of
the step they are plain IEEE double arithmetic and libm's exp, log, pow
and sqrt in a fixed order, which the native controller's C code
(fmu_sources/native/mgsta/mgsta_model.c) follows: both agree bit for bit.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .mgsta import (G0_NORMALISED, PAPER, ControllerParameters, nominal_input_matrix,
                    nominal_input_matrix_inv, structured_input)
from .robot import adjugate3, dot

__all__ = ["EXPLICIT", "IMPLICIT", "IMPLICIT_D", "MAX_ITERATIONS", "OK", "BRACKET_FAILED",
           "ImplicitStep", "RadiusSolution", "implicit_step", "solve3", "solve_radius"]

EXPLICIT, IMPLICIT, IMPLICIT_D = 1, 2, 3   # values of the `discretization` parameter
MAX_ITERATIONS = 200                       # hard bound of the scalar solve
OK, BRACKET_FAILED = 0, 1                  # solve status
_EPS = np.finfo(float).eps


class RadiusSolution(NamedTuple):
    """Result of `solve_radius`: y (3,), phi1(y), phi2(y), iterations, status."""

    y: np.ndarray
    phi1: np.ndarray
    phi2: np.ndarray
    iterations: int
    status: int


class ImplicitStep(NamedTuple):
    """Result of `implicit_step`: u_k, v_{k+1}, p_{k+1}, iterations, status."""

    u: np.ndarray
    v_next: np.ndarray
    p_next: np.ndarray
    iterations: int
    status: int


def solve3(M, w):
    """x = M^-1 w by the adjugate (Cramer's rule): x_i = `dot`(adj(M)_i, w) / det(M).

    The adjugate is robot.adjugate3.

    Parameters
    ----------
    M : a 3x3 matrix, nested sequence or array (3, 3)
    w : (3,)

    Returns
    -------
    x (3,), as floats
    """
    adj, det = adjugate3(M)
    w = [float(x) for x in w]
    return np.array([dot(row, w) / det for row in adj])


def _psi(r, alpha, beta, p):
    """psi1(r) = alpha r^-p + beta, psi2(r) = (alpha (1-p) r^-p + beta) psi1(r), and their d/dr.

    Parameters
    ----------
    r : the radius, > 0
    alpha, beta, p : MGSTA shape

    Returns
    -------
    (psi1, psi2, psi1', psi2')
    """
    rp = 1.0 / math.pow(r, p)
    psi1 = alpha * rp + beta
    c = alpha * (1.0 - p) * rp + beta
    d1 = -p * alpha * rp / r
    d2 = -p * alpha * (1.0 - p) * rp / r * psi1 + c * d1
    return psi1, c * psi1, d1, d2


def _residual(t, w, G0, hk1, h2bk2, alpha, beta, p):
    """g(t) = log ||M(e^t)^-1 w|| - t and g'(t), with y = M^-1 w.

    Parameters
    ----------
    t : log r
    w : (3,)
    G0 : (3, 3)
    hk1 : h k1
    h2bk2 : h^2 b k2
    alpha, beta, p : MGSTA shape

    Returns
    -------
    (g, g', y, psi1, psi2)
    """
    r = math.exp(t)
    psi1, psi2, d1, d2 = _psi(r, alpha, beta, p)
    a, c = 1.0 + h2bk2 * psi2, hk1 * psi1
    M = [[a * (i == j) + c * G0[i][j] for j in range(3)] for i in range(3)]
    y = solve3(M, w)
    # y' = -M^-1 M' y with M' = a' I + c' G0: d log||y|| / dt = r y.y' / ||y||^2
    da, dc = h2bk2 * d2, hk1 * d1
    My = [da * y[i] + dc * (G0[i][0] * y[0] + G0[i][1] * y[1] + G0[i][2] * y[2]) for i in range(3)]
    dy = solve3(M, My)
    n2 = y[0] * y[0] + y[1] * y[1] + y[2] * y[2]
    g = 0.5 * math.log(n2) - t
    dg = -r * (y[0] * dy[0] + y[1] * dy[1] + y[2] * dy[2]) / n2 - 1.0
    return g, dg, y, psi1, psi2


def _lower_radius(nw, c0, norm_g0, hk1, h2bk2, alpha, beta, p):
    """A lower bound of the root r.

    r (a + c ||G0||) >= ||w|| = nw is a sum of monomials C_j r^e_j (plus the
    constant c0 at p = 1/2), so some monomial is >= (nw - c0)/n.

    Parameters
    ----------
    nw : ||w||
    c0 : the constant term, h^2 b k2 alpha^2 (1 - p) at p = 1/2, else 0
    norm_g0 : a bound of ||G0|| (its Frobenius norm)
    hk1 : h k1
    h2bk2 : h^2 b k2
    alpha, beta, p : MGSTA shape

    Returns
    -------
    the smallest of those radii (> 0, at least 1e-300)
    """
    terms = [(1.0 + h2bk2 * beta * beta + hk1 * norm_g0 * beta, 1.0),
             (h2bk2 * (2.0 - p) * alpha * beta + hk1 * norm_g0 * alpha, 1.0 - p)]
    if p < 0.5:
        terms.append((h2bk2 * alpha * alpha * (1.0 - p), 1.0 - 2.0 * p))
    share = (nw - c0) / len(terms)
    low = min(math.pow(share / coef, 1.0 / e) for coef, e in terms if coef > 0.0)
    return max(low, 1e-300)


def solve_radius(w, G0, h, par: ControllerParameters) -> RadiusSolution:
    """Solve y + h k1 G0 phi1(y) + h^2 b k2 phi2(y) = w (step 3) for y.

    Parameters
    ----------
    w : right-hand side, (3,)
    G0 : nominal input matrix, (3, 3)
    h : sampling period, s
    par : ControllerParameters (k1, k2, alpha, beta, b, p)

    Returns
    -------
    RadiusSolution(y, phi1(y), phi2(y), iterations, status); status
    BRACKET_FAILED (y = NaN) when g(log ||w||) > 0 (Sym(G0) not >= 0)
    """
    w = np.asarray(w, float)
    G0 = np.asarray(G0, float)
    alpha, beta, p = par.alpha, par.beta, par.p
    hk1, h2bk2 = h * par.k1, h * h * par.b * par.k2
    nw = math.sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
    c0 = h2bk2 * alpha * alpha * (1.0 - p) if p >= 0.5 else 0.0
    if nw <= c0:   # y = 0 (w = 0, or the set-valued phi2(0) at p = 1/2)
        zero = np.zeros(3)
        return RadiusSolution(zero, zero, w / h2bk2 if nw > 0.0 else zero, 0, OK)
    t_hi = math.log(nw)
    g, dg, y, psi1, psi2 = _residual(t_hi, w, G0, hk1, h2bk2, alpha, beta, p)
    if g > 4.0 * _EPS or not math.isfinite(g):
        nan = np.full(3, np.nan)
        return RadiusSolution(nan, nan, nan, 1, BRACKET_FAILED)
    total = 0.0
    for row in G0.tolist():
        for x in row:
            total = total + x * x
    norm_g0 = math.sqrt(total)   # Frobenius >= spectral
    t_lo = math.log(_lower_radius(nw, c0, norm_g0, hk1, h2bk2, alpha, beta, p))
    t, iterations = t_hi, 1
    while abs(g) > 4.0 * _EPS and t_hi - t_lo > 4.0 * _EPS * (1.0 + abs(t)) \
            and iterations < MAX_ITERATIONS:
        if g > 0.0:
            t_lo = t
        else:
            t_hi = t
        t_new = t - g / dg
        t = t_new if t_lo < t_new < t_hi else 0.5 * (t_lo + t_hi)
        g, dg, y, psi1, psi2 = _residual(t, w, G0, hk1, h2bk2, alpha, beta, p)
        iterations += 1
    return RadiusSolution(y, psi1 * y, psi2 * y, iterations, OK)


def implicit_step(s, v, prediction, theta, h, par: ControllerParameters,
                  variant: int, structure: int = PAPER) -> ImplicitStep:
    """One step of the implicit MGSTA (module docstring, steps 1-4).

    Structure 2 (G0-normalised, u = G0^-1 (-k1 phi1 + b v)): step 3 with
    G0k replaced by I and u_k = G0k^-1 (-k1 phi1(y) + b v_{k+1}) (module
    docstring).

    Parameters
    ----------
    s : measured sliding variable s_k, (3,)
    v : integrator state v_k, (3,)
    prediction : p_k (3,), or None at the first step (p_0 = s_0)
    theta : heading theta_k of G0k, rad
    h : sampling period, s
    par : ControllerParameters
    variant : IMPLICIT or IMPLICIT_D
    structure : the controller structure, mgsta.PAPER (eq:GSTA) or
        mgsta.G0_NORMALISED

    Returns
    -------
    ImplicitStep(u_k, v_{k+1}, p_{k+1}, iterations, status)
    """
    s = np.asarray(s, float)
    v = np.asarray(v, float)
    if variant == IMPLICIT_D and prediction is not None:
        e = s - np.asarray(prediction, float)
    else:
        e = np.zeros(3)
    w = s + e + h * par.b * v
    if structure == G0_NORMALISED:
        G0 = np.eye(3)
    else:
        G0 = nominal_input_matrix(theta, par.Mn, par.kan, par.ran, par.ren)
    sol = solve_radius(w, G0, h, par)
    v_next = v - h * par.k2 * sol.phi2
    G0inv = nominal_input_matrix_inv(theta, par.Mn, par.kan, par.ran, par.ren)
    u = structured_input(sol.phi1, v_next, G0inv, par, structure)
    return ImplicitStep(u, v_next, sol.y - e, sol.iterations, sol.status)
