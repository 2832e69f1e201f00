"""MGSTAController.fmu: the MGSTA law (eq:GSTA) for the omnidirectional robot.

Inputs q, dq, qd, dqd; outputs nu, u, s (direct feedthrough of the current
inputs and v) and v (the integrator state, advanced by explicit Euler over
each doStep: v <- v + h (-k2 phi2(s))). Equations: mgsta_equations.mgsta.
"""
import numpy as np

from mgsta_equations import mgsta, validation as chk
from mgsta_equations.robot import wheel_pinv
from vector_slave import VectorSlave

DEFAULTS = mgsta.ControllerParameters()
POSITIVE = ("k1", "k2", "alpha", "beta", "b", "kan", "ran", "ren", "L", "r")


class MGSTAController(VectorSlave):
    author = "mgsta-cosim"
    description = "Multivariable generalized super-twisting controller (Moreno et al.)"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        for name in ("q", "dq", "qd", "dqd"):
            self.input(name, [0.0, 0.0, 0.0], {
                "q": "robot configuration [x, y, theta] (m, m, rad)",
                "dq": "robot velocity (m/s, m/s, rad/s)",
                "qd": "desired configuration", "dqd": "desired velocity"}[name])
        inputs = ("q", "dq", "qd", "dqd")  # nu, u and s feed them through
        self.output("nu", 4, "armature voltages nu = E^+ u (V)", depends_on=inputs)
        self.output("u", 3, "MGSTA control u = -k1 phi1(s) + b G0^-1 v (eq:GSTA)", depends_on=inputs)
        self.output("s", 3, "sliding variable s = Theta (q - qd) + (dq - dqd)", depends_on=inputs)
        self.output("v", 3, "MGSTA integrator state, v' = -k2 phi2(s)")
        for name in POSITIVE:
            self.parameter(name, getattr(DEFAULTS, name), chk.positive, f"MGSTA parameter {name} (> 0)")
        self.parameter("p", DEFAULTS.p, chk.exponent, "MGSTA power p in (0, 1/2]")
        self.parameter("Theta", list(DEFAULTS.Theta), chk.positive, "diagonal of Theta (1/s), > 0")
        self.parameter("Mn", list(DEFAULTS.Mn), chk.positive, "diagonal nominal inertia M_n, > 0")
        self.parameter("v0", list(DEFAULTS.v0), chk.finite, "initial integrator state v(0)")
        self.v = np.array(DEFAULTS.v0, float)
        self._par = None
        self._Epinv = None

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
        d = self.data
        out = mgsta.control(d["q"], d["dq"], d["qd"], d["dqd"], self.v, self.parameters(), self._Epinv)
        return {"nu": out.nu, "u": out.u, "s": out.s, "v": self.v}

    def internal_state(self):
        return {"v": self.v.tolist()}

    def set_internal_state(self, state):
        self.v = np.array(state["v"], float)

    def do_step(self, current_time, step_size):
        s = self.current()["s"]
        self.v = self.v + step_size * mgsta.integrator_rate(s, self.parameters())
        self._cache = None
        return True
