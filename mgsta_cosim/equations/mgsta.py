"""The multivariable generalized super-twisting algorithm (paper, sections
"Problem Statement" and "The Motivation Example").

    u  = -k1 phi1(s) + b G0(q)^-1 v                       (eq:GSTA)
    v' = -k2 phi2(s)
    phi1(x) = (alpha ||x||^-p + beta) x                     (eq:ST1)
    phi2(x) = J(x) phi1(x) = c(x) phi1(x)                   (eq:ST2)
    c(x)    = alpha (1 - p) ||x||^-p + beta                 (eq:c)

For the robot, x is the sliding variable s = Theta q~ + q~' (q~ = q - q_d),
G0(q) = M0(q) = (k_an r_en / r_an) M_n^-1 R(theta)^T, and the armature
voltages are nu = E^+ u.

The functions broadcast over leading axes (x of shape (..., n)) so the
design tool can evaluate them on many samples at once. At x = 0 they are
defined by continuity: phi1(0) = phi2(0) = 0 exactly.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from .robot import rotation, wheel_pinv


def _norm_pow(x, p):
    """||x||^-p over the last axis, with 0 where x = 0 (keepdims)."""
    n = np.linalg.norm(x, axis=-1, keepdims=True)
    return np.divide(1.0, n ** p, out=np.zeros_like(n), where=n > 0)


def phi1(x, alpha, beta, p):
    """(eq:ST1): (alpha ||x||^-p + beta) x, continuous, phi1(0) = 0."""
    x = np.asarray(x, float)
    return (alpha * _norm_pow(x, p) + beta) * x


def c_scalar(x, alpha, beta, p):
    """(eq:c): alpha (1-p) ||x||^-p + beta (shape (..., 1)); beta at x = 0."""
    return alpha * (1.0 - p) * _norm_pow(np.asarray(x, float), p) + beta


def phi2(x, alpha, beta, p):
    """(eq:ST2): c(x) phi1(x); phi2(0) = 0."""
    x = np.asarray(x, float)
    r = _norm_pow(x, p)
    return (alpha * (1.0 - p) * r + beta) * (alpha * r + beta) * x


def jacobian_phi1(x, alpha, beta, p):
    """(eq:J): (alpha||x||^-p + beta) I - alpha p ||x||^-p xx^T/||x||^2 (x != 0)."""
    x = np.asarray(x, float)
    n2 = np.sum(x * x, axis=-1)[..., None, None]
    r = _norm_pow(x, p)[..., None]
    eye = np.eye(x.shape[-1])
    return (alpha * r + beta) * eye - alpha * p * r * (x[..., :, None] * x[..., None, :]) / n2


def scaled_jacobian(x, alpha, beta, p):
    """Remark 1: J(x)/c(x), symmetric with I <= J/c < I/(1-p) (x != 0)."""
    return jacobian_phi1(x, alpha, beta, p) / c_scalar(x, alpha, beta, p)[..., None]


def sliding_variable(q, dq, qd, dqd, theta_diag):
    """s = Theta (q - q_d) + (q' - q_d') with diagonal Theta (1/s, m/s...)."""
    return (np.asarray(theta_diag, float) * (np.asarray(q, float) - qd)
            + (np.asarray(dq, float) - dqd))


def nominal_input_matrix(theta, Mn_diag, kan, ran, ren):
    """G0(q) = M0(q) = (k_an r_en / r_an) M_n^-1 R(theta)^T."""
    return (kan * ren / ran) * (rotation(theta).swapaxes(-1, -2)
                                / np.asarray(Mn_diag, float)[:, None])


def nominal_input_matrix_inv(theta, Mn_diag, kan, ran, ren):
    """G0(q)^-1 = (r_an / (k_an r_en)) R(theta) M_n (closed form)."""
    return (ran / (kan * ren)) * rotation(theta) * np.asarray(Mn_diag, float)


@dataclass(frozen=True)
class ControllerParameters:
    """MGSTA parameters; defaults are the paper's robot study."""

    k1: float = 42.0
    k2: float = 13.0
    alpha: float = 1.0
    beta: float = 1.0
    b: float = 3.0
    p: float = 0.4
    Theta: tuple = field(default=(2.0, 2.0, 2.0))   # diagonal of Theta (1/s)
    Mn: tuple = field(default=(7.7341, 7.7341, 7.7341))  # diagonal nominal M
    kan: float = 0.0130
    ran: float = 1.9
    ren: float = 57.0
    L: float = 0.1100
    r: float = 0.042
    v0: tuple = field(default=(0.0, 0.0, 0.0))


class ControlOutputs(NamedTuple):
    nu: np.ndarray   # armature voltages E^+ u (V), (4,)
    u: np.ndarray    # MGSTA control (eq:GSTA), (3,)
    s: np.ndarray    # sliding variable, (3,)


def control(q, dq, qd, dqd, v, par: ControllerParameters, Epinv=None) -> ControlOutputs:
    """Direct-feedthrough part of the controller: s, u (eq:GSTA), nu = E^+ u."""
    s = sliding_variable(q, dq, qd, dqd, par.Theta)
    G0inv = nominal_input_matrix_inv(q[2], par.Mn, par.kan, par.ran, par.ren)
    u = -par.k1 * phi1(s, par.alpha, par.beta, par.p) + par.b * (G0inv @ np.asarray(v, float))
    if Epinv is None:
        Epinv = wheel_pinv(par.L, par.r)
    return ControlOutputs(nu=Epinv @ u, u=u, s=s)


def integrator_rate(s, par: ControllerParameters):
    """v' = -k2 phi2(s) of (eq:GSTA)."""
    return -par.k2 * phi2(s, par.alpha, par.beta, par.p)
