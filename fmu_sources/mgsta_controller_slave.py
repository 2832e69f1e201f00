"""MGSTAController.fmu: the MGSTA law (eq:GSTA) for the omnidirectional robot.

Inputs q, dq, qd, dqd; outputs nu, u, s (direct feedthrough of the current
inputs and v) and v (the integrator state). The parameter `discretization`
picks the law: 1 explicit Euler (the paper's, the default: v <- v + h (-k2
phi2(s)) over each doStep), 2 "implicit", 3 "implicit-d" (issue 12:
u_k from the implicit step at the sampling period `h`, v and the prediction
p advanced by it at doStep; doStep with another step size is refused, and
so is the step after a failed solve; its nu and u are NaN, and reading
them is fmi2Error, as for every output that is not finite: vector_slave).
Output `iterations`: the scalar solve's iteration count (0 when explicit).
The Integer parameter `sample_steps` N >= 1 (issue 20, item 3; default 1,
the law above) makes it a discrete-time controller of period T = N h_c:
at communication point k (counted from the start) with k mod N = 0 the
outputs are computed from the current inputs and state, and the doStep
from there advances v over T in one (explicit: v <- v + T (-k2 phi2(s_j)));
between samples nu, u, s and iterations hold their sampled values and v
stays. The implicit modes take `h` as T: every doStep must be h / N.
In the explicit mode `h` is the sample period too, but not needed: a
doStep with N times its step other than h (the host ignored the
DefaultExperiment's step) runs the law at the host's period, and the first
such doStep of an instance returns fmi2Warning with the warning logged
(issue 22, item 4; `step_warning`, the text of the native twin's).
The Integer parameter `structure` (issue 21, item 4) picks the law's form:
1 the paper's u = -k1 phi1(s) + b G0(q)^-1 v (eq:GSTA, the default), 2 the
G0-normalised u = G0(q)^-1 (-k1 phi1(s) + b v) (mgsta.control_input); v's
integrator is the same; in the implicit modes the step of
implicit.implicit_step for that structure.
Equations: mgsta_equations.mgsta and mgsta_equations.implicit.
"""
import numpy as np

from mgsta_equations import implicit, mgsta, validation as chk
from mgsta_equations.robot import wheel_pinv
from si_units import ACCELERATION, CONFIGURATION, INERTIA, VELOCITY
from pythonfmu.enums import Fmi2Status
from vector_slave import Integer, VectorSlave

DEFAULTS = mgsta.ControllerParameters()
POSITIVE = ("k1", "k2", "alpha", "beta", "b", "kan", "ran", "ren", "L", "r")
PARAMETERS = {
    "k1": ("1", "MGSTA gain k1 of phi1(s) in u, > 0 (unit 1: no single SI unit, V s/m^2 "
                "on x and y, V s/rad on theta)"),
    "k2": ("1/s2", "MGSTA gain k2 of phi2(s) in v', > 0 (1/s^2)"),
    "alpha": ("1", "MGSTA gain alpha of ||s||^-p s in phi1, > 0 (unit 1: no SI unit, that of "
                   "||s||^p, and s mixes m/s and rad/s); alpha ||s||^-p is dimensionless"),
    "beta": ("1", "MGSTA gain beta of s in phi1, > 0 (dimensionless)"),
    "b": ("1", "MGSTA gain b of G0^-1 v in u, > 0 (dimensionless)"),
    "kan": ("N.m/A", "nominal motor torque constant k_an (N m/A), > 0"),
    "ran": ("Ohm", "nominal armature resistance r_an (Ohm), > 0"),
    "ren": ("1", "nominal gear ratio r_en (dimensionless), > 0"),
    "L": ("m", "centre-to-wheel distance L of E (m), > 0"),
    "r": ("m", "wheel radius r of E (m), > 0")}
"""Positive scalar parameter -> (unit, description)."""
U_UNITS = ("V/m", "V/m", "V")
"""Units of u = E nu (E has 1/r in its x and y rows, L/r in its theta row)."""
DISCRETIZATIONS = {implicit.EXPLICIT: "explicit Euler", implicit.IMPLICIT: "implicit",
                   implicit.IMPLICIT_D: "implicit-d"}
HELD = ("nu", "u", "s", "iterations")
"""The outputs held between samples (zero-order hold); v is the state."""
HELD_SPLIT = (4, 7, 10)   # nu[0:4], u[4:7], s[7:10], iterations[10:11] of the saved held values


class MGSTAController(VectorSlave):
    author = "mgsta-cosim"
    description = "Multivariable generalized super-twisting controller (Moreno et al.)"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        for name in ("q", "dq", "qd", "dqd"):
            self.input(name, [0.0, 0.0, 0.0], {
                "q": "robot configuration [x, y, theta] (m, m, rad)",
                "dq": "robot velocity (m/s, m/s, rad/s)",
                "qd": "desired configuration (m, m, rad)",
                "dqd": "desired velocity (m/s, m/s, rad/s)"}[name],
                CONFIGURATION if name in ("q", "qd") else VELOCITY)
        inputs = ("q", "dq", "qd", "dqd")  # nu, u and s feed them through
        self.output("nu", 4, "armature voltages nu = E^+ u (V)", "V", depends_on=inputs)
        self.output("u", 3, "MGSTA control u = -k1 phi1(s) + b G0^-1 v (eq:GSTA), u = E nu "
                    "(V/m, V/m, V)", U_UNITS, depends_on=inputs)
        self.output("s", 3, "sliding variable s = Theta (q - qd) + (dq - dqd) "
                    "(m/s, m/s, rad/s)", VELOCITY, depends_on=inputs)
        self.output("v", 3, "MGSTA integrator state, v' = -k2 phi2(s) "
                    "(m/s2, m/s2, rad/s2, as G0 u)", ACCELERATION)
        for name in POSITIVE:
            unit, description = PARAMETERS[name]
            self.parameter(name, getattr(DEFAULTS, name), chk.positive, description, unit=unit)
        self.parameter("p", DEFAULTS.p, chk.exponent, "MGSTA power p in (0, 1/2] (dimensionless)",
                       unit="1")
        self.parameter("Theta", list(DEFAULTS.Theta), chk.positive, "diagonal of Theta (1/s), > 0",
                       unit="1/s")
        self.parameter("Mn", list(DEFAULTS.Mn), chk.positive,
                       "diagonal nominal inertia M_n (kg, kg, kg m^2), > 0", unit=INERTIA)
        self.parameter("v0", list(DEFAULTS.v0), chk.finite,
                       "initial integrator state v(0) (m/s2, m/s2, rad/s2)", unit=ACCELERATION)
        self.parameter("discretization", implicit.EXPLICIT, chk.one_of(DISCRETIZATIONS),
                       "discretization of the law, a code (Integer, no unit): 1 = explicit "
                       "Euler (the paper's), 2 = implicit, 3 = implicit-d", kind=Integer)
        self.parameter("h", mgsta.H_DEFAULT, chk.positive,
                       "the controller's sample period (s), > 0: in modes 2 and 3 it must "
                       "equal sample_steps times the communication step; in mode 1 another "
                       "product runs, with a warning (once)",
                       unit="s")
        self.parameter("sample_steps", 1, chk.integer_range(1, mgsta.MAX_SAMPLE_STEPS),
                       "sample period of the controller in communication steps, a count "
                       f"(Integer, no unit) in [1, {mgsta.MAX_SAMPLE_STEPS}]: nu, u, s are "
                       "sampled every sample_steps-th communication point and held in "
                       "between; 1 (the default) samples at every one", kind=Integer)
        self.output("iterations", 1, "iterations of the implicit scalar solve at the last "
                    "output computation (0: explicit), a count (unit 1)", "1", depends_on=inputs)
        self.parameter("structure", mgsta.PAPER, chk.one_of(mgsta.STRUCTURES),
                       "structure of the law, a code (Integer, no unit): 1 = the paper's "
                       "u = -k1 phi1(s) + b G0^-1 v (eq:GSTA, the default), 2 = G0-normalised "
                       "u = G0^-1 (-k1 phi1(s) + b v)", kind=Integer)
        self.v = np.array(DEFAULTS.v0, float)
        self.prediction = None   # p_k of "implicit-d"; None until the first step (p_0 = s_0)
        self.phase = 0           # k mod N: the communication point k's place in its period
        self.held = None         # the HELD outputs of the last sample (N > 1), else None
        self._par = None
        self._Epinv = None
        self.step_warned = False  # once per instance: no part of the FMU state

    def changed(self, name):
        super().changed(name)
        if name == "v0" and not self.initialized:
            self.v = self.data["v0"].copy()
        if name in DEFAULTS.__dataclass_fields__:
            self._par = None

    def parameters(self) -> mgsta.ControllerParameters:
        if self._par is None:
            d = self.data
            self._par = mgsta.ControllerParameters(
                **{n: float(d[n][0]) for n in POSITIVE + ("p",)},
                Theta=tuple(d["Theta"]), Mn=tuple(d["Mn"]), v0=tuple(d["v0"]))
            self._Epinv = wheel_pinv(self._par.L, self._par.r)
        return self._par

    def outputs(self):
        if self.phase != 0:      # between samples: the zero-order hold
            return {**self.held, "v": self.v}
        d = self.data
        par = self.parameters()
        variant = int(d["discretization"][0])
        structure = int(d["structure"][0])
        if variant == implicit.EXPLICIT:
            out = mgsta.control(d["q"], d["dq"], d["qd"], d["dqd"], self.v, par, self._Epinv,
                                structure)
            return {"nu": out.nu, "u": out.u, "s": out.s, "v": self.v, "iterations": [0.0]}
        s = mgsta.sliding_variable(d["q"], d["dq"], d["qd"], d["dqd"], par.Theta)
        step = implicit.implicit_step(s, self.v, self.prediction, d["q"][2], self.value("h"),
                                      par, variant, structure)
        return {"nu": mgsta.voltages(step.u, par, self._Epinv), "u": step.u, "s": s, "v": self.v,
                "iterations": [float(step.iterations)], "step": step}

    def internal_state(self):
        p = None if self.prediction is None else self.prediction.tolist()
        held = None if self.held is None else np.concatenate(
            [self.held[n] for n in HELD]).tolist()    # nu, u, s, iterations: 11 values
        return {"v": self.v.tolist(), "p": p, "phase": self.phase, "held": held}

    def set_internal_state(self, state):
        self.v = np.array(state["v"], float)
        self.prediction = None if state["p"] is None else np.array(state["p"], float)
        self.phase = int(state["phase"])
        self.held = None if state["held"] is None else dict(zip(
            HELD, np.split(np.array(state["held"], float), HELD_SPLIT)))

    def step_warning(self, step_size) -> str | None:
        """The warning of an explicit-mode doStep whose sample period
        N step_size is not h (mgsta.off_period), else None.

        Parameters
        ----------
        step_size : the communication step, s

        Returns
        -------
        the text, as the native twin's model_step_warning writes it (``:g``
        as C's ``%g``), or None
        """
        n = int(self.data["sample_steps"][0])
        h = self.value("h")
        period = mgsta.sample_period(n, step_size)
        if int(self.data["discretization"][0]) != implicit.EXPLICIT or \
                not mgsta.off_period(n, step_size, h):
            return None
        return (f"communication step {step_size:g} s times sample_steps {n} is {period:g} s, "
                f"not h = {h:g} s: the explicit law runs at the host's sample period; set the "
                f"host's step to h / sample_steps = {h / n:g} s (or h to the period)")

    def do_step(self, current_time, step_size):
        """fmi2DoStep (VectorSlave.do_step); the first completed step of the
        instance with a `step_warning` logs it with status fmi2Warning (the
        status shim returns it).

        Parameters
        ----------
        current_time : the step's start time t, s
        step_size : the communication step, s
        """
        if not super().do_step(current_time, step_size):
            return False
        if not self.step_warned:
            warning = self.step_warning(step_size)
            if warning is not None:
                self.step_warned = True
                self.log(f"fmi2DoStep: {warning}", Fmi2Status.warning)
        return True

    def advance(self, t, step_size):
        """Advance the integrator state v (and the prediction p) over the step.

        At a sample (phase 0) the outputs are held (if N > 1) and v advances
        over the sample period T = N step_size in one; between samples only
        the phase advances. Explicit: v += T v' (either structure). Implicit:
        N step_size must
        equal h (mgsta.off_period) at every step, and a failed scalar solve
        fails the sample's step (`fail`).

        Parameters
        ----------
        t : the step's start time, s
        step_size : the communication step, s
        """
        n = int(self.data["sample_steps"][0])
        explicit = int(self.data["discretization"][0]) == implicit.EXPLICIT
        if not explicit:
            h = self.value("h")
            if mgsta.off_period(n, step_size, h):
                self.fail(f"communicationStepSize = {step_size!r} times sample_steps = {n} "
                          f"differs from h = {h!r}, the sampling period the implicit "
                          "discretization assumes")
                return False
        if self.phase == 0:
            out = self.current()
            if explicit:
                period = mgsta.sample_period(n, step_size)
                self.v = mgsta.sampled_integrator_step(self.v, out["s"], period,
                                                       self.parameters())
            else:
                step = out["step"]
                if step.status != implicit.OK:
                    self.fail(_bracket_reason(self.data["q"][2]))
                    return False
                self.v, self.prediction = step.v_next, step.p_next
            if n > 1:
                self.held = {name: np.array(out[name], float) for name in HELD}
        self.phase = (self.phase + 1) % n
        return True


def _bracket_reason(theta):
    """The logged reason of a failed implicit solve at heading theta (rad)."""
    return (f"implicit MGSTA step: no bracket for the scalar solve at theta = {theta!r} "
            "(Sym(G0) is not >= 0, |theta| >= pi/2?)")
