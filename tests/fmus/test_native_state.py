"""FMU state of both controllers: get -> step -> set -> step repeats the
first step exactly (the integrator v included), and a serialized state
restores a fresh instance."""
import numpy as np
import pytest

from hosts.fmu_driver import INPUTS, OUTPUTS, Driven
from mgsta_cosim.equations import mgsta

H = 1e-3
CONTROLLERS = ["MGSTAController.fmu", "MGSTAControllerNative.fmu"]
X = [0.1, -0.2, 0.3, 0.05, 0.0, -0.1, 0.0, 0.0, 0.7, 0.5, 0.5, 0.0]   # q, dq, qd, dqd
Y = [0.4, 0.2, -0.1, 0.0, 0.3, 0.0, 1.0, 1.0, 0.7, 0.5, 0.5, 0.0]
V = slice(OUTPUTS.index("v[1]"), OUTPUTS.index("v[3]") + 1)


def _warm(fmu):
    """An initialized instance whose integrator v has moved off v0."""
    inst = Driven(fmu).initialize(**{"v0[1]": 0.25})
    inst.set(INPUTS, X)
    for k in range(5):
        inst.step(k, H)
    return inst


@pytest.mark.parametrize("fmu", CONTROLLERS)
def test_get_step_set_step_repeats_the_step(models, fmu):
    inst = _warm(models / fmu)
    before = inst.get(OUTPUTS)
    state = inst.slave.getFMUstate()
    inst.step(5, H)
    first = inst.get(OUTPUTS)
    inst.set(INPUTS, Y)
    inst.step(6, H)
    inst.slave.setFMUstate(state)
    assert list(inst.get(INPUTS)) == X
    assert np.array_equal(inst.get(OUTPUTS), before)
    inst.step(5, H)
    assert np.array_equal(inst.get(OUTPUTS), first)
    # the step really moved v: v + h (-k2 phi2(s)) of the pure equations
    s = before[OUTPUTS.index("s[1]"):OUTPUTS.index("s[3]") + 1]
    expected = before[V] + H * mgsta.integrator_rate(s, mgsta.ControllerParameters())
    assert not np.array_equal(first[V], before[V])
    np.testing.assert_allclose(first[V], expected, rtol=1e-12, atol=0)
    inst.slave.freeFMUstate(state)
    inst.close()


@pytest.mark.parametrize("fmu", CONTROLLERS)
def test_serialized_state_restores_a_fresh_instance(models, fmu):
    inst = _warm(models / fmu)
    state = inst.slave.getFMUstate()
    blob = inst.slave.serializeFMUstate(state)
    inst.slave.freeFMUstate(state)
    inst.step(5, H)
    expected = inst.get(OUTPUTS)
    inst.close()

    fresh = Driven(models / fmu)          # v0, inputs and v at their defaults
    restored = fresh.slave.deSerializeFMUstate(blob)
    fresh.slave.setFMUstate(restored)
    assert list(fresh.get(INPUTS)) == X
    assert fresh.get(["v0[1]"])[0] == 0.25
    fresh.step(5, H)                      # restored to step mode as well
    assert np.array_equal(fresh.get(OUTPUTS), expected)
    fresh.slave.freeFMUstate(restored)
    fresh.close()


def test_native_refuses_a_foreign_serialized_state(models):
    inst = _warm(models / "MGSTAControllerNative.fmu")
    state = inst.slave.getFMUstate()
    blob = inst.slave.serializeFMUstate(state)
    for bad in (blob[:-8], b"x" * len(blob)):
        assert inst.status_of(inst.slave.deSerializeFMUstate, bad) == "error"
    assert any("not a serialized state" in text for text in inst.errors())
    inst.slave.freeFMUstate(state)
    inst.close()
