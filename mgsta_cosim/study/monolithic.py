"""Monolithic NumPy simulation of the paper's closed loop (no FMUs).

The independent reference for the co-simulation: one loop that calls the
same pure functions (mgsta_cosim.equations) with the paper's explicit
Euler method, t_k = k h, and records the same columns the co-simulation
does (`robot.q[i]`, `controller.s[i]`, `controller.nu[j]`, ...).
"""
from __future__ import annotations

import numpy as np

from ..equations import mgsta, reference, robot

__all__ = ["simulate_closed_loop"]


def simulate_closed_loop(stop_time: float = 10.0, step: float = 1e-3,
                         plant: robot.RobotParameters = robot.RobotParameters(),
                         controller: mgsta.ControllerParameters = mgsta.ControllerParameters(),
                         disturbance=((0, 0, 0), (0, 0, 0), (0, 0, 0)),
                         q0=(0.0, 0.0, 0.0), dq0=(0.0, 0.0, 0.0),
                         ref_start=(0.0, 0.0, np.pi / 4), ref_velocity=(0.5, 0.5, 0.0),
                         substeps: int = 1, integrator: int = 1) -> np.ndarray:
    """Closed loop (eq:rob) + (eq:GSTA) tracking the line reference.

    Parameters
    ----------
    stop_time : s, default 10
    step : s, default 1e-3
    plant : plant parameters (Table I)
    controller : controller parameters
    disturbance : (amplitudes, frequencies, phases) of the built-in profile
    q0, dq0 : the initial state
    ref_start, ref_velocity : the line q_d(t) = ref_start + ref_velocity t
    substeps : integrator substeps of the plant, default 1
    integrator : the plant's, 1 explicit Euler, 2 RK4; default 1

    Returns
    -------
    a structured array with time and the recorded vectors
    """
    n = int(np.floor(stop_time / step + 1e-9))
    k_plant = robot.constants(plant)
    Epinv = robot.wheel_pinv(controller.L, controller.r)
    amp, freq, phase = disturbance

    def w(t):
        return robot.disturbance_profile(t, amp, freq, phase)

    q, dq = np.array(q0, float), np.array(dq0, float)
    v = np.array(controller.v0, float)
    columns = {"robot.q": 3, "robot.dq": 3, "reference.qd": 3, "reference.dqd": 3,
               "controller.s": 3, "controller.u": 3, "controller.v": 3, "controller.nu": 4}
    rec = {name: np.empty((n + 1, size)) for name, size in columns.items()}
    for k in range(n + 1):
        t = k * step
        qd, dqd = reference.line(t, ref_start, ref_velocity)
        out = mgsta.control(q, dq, qd, dqd, v, controller, Epinv)
        for name, value in (("robot.q", q), ("robot.dq", dq), ("reference.qd", qd),
                            ("reference.dqd", dqd), ("controller.s", out.s),
                            ("controller.u", out.u), ("controller.v", v), ("controller.nu", out.nu)):
            rec[name][k] = value
        if k == n:
            break
        v = v + step * mgsta.integrator_rate(out.s, controller)
        q, dq = robot.advance(q, dq, out.nu, w, t, step, substeps, integrator, k_plant)
    fields = [("time", "f8")] + [(f"{name}[{i + 1}]", "f8")
                                 for name, size in columns.items() for i in range(size)]
    data = np.empty(n + 1, dtype=fields)
    data["time"] = np.arange(n + 1) * step
    for name, size in columns.items():
        for i in range(size):
            data[f"{name}[{i + 1}]"] = rec[name][:, i]
    return data
