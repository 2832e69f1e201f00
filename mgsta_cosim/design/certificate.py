"""Per-plant certificate of Theorem 1 for the robot (issue 21, item 1).

For one plant (parameter values, a payload and the wheels' effectiveness)
and one controller (gains, p, Theta, b, nominal model, structure), the
(eq:FeasibCond) margin gamma1 g_m - gamma4 - 2 sqrt(gamma3 gamma5) in a few
milliseconds, and, when it is positive and Assumption 1.2 can hold, the Q
check of the controller's own gains (`algorithm.best_q_for_gains`).

The constants of (eq:FeasibCond) involve G0, Delta_G and the scaled
Jacobian J(x)/c(x) only (not Delta_1..3, not c(x)), and J/c = lambda I +
(1 - lambda) x x^T / ||x||^2 with lambda in [1, 1/(1-p)). Each of them is an
extreme of an eigenvalue of a matrix affine in lambda (gamma3: in lambda^2),
so over lambda it is reached at an end: lambda = 1 or the closure 1/(1-p).
The fast path therefore samples the heading theta on a grid, the direction
x/||x|| on `directions` unit vectors, and lambda at its two ends, and takes
the extremes jointly over the plant's phases (without and with the payload,
before and after the wheel fault): the Lyapunov function (eq:Lyap) does
not depend on the plant, so one certificate covers the switching plant.

A plant's verdict: "falsified" when its simulated run is a counterexample
(diverged or not converged), else "certified" when the margin is positive,
Assumption 1.2 can hold (`algorithm.assumption_1_2_problem`) and the
controller's gains pass the Q check, else "not certified" (Theorem 1 is
sufficient only).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace

import numpy as np

from ..equations.mgsta import ControllerParameters, nominal_input_matrix_inv
from ..equations.robot import PlantEffects, RobotParameters, constants
from ..equations.sensors import SensorModel
from .algorithm import assumption_1_2_problem, best_q_for_gains
from .bounds import Sampling, eig_extremes, gram, sym2, unit_directions
from .examples import effective_input_matrix, loaded_plant, robot_model
from .options import STRUCTURES, RobotBox

__all__ = ["CERTIFIED", "Case", "Certificate", "FALSIFIED", "NOT_CERTIFIED", "VERDICTS",
           "case_from_values", "default_values", "certify", "fast_constants", "margin_of", "verdict"]

CERTIFIED, NOT_CERTIFIED, FALSIFIED = "certified", "not certified", "falsified"
VERDICTS = (CERTIFIED, NOT_CERTIFIED, FALSIFIED)
"""The verdicts of a plant."""
COUNTEREXAMPLES = ("diverged", "not converged")
"""The simulated statuses (study.verdict) that falsify a controller on a plant."""


@dataclass(frozen=True)
class Case:
    """One plant and one controller.

    Parameters
    ----------
    plant : the RobotParameters without the payload
    ctrl : the ControllerParameters (gains, p, b, Theta, nominal model)
    structure : "paper" or "normalised" (options.STRUCTURES)
    payload_mass : kg, on from some time (0: none)
    payload_inertia : kg m^2
    effectiveness : factor per wheel from the fault time, (4,)
    w_amp, w_freq : the disturbance's amplitudes (N, N, N m) and frequencies (rad/s)
    """

    plant: RobotParameters = RobotParameters()
    ctrl: ControllerParameters = ControllerParameters()
    structure: str = "paper"
    payload_mass: float = 0.0
    payload_inertia: float = 0.0
    effectiveness: tuple = (1.0, 1.0, 1.0, 1.0)
    w_amp: tuple = (0.0, 0.0, 0.0)
    w_freq: tuple = (0.0, 0.0, 0.0)

    def phases(self):
        """The plants the run goes through: (RobotParameters, effectiveness) without
        and with the payload, before and after the fault (duplicates left out)."""
        plants = [self.plant]
        if self.payload_mass or self.payload_inertia:
            plants.append(loaded_plant(self.payload_mass, self.payload_inertia, self.plant))
        healthy = (1.0, 1.0, 1.0, 1.0)
        effs = [healthy] if tuple(self.effectiveness) == healthy else [healthy, tuple(self.effectiveness)]
        return [(p, e) for p in plants for e in effs]


def _vector(values: dict, name: str, default) -> tuple:
    """The vector parameter `name` from "name[i]" entries over its default.

    Parameters
    ----------
    values : "instance.variable[i]" -> value
    name : "instance.variable"
    default : its default, a sequence
    """
    return tuple(float(values.get(f"{name}[{i + 1}]", d)) for i, d in enumerate(default))


def _overridden(defaults, instance: str, values: dict):
    """`defaults` (a parameters dataclass) with the entries of `values` named
    "instance.field" or "instance.field[i]" put in.

    Parameters
    ----------
    defaults : RobotParameters or ControllerParameters
    instance : the FMU instance its fields belong to, "robot" or "controller"
    values : "instance.variable[i]" -> number
    """
    changed = {}
    for f in fields(defaults):
        default, name = getattr(defaults, f.name), f"{instance}.{f.name}"
        if isinstance(default, tuple):
            changed[f.name] = _vector(values, name, default)
        elif name in values:
            changed[f.name] = float(values[name])
    return replace(defaults, **changed)


def case_from_values(values: dict) -> Case:
    """The Case of a run's start values ("robot.m1", "robot.fv[1]",
    "controller.k1", "controller.Mn[2]", "controller.structure", ...); what
    they do not set keeps its FMU default (Table I, the paper's controller).

    Parameters
    ----------
    values : "instance.variable[i]" -> number

    Returns
    -------
    the Case
    """
    structure = int(values.get("controller.structure", 1))
    return Case(plant=_overridden(RobotParameters(), "robot", values),
                ctrl=_overridden(ControllerParameters(), "controller", values),
                structure=STRUCTURES[structure - 1] if structure in (1, 2) else "paper",
                payload_mass=float(values.get("robot.payload_mass", 0.0)),
                payload_inertia=float(values.get("robot.payload_inertia", 0.0)),
                effectiveness=_vector(values, "robot.effectiveness", (1.0,) * 4),
                w_amp=_vector(values, "robot.w_amp", (0.0,) * 3),
                w_freq=_vector(values, "robot.w_freq", (0.0,) * 3))


def default_values() -> dict:
    """The FMU defaults as start values, "instance.variable[i]" -> number: the
    robot's RobotParameters, PlantEffects and SensorModel fields, q0, dq0 and
    the disturbance (zeros), the controller's ControllerParameters and structure 1.

    Returns
    -------
    the dict
    """
    out = {}

    def add(instance, obj):
        """Add the numeric fields of the dataclass `obj` under `instance`.

        Parameters
        ----------
        instance : "robot" or "controller"
        obj : a dataclass instance of defaults
        """
        for f in fields(obj):
            value = getattr(obj, f.name)
            if isinstance(value, tuple):
                out.update({f"{instance}.{f.name}[{i + 1}]": float(v) for i, v in enumerate(value)})
            elif isinstance(value, (int, float)) and not isinstance(value, bool):
                out[f"{instance}.{f.name}"] = value

    add("robot", RobotParameters())
    add("robot", PlantEffects())
    add("robot", SensorModel())
    for name in ("q0", "dq0", "w_amp", "w_freq", "w_phase"):
        out.update({f"robot.{name}[{i}]": 0.0 for i in range(1, 4)})
    add("controller", ControllerParameters())
    out["controller.structure"] = 1
    return out


def _jacobians(p: float, directions: int) -> np.ndarray:
    """J/c = lambda I + (1 - lambda) d d^T for the unit vectors d and lambda in
    {1, 1/(1-p)}.

    Parameters
    ----------
    p : the MGSTA power
    directions : the number of unit vectors (axes, diagonals and seeded Gaussians)

    Returns
    -------
    (2 directions, 3, 3)
    """
    d = unit_directions(3, directions, np.random.default_rng(0))
    out = []
    for lam in (1.0, 1.0 / (1.0 - p)):
        out.append(lam * np.eye(3) + (1.0 - lam) * d[:, :, None] * d[:, None, :])
    return np.concatenate(out)


def fast_constants(case: Case, theta_max: float = RobotBox().theta_max, theta_points: int = 9,
                   directions: int = 32) -> dict:
    """g_m, gamma1, gamma3, gamma4, gamma5 of (eq:FeasibCond), jointly over the
    Case's phases, |theta| <= theta_max on `theta_points` headings, the
    directions and the two ends of lambda (module docstring).

    Parameters
    ----------
    case : the Case
    theta_max : the heading bound, rad (RobotBox's)
    theta_points : headings sampled, ends and 0 included if odd
    directions : unit vectors of x

    Returns
    -------
    name -> value
    """
    c = case.ctrl
    th = np.linspace(-theta_max, theta_max, theta_points)
    g0inv = nominal_input_matrix_inv(th, c.Mn, c.kan, c.ran, c.ren)
    Gs, IGs = [], []
    for plant, eff in case.phases():
        mbar = effective_input_matrix(th, constants(plant), eff)
        ig = mbar @ g0inv
        IGs.append(ig)
        Gs.append(mbar if case.structure == "paper" else ig)
    G, IG = np.concatenate(Gs), np.concatenate(IGs)
    DG = IG - np.eye(3)
    J = _jacobians(c.p, directions)
    n, m = len(G), len(J)
    Gp = np.repeat(G, m, 0)
    IGp = np.repeat(IG, m, 0)
    DGp = np.repeat(DG, m, 0)
    Jp = np.tile(J, (n, 1, 1))
    JG = Jp @ Gp
    return {"g_m": float(eig_extremes(sym2(G))[0].min()),
            "gamma1": float(eig_extremes(sym2(Jp @ IGp))[0].min()),
            "gamma3": float(eig_extremes(gram(JG))[1].max()),
            "gamma4": float(eig_extremes(sym2(DGp @ JG))[1].max()),
            "gamma5": float(eig_extremes(gram(DG.swapaxes(-1, -2)))[1].max())}


def margin_of(k: dict):
    """The certificate of the constants `k` and what binds it.

    Parameters
    ----------
    k : g_m, gamma1, gamma3, gamma4, gamma5

    Returns
    -------
    (margin, binding): margin = gamma1 g_m - gamma4 - 2 sqrt(gamma3 gamma5) if
    g_m, gamma1 > 0; else (Assumption 1.1 or 1.3 fails) the smaller of
    min(g_m, gamma1) and that expression with their positive parts, so <= 0;
    binding names the constraint that limits it
    """
    cross = 2.0 * math.sqrt(max(k["gamma3"] * k["gamma5"], 0.0))
    if k["g_m"] <= 0 or k["gamma1"] <= 0:
        which = "Assumption 1.1 (g_m <= 0)" if k["g_m"] <= 0 else "Assumption 1.3 (gamma1 <= 0)"
        positive = max(k["gamma1"], 0.0) * max(k["g_m"], 0.0) - k["gamma4"] - cross
        return min(positive, k["g_m"], k["gamma1"]), which
    margin = k["gamma1"] * k["g_m"] - k["gamma4"] - cross
    binding = ("(eq:FeasibCond): 2 sqrt(gamma3 gamma5) = {:.4g} >= gamma4 = {:.4g}" if cross >= k["gamma4"]
               else "(eq:FeasibCond): gamma4 = {1:.4g} > 2 sqrt(gamma3 gamma5) = {0:.4g}")
    return margin, binding.format(cross, k["gamma4"]) + f" against gamma1 g_m = {k['gamma1'] * k['g_m']:.4g}"


@dataclass(frozen=True)
class Certificate:
    """Theorem 1 for one Case.

    Parameters
    ----------
    margin : the (eq:FeasibCond) margin of `margin_of`, > 0 if it holds
    binding : the constraint that limits the margin
    constants : g_m, gamma1, gamma3, gamma4, gamma5
    assumption : why Assumption 1.2 fails ("" if it can hold)
    q_min_eig : the best min eig of 2Q for the controller's gains (None: not checked)
    certified : margin > 0, no Assumption-1.2 problem, q_min_eig > 0
    """

    margin: float
    binding: str
    constants: dict = field(default_factory=dict)
    assumption: str = ""
    q_min_eig: float | None = None
    certified: bool = False


def certify(case: Case, q_check: bool = True, theta_points: int = 9, directions: int = 32,
            q_sampling: Sampling = Sampling(directions=8, per_decade=1, seed=1)) -> Certificate:
    """The Certificate of one Case: the fast margin and, if it is positive and
    Assumption 1.2 can hold, the Q check of case.ctrl's k1, k2 on every phase.

    Parameters
    ----------
    case : the Case
    q_check : run the Q check when it applies
    theta_points : headings of `fast_constants`
    directions : unit vectors of `fast_constants`
    q_sampling : the Sampling of the Q check

    Returns
    -------
    the Certificate
    """
    k = fast_constants(case, theta_points=theta_points, directions=directions)
    margin, binding = margin_of(k)
    box = RobotBox(grid=3, w_amp=case.w_amp, w_freq=case.w_freq)
    models = [robot_model(box, plant=p, ctrl=case.ctrl, effectiveness=e, structure=case.structure)
              for p, e in case.phases()]
    problem = assumption_1_2_problem(models[0])
    q = None
    if margin > 0 and not problem and q_check:
        q = min(best_q_for_gains(m, case.ctrl.k1, case.ctrl.k2, q_sampling)[0] for m in models)
    return Certificate(margin, binding, k, problem, q,
                       certified=margin > 0 and not problem and q is not None and q > 0)


def verdict(cert: Certificate, status: str | None = None) -> str:
    """The verdict of a plant: FALSIFIED if its simulated `status` is a
    counterexample (diverged, not converged), else CERTIFIED or NOT_CERTIFIED.

    Parameters
    ----------
    cert : the plant's Certificate
    status : its run's status (study.verdict), None: not simulated
    """
    if status in COUNTEREXAMPLES:
        return FALSIFIED
    return CERTIFIED if cert.certified else NOT_CERTIFIED
