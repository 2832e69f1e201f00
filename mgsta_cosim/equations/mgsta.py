"""The multivariable generalized super-twisting algorithm (paper, sections
"Problem Statement" and "The Motivation Example").

    u  = -k1 phi1(s) + b G0(q)^-1 v                       (eq:GSTA)
    v' = -k2 phi2(s)                                        (eq:GSTA), (eq:ST2)
    phi1(x) = (alpha ||x||^-p + beta) x                     (eq:ST1)
    phi2(x) = J(x) phi1(x) = c(x) phi1(x)                   (eq:ST2)
    c(x)    = alpha (1 - p) ||x||^-p + beta                 (eq:c)

For the robot, x is the sliding variable s = Theta q~ + q~' (q~ = q - q_d),
G0(q) = M0(q) = (k_an r_en / r_an) M_n^-1 R(theta)^T, and the armature
voltages are nu = E^+ u.

The controller structure (issue 21, item 4; `control`'s `structure`):
PAPER = 1 is (eq:GSTA) above, the default; G0_NORMALISED = 2 applies G0^-1
to the whole law, u = G0(q)^-1 (-k1 phi1(s) + b v), so that with G = G0 the
sliding dynamics become s' = -k1 phi1(s) + b v + (perturbation): the
classical decoupled MGSTA in s, instead of s' = -k1 G0 phi1(s) + b v. The
integrator v' = -k2 phi2(s) is the same in both.

The functions broadcast over leading axes (x of shape (..., n)) so the
design tool can evaluate them on many samples at once. At x = 0 they are
defined by continuity: phi1(0) = phi2(0) = 0 exactly.

The controller FMUs' path (`control`, `integrator_rate`, `voltages`) is a
fixed sequence of IEEE double operations: elementwise arithmetic, norms
summed left to right and square-rooted, libm's pow, cos and sin (Python's
math module, not NumPy's vectorized ufuncs, whose SIMD implementations
depend on the CPU), matrix-vector products written out (`matvec3`, no
BLAS). The native controller (fmu_sources/native/mgsta/mgsta_model.c,
compiled without FP contraction) performs the same operations in the same
order, so both agree bit for bit on every CPU and BLAS.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import NamedTuple

import math

import numpy as np

from .robot import RobotParameters, constants, matvec, rotation, wheel_pinv

__all__ = ["ControlOutputs", "ControllerParameters", "G0_NORMALISED", "H_DEFAULT", "H_TOLERANCE",
           "MAX_SAMPLE_STEPS", "PAPER", "off_period",
           "STRUCTURES", "c_scalar", "control", "control_input", "integrator_rate", "is_sample_instant", "jacobian_phi1", "matched_parameters", "matvec3",
           "nominal_input_matrix", "nominal_input_matrix_inv", "phi1", "phi2", "sample_period",
           "sampled_integrator_step", "scaled_jacobian", "sliding_variable", "structured_input",
           "voltages"]

PAPER, G0_NORMALISED = 1, 2   # values of the controller FMUs' `structure` parameter
STRUCTURES = {PAPER: "paper", G0_NORMALISED: "G0-normalised"}
"""Controller structure code -> name: 1 u = -k1 phi1(s) + b G0^-1 v (eq:GSTA),
2 u = G0^-1 (-k1 phi1(s) + b v)."""

MAX_SAMPLE_STEPS = 1_000_000
"""The largest admitted `sample_steps` N (a sample period of N communication steps)."""
H_DEFAULT = 1e-3
"""The controller FMUs' default sample period h, s (their parameter `h`)."""
H_TOLERANCE = 1e-9
"""Relative: N times the communication step must equal h (the implicit modes)."""

_LIBM_POW = np.frompyfunc(math.pow, 2, 1)


def _norm2(x):
    """||x||^2 over the last axis, summed left to right (x_0^2 + x_1^2) + ...
    (keepdims)."""
    total = x[..., :1] * x[..., :1]
    for i in range(1, x.shape[-1]):
        total = total + x[..., i:i + 1] * x[..., i:i + 1]
    return total


def _norm_pow(x, p):
    """||x||^-p = 1 / pow(||x||, p) over the last axis, with 0 where x = 0 (keepdims).

    libm's pow; the norm is the correctly rounded sqrt of `_norm2`.

    Parameters
    ----------
    x : array (..., n)
    p : the power
    """
    n = np.sqrt(_norm2(x))
    powered = np.asarray(_LIBM_POW(np.where(n > 0, n, 1.0), p), float)
    return np.where(n > 0, 1.0 / powered, 0.0)


def matvec3(A, x) -> np.ndarray:
    """A x, each row by `robot.dot` (fixed order, no BLAS).

    Parameters
    ----------
    A : a matrix, rows of 3
    x : a vector, (3,)

    Returns
    -------
    an array (len(A),)
    """
    return np.array(matvec(np.asarray(A, float).tolist(), [float(v) for v in x]))


def phi1(x, alpha, beta, p):
    """(eq:ST1): phi1(x) = (alpha ||x||^-p + beta) x, continuous, phi1(0) = 0.

    Parameters
    ----------
    x : array (..., n)
    alpha, beta : MGSTA parameters, > 0
    p : MGSTA power, in (0, 1/2]

    Returns
    -------
    phi1(x), shaped like x
    """
    x = np.asarray(x, float)
    return (alpha * _norm_pow(x, p) + beta) * x


def c_scalar(x, alpha, beta, p):
    """(eq:c): c(x) = alpha (1-p) ||x||^-p + beta; beta at x = 0.

    Parameters
    ----------
    x, alpha, beta, p : as in `phi1`

    Returns
    -------
    c(x), shape (..., 1)
    """
    return alpha * (1.0 - p) * _norm_pow(np.asarray(x, float), p) + beta


def phi2(x, alpha, beta, p):
    """(eq:ST2): phi2(x) = c(x) phi1(x); phi2(0) = 0.

    Parameters
    ----------
    x, alpha, beta, p : as in `phi1`

    Returns
    -------
    phi2(x), shaped like x
    """
    x = np.asarray(x, float)
    r = _norm_pow(x, p)
    return (alpha * (1.0 - p) * r + beta) * (alpha * r + beta) * x


def jacobian_phi1(x, alpha, beta, p):
    """(eq:J): J(x) = (alpha||x||^-p + beta) I - alpha p ||x||^-p xx^T/||x||^2 (x != 0).

    Parameters
    ----------
    x, alpha, beta, p : as in `phi1`

    Returns
    -------
    J(x), shape (..., n, n)
    """
    x = np.asarray(x, float)
    n2 = _norm2(x)[..., None]
    r = _norm_pow(x, p)[..., None]
    eye = np.eye(x.shape[-1])
    return (alpha * r + beta) * eye - alpha * p * r * (x[..., :, None] * x[..., None, :]) / n2


def scaled_jacobian(x, alpha, beta, p):
    """Remark 1: J(x)/c(x), symmetric with I <= J/c < I/(1-p) (x != 0).

    Parameters
    ----------
    x, alpha, beta, p : as in `phi1`

    Returns
    -------
    J(x)/c(x), shape (..., n, n)
    """
    return jacobian_phi1(x, alpha, beta, p) / c_scalar(x, alpha, beta, p)[..., None]


def sliding_variable(q, dq, qd, dqd, theta_diag):
    """Sliding variable s = Theta (q - q_d) + (q' - q_d') with diagonal Theta.

    Parameters
    ----------
    q : configuration, (m, m, rad)
    dq : its rate, (m/s, m/s, rad/s)
    qd : reference configuration, (m, m, rad)
    dqd : its rate, (m/s, m/s, rad/s)
    theta_diag : diagonal of Theta, 1/s

    Returns
    -------
    s, (m/s, m/s, rad/s), shaped like q
    """
    return (np.asarray(theta_diag, float) * (np.asarray(q, float) - qd)
            + (np.asarray(dq, float) - dqd))


def nominal_input_matrix(theta, Mn_diag, kan, ran, ren):
    """G0(q) = M0(q) = (k_an r_en / r_an) M_n^-1 R(theta)^T, the nominal input matrix.

    Parameters
    ----------
    theta : heading, rad; broadcasts
    Mn_diag : diagonal of M_n, (kg, kg, kg m^2)
    kan : torque constant, N m/A
    ran : armature resistance, Ohm
    ren : gear ratio, -

    Returns
    -------
    G0, shape (..., 3, 3)
    """
    return (kan * ren / ran) * (rotation(theta).swapaxes(-1, -2)
                                / np.asarray(Mn_diag, float)[:, None])


def nominal_input_matrix_inv(theta, Mn_diag, kan, ran, ren):
    """G0(q)^-1 = (r_an / (k_an r_en)) R(theta) M_n (closed form).

    Parameters
    ----------
    theta, Mn_diag, kan, ran, ren : as in `nominal_input_matrix`

    Returns
    -------
    G0^-1, shape (..., 3, 3)
    """
    return (ran / (kan * ren)) * rotation(theta) * np.asarray(Mn_diag, float)


@dataclass(frozen=True)
class ControllerParameters:
    """MGSTA parameters (eq:GSTA); defaults are the paper's robot study.

    Parameters
    ----------
    k1, k2 : gains
    alpha, beta, p : shape of phi1 (eq:ST1), p in (0, 1/2]
    b : gain of the integral term
    Theta : diagonal of Theta, 1/s
    Mn : diagonal of the nominal inertia M_n, (kg, kg, kg m^2)
    kan : nominal torque constant of G0, N m/A
    ran : nominal armature resistance of G0, Ohm
    ren : nominal gear ratio of G0, -
    L : centre-to-wheel distance of E^+, m
    r : wheel radius of E^+, m
    v0 : initial integrator state v(0)
    """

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


def matched_parameters(plant: RobotParameters = RobotParameters(),
                       base: ControllerParameters = ControllerParameters()) -> ControllerParameters:
    """`base` with its nominal model set to the true `plant`.

    Delta_M = 0, kappa = 1 in every channel: M_n = the diagonal of the plant's
    inertia matrix M (kg, kg, kg m^2), k_an = k_a (N m/A), r_an = r_a (Ohm),
    r_en = r_e.

    Parameters
    ----------
    plant : the true robot, RobotParameters
    base : the controller whose nominal model is replaced, ControllerParameters
    """
    Mn = tuple(float(m) for m in np.diag(constants(plant).M))
    return replace(base, Mn=Mn, kan=plant.ka, ran=plant.ra, ren=plant.re)


class ControlOutputs(NamedTuple):
    """Outputs of `control`: nu (armature voltages, V), u (MGSTA control), s (sliding variable)."""

    nu: np.ndarray   # armature voltages E^+ u (V), (4,)
    u: np.ndarray    # MGSTA control (eq:GSTA), (3,)
    s: np.ndarray    # sliding variable, (3,)


def structured_input(f, v, G0inv, par: ControllerParameters, structure: int = PAPER):
    """u from phi1's value f, v and G0^-1 in the chosen structure.

    1 (PAPER): u = -k1 f + b G0^-1 v (eq:GSTA), as -k1 f plus b times
    `matvec3`(G0^-1, v). 2 (G0_NORMALISED): u = G0^-1 (-k1 f + b v), as
    `matvec3`(G0^-1, -k1 f + b v). f is phi1(s) (`control_input`) or
    phi1(y) of the implicit step (implicit.implicit_step).

    Parameters
    ----------
    f : the value of phi1 (eq:ST1), (3,)
    v : the integrator state, (m/s2, m/s2, rad/s2), (3,)
    G0inv : G0(q)^-1, `nominal_input_matrix_inv`, (3, 3)
    par : the ControllerParameters
    structure : 1 (PAPER) or 2 (G0_NORMALISED)

    Returns
    -------
    u, (V/m, V/m, V) (u = E nu), (3,)

    Raises
    ------
    ValueError
        if `structure` is not a key of STRUCTURES
    """
    if structure == PAPER:
        return -par.k1 * f + par.b * matvec3(G0inv, v)
    if structure == G0_NORMALISED:
        return matvec3(G0inv, -par.k1 * f + par.b * np.asarray(v, float))
    raise ValueError(f"structure = {structure!r} must be one of "
                     + ", ".join(f"{k} ({name})" for k, name in STRUCTURES.items()))


def control_input(s, v, theta, par: ControllerParameters, structure: int = PAPER) -> np.ndarray:
    """The MGSTA control u from s and v, in the chosen structure.

    1 (PAPER, the default): u = -k1 phi1(s) + b G0(q)^-1 v (eq:GSTA);
    2 (G0_NORMALISED): u = G0(q)^-1 (-k1 phi1(s) + b v); by
    `structured_input` with f = phi1(s) (eq:ST1).

    Parameters
    ----------
    s : the sliding variable, (m/s, m/s, rad/s), (3,)
    theta : the heading q[2] of G0(q), rad
    v, par, structure : as in `structured_input`

    Returns
    -------
    u as `structured_input` returns it (ValueError for another structure)
    """
    G0inv = nominal_input_matrix_inv(theta, par.Mn, par.kan, par.ran, par.ren)
    return structured_input(phi1(s, par.alpha, par.beta, par.p), v, G0inv, par, structure)


def control(q, dq, qd, dqd, v, par: ControllerParameters, Epinv=None,
            structure: int = PAPER) -> ControlOutputs:
    """Direct-feedthrough part of the controller: s, u (eq:GSTA), nu = E^+ u.

    Parameters
    ----------
    q, dq, qd, dqd : as in `sliding_variable`
    v : integrator state, (3,)
    par : the ControllerParameters
    Epinv : precomputed E^+ (4x3), default wheel_pinv(par.L, par.r)
    structure : the law of `control_input`: 1 (PAPER, eq:GSTA, the default)
        or 2 (G0_NORMALISED)

    Returns
    -------
    ControlOutputs(nu, u, s)
    """
    s = sliding_variable(q, dq, qd, dqd, par.Theta)
    u = control_input(s, v, q[2], par, structure)
    return ControlOutputs(nu=voltages(u, par, Epinv), u=u, s=s)


def voltages(u, par: ControllerParameters, Epinv=None) -> np.ndarray:
    """The armature voltages nu = E^+ u, by `matvec3`.

    Parameters
    ----------
    u : MGSTA control, (3,)
    par : the ControllerParameters
    Epinv : precomputed E^+ (4x3), default wheel_pinv(par.L, par.r)

    Returns
    -------
    nu, V, (4,)
    """
    if Epinv is None:
        Epinv = wheel_pinv(par.L, par.r)
    return matvec3(Epinv, u)


def integrator_rate(s, par: ControllerParameters):
    """v' = -k2 phi2(s) of (eq:GSTA).

    Parameters
    ----------
    s : the sliding variable, (3,)
    par : the ControllerParameters

    Returns
    -------
    v', (3,)
    """
    return -par.k2 * phi2(s, par.alpha, par.beta, par.p)


# --- the sampled controller (issue 20, item 3) --------------------------------
# A discrete-time controller of period T = N h_c (h_c the communication step):
# at a sample instant t_k, k = j N (k the communication points counted from the
# start), s_j, u_j, nu_j are computed from that instant's inputs and v_j, and
# held (zero-order hold) until k = (j + 1) N; v_{j+1} = v_j + T (-k2 phi2(s_j)),
# applied in the doStep that starts at the sample. N = 1 is the paper's law.


def is_sample_instant(k: int, sample_steps: int) -> bool:
    """True if communication point k (counted from the start, k = 0 first) is a sample.

    Parameters
    ----------
    k : the communication point's index, >= 0
    sample_steps : N, communication steps per sample period, >= 1
    """
    return k % sample_steps == 0


def sample_period(sample_steps: int, step: float) -> float:
    """T = N h_c, one IEEE product (N = 1: exactly h_c).

    Parameters
    ----------
    sample_steps : N, communication steps per sample period, >= 1
    step : the communication step h_c, s
    """
    return float(sample_steps) * step


def off_period(sample_steps: int, step: float, h: float) -> bool:
    """True if the sample period T = N h_c is not h within H_TOLERANCE h (the
    implicit modes refuse such a step, the explicit one warns).

    Parameters
    ----------
    sample_steps : N, communication steps per sample period, >= 1
    step : the communication step h_c, s
    h : the controller's sample period parameter, s
    """
    return abs(sample_period(sample_steps, step) - h) > H_TOLERANCE * h


def sampled_integrator_step(v, s, period: float, par: ControllerParameters):
    """v_{j+1} = v_j + T (-k2 phi2(s_j)): explicit Euler of (eq:GSTA)'s
    integrator over one sample period (eq:ST2).

    Parameters
    ----------
    v : v_j, (3,)
    s : the sliding variable s_j at the sample, (3,)
    period : the sample period T, s
    par : the ControllerParameters

    Returns
    -------
    v_{j+1}, (3,)
    """
    return v + period * integrator_rate(s, par)
