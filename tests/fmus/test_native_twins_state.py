"""FMU state of the native plant and reference: get -> step -> set -> step
repeats the first step exactly, a serialized state restores a fresh
instance, and a forged serialized state (a NaN state, a parameter or an
Integer the setters refuse, a non-finite time, cut bytes) is refused with
the reason and leaves the instance as it was."""
import math
import struct

import numpy as np
import pytest

from hosts.fmu_driver import Driven
from mgsta_cosim.equations import robot
from mgsta_cosim.fmus import REFERENCE_NATIVE, ROBOT_NATIVE

H = 1e-3
Q = [f"{v}[{i}]" for v in ("q", "dq") for i in (1, 2, 3)]
NU = [f"nu[{j}]" for j in range(1, 5)]
REF = [f"{v}[{i}]" for v in ("qd", "dqd") for i in (1, 2, 3)]
VALUES_OFFSET = 32  # ModelState: magic[8], mode, outputs_valid, start_time, time, values[]
TIME_OFFSET = 24


def _warm_robot(models):
    inst = Driven(models / f"{ROBOT_NATIVE}.fmu", "robot").initialize(
        **{"q0[3]": 0.3, "dq0[1]": 0.2}, integrator=2, substeps=4)
    inst.set(NU, [5.0, -1.0, 3.0, 2.0])
    for k in range(5):
        inst.step(k, H)
    return inst


def test_get_step_set_step_repeats_the_step(models):
    inst = _warm_robot(models)
    before = inst.get(Q)
    state = inst.slave.getFMUstate()
    inst.step(5, H)
    first = inst.get(Q)
    inst.set(NU, [-4.0, 0.0, 1.0, 1.0])
    inst.step(6, H)
    inst.slave.setFMUstate(state)
    assert list(inst.get(NU)) == [5.0, -1.0, 3.0, 2.0]
    assert np.array_equal(inst.get(Q), before)
    inst.step(5, H)
    assert np.array_equal(inst.get(Q), first)
    # the step really moved the state: RK4 in 4 substeps of the pure equations
    q, dq = robot.advance(before[:3], before[3:], np.array([5.0, -1.0, 3.0, 2.0]),
                          lambda t: np.zeros(3), 5 * H, H, 4, 2,
                          robot.constants(robot.RobotParameters()))
    assert not np.array_equal(first, before)
    np.testing.assert_allclose(first, np.concatenate([q, dq]), rtol=1e-13, atol=1e-15)
    inst.slave.freeFMUstate(state)
    inst.close()


def test_serialized_state_restores_a_fresh_instance(models):
    inst = _warm_robot(models)
    state = inst.slave.getFMUstate()
    blob = inst.slave.serializeFMUstate(state)
    inst.slave.freeFMUstate(state)
    inst.step(5, H)
    expected = inst.get(Q)
    inst.close()

    fresh = Driven(models / f"{ROBOT_NATIVE}.fmu", "robot")   # everything at its start
    restored = fresh.slave.deSerializeFMUstate(blob)
    fresh.slave.setFMUstate(restored)
    assert fresh.get_integer(["integrator", "substeps"]) == [2, 4]
    assert fresh.get(["q0[3]"])[0] == 0.3
    fresh.step(5, H)                      # restored to step mode as well
    assert np.array_equal(fresh.get(Q), expected)
    fresh.slave.freeFMUstate(restored)
    fresh.close()


def test_reference_state_restores_its_time(models):
    inst = Driven(models / f"{REFERENCE_NATIVE}.fmu", "reference").initialize()
    for k in range(7):
        inst.step(k, H)
    state = inst.slave.getFMUstate()
    blob = inst.slave.serializeFMUstate(state)
    at_7 = inst.get(REF)
    assert at_7[0] == 0.5 * (6 * H + H)  # the line at the time after the last step
    inst.step(7, H)
    inst.slave.setFMUstate(state)
    assert np.array_equal(inst.get(REF), at_7)
    fresh = Driven(models / f"{REFERENCE_NATIVE}.fmu", "reference")
    restored = fresh.slave.deSerializeFMUstate(blob)
    fresh.slave.setFMUstate(restored)
    assert np.array_equal(fresh.get(REF), at_7)
    for each, s in ((inst, state), (fresh, restored)):
        each.slave.freeFMUstate(s)
        each.close()


def _forged(blob: bytes, offset: int, value: float) -> bytes:
    return blob[:offset] + struct.pack("<d", value) + blob[offset + 8:]


def _value_offset(inst, name: str) -> int:
    return VALUES_OFFSET + 8 * inst.vr[name]


FORGED = [  # (FMU, variable or "time" or "cut", forged value, reason logged)
    (ROBOT_NATIVE, "q[1]", math.nan, "state q[1] is not finite"),
    (ROBOT_NATIVE, "dq[3]", math.inf, "state dq[3] is not finite"),
    (ROBOT_NATIVE, "substeps", 0.0, "substeps = 0 must lie in [1, 10000]"),
    (ROBOT_NATIVE, "substeps", 1e9, "must lie in [1, 10000]"),
    (ROBOT_NATIVE, "integrator", 2.5, "integrator = 2.5 is not an fmi2Integer"),
    (ROBOT_NATIVE, "m1", -2.8, "m1 = -2.7999999999999998 must be > 0"),
    (ROBOT_NATIVE, "nu[2]", math.nan, "input nu[2] = nan is not finite"),
    (ROBOT_NATIVE, "time", math.inf, "time inf is not finite"),
    (ROBOT_NATIVE, "cut", 0.0, "bytes are not a serialized state of this model"),
    (REFERENCE_NATIVE, "shape", 3.0, "shape = 3 must be one of 1 (line), 2 (circle)"),
    (REFERENCE_NATIVE, "radius", 0.0, "radius = 0 must be > 0"),
    (REFERENCE_NATIVE, "time", math.nan, "time nan is not finite"),
]


@pytest.mark.parametrize("name,variable,value,reason", FORGED)
def test_forged_state_is_refused(models, name, variable, value, reason):
    inst = _warm_robot(models) if name == ROBOT_NATIVE else Driven(
        models / f"{name}.fmu", "reference").initialize()
    state = inst.slave.getFMUstate()
    blob = inst.slave.serializeFMUstate(state)
    names = Q if name == ROBOT_NATIVE else REF
    before = inst.get(names)
    if variable == "cut":
        bad = blob[:-8]
    else:
        offset = TIME_OFFSET if variable == "time" else _value_offset(inst, variable)
        bad = _forged(blob, offset, value)
    assert inst.status_of(inst.slave.deSerializeFMUstate, bad) == "error"
    assert any(reason in text for text in inst.errors()), inst.errors()
    assert np.array_equal(inst.get(names), before)   # unchanged and usable
    inst.step(5 if name == ROBOT_NATIVE else 0, H)
    inst.slave.freeFMUstate(state)
    inst.close()
