"""OmniRobot.fmu (eq:rob): closed forms of the Euler and RK4 integrators on
a constant push, and RK4 against SciPy."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from mgsta_cosim.equations import robot
from helpers import get, open_fmu, put

PAR = robot.RobotParameters()


def constant_push(fmu, vr):
    """Voltages that push along x with no torque at theta = 0, no friction."""
    for name in ("fv", "fd"):
        put(fmu, vr, name, [0.0, 0.0, 0.0])
    nu = robot.wheel_pinv(PAR.L, PAR.r) @ np.array([1.0, 0.0, 0.0])
    put(fmu, vr, "nu", nu)
    k = robot.constants(PAR)
    return PAR.ka * PAR.re / PAR.ra / k.M[0, 0]  # x'' (m/s^2)


@pytest.mark.parametrize("integrator,substeps", [(1, 1), (1, 4), (2, 1), (2, 3)])
def test_constant_push_closed_forms(models, integrator, substeps):
    h, n = 1e-3, 500
    with open_fmu(models / "OmniRobot.fmu", initialize=False) as (fmu, vr):
        fmu.setupExperiment(startTime=0.0)
        fmu.setInteger([vr["integrator"], vr["substeps"]], [integrator, substeps])
        fmu.enterInitializationMode()
        a = constant_push(fmu, vr)
        fmu.exitInitializationMode()
        for k in range(n):
            fmu.doStep(k * h, h)
        x, dx = get(fmu, vr, "q", 3)[0], get(fmu, vr, "dq", 3)[0]
    m = n * substeps  # integrator steps of length h/substeps
    hs = h / substeps
    exact_x = a * hs ** 2 * m * (m - 1) / 2 if integrator == 1 else a * (n * h) ** 2 / 2
    assert x == pytest.approx(exact_x, rel=1e-10)
    assert dx == pytest.approx(a * n * h, rel=1e-10)


def test_rk4_matches_scipy_with_rotation_friction_and_disturbance(models):
    q0, dq0 = [0.1, -0.2, 0.3], [0.2, 0.1, 1.5]
    nu = [1.0, -2.0, 0.5, 3.0]
    amp, freq, phase = [0.3, -0.2, 0.02], [1.0, 2.0, 3.0], [0.0, 0.5, 1.0]
    params = {f"{n}[{i + 1}]": val[i] for n, val in
              (("q0", q0), ("dq0", dq0), ("w_amp", amp), ("w_freq", freq), ("w_phase", phase))
              for i in range(3)}
    h, n = 1e-2, 100
    with open_fmu(models / "OmniRobot.fmu", initialize=False) as (fmu, vr):
        fmu.setupExperiment(startTime=0.0)
        fmu.setInteger([vr["integrator"], vr["substeps"]], [2, 4])
        fmu.setReal([vr[k] for k in params], list(params.values()))
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        put(fmu, vr, "nu", nu)
        for k in range(n):
            fmu.doStep(k * h, h)
        q, dq = get(fmu, vr, "q", 3), get(fmu, vr, "dq", 3)

    k = robot.constants(PAR)

    def rhs(t, y):
        w = np.array(amp) * np.sin(np.array(freq) * t + np.array(phase))
        return np.concatenate([y[3:], robot.acceleration(y[:3], y[3:], nu, w, k)])

    ref = solve_ivp(rhs, (0, n * h), q0 + dq0, method="DOP853", rtol=1e-12, atol=1e-12).y[:, -1]
    assert np.concatenate([q, dq]) == pytest.approx(ref, abs=1e-8)
    assert abs(q[2] - q0[2]) > 0.5  # the robot really turned (R(theta) exercised)
