"""Theorem 1's key condition (eq:FeasibCond), Algorithm 1 (steps 2-4) and the
independent check of Q (eq:DefQ) on samples.

Algorithm 1 is solved in closed form for a given p2: (eq:IneqPModb) is
Gamma0 < gamma1 g_m - gamma4 with Gamma0 = a/p1 + c p2, so p1* = a / (gamma1 g_m
- gamma4 - c p2); multiplied by p1 > 0, (eq:IneqPMod) is the quadratic
C2 p1^2 + C1 p1 + C0 > 0, so p1# is p1* or its largest root (C2 > 0 needed).
p2 is chosen on a log grid to minimise max(k1, k2), k2 = b p1/p2
(eq:Selectionk2) and k1 the midpoint of (eq:Selectionk1).
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from .bounds import (FEASIBILITY_TERMS, Constants, Progress, Sampling, UncertaintyModel,
                     estimate_constants, pair_blocks, pair_count, part_of, sym2)

__all__ = ["Design", "QCheck", "alphas", "assumption_1_2_problem", "best_q_for_gains", "bisect_feasible", "check_q",
           "design_gains", "feasibility_margin", "gains_inside", "q_matrices", "steps_2_3"]


def assumption_1_2_problem(model: UncertaintyModel) -> str:
    """Why Theorem 1 cannot certify `model` at its p ("" if it can be tried).

    For p < 1/2, phi2 is continuous with phi2(0) = 0, so v' = -k2 phi2(s) = 0 on
    s = 0 and v cannot follow a perturbation whose derivative does not vanish
    there: Delta_2 phi2 = d/dt[(I + Delta_G)^-1 f2] needs ||Delta_2|| ~ ||s||^(2p-1) -> inf
    (Assumption 1.2 fails). At p = 1/2, ||phi2(s)|| >= alpha^2 / 2 keeps Delta_2 bounded.

    Parameters
    ----------
    model : the UncertaintyModel (p, df2_at_zero)

    Returns
    -------
    one line, or ""
    """
    if model.p >= 0.5 or not model.df2_at_zero:
        return ""
    return (f"not certified: Assumption 1.2 fails at p = {model.p:g} < 1/2: d/dt[(I+Delta_G)^-1 f2] "
            f"does not vanish at s = 0 ({model.df2_at_zero}), where phi2(s) -> 0 "
            f"(Delta_2 ~ ||s||^{2 * model.p - 1:g}); use p = 1/2")


def feasibility_margin(c: Constants) -> float:
    """gamma1 g_m - gamma4 - 2 sqrt(gamma3 gamma5) of the Constants c.

    Returns
    -------
    the margin: > 0 iff (eq:FeasibCond) holds
    """
    return c["gamma1"] * c["g_m"] - c["gamma4"] - 2.0 * math.sqrt(c["gamma3"] * c["gamma5"])


@dataclass(frozen=True)
class Design:
    """Outcome of Algorithm 1; `failed_step` is None when gains were found.

    Parameters
    ----------
    feasible : gains were found
    message : why not (or "gains found")
    failed_step : first failing step of Algorithm 1
    p2, p1 : the chosen Lyapunov weights
    p1_star, p1_sharp : p1* (eq:IneqPModb) and p1# (eq:IneqPMod)
    k2 : (eq:Selectionk2)
    k1_low, k1_high : the interval (eq:Selectionk1)
    k1 : its midpoint
    alpha0, alpha1, alpha2 : the coefficients (eq:DefAlphas) of (eq:Polyk1)
    """

    feasible: bool
    message: str
    failed_step: int | None = None
    p2: float = math.nan
    p1_star: float = math.nan
    p1_sharp: float = math.nan
    p1: float = math.nan
    k2: float = math.nan
    k1_low: float = math.nan
    k1_high: float = math.nan
    k1: float = math.nan
    alpha0: float = math.nan
    alpha1: float = math.nan
    alpha2: float = math.nan

    def as_dict(self):
        """Returns the fields as a plain dict (for JSON)."""
        return asdict(self)


def _xis(c: Constants, b, p1, p2):
    """Xi1, Xi2, Xi3 of section "Main Result".

    Parameters
    ----------
    c : the Constants
    b : MGSTA gain
    p1, p2 : Lyapunov weights
    """
    xi1 = (c["theta8"] + c["theta9"] * p2
           + (c["theta10"] * p2 + c["theta11"] * p2 ** 2 + c["theta12"]) / (b * p1))
    xi2 = (c["theta3"] + (c["theta4"] + c["theta5"]) * p2 + c["theta7"] * p2 ** 2) / b
    xi3 = (c["gamma3"] + c["theta1"] * p2 + c["theta2"] * p2 ** 2) / b
    return xi1, xi2, xi3


def alphas(c: Constants, b, p1, p2):
    """Coefficients of (eq:Polyk1).

    Parameters
    ----------
    c : the Constants
    b : MGSTA gain
    p1, p2 : Lyapunov weights

    Returns
    -------
    (alpha2, alpha1, alpha0) of (eq:DefAlphas)
    """
    xi1, xi2, xi3 = _xis(c, b, p1, p2)
    g1t = c["gamma1"] - p2 * c["mu4"]
    a2 = xi3 / g1t
    a1 = (xi2 + c["gamma4"] * p1 + c["theta6"] * p1 * p2) / g1t + c["mu2"] - c["g_m"] * p1
    a0 = (2 * b * p1 / p2 + c["mu1"] * p1 + c["mu3"]
          + (c["gamma5"] * b * p1 + xi1) * p1 / g1t)
    return a2, a1, a0


def steps_2_3(c: Constants, b, p2):
    """Algorithm 1 steps 2-3.

    Parameters
    ----------
    c : the Constants
    b : MGSTA gain
    p2 : Lyapunov weight

    Returns
    -------
    (p1*, p1#) for this p2 (eq:IneqPModb), (eq:IneqPMod), or (step, reason) of
    the first failing step
    """
    g1t = c["gamma1"] - p2 * c["mu4"]
    if g1t <= 0:
        return 2, f"(eq:Cond1p2) gamma1 > p2 mu4 fails: {c['gamma1']:.4g} <= {p2 * c['mu4']:.4g}"
    _, xi2, xi3 = _xis(c, b, 1.0, p2)
    a = xi2 + g1t * c["mu2"]
    c0 = (c["theta6"] + c["mu4"] * c["g_m"]) * p2 + c["gamma4"] - c["gamma1"] * c["g_m"]
    if c0 >= 0:
        return 2, ("(eq:IneqPModb) fails for every p1: gamma1 g_m - gamma4 - "
                   f"(theta6 + mu4 g_m) p2 = {-c0:.4g} <= 0")
    p1_star = max(a / -c0, 0.0)
    C2 = c0 ** 2 - 4 * b * xi3 * c["gamma5"]
    if C2 <= 0:
        return 3, ("(eq:IneqPMod) fails for large p1: Gamma1 -> (gamma1 g_m - gamma4 - ...)^2 "
                   f"- 4 b Xi3 gamma5 = {C2:.4g} <= 0, i.e. (eq:FeasibCond) is violated")
    C1 = 2 * a * c0 - 4 * xi3 * ((2 * b / p2 + c["mu1"]) * g1t + c["theta8"] + c["theta9"] * p2)
    C0 = a ** 2 - 4 * xi3 * (c["mu3"] * g1t + (c["theta10"] * p2 + c["theta11"] * p2 ** 2
                                              + c["theta12"]) / b)
    disc = C1 ** 2 - 4 * C2 * C0
    root = (-C1 + math.sqrt(disc)) / (2 * C2) if disc > 0 else 0.0
    return p1_star, max(p1_star, root)


def design_gains(c: Constants, b: float, p2: float | None = None,
                 margin: float = 1.1, grid: int = 400) -> Design:
    """Algorithm 1 steps 2-4 with p1 = margin * max(p1#, 1/p2) and k1 the
    midpoint of (eq:Selectionk1) (the vertex of (eq:Polyk1)).

    Parameters
    ----------
    c : the Constants
    b : MGSTA gain
    p2 : Lyapunov weight; None: p2 runs over a log grid of `grid` values
        1e-8..1e4 and the feasible one with the smallest max(k1, k2) is returned
    margin : factor (> 1) on p1, default 1.1
    grid : number of p2 values, default 400

    Returns
    -------
    a Design (infeasible with the reason and failed_step if no p2 works)
    """
    if c["gamma1"] <= 0 or c["g_m"] <= 0:
        return Design(False, "Assumption 1 fails: g_m or gamma1 is not positive "
                      f"(g_m = {c['g_m']:.4g}, gamma1 = {c['gamma1']:.4g})", failed_step=1)
    candidates = [p2] if p2 is not None else list(np.logspace(-8, 4, grid))
    best, first_fail = None, None
    for q2 in candidates:
        r = steps_2_3(c, b, q2)
        if isinstance(r[0], int):
            first_fail = first_fail or r
            continue
        d = _step_4(c, b, q2, r[0], r[1], margin)
        if d.feasible and (best is None or max(d.k1, d.k2) < max(best.k1, best.k2)):
            best = d
        elif not d.feasible:
            first_fail = first_fail or (4, d.message)
    if best is not None:
        return best
    step, why = first_fail
    where = f"p2 = {p2:g}" if p2 is not None else "every p2 in 1e-8..1e4"
    return Design(False, f"Algorithm 1 step {step} infeasible for {where}: {why}", failed_step=step)


def _step_4(c: Constants, b, p2, p1_star, p1_sharp, margin) -> Design:
    """Step 4: p1, k2 (eq:Selectionk2) and the k1 interval (eq:Selectionk1).

    Parameters
    ----------
    c : the Constants
    b : MGSTA gain
    p2 : Lyapunov weight
    p1_star, p1_sharp : p1* and p1# of `steps_2_3`
    margin : factor on p1 = margin * max(p1#, 1/p2)

    Returns
    -------
    a Design
    """
    p1 = margin * max(p1_sharp, 1.0 / p2)
    a2, a1, a0 = alphas(c, b, p1, p2)
    disc = a1 ** 2 - 4 * a2 * a0
    common = dict(p2=p2, p1_star=p1_star, p1_sharp=p1_sharp, p1=p1, k2=b * p1 / p2,
                  alpha0=a0, alpha1=a1, alpha2=a2)
    if a2 <= 0 or a1 >= 0 or disc <= 0:
        return Design(False, f"(eq:Selectionk1) interval empty (alpha2={a2:.4g}, alpha1={a1:.4g}, "
                      f"discriminant={disc:.4g})", failed_step=4, **common)
    lo = max((-a1 - math.sqrt(disc)) / (2 * a2), 0.0)
    hi = (-a1 + math.sqrt(disc)) / (2 * a2)
    return Design(True, "gains found", k1_low=lo, k1_high=hi, k1=-a1 / (2 * a2), **common)


def q_matrices(k, b, k1, k2, p1, p2):
    """(2Q_exact, Q_paper) for a pair block: V' = -(c/2) zeta^T (2Q_exact) zeta
    along (eq:m1)-(eq:m2) for zeta1 = phi1(x), and Q_paper = (eq:DefQ) as printed.

    The blocks are 2Q11, Q21 (eq:DefQ21), 2Q22; (eq:DefQ) prints Q11, Q21, Q22.

    Parameters
    ----------
    k : a bounds.Block of samples
    b : MGSTA gain
    k1, k2 : gains
    p1, p2 : Lyapunov weights

    Returns
    -------
    (2Q_exact, Q_paper), each (N, 2n, 2n)
    """
    n = k.x.shape[-1]
    eye = np.eye(n)
    GK1 = k1 * k.G - k.D1                     # G K~1 with K~1 = k1 I - G^-1 Delta_1
    K2 = k2 * eye - k.D2
    q11 = 0.5 * sym2(p1 * GK1 - (K2 + k.A @ GK1))
    q21 = (-k.J @ GK1 + p2 * (K2 + k.A @ GK1)
           + b * (eye + k.DG.swapaxes(-1, -2)) @ (k.A.swapaxes(-1, -2) - p1 * eye))
    q22 = 0.5 * b * sym2((k.J - p2 * k.A) @ k.IG)

    def assemble(d11, d22):
        """The symmetric block matrix [[d11, Q21^T], [Q21, d22]].

        Parameters
        ----------
        d11, d22 : the diagonal blocks, (N, n, n)
        """
        return np.concatenate([np.concatenate([d11, q21.swapaxes(-1, -2)], -1),
                               np.concatenate([q21, d22], -1)], -2)

    return assemble(2 * q11, 2 * q22), assemble(q11, q22)


@dataclass(frozen=True)
class QCheck:
    """Smallest eigenvalues of Q over the sampled pairs (from `check_q`).

    Parameters
    ----------
    min_eig_exact : of 2Q_exact (what V' < 0 needs)
    min_eig_paper : of (eq:DefQ) as printed
    pairs : number of (context, x) pairs
    """

    min_eig_exact: float   # of 2Q_exact (what V' < 0 needs)
    min_eig_paper: float   # of (eq:DefQ) as printed
    pairs: int


def check_q(model: UncertaintyModel, d: Design, s: Sampling = Sampling(seed=1),
            progress: Progress | None = None) -> QCheck:
    """Evaluate Q for the gains of `d` on fresh samples.

    Parameters
    ----------
    model : the UncertaintyModel
    d : a feasible Design
    s : the Sampling, default seed 1 (independent of the seed-0 samples the
        constants came from)
    progress : a bounds.Progress callback (stage "Q check") or None

    Returns
    -------
    a QCheck
    """
    lo_e, lo_p, pairs = math.inf, math.inf, 0
    for k in pair_blocks(model, s, progress, "Q check"):
        qe, qp = q_matrices(k, model.b, d.k1, d.k2, d.p1, d.p2)
        lo_e = min(lo_e, float(np.linalg.eigvalsh(qe)[:, 0].min()))
        lo_p = min(lo_p, float(np.linalg.eigvalsh(qp)[:, 0].min()))
        pairs += len(k.x)
    return QCheck(lo_e, lo_p, pairs)


def bisect_feasible(make_model, lo: float, hi: float, s: Sampling = Sampling(),
                    tol: float = 1e-4, progress: Progress | None = None) -> float:
    """Largest u in [lo, hi] with (eq:FeasibCond) true for make_model(u),
    by bisection (assumes feasibility is monotone in u; lo must be feasible).

    Parameters
    ----------
    make_model : u -> UncertaintyModel
    lo, hi : the search interval
    s : the Sampling of the constants
    tol : bisection tolerance, default 1e-4
    progress : a bounds.Progress callback (stage "bisecting (eq:FeasibCond)",
        the pairs of every evaluation at most needed) or None

    Returns
    -------
    u

    Raises
    ------
    ValueError
        if lo is infeasible
    """
    evaluations = 2 + max(0, math.ceil(math.log2((hi - lo) / tol)))
    per = pair_count(make_model(lo), s) if progress is not None else 0
    done = []   # the u evaluated so far

    def ok(u):
        part = part_of(progress, "bisecting (eq:FeasibCond)", len(done) * per, evaluations * per)
        done.append(u)
        c = estimate_constants(make_model(u), s, FEASIBILITY_TERMS, part)
        return feasibility_margin(c) > 0

    if not ok(lo):
        raise ValueError(f"(eq:FeasibCond) already fails at the lower end {lo:g}")
    if ok(hi):
        return hi
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return lo


def gains_inside(c: Constants, b: float, k1: float, k2: float, grid: int = 400):
    """Is there a p2 (log grid 1e-8..1e4) with p1 = k2 p2 / b (eq:Selectionk2),
    p1 >= p1#, p1 p2 > 1 and k1 inside (eq:Selectionk1)?

    Parameters
    ----------
    c : the Constants
    b : MGSTA gain
    k1, k2 : the gains to check
    grid : number of p2 values, default 400

    Returns
    -------
    the first such Design, or None
    """
    for p2 in np.logspace(-8, 4, grid):
        r = steps_2_3(c, b, p2)
        p1 = k2 * p2 / b
        if isinstance(r[0], int) or p1 < r[1] or p1 * p2 <= 1:
            continue
        d = _step_4(c, b, p2, r[0], r[1], p1 / max(r[1], 1.0 / p2))
        if d.feasible and d.k1_low < k1 < d.k1_high:
            return d
    return None


def best_q_for_gains(model: UncertaintyModel, k1: float, k2: float, s: Sampling,
                     grid: int = 12, progress: Progress | None = None):
    """Largest (over p2 on a log grid with p1 = k2 p2 / b, p1 p2 > 1) smallest
    eigenvalue of 2Q_exact for fixed gains: > 0 means the Lyapunov function
    (eq:Lyap) certifies k1, k2 on the samples, whatever Algorithm 1 says.

    Parameters
    ----------
    model : the UncertaintyModel
    k1, k2 : the gains
    s : the Sampling
    grid : number of p2 values, default 12
    progress : a bounds.Progress callback (one stage, "Q check of k1 = .., k2 = ..",
        over the pairs of all `grid` checks) or None

    Returns
    -------
    (min eig, p2)
    """
    lo = 0.5 * math.log10(model.b / k2) + 1e-3          # p1 p2 > 1
    best = (-math.inf, math.nan)
    per = pair_count(model, s) if progress is not None else 0
    stage = f"Q check of k1 = {k1:g}, k2 = {k2:g} over {grid} values of p2"
    for i, p2 in enumerate(np.logspace(lo, lo + 4, grid)):
        d = Design(True, "fixed gains", p2=p2, p1=k2 * p2 / model.b, k1=k1, k2=k2)
        part = part_of(progress, stage, i * per, grid * per)
        best = max(best, (check_q(model, d, s, part).min_eig_exact, p2))
    return best
