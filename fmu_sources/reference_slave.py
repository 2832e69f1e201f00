"""Reference.fmu: the desired trajectory q_d(t), q_d'(t).

shape 1 = line q_d = start + velocity t (default: the paper's
[0.5 t, 0.5 t, pi/4]); shape 2 = circle of `radius` about `center` at rate
`omega`, heading start[3]. Equations: mgsta_equations.reference.
"""
import math

from mgsta_equations import reference, validation as chk
from si_units import CONFIGURATION, VELOCITY
from vector_slave import Integer, VectorSlave


class Reference(VectorSlave):
    author = "mgsta-cosim"
    description = "Desired trajectory for the robot tracking study"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.output("qd", 3, "desired configuration (m, m, rad)", CONFIGURATION)
        self.output("dqd", 3, "desired velocity (m/s, m/s, rad/s)", VELOCITY)
        self.parameter("shape", reference.LINE, chk.one_of(reference.SHAPES),
                       "shape of the trajectory, a code (Integer, no unit): 1 = line "
                       "(the paper's), 2 = circle", kind=Integer)
        self.parameter("start", [0.0, 0.0, math.pi / 4], chk.finite,
                       "line: q_d(0) (m, m, rad); circle: start[3] is the heading",
                       unit=CONFIGURATION)
        self.parameter("velocity", [0.5, 0.5, 0.0], chk.finite, "line: q_d' (m/s, m/s, rad/s)",
                       unit=VELOCITY)
        self.parameter("center", [0.0, 0.0], chk.finite, "circle: centre (m)", unit="m")
        self.parameter("radius", 1.0, chk.positive, "circle: radius (m)", unit="m")
        self.parameter("omega", 0.5, chk.finite, "circle: angular rate (rad/s)", unit="rad/s")
        self.time = 0.0

    def setup_experiment(self, start_time, stop_time, tolerance):
        """Start the trajectory's clock at start_time.

        Parameters
        ----------
        start_time : s
        stop_time : s, unused
        tolerance : unused
        """
        self.time = start_time

    def outputs(self):
        d = self.data
        if int(d["shape"][0]) == reference.CIRCLE:
            qd, dqd = reference.circle(self.time, d["center"], self.value("radius"),
                                       self.value("omega"), float(d["start"][2]))
        else:
            qd, dqd = reference.line(self.time, d["start"], d["velocity"])
        return {"qd": qd, "dqd": dqd}

    def internal_state(self):
        return {"time": self.time}

    def set_internal_state(self, state):
        self.time = float(state["time"])

    def advance(self, t, h):
        """Move the trajectory's clock to t + h.

        Parameters
        ----------
        t : the step's start time, s
        h : the communication step, s
        """
        self.time = t + h
        return True
