"""Uncertainty models of the paper's two examples (section "Examples").

* `AcademicPlant` / `academic_model`: n = 2, G0 = I, Delta_G = [[0, g], [g, 0]]
  with |g| <= gbar, plus a perturbation f = Delta_1(t) phi1(x) + (I + Delta_G) h(t)
  that satisfies Assumption 1 (our choice; the paper leaves f free).
* `RobotBox` / `robot_model`: the omnidirectional robot of section "The
  Motivation Example" with Table I as the true plant and the nominal values
  (M_n, k_an, r_an, r_en) of ControllerParameters, over an operating box.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..equations.mgsta import (ControllerParameters, matched_parameters, nominal_input_matrix, phi1,
                               phi2)
from ..equations.robot import (B_MATRIX, PlantEffects, RobotParameters, constants, coriolis_matrix,
                               input_matrix, loaded_parameters)
from .bounds import UncertaintyModel
from .options import NOMINALS, STRUCTURES, RobotBox

__all__ = ["NOMINALS", "PAPER_ROBOT", "PLANT", "STRUCTURES", "SWAP", "AcademicPlant", "RobotBox",
           "academic_model", "effective_input_matrix", "loaded_plant", "robot_controller", "robot_df2_at_zero",
           "robot_model", "tracking_residual"]

SWAP = np.array([[0.0, 1.0], [1.0, 0.0]])


def _rot2(a):
    """Planar rotation [[cos a, -sin a], [sin a, cos a]], broadcast (..., 2, 2)."""
    c, s = np.cos(a), np.sin(a)
    return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)


@dataclass(frozen=True)
class AcademicPlant:
    """Section "An Academic Example" with our perturbation (units free).

    Delta_1(t) = d1 R(t) (rotation), f2 = (I + Delta_G) h(t) with
    h(t) = h0 [sin t, cos t], so d/dt[(I+Delta_G)^-1 f2] = h'(t) = Delta_2 phi2(x)
    with the rank-one Delta_2 = h' phi2^T / ||phi2||^2 and Delta_3 = 0.
    For p = 1/2, ||phi2(x)|| >= alpha^2 (1-p), so ||Delta_2|| <= h0 / (alpha^2 (1-p)).

    Parameters
    ----------
    gbar : bound |g| <= gbar of the coupling
    d1 : ||Delta_1||
    h0 : amplitude of h(t)
    alpha, beta, p, b : MGSTA parameters (eq:GSTA)
    omega_g : rate, rad/s, of the worst-case switching g(t) = gbar sign(sin omega_g t)
    """

    gbar: float = 0.2
    d1: float = 0.5
    h0: float = 0.25
    alpha: float = 1.0
    beta: float = 1.0
    p: float = 0.5
    b: float = 1.0
    omega_g: float = 5.0   # worst-case switching g(t) = gbar sign(sin omega_g t)

    def delta_g(self, g):
        """Delta_G = [[0, g], [g, 0]] for the coupling g (broadcasts). Returns (..., 2, 2)."""
        return np.asarray(g, float)[..., None, None] * SWAP

    def delta1(self, t):
        """Delta_1(t) = d1 R(t) at time t. Returns (..., 2, 2)."""
        return self.d1 * _rot2(np.asarray(t, float))

    def h(self, t):
        """h(t) = h0 [sin t, cos t] at time t. Returns (..., 2)."""
        return self.h0 * np.stack([np.sin(t), np.cos(t)], -1)

    def hdot(self, t):
        """h'(t) = h0 [cos t, -sin t] at time t. Returns (..., 2)."""
        return self.h0 * np.stack([np.cos(t), -np.sin(t)], -1)

    def delta2(self, t, x):
        """Rank-one Delta_2 = h'(t) phi2(x)^T / ||phi2(x)||^2.

        Parameters
        ----------
        t : time
        x : state (x != 0)

        Returns
        -------
        Delta_2, (..., 2, 2)
        """
        f = phi2(x, self.alpha, self.beta, self.p)
        return self.hdot(t)[..., :, None] * f[..., None, :] / np.sum(f * f, -1)[..., None, None]

    def g_worst(self, t):
        """The switching coupling gbar sign(sin omega_g t) of the simulation at time t."""
        return self.gbar * np.sign(np.sin(self.omega_g * t))

    def f(self, t, x, g):
        """f(t, x) = Delta_1 phi1(x) + (I + Delta_G) h(t)  (eq:f).

        Parameters
        ----------
        t : time
        x : state, (..., 2)
        g : coupling

        Returns
        -------
        f, shaped like x
        """
        ig = np.eye(2) + self.delta_g(g)
        return (np.einsum("...ij,...j->...i", self.delta1(t), phi1(x, self.alpha, self.beta, self.p))
                + ig @ self.h(t))


def academic_model(plant: AcademicPlant, n_t: int = 24, g_levels: int = 5) -> UncertaintyModel:
    """Contexts: t on a grid over one period 2 pi times g in gbar*linspace(-1, 1)
    (the corners +-gbar included: the extremes are convex in g).

    Parameters
    ----------
    plant : the AcademicPlant
    n_t : number of times, default 24
    g_levels : number of g values, default 5

    Returns
    -------
    the UncertaintyModel
    """

    def contexts(rng):
        t = 2.0 * np.pi * np.arange(n_t) / n_t
        g = plant.gbar * np.linspace(-1.0, 1.0, g_levels)
        tt, gg = np.meshgrid(t, g, indexing="ij")
        return tt.ravel(), {"g": gg.ravel()}

    eye = np.eye(2)
    return UncertaintyModel(
        n=2, G0=lambda t, x, w: eye, DG=lambda t, x, w: plant.delta_g(w["g"]),
        D1=lambda t, x, w: plant.delta1(t), D2=lambda t, x, w: plant.delta2(t, x),
        D3=lambda t, x, w: np.zeros((2, 2)), contexts=contexts,
        alpha=plant.alpha, beta=plant.beta, p=plant.p, b=plant.b,
        name=f"academic gbar={plant.gbar:g}",
        notes={"gbar": plant.gbar, "d1": plant.d1, "h0": plant.h0},
        df2_at_zero="h'(t)" if plant.h0 != 0 else "")


PAPER_ROBOT = {
    "g_m": 0.0714, "g_M": 5.2696, "delta1": 2.0, "delta2": 4.0080, "delta3": 1.3434,
    "gamma1": 1.9957, "gamma2": 3.2688, "gamma3": 18.4838, "gamma4": 2.5907e-4,
    "gamma5": 4.6706e-6,
}
"""Values the paper reports (section "The Motivation Example"), for display only."""
PLANT = RobotParameters()
"""The true plant of the robot example (Table I)."""


def loaded_plant(payload_mass: float = 0.0, payload_inertia: float = 0.0,
                 plant: RobotParameters = PLANT) -> RobotParameters:
    """`plant` with a payload on the body (equations.robot.loaded_parameters).

    Parameters
    ----------
    payload_mass : kg, added to m1
    payload_inertia : kg m^2, added to J1
    plant : the RobotParameters, default Table I
    """
    return loaded_parameters(plant, PlantEffects(payload_mass=payload_mass,
                                                 payload_inertia=payload_inertia))


def robot_controller(nominal: str = "paper", plant: RobotParameters = PLANT):
    """ControllerParameters with the nominal model used for G0 = M0(q).

    Parameters
    ----------
    nominal : one of NOMINALS:
        "paper": M_n = 7.7341 I, r_en = 57 (section "The Motivation Example");
        "table": M_n = diag M of Table I, r_en = 57 (only the gear-ratio mismatch);
        "matched": M_n = diag M, r_en = r_e = 58 (Delta_M = 0)
    plant : the true RobotParameters

    Returns
    -------
    the ControllerParameters

    Raises
    ------
    ValueError
        for an unknown nominal
    """
    if nominal not in NOMINALS:
        raise ValueError(f"nominal must be one of {NOMINALS}, got {nominal!r}")
    ctrl = ControllerParameters()
    if nominal == "paper":
        return ctrl
    matched = matched_parameters(plant, ctrl)
    return matched if nominal == "matched" else replace(ctrl, Mn=matched.Mn)


def effective_input_matrix(theta, k, effectiveness=(1.0, 1.0, 1.0, 1.0)):
    """Mbar_eff = (k_a r_e / r_a) M^-1 R(theta)^T W with W = E diag(effectiveness) E^+.

    u = E nu and the wheels receive effectiveness_i nu_i, nu = E^+ u, so the
    s-dynamics see W u; W = I for healthy wheels.

    Parameters
    ----------
    theta : heading, rad; broadcasts
    k : the RobotConstants of the (loaded) plant
    effectiveness : factor per wheel, (4,)

    Returns
    -------
    Mbar_eff, (..., 3, 3)
    """
    W = k.E @ np.diag(np.asarray(effectiveness, float)) @ np.linalg.pinv(k.E)
    return input_matrix(theta, k) @ W


def tracking_residual(qerr, s, dq, k, Th, ig_inv_minv, D3):
    """The part of d/dt[(I + Delta_M)^-1 f2] the paper's (Delta_2, Delta_3) drop.

    With q_d' constant, q~' = s - Theta q~ and q'' = s' - Theta s + Theta^2 q~; the
    paper writes q~' as s (in Delta_2 phi2) and q'' as s' (in Delta_3 s'), so the
    exact derivative is Delta_2 s + Delta_3 s' + r with
    r = -(I+Delta_M)^-1 M^-1 (C Theta + F_v - M Theta^2) Theta q~ + Delta_3 (Theta^2 q~ - Theta s),
    whose leading part is (I+Delta_M)^-1 Theta^3 q~ (docs/design.md, section 6).

    Parameters
    ----------
    qerr : q~, (N, 3)
    s : the sliding variable, (N, 3)
    dq : q', (N, 3)
    k : the RobotConstants
    Th : Theta, 3x3
    ig_inv_minv : (I + Delta_M)^-1 M^-1, (N, 3, 3) or 3x3
    D3 : the paper's Delta_3, (N, 3, 3)

    Returns
    -------
    r, (N, 3)
    """
    C = coriolis_matrix(dq, k)
    inner = C @ Th + np.diag(k.fv) - k.M @ Th @ Th
    tq = (Th @ np.asarray(qerr, float)[..., None])
    lead = -(ig_inv_minv @ inner @ tq)[..., 0]
    rest = (D3 @ (Th @ tq - (Th @ np.asarray(s, float)[..., None])))[..., 0]
    return lead + rest


def _rank_one(r, x, ctrl):
    """r phi2(x)^T / ||phi2(x)||^2, the Delta_2 with Delta_2 phi2(x) = r.

    Parameters
    ----------
    r : vectors, (N, n)
    x : states, (N, n), x != 0
    ctrl : the ControllerParameters (alpha, beta, p)
    """
    f = phi2(x, ctrl.alpha, ctrl.beta, ctrl.p)
    return r[..., :, None] * f[..., None, :] / np.sum(f * f, -1)[..., None, None]


def robot_df2_at_zero(box: RobotBox, exact: bool = True) -> str:
    """What of the robot's d/dt[(I + Delta_M)^-1 f2] does not vanish at s = 0 ("" if nothing).

    Parameters
    ----------
    box : the RobotBox (err_max, the disturbance)
    exact : with the tracking term the paper drops (`tracking_residual`)

    Returns
    -------
    a phrase naming the terms, or ""
    """
    terms = []
    if any(a * f != 0 for a, f in zip(box.w_amp, box.w_freq)):
        terms.append("the disturbance's w'(t)")
    if exact and box.err_max > 0:
        terms.append(f"the tracking term (I+Delta_M)^-1 Theta^3 q~ (|q~| <= {box.err_max:g} m)")
    return " and ".join(terms)


def robot_model(box: RobotBox = RobotBox(), plant: RobotParameters = PLANT,
                ctrl: ControllerParameters = ControllerParameters(), exact: bool = True,
                effectiveness=(1.0, 1.0, 1.0, 1.0), structure: str = "paper") -> UncertaintyModel:
    """x = s; G0 = M0(q), Delta_G = Delta_M = (Mbar - M0) M0^-1 with
    Mbar = (k_a r_e / r_a) M^-1 R^T W (Table I, W of `effective_input_matrix`);
    Delta_1..3 of section "The Motivation Example" (Delta_3 with q'' replaced
    by s', as the paper does) and, if `exact`, Delta_2 corrected by the
    rank-one r phi2^T / ||phi2||^2 of `tracking_residual` (and of the
    disturbance's derivative (I+Delta_M)^-1 M^-1 w'(t)), so that
    Delta_2 phi2 + Delta_3 s' is d/dt[(I+Delta_M)^-1 f2].

    Parameters
    ----------
    box : the RobotBox operating box (and disturbance)
    plant : the true RobotParameters (eq:rob), the payload included if any
    ctrl : the ControllerParameters (nominal model and MGSTA parameters)
    exact : correct Delta_2 as above (False: the paper's Delta_2)
    effectiveness : factor per wheel on nu, (4,)
    structure : "paper" (u = -k1 phi1 + b G0^-1 v) or "normalised"
        (u = G0^-1 (-k1 phi1 + b v): G0 = I, Delta_G unchanged)

    Returns
    -------
    the UncertaintyModel
    """
    if structure not in STRUCTURES:
        raise ValueError(f"structure must be one of {STRUCTURES}, got {structure!r}")
    k = constants(plant)
    Th = np.diag(ctrl.Theta)
    fv, fd = np.diag(k.fv), np.diag(k.fd)
    qd_dot = np.asarray(box.qd_dot, float)
    e3 = np.array([0.0, 0.0, 1.0])
    amp, freq, phase = (np.asarray(v, float) for v in (box.w_amp, box.w_freq, box.w_phase))
    disturbed = bool(np.any(amp * freq != 0))

    def m0(w):
        return nominal_input_matrix(w["theta"], ctrl.Mn, ctrl.kan, ctrl.ran, ctrl.ren)

    def mbar(w):
        return effective_input_matrix(w["theta"], k, effectiveness)

    def ig_inv_minv(w):
        """(I + Delta_M)^-1 M^-1 = M0 Mbar^-1 M^-1."""
        return m0(w) @ np.linalg.inv(mbar(w)) @ k.Minv

    def delta_m(t, x, w):
        """Delta_M = Mbar M0^-1 - I (a MatrixFn).

        Parameters
        ----------
        t, x : time and states (unused)
        w : the context dict ("theta")
        """
        return mbar(w) @ np.linalg.inv(m0(w)) - np.eye(3)

    def d1(t, x, w):
        """Delta_1 = Theta - M^-1 (C(q') + F_v) (a MatrixFn).

        Parameters
        ----------
        t, x : time and states (unused)
        w : the context dict ("dq")
        """
        return Th - k.Minv @ (coriolis_matrix(w["dq"], k) + fv)

    def d2(t, x, w):
        """Delta_2 = (I + Delta_M)^-1 M^-1 (C Theta + F_v - M Theta^2), plus the
        rank-one correction if `exact` (a MatrixFn).

        Parameters
        ----------
        t : time (the disturbance's)
        x : states s
        w : the context dict ("theta", "dq", "qerr", "omega")
        """
        C = coriolis_matrix(w["dq"], k)
        paper = ig_inv_minv(w) @ (C @ Th + fv - k.M @ Th @ Th)
        if not exact:
            return paper
        r = tracking_residual(w["qerr"], x, w["dq"], k, Th, ig_inv_minv(w), d3(t, x, w))
        if disturbed:
            wdot = amp * freq * np.cos(np.asarray(t, float)[:, None] * freq + phase)
            r = r + (ig_inv_minv(w) @ wdot[..., None])[..., 0]
        return paper + _rank_one(r, x, ctrl)

    def d3(t, x, w):
        """Delta_3: the Coriolis and dry-friction terms through (I + Delta_M)^-1 M^-1 (a MatrixFn).

        Parameters
        ----------
        t, x : time and states (unused)
        w : the context dict ("theta", "omega", "qerr", "dq")
        """
        sech2 = 1.0 - np.tanh(w["omega"]) ** 2
        v = (Th @ w["qerr"][..., None])[..., 0] - qd_dot
        cor = k.coriolis * sech2[:, None, None] * (v @ B_MATRIX.T)[:, :, None] * e3
        fric = fd * (1.0 - np.tanh(w["dq"]) ** 2)[:, None, :]
        return ig_inv_minv(w) @ (cor - fric)

    def contexts(rng):
        """theta x theta' on a grid, (x~, y~) at the box corners and centre,
        |x'| = |y'| in {0, speed_max} (only the tiny dry-friction term uses it);
        with a disturbance, t at 4 points of its period 2 pi."""
        g = np.linspace(-1.0, 1.0, box.grid)
        corners = box.err_max * np.array([[0, 0], [1, 1], [1, -1], [-1, 1], [-1, -1]], float)
        times = 2.0 * np.pi * np.arange(4) / 4 if disturbed else [0.0]
        th, om, ci, vi, tt = np.meshgrid(box.theta_max * g, box.omega_max * g,
                                         np.arange(len(corners)), [0.0, box.speed_max], times,
                                         indexing="ij")
        th, om, ci, vi, tt = (a.ravel() for a in (th, om, ci, vi, tt))
        qerr = np.concatenate([corners[ci], np.zeros((len(ci), 1))], -1)
        return tt, {"theta": th, "omega": om, "qerr": qerr, "dq": np.stack([vi, vi, om], -1)}

    eye = np.eye(3)
    g0 = (lambda t, x, w: m0(w)) if structure == "paper" else (lambda t, x, w: eye)
    return UncertaintyModel(
        n=3, G0=g0, DG=delta_m, D1=d1, D2=d2, D3=d3,
        contexts=contexts, alpha=ctrl.alpha, beta=ctrl.beta, p=ctrl.p, b=ctrl.b,
        name="robot",
        notes={**box.__dict__, "structure": structure,
               "effectiveness": tuple(float(e) for e in effectiveness)},
        df2_at_zero=robot_df2_at_zero(box, exact))
