"""OmniRobot.fmu: the four-wheeled omnidirectional robot (eq:rob).

Inputs nu (armature voltages, V) and w (disturbance, N, N, N m), held over
each communication step; outputs q, dq (states, no direct feedthrough).
The disturbance actually applied is w + w_amp sin(w_freq t + w_phase).
Integrator 1 = explicit Euler (the paper's), 2 = RK4, with `substeps`
equal substeps per communication step. Equations: mgsta_equations.robot.
"""
import numpy as np

from mgsta_equations import robot, validation as chk
from vector_slave import Integer, VectorSlave

DEFAULTS = robot.RobotParameters()
MAX_SUBSTEPS = 10000
"""Beyond this one communication step would take minutes of Python work."""
POSITIVE = ("m1", "m2", "J1", "L", "r", "ka", "ra", "re")
NONNEGATIVE = ("J2", "J3", "Jm", "l1", "l2")


class OmniRobot(VectorSlave):
    author = "mgsta-cosim"
    description = "Four-wheeled omnidirectional mobile robot (Table I of Moreno et al.)"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.input("nu", [0.0] * 4, "armature voltages (V)")
        self.input("w", [0.0] * 3, "external disturbance (N, N, N m)")
        self.output("q", 3, "configuration [x, y, theta] (m, m, rad)")
        self.output("dq", 3, "velocity (m/s, m/s, rad/s)")
        for name in POSITIVE:
            self.parameter(name, getattr(DEFAULTS, name), chk.positive, f"Table I {name} (> 0)")
        for name in NONNEGATIVE:
            self.parameter(name, getattr(DEFAULTS, name), chk.nonnegative, f"Table I {name} (>= 0)")
        self.parameter("fv", list(DEFAULTS.fv), chk.nonnegative, "viscous friction (kg/s, kg/s, kg m^2/s)")
        self.parameter("fd", list(DEFAULTS.fd), chk.nonnegative, "dry friction (N, N, N m)")
        self.parameter("q0", [0.0] * 3, chk.finite, "initial configuration")
        self.parameter("dq0", [0.0] * 3, chk.finite, "initial velocity")
        self.parameter("w_amp", [0.0] * 3, chk.finite, "built-in disturbance amplitude")
        self.parameter("w_freq", [0.0] * 3, chk.finite, "built-in disturbance frequency (rad/s)")
        self.parameter("w_phase", [0.0] * 3, chk.finite, "built-in disturbance phase (rad)")
        self.parameter("integrator", 1, chk.one_of({1: "explicit Euler", 2: "RK4"}),
                       "1 = explicit Euler (the paper's), 2 = classical RK4", kind=Integer)
        self.parameter("substeps", 1, chk.integer_range(1, MAX_SUBSTEPS),
                       f"integrator substeps per communication step (1 to {MAX_SUBSTEPS})",
                       kind=Integer)
        self.state = (np.zeros(3), np.zeros(3))
        self._k = None

    def changed(self, name):
        super().changed(name)
        if name in ("q0", "dq0") and not self.initialized:
            self.state = (self.data["q0"].copy(), self.data["dq0"].copy())
        if name in DEFAULTS.__dataclass_fields__:
            self._k = None

    def constants(self) -> robot.RobotConstants:
        if self._k is None:
            d = self.data
            par = robot.RobotParameters(
                **{n: float(d[n][0]) for n in POSITIVE + NONNEGATIVE},
                fv=tuple(d["fv"]), fd=tuple(d["fd"]))
            self._k = robot.constants(par)
        return self._k

    def outputs(self):
        return {"q": self.state[0], "dq": self.state[1]}

    def disturbance(self, t):
        d = self.data
        return d["w"] + robot.disturbance_profile(t, d["w_amp"], d["w_freq"], d["w_phase"])

    def do_step(self, current_time, step_size):
        d = self.data
        self.state = robot.advance(*self.state, d["nu"].copy(), self.disturbance, current_time,
                                   step_size, int(d["substeps"][0]), int(d["integrator"][0]),
                                   self.constants())
        self._cache = None
        return True
