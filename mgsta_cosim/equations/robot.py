"""Four-wheeled omnidirectional mobile robot (paper, section "Motivation
Example", equation (eq:rob)).

    q'' = M^-1 [ (k_a r_e / r_a) R(theta)^T E nu - C(q') q' - f_r(q') + w ]

q = [x, y, theta] (m, m, rad), nu in R^4 armature voltages (V),
w in R^3 external disturbance (N, N, N m).

Pure functions; the plant FMU, the monolithic reference simulation and
the design tool all call these. The per-step path of the plant (`constants`,
`acceleration`, `disturbance_profile`) is a fixed sequence of IEEE double
operations: products and the 3x3 inverse written out (`dot`, `matvec`,
`adjugate3`: no BLAS, no fused multiply-add) and scalar libm sin, cos and
tanh (Python's math module, not NumPy's vectorized ufuncs, whose SIMD
implementations depend on the CPU). The native twin
(fmu_sources/native/omnirobot/robot_model.c, compiled without FP
contraction) performs the same operations in the same order, so both agree
bit for bit on every CPU and BLAS.

Plant effects (issue 11, `PlantEffects`): a payload adds payload_mass (kg)
to the body mass m1 and payload_inertia (kg m^2) to the body inertia J1 in
M (so M and M^-1 change; the controller does not know), and a loss of
actuator effectiveness multiplies nu_i by effectiveness_i in [0, 1]. Each
effect switches on at the start of the first integrator substep whose
start time t + j h/n (s) is >= its switch time (payload_time, fault_time):
the effect is then on over that whole substep and every later one, and
off over every substep that starts before. With one substep this is the
first communication step whose start time t_k >= the switch time.

Voltage saturation (issue 20, `PlantEffects.nu_max`): with nu_max > 0 (V)
each wheel's voltage is clip(nu_i, -nu_max, nu_max) before the
effectiveness factor (`applied_voltages`); nu_max = 0 means no limit.
At the defaults (no payload, effectiveness 1, no limit)
`advance_with_effects` equals `advance` bit for bit.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
import math
from typing import Callable, NamedTuple

import numpy as np

__all__ = ["B_MATRIX", "Disturbance", "INTEGRATORS", "PlantEffects", "RobotConstants",
           "RobotParameters", "SwitchedConstants", "acceleration", "adjugate3",
           "advance", "advance_with_effects", "applied_voltages", "constants",
           "constants_at", "coriolis_matrix", "disturbance_profile", "dot",
           "effective_voltages", "friction", "inertia_matrix", "input_matrix",
           "inverse3", "last_applied_voltages", "loaded_parameters", "matvec",
           "rotation", "saturated_voltages", "step_euler", "step_rk4",
           "switched_constants", "voltages_at", "wheel_matrix", "wheel_pinv"]


@dataclass(frozen=True)
class RobotParameters:
    """Table I of the paper (the *true* plant of (eq:rob)).

    Parameters
    ----------
    m1 : body mass, kg
    m2 : wheel mass, kg
    J1 : body inertia, kg m^2
    J2 : wheel inertia about the motor shaft, kg m^2
    J3 : wheel inertia perpendicular to the motor shaft, kg m^2
    L : centre-to-wheel distance, m
    l1 : centre-to-front length, m
    l2 : centre-to-side length, m
    r : wheel radius, m
    Jm : motor-shaft inertia, kg m^2
    ka : torque constant, N m/A
    ra : armature resistance, Ohm
    re : gear ratio, -
    fv : viscous friction, (kg/s, kg/s, kg m^2/s)
    fd : dry friction, (N, N, N m)
    """

    m1: float = 2.8          # body mass (kg)
    m2: float = 0.38         # wheel mass (kg)
    J1: float = 0.0608       # body inertia (kg m^2)
    J2: float = 3.24e-4      # wheel inertia about the motor shaft (kg m^2)
    J3: float = 4.69e-4      # wheel inertia perpendicular to the shaft (kg m^2)
    L: float = 0.1100        # centre-to-wheel distance (m)
    l1: float = 0.1524       # centre-to-front length (m)
    l2: float = 0.1505       # centre-to-side length (m)
    r: float = 0.042         # wheel radius (m)
    Jm: float = 5.7e-7       # motor-shaft inertia (kg m^2)
    ka: float = 0.013        # torque constant (N m / A)
    ra: float = 1.9          # armature resistance (Ohm)
    re: float = 58.0         # gear ratio (-)
    fv: tuple = field(default=(1e-4, 1e-4, 1e-4))  # viscous friction (kg/s, kg/s, kg m^2/s)
    fd: tuple = field(default=(1e-4, 1e-4, 1e-4))  # dry friction (N, N, N m)


class RobotConstants(NamedTuple):
    """Quantities of (eq:rob) that do not depend on the state (see `constants`).

    Parameters
    ----------
    M, Minv : inertia matrix and its inverse, 3x3
    E : transpose of the wheel Jacobian, 3x4, 1/m
    gain : k_a r_e / r_a, N m/V
    coriolis : 4 (J2 + Jm r_e^2) / r^2, kg
    fv, fd : viscous and dry coefficients, (3,)
    """

    M: np.ndarray        # inertia matrix (3x3)
    Minv: np.ndarray     # its inverse
    E: np.ndarray        # transpose of the wheel Jacobian (3x4)
    gain: float          # k_a r_e / r_a (N m / V)
    coriolis: float      # 4 (J2 + Jm r_e^2) / r^2 (kg)
    fv: np.ndarray       # viscous coefficients (3,)
    fd: np.ndarray       # dry coefficients (3,)


@dataclass(frozen=True)
class PlantEffects:
    """The plant effects a campaign samples (issue 11).

    The defaults leave the plant as Table I states it. "From this time on":
    from the first substep whose start time is >= it (see the module docstring).

    Parameters
    ----------
    payload_mass : mass added to the body, kg, >= 0
    payload_inertia : rotational inertia added to the body, kg m^2, >= 0
    payload_time : from this time on the payload is on, s, finite
    effectiveness : factor per wheel on nu_i, 1 = healthy, 0 = dead, 4 values in [0, 1]
    fault_time : from this time on nu_i is multiplied by effectiveness_i, s, finite
    nu_max : voltage limit, V, >= 0: each nu_i is clipped to [-nu_max, nu_max]
        before the effectiveness factor; 0 = no limit
    """

    payload_mass: float = 0.0      # kg
    payload_inertia: float = 0.0   # kg m^2
    payload_time: float = 0.0      # s
    effectiveness: tuple = field(default=(1.0, 1.0, 1.0, 1.0))  # (-), each in [0, 1]
    fault_time: float = 0.0        # s
    nu_max: float = 0.0            # V, 0 = no limit


class SwitchedConstants(NamedTuple):
    """The constants of the plant with its effects, computed once (`switched_constants`).

    Parameters
    ----------
    unloaded, loaded : the RobotConstants before and from payload_time
    payload_time : s
    effectiveness : (4,), -, applied to nu from fault_time
    fault_time : s
    nu_max : the voltage limit, V, 0 = none
    """

    unloaded: RobotConstants     # before payload_time
    loaded: RobotConstants       # from payload_time on (m1 + payload_mass, J1 + payload_inertia)
    payload_time: float          # s
    effectiveness: np.ndarray    # (4,), each in [0, 1]
    fault_time: float            # s
    nu_max: float = 0.0          # V, 0 = no limit


B_MATRIX = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])

_LIBM_COS = np.frompyfunc(math.cos, 1, 1)
_LIBM_SIN = np.frompyfunc(math.sin, 1, 1)
_LIBM_TANH = np.frompyfunc(math.tanh, 1, 1)


def _libm(f, x) -> np.ndarray:
    """The scalar libm function f elementwise on x, as floats.

    Parameters
    ----------
    f : a np.frompyfunc of math.*
    x : array-like
    """
    return np.asarray(f(np.asarray(x, float)), float)


def dot(a, b) -> float:
    """sum_j a_j b_j in the fixed order (((a_0 b_0 + a_1 b_1) + a_2 b_2) + ...).

    Each product and sum is rounded (no fused multiply-add).

    Parameters
    ----------
    a, b : sequences of floats of one length >= 1
    """
    total = float(a[0]) * float(b[0])
    for j in range(1, len(a)):
        total = total + float(a[j]) * float(b[j])
    return total


def matvec(A, x) -> list:
    """A x row by row with `dot`.

    Parameters
    ----------
    A : rows of floats
    x : floats

    Returns
    -------
    a list
    """
    return [dot(row, x) for row in A]


def adjugate3(M):
    """The adjugate adj(M) (adj M = det(M) I) and det(M) of a 3x3 matrix M,
    each cofactor a written-out difference of two products, det expanded
    along the first row. Returns (adj as 3 lists of 3 floats, det)."""
    m = [[float(M[i][j]) for j in range(3)] for i in range(3)]
    c00 = m[1][1] * m[2][2] - m[1][2] * m[2][1]
    c01 = m[1][2] * m[2][0] - m[1][0] * m[2][2]
    c02 = m[1][0] * m[2][1] - m[1][1] * m[2][0]
    det = m[0][0] * c00 + m[0][1] * c01 + m[0][2] * c02
    adj = [[c00, m[0][2] * m[2][1] - m[0][1] * m[2][2], m[0][1] * m[1][2] - m[0][2] * m[1][1]],
           [c01, m[0][0] * m[2][2] - m[0][2] * m[2][0], m[0][2] * m[1][0] - m[0][0] * m[1][2]],
           [c02, m[0][1] * m[2][0] - m[0][0] * m[2][1], m[0][0] * m[1][1] - m[0][1] * m[1][0]]]
    return adj, det


def inverse3(M) -> np.ndarray:
    """M^-1 = adj(M) / det(M) (`adjugate3`), entry by entry, for a 3x3 M.

    Returns M^-1 (3x3)."""
    adj, det = adjugate3(M)
    return np.array([[adj[i][j] / det for j in range(3)] for i in range(3)])


def wheel_matrix(L: float, r: float) -> np.ndarray:
    """E = (1/r) [[1,1,1,1],[1,-1,1,-1],[L,-L,-L,L]] of (eq:rob).

    Parameters
    ----------
    L : centre-to-wheel distance, m
    r : wheel radius, m

    Returns
    -------
    E (3x4, 1/m)
    """
    return np.array([[1.0, 1.0, 1.0, 1.0],
                     [1.0, -1.0, 1.0, -1.0],
                     [L, -L, -L, L]]) / r


def wheel_pinv(L: float, r: float) -> np.ndarray:
    """Right pseudo-inverse E^+ = E^T (E E^T)^-1, so that E E^+ = I.

    E E^T is diagonal (its off-diagonal sums cancel exactly), so
    E^+[j][i] = E[i][j] * (1 / (E E^T)[i][i]), (E E^T)[i][i] summed from 0
    in the order of the native controller (mgsta_model.c).

    Parameters
    ----------
    L, r : m, as in `wheel_matrix`

    Returns
    -------
    E^+ (4x3, m)
    """
    P = np.empty((4, 3))
    for i, row in enumerate(wheel_matrix(L, r).tolist()):
        d = 0.0
        for e in row:
            d = d + e * e
        P[:, i] = [e * (1.0 / d) for e in row]
    return P


def rotation(theta):
    """Planar rotation R(theta) of (eq:rob) for the heading theta (rad).

    Returns R, shape (..., 3, 3) (broadcasts over theta); cos and sin are
    libm's (math.cos, math.sin), as in the native twins."""
    c, s = _libm(_LIBM_COS, theta), _libm(_LIBM_SIN, theta)
    z, o = np.zeros_like(c), np.ones_like(c)
    return np.stack([np.stack([c, s, z], -1),
                     np.stack([-s, c, z], -1),
                     np.stack([z, z, o], -1)], -2)


def inertia_matrix(par: RobotParameters) -> np.ndarray:
    """M = diag{M1, M2, M3} + (J2 + Jm r_e^2) E E^T of (eq:rob).

    par: the RobotParameters. Returns M (3x3; kg, kg, kg m^2); entry i, j is
    diag_ij + (J2 + Jm r_e^2) `dot`(E_i, E_j), squares as products."""
    M12 = par.m1 + 4.0 * par.m2
    M3 = 4.0 * par.m2 * (par.l1 * par.l1 + par.l2 * par.l2) + par.J1 + 4.0 * par.J3
    diag = (M12, M12, M3)
    shaft = par.J2 + par.Jm * (par.re * par.re)
    E = wheel_matrix(par.L, par.r).tolist()
    return np.array([[(diag[i] if i == j else 0.0) + shaft * dot(E[i], E[j]) for j in range(3)]
                     for i in range(3)])


def constants(par: RobotParameters) -> RobotConstants:
    """Precompute the state-independent part of (eq:rob) from the
    RobotParameters par: M, M^-1 (`inverse3`), E, gain, Coriolis factor.
    Returns the RobotConstants."""
    M = inertia_matrix(par)
    return RobotConstants(
        M=M, Minv=inverse3(M), E=wheel_matrix(par.L, par.r),
        gain=par.ka * par.re / par.ra,
        coriolis=4.0 / (par.r * par.r) * (par.J2 + par.Jm * (par.re * par.re)),
        fv=np.asarray(par.fv, float), fd=np.asarray(par.fd, float))


def loaded_parameters(par: RobotParameters, effects: PlantEffects) -> RobotParameters:
    """The RobotParameters par with the payload of `effects` on (equal to par at no payload).

    m1 + payload_mass (kg) and J1 + payload_inertia (kg m^2), the rest unchanged.

    Parameters
    ----------
    par : the RobotParameters
    effects : the PlantEffects
    """
    return replace(par, m1=par.m1 + effects.payload_mass, J1=par.J1 + effects.payload_inertia)


def switched_constants(par: RobotParameters, effects: PlantEffects) -> SwitchedConstants:
    """Both constant sets of the plant with its effects, computed once.

    `constants` of par and of `loaded_parameters`.

    Parameters
    ----------
    par : the plant, RobotParameters
    effects : its PlantEffects

    Returns
    -------
    the SwitchedConstants
    """
    return SwitchedConstants(
        unloaded=constants(par), loaded=constants(loaded_parameters(par, effects)),
        payload_time=float(effects.payload_time),
        effectiveness=np.asarray(effects.effectiveness, float),
        fault_time=float(effects.fault_time), nu_max=float(effects.nu_max))


def constants_at(sc: SwitchedConstants, t: float) -> RobotConstants:
    """The RobotConstants in force over a substep.

    sc.loaded if t >= sc.payload_time, else sc.unloaded.

    Parameters
    ----------
    sc : the SwitchedConstants
    t : the substep's start time, s
    """
    return sc.loaded if t >= sc.payload_time else sc.unloaded


def effective_voltages(nu, effectiveness) -> np.ndarray:
    """The voltages the wheels receive, effectiveness_i nu_i.

    Parameters
    ----------
    nu : armature voltages, V, (4,)
    effectiveness : factors in [0, 1], (4,)

    Returns
    -------
    (4,), V
    """
    return np.asarray(effectiveness, float) * np.asarray(nu, float)


def saturated_voltages(nu, nu_max: float):
    """Each voltage clipped to [-nu_max, nu_max]; nu itself when nu_max is 0 (no limit).

    Per wheel: nu_max if nu_i > nu_max, -nu_max if nu_i < -nu_max, else
    nu_i (comparisons only, no arithmetic).

    Parameters
    ----------
    nu : armature voltages, V, (4,)
    nu_max : the limit, V, >= 0; 0 = none

    Returns
    -------
    (4,), V (nu unchanged, the same object, when nu_max is 0)
    """
    if nu_max == 0.0:
        return nu
    out = []
    for v in nu:
        v = float(v)
        out.append(nu_max if v > nu_max else (-nu_max if v < -nu_max else v))
    return np.array(out)


def applied_voltages(sc: SwitchedConstants, nu, t: float):
    """The voltages (V) the motors receive over a substep that starts at t (s).

    `voltages_at`(sc, `saturated_voltages`(nu, sc.nu_max), t): saturation
    first, then the effectiveness factor from fault_time on.

    Parameters
    ----------
    sc : the SwitchedConstants
    nu : armature voltages, V, (4,)
    t : the substep's start time, s
    """
    return voltages_at(sc, saturated_voltages(nu, sc.nu_max), t)


def voltages_at(sc: SwitchedConstants, nu, t: float) -> np.ndarray:
    """The voltages (V) applied over a substep.

    The `effective_voltages` of nu if t >= sc.fault_time, else nu itself.

    Parameters
    ----------
    sc : the SwitchedConstants
    nu : armature voltages, V, (4,)
    t : the substep's start time, s
    """
    return effective_voltages(nu, sc.effectiveness) if t >= sc.fault_time else nu


def coriolis_matrix(dq, k: RobotConstants) -> np.ndarray:
    """C(q') = 4/r^2 (J2 + Jm r_e^2) tanh(theta') B of (eq:rob).

    Parameters
    ----------
    dq : velocity q', (m/s, m/s, rad/s), shape (..., 3)
    k : the RobotConstants

    Returns
    -------
    C, shape (..., 3, 3) (tanh: libm's)
    """
    return k.coriolis * _libm(_LIBM_TANH, np.asarray(dq, float)[..., 2])[..., None, None] * B_MATRIX


def input_matrix(theta, k: RobotConstants) -> np.ndarray:
    """Mbar(q) = (k_a r_e / r_a) M^-1 R(theta)^T, the input matrix of the s-dynamics.

    (eq:S_dynamics) for u = E nu (section "Motivation Example"); for the
    design tool (a NumPy matrix product, not in the FMUs' path).

    Parameters
    ----------
    theta : heading, rad; broadcasts
    k : the RobotConstants

    Returns
    -------
    Mbar, shape (..., 3, 3)
    """
    return k.gain * k.Minv @ rotation(theta).swapaxes(-1, -2)


def friction(dq, k: RobotConstants) -> np.ndarray:
    """f_r(q') = f_v q' + f_d tanh(q') (viscous plus dry, elementwise).

    Parameters
    ----------
    dq : velocity, (m/s, m/s, rad/s)
    k : the RobotConstants

    Returns
    -------
    f_r, (N, N, N m), shaped like dq (tanh: libm's)
    """
    dq = np.asarray(dq, float)
    return k.fv * dq + k.fd * _libm(_LIBM_TANH, dq)


def acceleration(q, dq, nu, w, k: RobotConstants) -> np.ndarray:
    """q'' of (eq:rob).

    In this order (the native twin's): E nu and M^-1 force by `matvec`;
    R(theta)^T E nu = (c e_0 - s e_1, s e_0 + c e_1, e_2); C(q') q' =
    (g q'_1, (-g) q'_0, 0) with g = coriolis tanh(theta'); force_i =
    gain drive_i - (C q')_i - `friction`_i + w_i.

    Parameters
    ----------
    q : configuration, (m, m, rad)
    dq : velocity, (m/s, m/s, rad/s)
    nu : armature voltages, V, (4,)
    w : disturbance, (N, N, N m)
    k : the RobotConstants

    Returns
    -------
    q'', (m/s^2, m/s^2, rad/s^2), (3,)
    """
    theta = float(q[2])
    fr = friction(dq, k).tolist()
    dq = [float(x) for x in dq]
    w = [float(x) for x in w]
    c, s = math.cos(theta), math.sin(theta)
    e = matvec(k.E.tolist(), [float(x) for x in nu])
    drive = (c * e[0] - s * e[1], s * e[0] + c * e[1], e[2])
    g = k.coriolis * math.tanh(dq[2])
    coriolis = (g * dq[1], -g * dq[0], 0.0)
    force = [k.gain * drive[i] - coriolis[i] - fr[i] + w[i] for i in range(3)]
    return np.array(matvec(k.Minv.tolist(), force))


def disturbance_profile(t: float, amp, freq, phase) -> np.ndarray:
    """Built-in disturbance w_i(t) = amp_i sin(freq_i t + phase_i).

    Parameters
    ----------
    t : time, s
    amp : amplitudes, (N, N, N m), (3,)
    freq : frequencies, rad/s, (3,)
    phase : phases, rad, (3,)

    Returns
    -------
    w(t), (N, N, N m), (3,) (sin: libm's, as in the native plant)
    """
    return np.array([float(a) * math.sin(float(f) * t + float(p))
                     for a, f, p in zip(amp, freq, phase)])


Disturbance = Callable[[float], np.ndarray]


def step_euler(q, dq, nu, w: Disturbance, t: float, h: float, k: RobotConstants):
    """One explicit-Euler step (the paper's method).

    Parameters
    ----------
    q, dq, nu, k : as in `acceleration`
    w : the Disturbance, t -> w(t)
    t : start time, s
    h : step length, s

    Returns
    -------
    the new (q, dq)
    """
    a = acceleration(q, dq, nu, w(t), k)
    return q + h * dq, dq + h * a


def step_rk4(q, dq, nu, w: Disturbance, t: float, h: float, k: RobotConstants):
    """One classical Runge-Kutta step; nu is held over the step (zero-order hold).

    Parameters
    ----------
    q, dq, nu, k : as in `acceleration`
    w : the Disturbance, t -> w(t)
    t : start time, s
    h : step length, s

    Returns
    -------
    the new (q, dq)
    """
    def f(tt, qq, vv):
        """The rate (q', q'') at time tt, state (qq, vv), under the held nu.

        Parameters
        ----------
        tt : time, s
        qq : configuration, (m, m, rad)
        vv : velocity, (m/s, m/s, rad/s)
        """
        return vv, acceleration(qq, vv, nu, w(tt), k)

    k1q, k1v = f(t, q, dq)
    k2q, k2v = f(t + h / 2, q + h / 2 * k1q, dq + h / 2 * k1v)
    k3q, k3v = f(t + h / 2, q + h / 2 * k2q, dq + h / 2 * k2v)
    k4q, k4v = f(t + h, q + h * k3q, dq + h * k3v)
    return (q + h / 6 * (k1q + 2 * k2q + 2 * k3q + k4q),
            dq + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v))


INTEGRATORS = {1: step_euler, 2: step_rk4}
"""Integrator codes of the plant FMU's `integrator` parameter: 1 Euler, 2 RK4."""


def advance(q, dq, nu, w: Disturbance, t: float, h: float, substeps: int,
            integrator: int, k: RobotConstants):
    """Advance the plant over one communication step in `substeps` equal substeps.

    The sub-time is computed as t + j*h/n (never by accumulation).

    Parameters
    ----------
    q, dq, nu, w : as in `step_euler`
    t : start time, s
    h : communication step, s
    substeps : number of substeps n
    integrator : code of INTEGRATORS (1 Euler, 2 RK4)
    k : the RobotConstants

    Returns
    -------
    (q, dq) at t + h
    """
    step = INTEGRATORS[integrator]
    hs = h / substeps
    for j in range(substeps):
        q, dq = step(q, dq, nu, w, t + j * hs, hs, k)
    return q, dq


def advance_with_effects(q, dq, nu, w: Disturbance, t: float, h: float, substeps: int,
                         integrator: int, sc: SwitchedConstants):
    """`advance` with the plant effects.

    Over the substep j that starts at t_j = t + j*h/n (s) the constants
    `constants_at`(sc, t_j) and the voltages `applied_voltages`(sc, nu, t_j)
    are held (RK4 stages included). Equals `advance` bit for bit when sc has
    no payload, effectiveness 1 and no voltage limit.

    Parameters
    ----------
    q, dq, nu, w, t, h, substeps, integrator : as in `advance`
    sc : the SwitchedConstants

    Returns
    -------
    (q, dq) at t + h
    """
    step = INTEGRATORS[integrator]
    hs = h / substeps
    for j in range(substeps):
        tj = t + j * hs
        q, dq = step(q, dq, applied_voltages(sc, nu, tj), w, tj, hs, constants_at(sc, tj))
    return q, dq


def last_applied_voltages(sc: SwitchedConstants, nu, t: float, h: float, substeps: int):
    """The voltages (V) applied over the last substep of the step from t over h.

    `applied_voltages` at t_{n-1} = t + (n-1)*(h/n), the sub-time of
    `advance_with_effects` (the plant FMU's output nu_applied).

    Parameters
    ----------
    sc : the SwitchedConstants
    nu : armature voltages, V, (4,), held over the step
    t : the step's start time, s
    h : the communication step, s
    substeps : number of substeps n
    """
    return np.array(applied_voltages(sc, nu, t + (substeps - 1) * (h / substeps)), float)
