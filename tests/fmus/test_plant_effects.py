"""The payload and the actuator fault (issue 11) in both plant FMUs,
OmniRobot.fmu and OmniRobotNative.fmu, driven call by call:

- a constant push from rest with no friction follows the closed form
  x'' = gain (E nu)_x / M11, M11 with payload_mass from the first step
  whose start time t_k >= payload_time (the old M11 before);
- a wheel at effectiveness 0 equals that wheel's nu_i = 0, effectiveness
  0.5 equals nu_i halved, from the first step with t_k >= fault_time;
- bad values are fmi2Error with the same logged reason in both, the old
  value kept; the edges of the ranges are accepted;
- the native and pythonfmu plants agree open loop on recorded voltages
  with the effects on (the tolerance of test_native_twins_equivalence.py);
- the native plant's constant cache: a parameter set after fmi2Reset
  takes effect, a forged cache in a serialized state is refused.
"""
import ctypes
import math
import struct

import numpy as np
import pytest

from hosts.c_host import model_library
from hosts.fmu_driver import Driven
from mgsta_cosim import study
from mgsta_cosim.equations import robot
from mgsta_cosim.fmus import ROBOT_NATIVE

PLANTS = ["OmniRobot", ROBOT_NATIVE]
H = 1e-3
Q = [f"{v}[{i}]" for v in ("q", "dq") for i in (1, 2, 3)]
NU = [f"nu[{j}]" for j in range(1, 5)]
EFF = [f"effectiveness[{j}]" for j in range(1, 5)]
PAR = robot.RobotParameters()
GAIN = PAR.ka * PAR.re / PAR.ra                                      # N m / V
M11 = PAR.m1 + 4 * PAR.m2 + 4 * (PAR.J2 + PAR.Jm * PAR.re ** 2) / PAR.r ** 2  # kg
PUSH_X = list(robot.wheel_pinv(PAR.L, PAR.r) @ np.array([1.0, 0.0, 0.0]))  # (E nu)_x = 1/m V
FRICTIONLESS = {f"{n}[{i}]": 0.0 for n in ("fv", "fd") for i in (1, 2, 3)}


def drive(fmu, parameters: dict, voltages, integers=None) -> np.ndarray:
    """q, dq at t_0..t_N of the plant `fmu` with `parameters` (Reals) and
    `integers` set before initialization, fed row k of `voltages` over the
    step from t_k = k H."""
    inst = Driven(fmu, "robot").initialize(**parameters, **(integers or {}))
    rows = [inst.get(Q)]
    for k, row in enumerate(voltages):
        inst.set(NU, row)
        inst.step(k, H)
        rows.append(inst.get(Q))
    assert inst.errors() == []
    inst.close()
    return np.array(rows)


def _euler_push(a_of_step, n: int) -> tuple[float, float]:
    """x, x' after n explicit-Euler steps from rest, the acceleration of
    step k being a_of_step(k): x' sums h a_k, x sums h x'_k."""
    x = dx = 0.0
    for k in range(n):
        x, dx = x + H * dx, dx + H * a_of_step(k)
    return x, dx


@pytest.mark.parametrize("plant", PLANTS)
@pytest.mark.parametrize("nudge", [False, True])
def test_payload_switches_the_mass_at_the_documented_step(models, plant, nudge):
    """payload_time = t_40 = 40 h: steps 0..39 push the Table I mass, steps
    40.. the loaded one; one ulp later the switch moves to step 41."""
    n, mp, ks = 80, 1.4, 40
    tp = ks * H if not nudge else math.nextafter(ks * H, math.inf)
    first = ks + nudge
    parameters = {**FRICTIONLESS, "payload_mass": mp, "payload_inertia": 0.02, "payload_time": tp}
    rows = drive(models / f"{plant}.fmu", parameters, [PUSH_X] * n)
    x, dx = _euler_push(lambda k: GAIN / (M11 if k < first else M11 + mp), n)
    assert rows[-1, 0] == pytest.approx(x, rel=1e-12)
    assert rows[-1, 3] == pytest.approx(dx, rel=1e-12)
    unloaded = drive(models / f"{plant}.fmu", FRICTIONLESS, [PUSH_X] * n)
    assert np.array_equal(rows[:first + 1], unloaded[:first + 1])   # identical until the switch
    assert rows[first + 1, 3] < unloaded[first + 1, 3]


def _voltages(n: int, seed: int = 3) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-12, 12, size=(n, 4))


@pytest.mark.parametrize("plant", PLANTS)
def test_dead_and_half_wheels_equal_their_reduced_voltages(models, plant):
    """From fault_time = t_30 on: effectiveness 0 on wheel 2 = nu_2 set to 0,
    effectiveness 0.5 on wheel 4 = nu_4 halved (the plant turns and rubs:
    full equations, RK4 in 3 substeps)."""
    n, kf = 120, 30
    nu = _voltages(n)
    fmu = models / f"{plant}.fmu"
    ints = {"integrator": 2, "substeps": 3}
    faulty = drive(fmu, {"effectiveness[2]": 0.0, "effectiveness[4]": 0.5, "fault_time": kf * H},
                   nu, ints)
    reduced = nu.copy()
    reduced[kf:, 1] = 0.0
    reduced[kf:, 3] = nu[kf:, 3] * 0.5
    assert np.array_equal(faulty, drive(fmu, {}, reduced, ints))
    assert not np.array_equal(faulty, drive(fmu, {}, nu, ints))
    assert abs(faulty[-1, 2]) > 1e-3  # the heading moved: R(theta) and Coriolis in play


NAN, INF = math.nan, math.inf
BAD = [("payload_mass", -1.0, "must be >= 0"), ("payload_mass", NAN, "is not finite"),
       ("payload_mass", INF, "is not finite"), ("payload_inertia", -1e-9, "must be >= 0"),
       ("payload_inertia", -INF, "is not finite"), ("payload_time", NAN, "is not finite"),
       ("payload_time", INF, "is not finite"), ("effectiveness[1]", 1.5, "must lie in [0, 1]"),
       ("effectiveness[2]", -0.1, "must lie in [0, 1]"),
       ("effectiveness[3]", NAN, "is not finite"), ("effectiveness[4]", INF, "is not finite"),
       ("effectiveness[4]", 1.0000000000000002, "must lie in [0, 1]"),
       ("fault_time", -INF, "is not finite"), ("fault_time", NAN, "is not finite")]


@pytest.mark.parametrize("name,value,reason", BAD)
def test_bad_effect_parameter_is_refused_with_the_same_reason(models, name, value, reason):
    """fmi2Error, the value kept, the reason `<name> = <value> <reason>` logged
    by both plants."""
    for plant in PLANTS:
        inst = Driven(models / f"{plant}.fmu", "robot")
        before = list(inst.get([name]))
        assert inst.status_of(inst.set, [name], [value]) == "error", plant
        assert list(inst.get([name])) == before, plant
        [message] = [text for text in inst.errors() if text.startswith(f"{name} = ")]
        assert message.endswith(f" {reason}"), (plant, message)
        inst.slave.setupExperiment(startTime=0.0)     # still usable
        inst.slave.enterInitializationMode()
        inst.slave.exitInitializationMode()
        inst.step(0, H)
        inst.close()


@pytest.mark.parametrize("name,value", [("payload_mass", 0.0), ("payload_inertia", 0.0),
                                        ("payload_time", -5.0), ("effectiveness[1]", 0.0),
                                        ("effectiveness[3]", 1.0), ("fault_time", 1e9)])
def test_edge_effect_values_are_accepted(models, name, value):
    for plant in PLANTS:
        inst = Driven(models / f"{plant}.fmu", "robot")
        assert inst.status_of(inst.set, [name], [value]) == "ok", plant
        assert list(inst.get([name])) == [value]
        inst.close()


def test_defaults_are_no_payload_and_healthy_wheels(models):
    for plant in PLANTS:
        inst = Driven(models / f"{plant}.fmu", "robot").initialize()
        assert list(inst.get(["payload_mass", "payload_inertia", "payload_time", "fault_time"])) \
            == [0.0, 0.0, 0.0, 0.0]
        assert list(inst.get(EFF)) == [1.0] * 4
        inst.close()


TABLE_I = ("m1", "m2", "J1", "J2", "J3", "L", "l1", "l2", "r", "Jm", "ka", "ra", "re")


def _flat(k: robot.RobotConstants) -> list:
    """A RobotConstants in the C struct's order (38 doubles)."""
    return [*k.M.ravel(), *k.Minv.ravel(), *k.E.ravel(), k.gain, k.coriolis, *k.fv, *k.fd]


def test_native_switched_constants_equal_python_bit_for_bit(models, tmp_path):
    """robot_switched_constants (C) against robot.switched_constants on
    Table I with a payload and on 200 random plants and effects."""
    library = model_library(models / f"{ROBOT_NATIVE}.fmu", tmp_path)
    rng = np.random.default_rng(12)
    for i in range(201):
        par = PAR if i == 0 else robot.RobotParameters(
            **{n: getattr(PAR, n) * rng.uniform(0.3, 3.0) for n in TABLE_I},
            fv=tuple(rng.uniform(0, 1e-3, 3)), fd=tuple(rng.uniform(0, 1e-3, 3)))
        fx = robot.PlantEffects(payload_mass=rng.uniform(0, 3), payload_inertia=rng.uniform(0, 0.1),
                                payload_time=rng.uniform(-1, 10),
                                effectiveness=tuple(rng.uniform(0, 1, 4)),
                                fault_time=rng.uniform(-1, 10))
        values = [getattr(par, n) for n in TABLE_I] + [*par.fv, *par.fd]
        effects = [fx.payload_mass, fx.payload_inertia, fx.payload_time, *fx.effectiveness,
                   fx.fault_time]
        out = (ctypes.c_double * 82)()
        library.robot_switched_constants((ctypes.c_double * 19)(*values),
                                         (ctypes.c_double * 8)(*effects), out)
        sc = robot.switched_constants(par, fx)
        expected = (_flat(sc.unloaded) + _flat(sc.loaded)
                    + [sc.payload_time, *sc.effectiveness, sc.fault_time])
        assert np.array(out[:]).tobytes() == np.array(expected).tobytes(), i


@pytest.fixture(scope="module")
def recorded_voltages(models):
    run = study.run(models, "disturbed", stop_time=6.0, step=H, fmus="native")
    assert run.error is None
    return np.stack([run.data[f"robot.{n}"] for n in NU], axis=1)[:-1]


EFFECTS = {"payload_mass": 1.4, "payload_inertia": 0.03, "payload_time": 2.5,
           "effectiveness[2]": 0.6, "effectiveness[3]": 0.85, "fault_time": 1.2,
           "w_amp[1]": 0.5, "w_amp[2]": 0.5, "w_amp[3]": 0.05, "w_freq[1]": 1.0,
           "w_freq[2]": 1.0, "w_freq[3]": 2.0, "w_phase[2]": math.pi / 2}


@pytest.mark.parametrize("integrator,substeps", [(1, 1), (2, 4)])
@pytest.mark.slow
def test_native_and_python_plants_agree_with_the_effects_on(models, recorded_voltages,
                                                          integrator, substeps):
    ints = {"integrator": integrator, "substeps": substeps}
    python = drive(models / "OmniRobot.fmu", EFFECTS, recorded_voltages, ints)
    native = drive(models / f"{ROBOT_NATIVE}.fmu", EFFECTS, recorded_voltages, ints)
    healthy = drive(models / f"{ROBOT_NATIVE}.fmu", {}, recorded_voltages, ints)
    assert np.max(np.abs(native[-1] - healthy[-1])) > 1e-2  # the effects changed the motion
    for part in (slice(0, 3), slice(3, 6)):
        scale = max(1.0, float(np.max(np.abs(python[:, part]))))
        assert np.max(np.abs(native[:, part] - python[:, part])) <= 1e-13 * scale


@pytest.mark.parametrize("plant", PLANTS)
def test_effect_set_after_reset_takes_effect(models, plant):
    """Steps with the healthy plant, fmi2Reset, then a payload: the loaded
    mass from the start (the native plant recomputes its cached constants)."""
    inst = Driven(models / f"{plant}.fmu", "robot")
    inst.initialize(**FRICTIONLESS)
    inst.set(NU, PUSH_X)
    inst.step(0, H)
    assert inst.get(["dq[1]"])[0] == pytest.approx(H * GAIN / M11, rel=1e-13)
    inst.slave.reset()
    inst.initialize(**FRICTIONLESS, payload_mass=2.8)
    inst.set(NU, PUSH_X)
    inst.step(0, H)
    assert inst.get(["dq[1]"])[0] == pytest.approx(H * GAIN / (M11 + 2.8), rel=1e-13)
    inst.close()


VALUES_OFFSET = 32  # ModelState: magic[8], mode, outputs_valid, start_time, time, values[]


def _stepped_native_state(models):
    inst = Driven(models / f"{ROBOT_NATIVE}.fmu", "robot")
    inst.initialize(payload_mass=1.0, payload_time=0.0)
    inst.set(NU, [5.0, -1.0, 3.0, 2.0])
    for k in range(3):
        inst.step(k, H)
    state = inst.slave.getFMUstate()
    blob = bytearray(inst.slave.serializeFMUstate(state))
    inst.slave.freeFMUstate(state)
    return inst, blob


@pytest.mark.parametrize("where,value,reason", [
    (1 + 0, 99.0, "the cached plant constants are not those of the parameters"),    # M[0][0]
    (1 + 9, 1e-3, "the cached plant constants are not those of the parameters"),    # Minv[0][0]
    (1 + 38 + 9, 0.0, "the cached plant constants are not those of the parameters"),  # loaded Minv
    (1 + 76, 1e9, "the cached plant constants are not those of the parameters"),    # payload_time
    (0, 0.5, "the plant constants' cache flag is neither 0 nor 1")])
def test_forged_constant_cache_is_refused(models, where, value, reason):
    """A serialized state whose cached constants (extra[1..]) or flag
    (extra[0]) do not follow from its parameters is refused with the reason;
    the instance is unchanged and steps on."""
    inst, blob = _stepped_native_state(models)
    n_variables = len(inst.md.modelVariables)
    extra = VALUES_OFFSET + 8 * n_variables
    before = inst.get(Q)
    forged = bytearray(blob)
    struct.pack_into("<d", forged, extra + 8 * where, value)
    assert forged != blob
    assert inst.status_of(inst.slave.deSerializeFMUstate, bytes(forged)) == "error"
    assert any(reason in text for text in inst.errors()), inst.errors()
    assert np.array_equal(inst.get(Q), before)
    inst.step(3, H)
    inst.close()


def test_state_with_a_cleared_cache_restores_and_recomputes(models):
    """Flag 0 (a state saved before the first step, or cleared): the
    constants are recomputed, the step equals the uncached one."""
    inst, blob = _stepped_native_state(models)
    extra = VALUES_OFFSET + 8 * len(inst.md.modelVariables)
    inst.step(3, H)
    expected = inst.get(Q)
    cleared = bytearray(blob)
    struct.pack_into("<d", cleared, extra, 0.0)
    for i in range(1, 1 + 2 * 38 + 6):
        struct.pack_into("<d", cleared, extra + 8 * i, 0.0)
    state = inst.slave.deSerializeFMUstate(bytes(cleared))
    inst.slave.setFMUstate(state)
    inst.step(3, H)
    assert np.array_equal(inst.get(Q), expected)
    inst.slave.freeFMUstate(state)
    inst.close()
