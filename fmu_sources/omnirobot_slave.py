"""OmniRobot.fmu: the four-wheeled omnidirectional robot (eq:rob).

Inputs nu (armature voltages, V) and w (disturbance, N, N, N m), held over
each communication step; outputs q, dq (the true state), qm, dqm, nu_applied (no
direct feedthrough; nu_applied reads the present nu before the first step).
The disturbance actually applied is w + w_amp sin(w_freq t + w_phase).
Plant effects (robot.PlantEffects): payload_mass (kg) and payload_inertia
(kg m^2) are added to m1 and J1 from payload_time (s) on, and nu_i is
multiplied by effectiveness[i] (in [0, 1]) from fault_time (s) on, each
from the first substep whose start time t + j h/n is >= the switch time.
Integrator 1 = explicit Euler (the paper's), 2 = RK4, with `substeps`
equal substeps per communication step. Equations: mgsta_equations.robot.

Actuators and sensors (issue 20), off by default: with nu_max > 0 (V) each
nu_i is clipped to [-nu_max, nu_max] before the effectiveness factor;
nu_applied is the voltage applied over the last substep of the last step
(before the first step: what the present nu give at the start time). The
outputs qm, dqm are the sensors' report (mgsta_equations.sensors):
m_k = quantize(x_k + sigma gauss(seed, k, channel)) at the k-th
communication point, reported delay_steps points late (m_0 until then);
q, dq stay the true state. At the defaults qm, dqm are copies of q, dq.
"""
import numpy as np

from mgsta_equations import robot, sensors, validation as chk
from si_units import CONFIGURATION, FORCE, VELOCITY
from vector_slave import Integer, VectorSlave

DEFAULTS = robot.RobotParameters()
EFFECTS = robot.PlantEffects()
SENSORS = sensors.SensorModel()
SENSOR_FIELDS = tuple(SENSORS.__dataclass_fields__)
MAX_SUBSTEPS = 10000
"""Beyond this one communication step would take minutes of Python work."""
POSITIVE = ("m1", "m2", "J1", "L", "r", "ka", "ra", "re")
NONNEGATIVE = ("J2", "J3", "Jm", "l1", "l2")
TABLE_I = {"m1": ("kg", "body mass"), "m2": ("kg", "wheel mass"),
           "J1": ("kg.m2", "body inertia"),
           "J2": ("kg.m2", "wheel inertia about the motor shaft"),
           "J3": ("kg.m2", "wheel inertia perpendicular to the motor shaft"),
           "Jm": ("kg.m2", "motor shaft inertia"), "L": ("m", "centre-to-wheel distance"),
           "l1": ("m", "centre-to-front length"), "l2": ("m", "centre-to-side length"),
           "r": ("m", "wheel radius"), "ka": ("N.m/A", "motor torque constant"),
           "ra": ("Ohm", "armature resistance"), "re": ("1", "gear ratio")}
"""Table I parameter -> (unit, what it is)."""


class OmniRobot(VectorSlave):
    author = "mgsta-cosim"
    description = "Four-wheeled omnidirectional mobile robot (Table I of Moreno et al.)"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.input("nu", [0.0] * 4, "armature voltages (V)", "V")
        self.input("w", [0.0] * 3, "external disturbance (N, N, N m)", FORCE)
        self.output("q", 3, "configuration [x, y, theta] (m, m, rad)", CONFIGURATION)
        self.output("dq", 3, "velocity (m/s, m/s, rad/s)", VELOCITY)
        for name in POSITIVE:
            unit, what = TABLE_I[name]
            self.parameter(name, getattr(DEFAULTS, name), chk.positive,
                           f"Table I {name}: {what} ({unit}, > 0)", unit=unit)
        for name in NONNEGATIVE:
            unit, what = TABLE_I[name]
            self.parameter(name, getattr(DEFAULTS, name), chk.nonnegative,
                           f"Table I {name}: {what} ({unit}, >= 0)", unit=unit)
        self.parameter("fv", list(DEFAULTS.fv), chk.nonnegative,
                       "viscous friction (kg/s, kg/s, kg m^2/s)", unit=("kg/s", "kg/s", "kg.m2/s"))
        self.parameter("fd", list(DEFAULTS.fd), chk.nonnegative, "dry friction (N, N, N m)",
                       unit=FORCE)
        self.parameter("q0", [0.0] * 3, chk.finite, "initial configuration (m, m, rad)",
                       unit=CONFIGURATION)
        self.parameter("dq0", [0.0] * 3, chk.finite, "initial velocity (m/s, m/s, rad/s)",
                       unit=VELOCITY)
        self.parameter("w_amp", [0.0] * 3, chk.finite,
                       "built-in disturbance amplitude (N, N, N m)", unit=FORCE)
        self.parameter("w_freq", [0.0] * 3, chk.finite, "built-in disturbance frequency (rad/s)",
                       unit="rad/s")
        self.parameter("w_phase", [0.0] * 3, chk.finite, "built-in disturbance phase (rad)",
                       unit="rad")
        self.parameter("integrator", 1, chk.one_of({1: "explicit Euler", 2: "RK4"}),
                       "integration method, a code (Integer, no unit): 1 = explicit Euler "
                       "(the paper's), 2 = classical RK4", kind=Integer)
        self.parameter("substeps", 1, chk.integer_range(1, MAX_SUBSTEPS),
                       "integrator substeps per communication step, a count (Integer, no unit; "
                       f"1 to {MAX_SUBSTEPS})", kind=Integer)
        self.parameter("payload_mass", EFFECTS.payload_mass, chk.nonnegative,
                       "payload mass added to m1 from payload_time (kg, >= 0)", unit="kg")
        self.parameter("payload_inertia", EFFECTS.payload_inertia, chk.nonnegative,
                       "payload inertia added to J1 from payload_time (kg m^2, >= 0)",
                       unit="kg.m2")
        self.parameter("payload_time", EFFECTS.payload_time, chk.finite,
                       "the payload is on from the first substep starting at or after this time (s)",
                       unit="s")
        self.parameter("effectiveness", list(EFFECTS.effectiveness), chk.fraction,
                       "actuator effectiveness per wheel from fault_time (-, in [0, 1], 1 = healthy)",
                       unit="1")
        self.parameter("fault_time", EFFECTS.fault_time, chk.finite,
                       "nu_i is multiplied by effectiveness[i] from the first substep "
                       "starting at or after this time (s)", unit="s")
        self.parameter("nu_max", EFFECTS.nu_max, chk.nonnegative,
                       "voltage saturation (V, >= 0; 0 = no limit): each nu_i is clipped to "
                       "[-nu_max, nu_max] before the effectiveness factor", unit="V")
        self.parameter("noise_q", list(SENSORS.noise_q), chk.nonnegative,
                       "standard deviation of the noise on the measured qm (m, m, rad; >= 0, "
                       "0 = none)", unit=CONFIGURATION)
        self.parameter("noise_dq", list(SENSORS.noise_dq), chk.nonnegative,
                       "standard deviation of the noise on the measured dqm (m/s, m/s, rad/s; "
                       ">= 0, 0 = none)", unit=VELOCITY)
        self.parameter("noise_seed", SENSORS.noise_seed, None,
                       "seed of the measurement noise, a code (Integer, no unit; any value)",
                       kind=Integer)
        self.parameter("quant_q", list(SENSORS.quant_q), chk.nonnegative,
                       "encoder quantization step of qm (m, m, rad; >= 0, 0 = none): "
                       "step floor(x / step + 0.5)", unit=CONFIGURATION)
        self.parameter("quant_dq", list(SENSORS.quant_dq), chk.nonnegative,
                       "quantization step of dqm (m/s, m/s, rad/s; >= 0, 0 = none)",
                       unit=VELOCITY)
        self.parameter("delay_steps", SENSORS.delay_steps,
                       chk.integer_range(0, sensors.MAX_DELAY_STEPS),
                       "delay of qm and dqm, a count of communication steps (Integer, no unit; "
                       f"0 to {sensors.MAX_DELAY_STEPS})", kind=Integer)
        self.output("qm", 3, "measured configuration (m, m, rad): the sensors' report of q",
                    CONFIGURATION)
        self.output("dqm", 3, "measured velocity (m/s, m/s, rad/s): the sensors' report of dq",
                    VELOCITY)
        self.output("nu_applied", 4, "voltage applied to each motor over the last step, after "
                    "saturation and effectiveness (V)", "V")
        self.state = (np.zeros(3), np.zeros(3))
        self._k = None
        self.start_time = 0.0
        self.steps = 0            # k: the doSteps taken
        self.history = ()         # m_{max(k-d,0)} .. m_k as (qm, dqm) tuples, () before a step
        self.nu_applied = None    # over the last step's last substep; None before a step

    def changed(self, name):
        super().changed(name)
        if name in ("q0", "dq0") and not self.initialized:
            self.state = (self.data["q0"].copy(), self.data["dq0"].copy())
        if name in DEFAULTS.__dataclass_fields__ or name in EFFECTS.__dataclass_fields__:
            self._k = None

    def constants(self) -> robot.SwitchedConstants:
        """Both constant sets (without and with the payload), computed once
        until a parameter changes."""
        if self._k is None:
            d = self.data
            par = robot.RobotParameters(
                **{n: float(d[n][0]) for n in POSITIVE + NONNEGATIVE},
                fv=tuple(d["fv"]), fd=tuple(d["fd"]))
            effects = robot.PlantEffects(
                **{n: float(d[n][0]) for n in ("payload_mass", "payload_inertia",
                                               "payload_time", "fault_time")},
                effectiveness=tuple(d["effectiveness"]), nu_max=float(d["nu_max"][0]))
            self._k = robot.switched_constants(par, effects)
        return self._k

    def setup_experiment(self, start_time, stop_time, tolerance):
        """Keep the start time (nu_applied before the first step).

        Parameters
        ----------
        start_time : s
        stop_time : s, unused
        tolerance : unused
        """
        self.start_time = float(start_time)

    def sensors(self) -> sensors.SensorModel:
        """The SensorModel of the present parameters."""
        d = self.data
        return sensors.SensorModel(
            noise_q=tuple(d["noise_q"]), noise_dq=tuple(d["noise_dq"]),
            noise_seed=int(d["noise_seed"][0]), quant_q=tuple(d["quant_q"]),
            quant_dq=tuple(d["quant_dq"]), delay_steps=int(d["delay_steps"][0]))

    def measurement(self, k):
        """m_k of the present state, as a (qm, dqm) pair of tuples.

        Parameters
        ----------
        k : the communication point's index, a count
        """
        qm, dqm = sensors.measured_state(*self.state, self.sensors(), k)
        return tuple(qm), tuple(dqm)

    def outputs(self):
        reported = self.history[0] if self.history else self.measurement(0)
        if self.nu_applied is None:
            applied = robot.applied_voltages(self.constants(), self.data["nu"].copy(),
                                             self.start_time)
        else:
            applied = self.nu_applied
        return {"q": self.state[0], "dq": self.state[1], "qm": np.array(reported[0]),
                "dqm": np.array(reported[1]), "nu_applied": np.array(applied, float)}

    def internal_state(self):
        return {"q": self.state[0].tolist(), "dq": self.state[1].tolist(), "steps": self.steps,
                "start_time": self.start_time,
                "history": [[*qm, *dqm] for qm, dqm in self.history],
                "nu_applied": None if self.nu_applied is None else list(self.nu_applied)}

    def set_internal_state(self, state):
        self.state = (np.array(state["q"], float), np.array(state["dq"], float))
        self.steps = int(state["steps"])
        self.start_time = float(state["start_time"])
        self.history = tuple((tuple(m[:3]), tuple(m[3:])) for m in state["history"])
        self.nu_applied = None if state["nu_applied"] is None else tuple(state["nu_applied"])

    def disturbance(self, t):
        d = self.data
        return d["w"] + robot.disturbance_profile(t, d["w_amp"], d["w_freq"], d["w_phase"])

    def advance(self, t, h):
        """Advance (q, q') over h with the plant effects (`robot.advance_with_effects`),
        then count the step, take its measurement and keep the voltages applied.

        Parameters
        ----------
        t : the step's start time, s
        h : the communication step, s
        """
        d = self.data
        history = self.history or (self.measurement(0),)
        nu, substeps = d["nu"].copy(), int(d["substeps"][0])
        self.state = robot.advance_with_effects(
            *self.state, nu, self.disturbance, t, h, substeps, int(d["integrator"][0]),
            self.constants())
        self.steps = self.steps + 1
        keep = int(d["delay_steps"][0]) + 1
        self.history = (history + (self.measurement(self.steps),))[-keep:]
        self.nu_applied = tuple(robot.last_applied_voltages(self.constants(), nu, t, h, substeps))
        return True
