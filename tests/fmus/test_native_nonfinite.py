"""Nothing non-finite leaves an FMU or stays in it (issue 18 U): admissible
finite values that overflow the equations (a step of 1e300 s with RK4,
inputs of 1e308, L = 1e-320, the implicit controller at theta = 3) make
the step or the read fmi2Error with the reason logged, the instance keeps
its last good state, and a normal step from it works; both twins (the
native core fmi2_core.c and the pythonfmu vector_slave.py) alike."""
import math

import numpy as np
import pytest

from hosts.fmu_driver import INPUTS, OUTPUTS, Driven

H = 1e-3
ROBOTS = ["OmniRobot.fmu", "OmniRobotNative.fmu"]
CONTROLLERS = ["MGSTAController.fmu", "MGSTAControllerNative.fmu"]
NU = [f"nu[{i}]" for i in range(1, 5)]
STATE = [f"{v}[{i}]" for v in ("q", "dq") for i in (1, 2, 3)]
X = [0.1, -0.2, 0.3, 0.05, 0.0, -0.1, 0.0, 0.0, 0.7, 0.5, 0.5, 0.0]   # q, dq, qd, dqd
V = ["v[1]", "v[2]", "v[3]"]


def refused_step(inst, reason):
    """The last error is the refusal of the step from t = 0.001."""
    assert inst.errors(), inst.log
    last = inst.errors()[-1]
    assert last.startswith("fmi2DoStep: the step from t = 0.001 over h = ") and reason in last
    assert last.endswith(": refused, the state at t = 0.001 is kept"), last


def robot(models, fmu, name="robot"):
    """A robot (RK4) after one step with nu = 1, 2, 3, 4 V."""
    inst = Driven(models / fmu, name).initialize(integrator=2)
    inst.set(NU, [1.0, 2.0, 3.0, 4.0])
    inst.step(0, H)
    return inst


@pytest.mark.parametrize("fmu", ROBOTS)
@pytest.mark.parametrize("case", ["h = 1e300", "nu = 1e308"])
def test_a_robot_step_that_overflows_is_refused_and_undone(models, fmu, case):
    inst, twin = robot(models, fmu), robot(models, fmu, "twin")
    before = inst.get(STATE)
    if case == "h = 1e300":
        status = inst.status_of(inst.slave.doStep, H, 1e300)
    else:
        inst.set(NU, [1e308] * 4)
        status = inst.status_of(inst.slave.doStep, H, H)
        inst.set(NU, [1.0, 2.0, 3.0, 4.0])
    assert status == "error"
    refused_step(inst, "q[1] = nan, not finite")
    np.testing.assert_array_equal(inst.get(STATE), before)
    inst.step(1, H)
    twin.step(1, H)
    assert not [e for e in inst.errors() if "refused" not in e]
    np.testing.assert_array_equal(inst.get(STATE), twin.get(STATE))
    assert np.all(np.isfinite(inst.get(STATE))) and not np.array_equal(inst.get(STATE), before)
    inst.close()
    twin.close()


def controller(models, fmu, name="controller"):
    """A controller after one step at inputs X."""
    inst = Driven(models / fmu, name).initialize()
    inst.set(INPUTS, X)
    inst.step(0, H)
    return inst


@pytest.mark.parametrize("fmu", CONTROLLERS)
def test_controller_inputs_that_overflow_refuse_the_read_and_the_step(models, fmu):
    inst, twin = controller(models, fmu), controller(models, fmu, "twin")
    before = inst.get(OUTPUTS)
    inst.set(INPUTS, [1e308] * 6 + [-1e308] * 6)  # q - qd overflows
    assert inst.status_of(inst.slave.getReal, [inst.vr[n] for n in OUTPUTS]) == "error"
    assert inst.errors()[0].startswith("fmi2GetReal: output nu[1] = ")
    assert inst.errors()[0].endswith(" is not finite for the present inputs and state")
    assert inst.status_of(inst.slave.doStep, H, H) == "error"
    refused_step(inst, "not finite")
    np.testing.assert_array_equal(inst.get(V), before[-3:])  # the state v is kept
    inst.set(INPUTS, X)
    np.testing.assert_array_equal(inst.get(OUTPUTS), before)
    inst.step(1, H)
    twin.step(1, H)
    np.testing.assert_array_equal(inst.get(OUTPUTS), twin.get(OUTPUTS))
    inst.close()
    twin.close()


@pytest.mark.parametrize("fmu", CONTROLLERS)
def test_a_tiny_L_refuses_the_read_and_the_step(models, fmu):
    """L = 1e-320 m (admissible: > 0) makes E^+ infinite: no output."""
    inst = Driven(models / fmu).initialize(L=1e-320)
    inst.set(INPUTS, X)
    assert inst.status_of(inst.slave.getReal, [inst.vr["nu[1]"]]) == "error"
    assert inst.errors()[-1].startswith("fmi2GetReal: output nu[1] ")
    assert inst.status_of(inst.slave.doStep, 0.0, H) == "error"
    last = inst.errors()[-1]
    assert last.startswith("fmi2DoStep: the step from t = 0 over h = 0.001 gives ")
    assert last.endswith(": refused, the state at t = 0 is kept")
    assert inst.status_of(inst.slave.doStep, 0.0, H) == "error"  # still at t = 0
    inst.close()


@pytest.mark.parametrize("fmu", CONTROLLERS)
@pytest.mark.parametrize("mode", [2, 3])
def test_the_implicit_controller_at_theta_3_hands_out_no_nan(models, fmu, mode):
    inst = Driven(models / fmu).initialize(discretization=mode)
    inst.set(INPUTS, [0.1, 0.0, 3.0, 0, 0, 0, 0, 0, 3.0, 0, 0, 0])
    v = inst.get(V)
    assert inst.status_of(inst.slave.getReal, [inst.vr["u[1]"]]) == "error"
    assert inst.errors()[-1] == ("fmi2GetReal: output u[1] = nan is not finite for the "
                                 "present inputs and state")
    assert inst.status_of(inst.slave.doStep, 0.0, H) == "error"
    np.testing.assert_array_equal(inst.get(V), v)
    inst.set(INPUTS, X)
    assert np.all(np.isfinite(inst.get(OUTPUTS)))
    inst.step(0, H)
    assert math.isfinite(inst.get(V)[0])
    inst.close()
