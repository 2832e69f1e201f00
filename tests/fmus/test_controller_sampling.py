"""The controllers' sample period `sample_steps` N (issue 20, item 3): a
discrete-time MGSTA of period T = N h_c with a zero-order hold, in both
controller FMUs. N = 1 (the default) is the controller of before, bit for
bit; with N > 1 nu, u, s are piecewise constant over N steps and equal at
each sample the law on that instant's inputs and v_j, and v_{j+1} = v_j +
T (-k2 phi2(s_j)), recomputed here from the recorded inputs with
mgsta_cosim.equations; both twins agree bit for bit (recorded inputs and
the closed loop under the Gauss-Seidel master); bad N and an implicit h
other than N h_c are refused with a reason."""
import csv
import math
from pathlib import Path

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
HELD = slice(0, OUTPUTS.index("v[1]"))           # nu, u, s
REFERENCE = Path(__file__).parent / "data" / "paper_controller_reference.csv"


def sl(name):
    return slice(OUTPUTS.index(f"{name}[1]"), OUTPUTS.index(f"{name}[{OUTPUT_VECTORS[name]}]") + 1)


def drive(fmu, inputs, **start):
    """Outputs and iterations (ALL order) at t_k = k H, inputs row k set at t_k."""
    return fmu_driver.drive(fmu, inputs, H, start, names=ALL, strict=True)


def law(row, v):
    """nu, u, s (HELD order) of the explicit law on inputs `row` and state v."""
    out = mgsta.control(row[0:3], row[3:6], row[6:9], row[9:12], v, PAR)
    return np.concatenate([out.nu, out.u, out.s])


def expected_sampled(inputs, n):
    """nu, u, s and v (OUTPUTS order) of the sampled explicit law at every t_k,
    recomputed independently from the inputs: sample at k = j n, hold
    until k = (j + 1) n, v_{j+1} = v_j + n H (-k2 phi2(s_j)) from t_{jn+1} on."""
    rows, held, v = [], None, np.zeros(3)
    for k, row in enumerate(inputs):
        if k % n == 0:
            held = law(row, v)
            rows.append(np.concatenate([held, v]))
            v = v + (n * H) * mgsta.integrator_rate(held[7:10], PAR)
        else:
            rows.append(np.concatenate([held, v]))
    return np.array(rows)


def reference_segments():
    """The recorded paper run of before (see data/README.md): (inputs, outputs)
    of its rows 0..299 and 9700..9999."""
    with open(REFERENCE, newline="") as f:
        rows = csv.reader(line for line in f if not line.startswith("#"))
        assert next(rows) == ["row", *INPUTS, *OUTPUTS]
        data = np.array([[float(x) for x in row] for row in rows])
    first, second = data[data[:, 0] < 5000, 1:], data[data[:, 0] >= 5000, 1:]
    return [(part[:, :len(INPUTS)], part[:, len(INPUTS):]) for part in (first, second)]


@pytest.fixture(scope="module")
def recorded(models):
    """Controller inputs of 0.5 s of the paper run (INPUTS order)."""
    run = study.run(models, "paper", stop_time=0.5, step=H, controller="python")
    assert run.error is None
    return np.stack([run.data[f"controller.{n}"] for n in INPUTS], axis=1)


@pytest.mark.slow
@pytest.mark.parametrize("fmu", CONTROLLERS)
def test_n_one_gives_the_paper_run_of_before_bit_for_bit(models, fmu):
    """(a) sample_steps = 1, set or left at its default: the outputs recorded
    on the paper run before the parameter existed, exactly."""
    for inputs, outputs in reference_segments():
        v0 = {f"v0[{i + 1}]": outputs[0, sl("v")][i] for i in range(3)}
        for start in ({}, {"sample_steps": 1}):
            got = drive(models / fmu, inputs, **v0, **start)
            assert np.array_equal(got[:, :len(OUTPUTS)], outputs)


@pytest.mark.slow
@pytest.mark.parametrize("fmu", CONTROLLERS)
def test_n_four_holds_and_samples_the_law(models, recorded, fmu):
    """(b) N = 4: nu, u, s piecewise constant over 4 steps, at each sample the
    law on that instant's inputs and v_j; v advances once per period."""
    got = drive(models / fmu, recorded, sample_steps=4)
    expected = expected_sampled(recorded, 4)
    assert np.array_equal(got[:, :len(OUTPUTS)], expected)
    assert not np.any(got[:, -1])                               # explicit: no iterations
    blocks = got[:len(got) // 4 * 4, HELD].reshape(-1, 4, HELD.stop)
    assert np.array_equal(blocks, np.repeat(blocks[:, :1], 4, axis=1))   # held 4 steps
    assert not np.array_equal(blocks[1:, 0], blocks[:-1, 0])    # and sampled anew
    # the hold is real: between samples the law on the current inputs differs
    live = [law(recorded[k], got[k, sl("v")]) for k in range(1, 40) if k % 4]
    assert all(not np.array_equal(y, got[k, HELD])
               for y, k in zip(live, [k for k in range(1, 40) if k % 4]))
    unsampled = drive(models / fmu, recorded[:40])                 # N = 1: another law
    assert not np.array_equal(unsampled[:, HELD], got[:40, HELD])


@pytest.mark.parametrize("fmu", CONTROLLERS)
def test_v_after_a_sample_period_is_explicit_euler_over_t(models, fmu):
    """(c) one period of N = 4 at constant inputs: v = v0 + T (-k2 phi2(s_0)),
    T = 4 h, phi2 written out from (eq:ST2); v then stays until the next
    sample, where u is the law on the inputs and that v."""
    v0 = [0.3, -0.1, 0.2]
    inst = Driven(models / fmu).initialize(
        sample_steps=4, **{f"v0[{i + 1}]": v0[i] for i in range(3)})
    inst.set(INPUTS, X)
    first = inst.get(ALL)
    vs = []
    for k in range(4):
        inst.step(k, H)
        vs.append(inst.get(ALL))
    inst.close()
    s = np.array(X[0:3]) * np.array(PAR.Theta) - np.array(X[6:9]) * np.array(PAR.Theta) \
        + np.array(X[3:6]) - np.array(X[9:12])
    np.testing.assert_allclose(first[sl("s")], s, rtol=1e-15, atol=1e-16)
    r = math.sqrt(float(s @ s)) ** -PAR.p
    phi2 = (PAR.alpha * (1 - PAR.p) * r + PAR.beta) * (PAR.alpha * r + PAR.beta) * s
    T = 4 * H
    v1 = np.array(v0) - T * PAR.k2 * phi2
    for row in vs:
        np.testing.assert_allclose(row[sl("v")], v1, rtol=1e-14)
        assert np.array_equal(row[sl("v")], vs[0][sl("v")])     # once per period
    assert np.array_equal(vs[0][sl("v")],
                          mgsta.sampled_integrator_step(np.array(v0), first[sl("s")], T, PAR))
    for row in vs[:3]:
        assert np.array_equal(row[:len(OUTPUTS)][HELD], first[HELD])  # held
    assert np.array_equal(vs[3][HELD], law(np.array(X), vs[3][sl("v")]))  # k = 4: sampled


@pytest.mark.parametrize("fmu", CONTROLLERS)
def test_hold_ignores_input_changes_until_the_next_sample(models, fmu):
    inst = Driven(models / fmu).initialize(sample_steps=3)
    inst.set(INPUTS, X)
    sampled = inst.get(ALL)
    inst.step(0, H)
    inst.set(INPUTS, Y)
    assert np.array_equal(inst.get(ALL)[HELD], sampled[HELD])
    inst.step(1, H)
    assert np.array_equal(inst.get(ALL)[HELD], sampled[HELD])
    inst.step(2, H)
    now = inst.get(ALL)
    assert np.array_equal(now[HELD], law(np.array(Y), now[sl("v")]))
    inst.close()


@pytest.mark.parametrize("fmu", CONTROLLERS)
def test_fmu_state_keeps_the_phase_and_the_held_outputs(models, fmu):
    inst = Driven(models / fmu).initialize(sample_steps=5)
    inst.set(INPUTS, X)
    for k in range(7):                                           # phase 2 of 5
        inst.step(k, H)
    inst.set(INPUTS, Y)
    state = inst.slave.getFMUstate()
    blob = inst.slave.serializeFMUstate(state)
    before = inst.get(ALL)
    after = []
    for k in range(7, 11):
        inst.step(k, H)
        after.append(inst.get(ALL))
    inst.slave.setFMUstate(state)
    inst.slave.freeFMUstate(state)
    np.testing.assert_array_equal(inst.get(ALL), before)
    inst.close()
    fresh = Driven(models / fmu)
    restored = fresh.slave.deSerializeFMUstate(blob)
    fresh.slave.setFMUstate(restored)
    fresh.slave.freeFMUstate(restored)
    assert fresh.get_integer(["sample_steps"]) == [5]
    np.testing.assert_array_equal(fresh.get(ALL), before)
    for k, expected in zip(range(7, 11), after):
        fresh.step(k, H)
        np.testing.assert_array_equal(fresh.get(ALL), expected)
    fresh.close()
    assert np.array_equal(after[0][HELD], before[HELD])          # k = 8 still held
    assert not np.array_equal(after[2][HELD], before[HELD])      # k = 10 sampled (Y)


@pytest.mark.slow
@pytest.mark.parametrize("mode", [im.IMPLICIT, im.IMPLICIT_D])
def test_sampled_implicit_modes_step_at_h_equal_n_hc(models, recorded, mode):
    """Implicit with N = 4, h = 4 h_c: the implicit step of period h at each
    sample, held in between; the twins agree bit for bit."""
    n, period = 4, 4 * H
    out = {fmu: drive(models / fmu, recorded[:200], sample_steps=n, discretization=mode,
                      h=period) for fmu in CONTROLLERS}
    assert out[CONTROLLERS[0]].tobytes() == out[CONTROLLERS[1]].tobytes()
    got, v, prediction = out[CONTROLLERS[0]], np.zeros(3), None
    for k, row in enumerate(recorded[:200]):
        if k % n == 0:
            q, dq, qd, dqd = row[0:3], row[3:6], row[6:9], row[9:12]
            s = mgsta.sliding_variable(q, dq, qd, dqd, PAR.Theta)
            step = im.implicit_step(s, v, prediction, q[2], period, PAR, mode)
            held = np.concatenate([mgsta.voltages(step.u, PAR), step.u, s, [step.iterations]])
            np.testing.assert_array_equal(got[k, sl("v")], v)
            v, prediction = step.v_next, step.p_next
        else:
            np.testing.assert_array_equal(got[k, sl("v")], v)
        np.testing.assert_array_equal(np.delete(got[k], sl("v")), held)


@pytest.mark.slow
def test_twins_agree_bit_for_bit_on_the_closed_loop_with_n_five(models):
    """(d) the paper closed loop (2 s) with controller.sample_steps = 5 under
    the Gauss-Seidel master: native = python in every column; the
    controller sees that instant's plant and reference outputs (feedthrough
    ordered as declared) and samples them at k = 5 j."""
    runs = {fmus: study.run(models, "paper", stop_time=2.0, step=H, fmus=fmus,
                            start_values={"controller.sample_steps": 5})
            for fmus in ("native", "python")}
    native, python = runs["native"].data, runs["python"].data
    assert runs["native"].error is None and runs["python"].error is None
    assert native.dtype.names == python.dtype.names
    for name in native.dtype.names:
        assert np.array_equal(native[name], python[name]), name
    for i in (1, 2, 3):
        assert np.array_equal(native[f"controller.q[{i}]"], native[f"robot.q[{i}]"])
        assert np.array_equal(native[f"controller.qd[{i}]"], native[f"reference.qd[{i}]"])
    for i in (1, 2, 3, 4):
        assert np.array_equal(native[f"robot.nu[{i}]"], native[f"controller.nu[{i}]"])
    inputs = np.stack([native[f"controller.{n}"] for n in INPUTS], axis=1)
    outputs = np.stack([native[f"controller.{n}"] for n in OUTPUTS], axis=1)
    assert np.array_equal(outputs, expected_sampled(inputs, 5))
    default = study.run(models, "paper", stop_time=2.0, step=H, fmus="native").data
    assert not np.array_equal(default["controller.u[1]"], native["controller.u[1]"])


@pytest.mark.parametrize("fmu", CONTROLLERS)
def test_sample_steps_is_a_unitless_integer_count_with_declared_feedthrough(models, fmu):
    inst = Driven(models / fmu)
    [var] = [v for v in inst.md.modelVariables if v.name == "sample_steps"]
    assert (var.type, var.causality, var.variability, var.start) == (
        "Integer", "parameter", "fixed", "1")
    assert "a count" in var.description and var.unit is None
    index = {v.name: i for i, v in enumerate(inst.md.modelVariables, start=1)}
    for out in inst.md.outputs:
        if out.variable.name.split("[")[0] in ("nu", "u", "s"):
            deps = sorted(index[d.name] for d in out.dependencies)
            assert deps == sorted(index[n] for n in INPUTS), out.variable.name
    inst.close()


MESSAGE = "must lie in [1, 1000000]"


@pytest.mark.parametrize("value", [0, -1, 1000001, 2147483647, -2147483648])
def test_bad_sample_steps_is_refused_with_the_same_reason(models, value):
    """(e) N < 1 or absurdly large: fmi2Error, N kept at 1, the same logged
    reason from both twins."""
    reasons = []
    for fmu in CONTROLLERS:
        inst = Driven(models / fmu)
        status = inst.status_of(inst.slave.setInteger, [inst.vr["sample_steps"]], [value])
        assert status == "error"
        assert inst.get_integer(["sample_steps"]) == [1]
        [message] = [e for e in inst.errors() if "sample_steps = " in e]
        reasons.append(message)
        inst.close()
    assert reasons[0] == reasons[1] == f"sample_steps = {value} {MESSAGE}"


@pytest.mark.parametrize("fmu", CONTROLLERS)
@pytest.mark.parametrize("mode", [im.IMPLICIT, im.IMPLICIT_D])
def test_implicit_h_must_equal_n_times_the_communication_step(models, fmu, mode):
    """(e) implicit with N = 4: h = 1e-3 = h_c is refused at doStep (h must be
    N h_c), the state kept; h = 4e-3 with h_c = 1e-3 steps."""
    inst = Driven(models / fmu).initialize(sample_steps=4, discretization=mode, h=H)
    inst.set(INPUTS, X)
    before = inst.get(ALL)
    assert inst.status_of(inst.slave.doStep, 0.0, H) == "error"
    assert any("communicationStepSize" in e and "sample_steps" in e and "differs from h" in e
               for e in inst.errors()), inst.log
    np.testing.assert_array_equal(inst.get(ALL), before)
    assert inst.status_of(inst.slave.doStep, 0.0, H / 4) == "ok"       # 4 x 0.25 ms = h
    inst.close()
    inst = Driven(models / fmu).initialize(sample_steps=4, discretization=mode, h=4 * H)
    inst.set(INPUTS, X)
    for k in range(5):
        assert inst.status_of(inst.slave.doStep, k * H, H) == "ok"
    assert inst.status_of(inst.slave.doStep, 5 * H, 2 * H) == "error"   # mid-period too
    inst.close()
