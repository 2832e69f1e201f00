"""The controllers' `discretization` parameter (issue 12, item 1): both
controller FMUs run the implicit step of mgsta_cosim.equations.implicit in
modes 2 and 3, agree with each other bit for bit on recorded inputs (the
same IEEE operations in the same order, the same libm), keep the
prediction p in their FMU state, report the solver's iterations, and refuse
bad modes, bad h, a step size other than h and a failed solve."""
import math

import numpy as np
import pytest

from hosts import fmu_driver
from hosts.fmu_driver import INPUTS, OUTPUT_VECTORS, OUTPUTS, Driven
from mgsta_cosim import study
from mgsta_cosim.equations import implicit as im
from mgsta_cosim.equations import mgsta

H = 1e-3
CONTROLLERS = ["MGSTAController.fmu", "MGSTAControllerNative.fmu"]
PAR = mgsta.ControllerParameters()
X = [0.1, -0.2, 0.3, 0.05, 0.0, -0.1, 0.0, 0.0, 0.7, 0.5, 0.5, 0.0]   # q, dq, qd, dqd
Y = [0.4, 0.2, -0.1, 0.0, 0.3, 0.0, 1.0, 1.0, 0.7, 0.5, 0.5, 0.0]
ALL = OUTPUTS + ["iterations[1]"]


def sl(name):
    return slice(OUTPUTS.index(f"{name}[1]"), OUTPUTS.index(f"{name}[{OUTPUT_VECTORS[name]}]") + 1)


def start(fmu, mode, h=H):
    return Driven(fmu).initialize(discretization=mode, h=h)


def drive(fmu, inputs, mode):
    """Outputs and iterations (ALL order) at t_k = k H, inputs row k at t_k."""
    return fmu_driver.drive(fmu, inputs, H, {"discretization": mode, "h": H}, names=ALL, strict=True)


@pytest.fixture(scope="module")
def recorded(models):
    run = study.run(models, "paper", stop_time=2.0, step=H, controller="python")
    assert run.error is None
    return np.stack([run.data[f"controller.{n}"] for n in INPUTS], axis=1)


@pytest.mark.parametrize("mode", [im.IMPLICIT, im.IMPLICIT_D])
@pytest.mark.slow
def test_python_controller_runs_the_pure_implicit_step(models, recorded, mode):
    out = drive(models / "MGSTAController.fmu", recorded[:400], mode)
    v, prediction = np.zeros(3), None
    for k, row in enumerate(recorded[:400]):
        q, dq, qd, dqd = row[0:3], row[3:6], row[6:9], row[9:12]
        s = mgsta.sliding_variable(q, dq, qd, dqd, PAR.Theta)
        step = im.implicit_step(s, v, prediction, q[2], H, PAR, mode)
        np.testing.assert_array_equal(out[k, sl("u")], step.u)
        np.testing.assert_array_equal(out[k, sl("v")], v)
        assert out[k, -1] == step.iterations >= 1
        v, prediction = step.v_next, step.p_next


@pytest.mark.parametrize("mode", [im.EXPLICIT, im.IMPLICIT, im.IMPLICIT_D])
@pytest.mark.slow
def test_native_and_python_agree_on_recorded_inputs(models, recorded, mode):
    python = drive(models / "MGSTAController.fmu", recorded, mode)
    native = drive(models / "MGSTAControllerNative.fmu", recorded, mode)
    assert native.tobytes() == python.tobytes()   # outputs and iteration counts
    if mode == im.EXPLICIT:
        assert not np.any(python[:, -1])
    else:
        assert python[:, -1].min() >= 1 and python[:, -1].max() <= 12
        # the implicit law is another law: u differs from explicit Euler's
        explicit = drive(models / "MGSTAController.fmu", recorded[:50], im.EXPLICIT)
        assert not np.allclose(explicit[:, sl("u")], python[:50, sl("u")], rtol=1e-6)


@pytest.mark.parametrize("fmu", CONTROLLERS)
def test_prediction_identity_through_the_fmu(models, fmu):
    """implicit-d: after a step with held inputs, e_{k+1} = s - p_{k+1} = -h G0 u_k,
    visible in u_{k+1}: compare with the pure step fed p = s + h G0 u."""
    inst = start(models / fmu, im.IMPLICIT_D)
    inst.set(INPUTS, X)
    first = inst.get(ALL)
    inst.step(0, H)
    second = inst.get(ALL)
    inst.close()
    q = np.array(X[0:3])
    s = first[sl("s")]
    G0 = mgsta.nominal_input_matrix(q[2], PAR.Mn, PAR.kan, PAR.ran, PAR.ren)
    p1 = s + H * G0 @ first[sl("u")]
    step = im.implicit_step(s, second[sl("v")], p1, q[2], H, PAR, im.IMPLICIT_D)
    np.testing.assert_allclose(second[sl("u")], step.u, rtol=1e-11)


@pytest.mark.parametrize("fmu", CONTROLLERS)
@pytest.mark.parametrize("mode", [im.IMPLICIT, im.IMPLICIT_D])
def test_fmu_state_round_trip_includes_the_prediction(models, fmu, mode):
    inst = start(models / fmu, mode)
    inst.set(INPUTS, X)
    for k in range(5):
        inst.step(k, H)
    inst.set(INPUTS, Y)
    state = inst.slave.getFMUstate()
    blob = inst.slave.serializeFMUstate(state)
    before = inst.get(ALL)
    inst.step(5, H)
    first = inst.get(ALL)
    inst.step(6, H)
    inst.slave.setFMUstate(state)
    np.testing.assert_array_equal(inst.get(ALL), before)
    inst.step(5, H)
    np.testing.assert_array_equal(inst.get(ALL), first)
    inst.slave.freeFMUstate(state)
    inst.close()
    fresh = Driven(models / fmu)
    restored = fresh.slave.deSerializeFMUstate(blob)
    fresh.slave.setFMUstate(restored)
    fresh.slave.freeFMUstate(restored)
    np.testing.assert_array_equal(fresh.get(ALL), before)
    fresh.step(5, H)
    np.testing.assert_array_equal(fresh.get(ALL), first)
    fresh.close()
    if mode == im.IMPLICIT_D:   # p matters: without it (p_0 = s_0 again) u would differ
        other = start(models / fmu, mode)
        other.set(INPUTS, Y)
        assert not np.array_equal(other.get(ALL)[sl("u")], before[sl("u")])
        other.close()


@pytest.mark.parametrize("fmu", CONTROLLERS)
@pytest.mark.parametrize("value", [0, 4, -1, 1000])
def test_bad_discretization_is_refused(models, fmu, value):
    inst = Driven(models / fmu)
    assert inst.status_of(inst.slave.setInteger, [inst.vr["discretization"]], [value]) == "error"
    assert any("discretization" in e for e in inst.errors()), inst.log
    assert inst.get_integer(["discretization"]) == [1]
    inst.close()


@pytest.mark.parametrize("fmu", CONTROLLERS)
@pytest.mark.parametrize("value", [0.0, -1e-3, math.nan, math.inf])
def test_bad_sampling_period_is_refused(models, fmu, value):
    inst = Driven(models / fmu)
    assert inst.status_of(inst.slave.setReal, [inst.vr["h"]], [value]) == "error"
    assert any("h = " in e for e in inst.errors()), inst.log
    assert inst.get(["h"])[0] == 1e-3
    inst.close()


@pytest.mark.parametrize("fmu", CONTROLLERS)
@pytest.mark.parametrize("mode", [im.IMPLICIT, im.IMPLICIT_D])
def test_implicit_step_size_must_equal_h(models, fmu, mode):
    inst = start(models / fmu, mode)
    inst.set(INPUTS, X)
    before = inst.get(ALL)
    assert inst.status_of(inst.slave.doStep, 0.0, 2e-3) == "error"
    assert any("communicationStepSize" in e and "differs from h" in e for e in inst.errors())
    np.testing.assert_array_equal(inst.get(ALL), before)       # nothing lost
    assert inst.status_of(inst.slave.doStep, 0.0, H * (1 + 1e-12)) == "ok"
    inst.close()
    explicit = start(models / fmu, im.EXPLICIT)                 # explicit ignores h
    explicit.set(INPUTS, X)
    assert explicit.status_of(explicit.slave.doStep, 0.0, 2e-3) == "ok"
    explicit.close()


@pytest.mark.parametrize("fmu", CONTROLLERS)
def test_heading_beyond_half_pi_fails_the_step_with_a_reason(models, fmu):
    inst = start(models / fmu, im.IMPLICIT)
    inst.set(INPUTS, [0.1, 0.0, math.pi, 0, 0, 0, 0, 0, math.pi, 0, 0, 0])
    u = [inst.vr[n] for n in OUTPUTS[sl("u")]]
    assert inst.status_of(inst.slave.getReal, u) == "error"     # no NaN handed out
    assert "is not finite" in inst.errors()[-1], inst.log
    v = inst.get(OUTPUTS[sl("v")])
    assert inst.status_of(inst.slave.doStep, 0.0, H) == "error"
    np.testing.assert_array_equal(inst.get(OUTPUTS[sl("v")]), v)    # the state is kept
    assert any("no bracket" in e for e in inst.errors()), inst.log
    inst.close()
