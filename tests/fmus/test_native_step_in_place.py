"""The native robot steps its state in place (MODEL_STEP_EXTRA: its sensor
history of 6006 doubles is too large to copy at every step), keeping only
what a step writes to restore it: a refused step leaves every byte of its
FMU state (fmi2SerializeFMUstate: the whole state, history included) as it
was, at the first step (the history's slot 0 written too) and later, with
and without a sensor delay, and the steps after it give the bytes of a
twin that never had one."""
import pytest

from hosts.fmu_driver import Driven

H = 1e-3
NU = [f"nu[{i}]" for i in range(1, 5)]
SENSORS = {"noise_q[1]": 1e-3, "noise_dq[2]": 1e-2, "quant_q[3]": 1e-4, "noise_seed": 5}


def robot(models, name, delay):
    """A native robot (RK4) with noisy, quantised sensors `delay` steps late."""
    inst = Driven(models / "OmniRobotNative.fmu", name).initialize(
        integrator=2, delay_steps=delay, **SENSORS)
    inst.set(NU, [1.0, 2.0, 3.0, 4.0])
    return inst


def state(inst) -> bytes:
    """The instance's whole FMU state, serialized."""
    handle = inst.slave.getFMUstate()
    blob = bytes(inst.slave.serializeFMUstate(handle))
    inst.slave.freeFMUstate(handle)
    return blob


@pytest.mark.parametrize("delay", [0, 4])
@pytest.mark.parametrize("refused_at", [0, 3])
def test_a_refused_step_leaves_every_byte_of_the_state(models, delay, refused_at):
    inst, twin = robot(models, "robot", delay), robot(models, "twin", delay)
    for k in range(refused_at):
        inst.step(k, H)
        twin.step(k, H)
    inst.get(["qm[1]"])  # the outputs at t computed, as a step computes them first
    before = state(inst)
    assert inst.status_of(inst.slave.doStep, refused_at * H, 1e300) == "error"
    assert inst.errors()[-1].endswith("is kept"), inst.log
    assert state(inst) == before
    for k in range(refused_at, refused_at + 2 * delay + 3):
        inst.step(k, H)
        twin.step(k, H)
        assert state(inst) == state(twin)
    assert state(inst) != before
    inst.close()
    twin.close()
