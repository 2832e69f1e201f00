"""FMU state of the pythonfmu plant and reference (issue 22, item 5): all
six FMUs declare canGetAndSetFMUstate and canSerializeFMUstate, and for
the plant and the reference the continuation from a restored (or
deserialized, in a fresh instance) state is bit for bit the native
twin's continuation from its own state."""
import fmpy
import numpy as np
import pytest

from hosts.fmu_driver import Driven
from mgsta_cosim.fmus import (CONTROLLER, CONTROLLER_NATIVE, REFERENCE, REFERENCE_NATIVE, ROBOT,
                              ROBOT_NATIVE)

H = 1e-3
Q = [f"{v}[{i}]" for v in ("q", "dq", "qm", "dqm") for i in (1, 2, 3)]
NU = [f"nu[{j}]" for j in range(1, 5)]
REF = [f"{v}[{i}]" for v in ("qd", "dqd") for i in (1, 2, 3)]
ROBOT_SET = {"q0[3]": 0.3, "dq0[1]": 0.2, "integrator": 2, "substeps": 3, "delay_steps": 2,
             "noise_q[1]": 1e-3, "noise_dq[3]": 1e-2, "quant_q[2]": 1e-4}
CIRCLE = {"shape": 2, "radius": 0.7, "omega": 1.3}


@pytest.mark.parametrize("name", [ROBOT, CONTROLLER, REFERENCE, ROBOT_NATIVE, CONTROLLER_NATIVE,
                                  REFERENCE_NATIVE])
def test_every_fmu_declares_its_state(models, name):
    cs = fmpy.read_model_description(str(models / f"{name}.fmu")).coSimulation
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate


def _voltages(k):
    return [5.0 * np.sin(0.7 * k), -1.0 + 0.1 * k, 3.0, 2.0 * np.cos(k)]


def _three_ways(fmu, label, warm, run):
    """Rows of `run` from the state `warm` leaves, three ways: straight on,
    restored in the same instance, deserialized into a fresh one."""
    inst = warm(Driven(fmu, label))
    state = inst.slave.getFMUstate()
    blob = inst.slave.serializeFMUstate(state)
    straight = run(inst)
    inst.slave.setFMUstate(state)
    restored = run(inst)
    fresh = Driven(fmu, f"{label}_fresh")
    fresh_state = fresh.slave.deSerializeFMUstate(blob)
    fresh.slave.setFMUstate(fresh_state)
    deserialized = run(fresh)
    assert inst.errors() == [] and fresh.errors() == []
    for each, s in ((inst, state), (fresh, fresh_state)):
        each.slave.freeFMUstate(s)
        each.close()
    return straight, restored, deserialized


def _warm_robot(inst):
    inst.initialize(**ROBOT_SET)
    for k in range(6):
        inst.set(NU, _voltages(k))
        inst.step(k, H)
    return inst


def _run_robot(inst):
    rows = []
    for k in range(6, 14):
        inst.set(NU, _voltages(k))
        inst.step(k, H)
        rows.append(inst.get(Q))
    return np.array(rows)


def _warm_reference(inst):
    inst.initialize(**CIRCLE)
    for k in range(7):
        inst.step(k, H)
    return inst


def _run_reference(inst):
    rows = [inst.get(REF)]   # first: the restored clock's point (t = 7 ms)
    for k in range(7, 12):
        inst.step(k, H)
        rows.append(inst.get(REF))
    return np.array(rows)


@pytest.mark.parametrize("python,native,label,warm,run", [
    (ROBOT, ROBOT_NATIVE, "robot", _warm_robot, _run_robot),
    (REFERENCE, REFERENCE_NATIVE, "reference", _warm_reference, _run_reference)])
def test_state_continues_as_the_native_twin(models, python, native, label, warm, run):
    ways = [rows for name in (python, native)
            for rows in _three_ways(models / f"{name}.fmu", label, warm, run)]
    for rows in ways:   # bit for bit (the plant's noise and delay included)
        assert np.array_equal(rows, ways[3])
