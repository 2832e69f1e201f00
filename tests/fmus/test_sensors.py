"""The plant's sensors and voltage saturation (issue 20) in both plant
FMUs, OmniRobot.fmu and OmniRobotNative.fmu, driven call by call, and in
the closed loop:

- open loop: qm at point k equals quantize(q at k - d) (q at 0 while
  k < d), the noise is sigma gauss(seed, k, channel) on the true state,
  the same bits in both plants, whenever and however often it is read;
- saturation: a large constant input gives nu_applied = +-nu_max exactly,
  nu_applied = clip(nu) effectiveness, and the motion equals that of the
  unlimited plant fed the clipped voltages;
- FMU states carry the measurement history; the native plant refuses a
  forged step count;
- the closed loop with noise, quantization, delay and saturation all on:
  the native and pythonfmu FMUs give the same CSV bit for bit, and a
  saturated run keeps |nu_applied| <= nu_max.
"""
import math
import struct

import numpy as np
import pytest

from hosts.fmu_driver import Driven
from mgsta_cosim import study
from mgsta_cosim.equations import sensors
from mgsta_cosim.fmus import ROBOT_NATIVE

PLANTS = ["OmniRobot", ROBOT_NATIVE]
H = 1e-3
Q = [f"{v}[{i}]" for v in ("q", "dq") for i in (1, 2, 3)]
QM = [f"{v}m[{i}]" for v in ("q", "dq") for i in (1, 2, 3)]
NU = [f"nu[{j}]" for j in range(1, 5)]
APPLIED = [f"nu_applied[{j}]" for j in range(1, 5)]


def _voltages(n: int, seed: int = 3, size: float = 12.0) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-size, size, size=(n, 4))


def drive(fmu, values: dict, voltages, names=Q + QM + APPLIED, read=lambda k: True):
    """The variables `names` at t_0..t_N (a row of NaN where `read(k)` is
    False) of the plant `fmu` with the start `values`, fed row k of
    `voltages` over the step from t_k = k H (set before row k is read)."""
    inst = Driven(fmu, "robot").initialize(**values)
    rows = []
    for k, row in enumerate(voltages):
        inst.set(NU, row)
        rows.append(inst.get(names) if read(k) else np.full(len(names), math.nan))
        inst.step(k, H)
    rows.append(inst.get(names))
    assert inst.errors() == []
    inst.close()
    return np.array(rows)


QUANT = {"quant_q[1]": 1e-4, "quant_q[2]": 2e-4, "quant_q[3]": 1e-3,
         "quant_dq[1]": 1e-3, "quant_dq[2]": 1e-3, "quant_dq[3]": 1e-2}
STEPS = np.array([1e-4, 2e-4, 1e-3, 1e-3, 1e-3, 1e-2])


@pytest.mark.parametrize("plant", PLANTS)
@pytest.mark.parametrize("d", [0, 1, 7])
def test_quantized_delayed_report_closed_form(models, plant, d):
    """qm at k = step floor(q_{max(k-d,0)} / step + 0.5) per channel."""
    rows = drive(models / f"{plant}.fmu", {**QUANT, "delay_steps": d}, _voltages(60))
    q, qm = rows[:, :6], rows[:, 6:12]
    source = q[[max(k - d, 0) for k in range(len(q))]]
    assert np.array_equal(qm, STEPS * np.floor(source / STEPS + 0.5))
    assert np.max(np.abs(q[-1])) > 1e-3 and not np.array_equal(qm, q)


NOISE = {"noise_q[1]": 1e-4, "noise_q[2]": 2e-4, "noise_q[3]": 1e-3,
         "noise_dq[1]": 1e-3, "noise_dq[2]": 2e-3, "noise_dq[3]": 1e-2, "noise_seed": 42}
SIGMA = np.array([1e-4, 2e-4, 1e-3, 1e-3, 2e-3, 1e-2])


@pytest.mark.parametrize("plant", PLANTS)
def test_noise_is_sigma_gauss_on_the_true_state(models, plant):
    rows = drive(models / f"{plant}.fmu", NOISE, _voltages(50))
    q, qm = rows[:, :6], rows[:, 6:12]
    g = np.array([[sensors.gauss(42, k, c) for c in range(6)] for k in range(len(q))])
    assert np.array_equal(qm, q + SIGMA * g)


ALL_ON = {**NOISE, **QUANT, "delay_steps": 3, "nu_max": 6.0, "effectiveness[2]": 0.5,
          "fault_time": 0.02}


@pytest.mark.slow
def test_the_plants_report_the_same_bits_read_in_any_pattern(models):
    """Both plants with noise, quantization, delay and saturation on: equal
    rows; reading every step, every third or never gives the same values."""
    nu = _voltages(90)
    every = {p: drive(models / f"{p}.fmu", ALL_ON, nu) for p in PLANTS}
    assert np.array_equal(every["OmniRobot"], every[ROBOT_NATIVE])
    for plant in PLANTS:
        sparse = drive(models / f"{plant}.fmu", ALL_ON, nu, read=lambda k: k % 3 == 0)
        assert np.array_equal(sparse[::3], every[plant][::3])
        never = drive(models / f"{plant}.fmu", ALL_ON, nu, read=lambda k: False)
        assert np.array_equal(never[-1], every[plant][-1])


@pytest.mark.parametrize("plant", PLANTS)
def test_large_constant_input_saturates_exactly_at_nu_max(models, plant):
    """nu = (40, -40, 13, 5) V with nu_max = 12: nu_applied = (12, -12, 12, 5)
    from the start (before the first step: from the present input), times
    effectiveness from fault_time on."""
    nu = np.tile([40.0, -40.0, 13.0, 5.0], (40, 1))
    rows = drive(models / f"{plant}.fmu", {"nu_max": 12.0, "effectiveness[3]": 0.25,
                                           "fault_time": 20 * H}, nu)
    applied = rows[:, 12:]
    clipped = np.array([12.0, -12.0, 12.0, 5.0])
    assert np.array_equal(applied[:21], np.tile(clipped, (21, 1)))   # steps 0..19 and t_0
    assert np.array_equal(applied[21:], np.tile(clipped * [1, 1, 0.25, 1], (20, 1)))
    assert np.max(np.abs(applied)) == 12.0


@pytest.mark.parametrize("plant", PLANTS)
@pytest.mark.slow
def test_saturated_plant_moves_as_if_fed_the_clipped_voltages(models, plant):
    nu = _voltages(80, size=30.0)
    ints = {"integrator": 2, "substeps": 3}
    limited = drive(models / f"{plant}.fmu", {"nu_max": 12.0, **ints}, nu)
    clipped = drive(models / f"{plant}.fmu", ints, np.clip(nu, -12, 12))
    assert np.array_equal(limited[:, :12], clipped[:, :12])
    # nu_applied after step k is the clipped input of that step; at t_0 that of the first
    assert np.array_equal(limited[1:, 12:], np.clip(nu, -12, 12))
    assert np.array_equal(limited[0, 12:], np.clip(nu[0], -12, 12))
    assert np.max(np.abs(limited[:, 12:])) == 12.0


@pytest.mark.parametrize("plant", PLANTS)
def test_defaults_report_the_true_state_and_the_input(models, plant):
    nu = _voltages(30)
    rows = drive(models / f"{plant}.fmu", {}, nu)
    assert rows[:, :6].tobytes() == rows[:, 6:12].tobytes()
    assert np.array_equal(rows[1:, 12:], nu) and np.array_equal(rows[0, 12:], nu[0])


@pytest.mark.parametrize("plant", PLANTS)
def test_an_fmu_state_carries_the_measurement_history(models, plant):
    """Save at k = 5 (delay 3, noise on), run to 12, restore, run to 12
    again: the same reports, and the same as an uninterrupted run."""
    nu = _voltages(12)
    inst = Driven(models / f"{plant}.fmu", "robot").initialize(**ALL_ON)
    for k in range(5):
        inst.set(NU, nu[k])
        inst.step(k, H)
    state = inst.slave.getFMUstate()
    runs = []
    for _ in range(2):
        inst.slave.setFMUstate(state)
        rows = []
        for k in range(5, 12):
            inst.set(NU, nu[k])
            inst.step(k, H)
            rows.append(inst.get(Q + QM + APPLIED))
        runs.append(np.array(rows))
    inst.slave.freeFMUstate(state)
    assert inst.errors() == []
    inst.close()
    assert np.array_equal(runs[0], runs[1])
    assert np.array_equal(runs[0], drive(models / f"{plant}.fmu", ALL_ON, nu)[6:])


VALUES_OFFSET = 32  # ModelState: magic[8], mode, outputs_valid, start_time, time, values[]
N_SWITCHED = 2 * 38 + 7  # RobotSwitched: two RobotConstants, payload_time, effectiveness, ...


@pytest.mark.parametrize("value", [0.5, -1.0, math.inf])
def test_native_state_with_a_forged_step_count_is_refused(models, value):
    inst = Driven(models / f"{ROBOT_NATIVE}.fmu", "robot").initialize(**ALL_ON)
    for k in range(3):
        inst.set(NU, [5.0, -1.0, 3.0, 2.0])
        inst.step(k, H)
    state = inst.slave.getFMUstate()
    blob = bytearray(inst.slave.serializeFMUstate(state))
    inst.slave.freeFMUstate(state)
    steps = VALUES_OFFSET + 8 * len(inst.md.modelVariables) + 8 * (1 + N_SWITCHED)
    assert struct.unpack_from("<d", blob, steps)[0] == 3.0
    struct.pack_into("<d", blob, steps, value)
    before = inst.get(QM)
    assert inst.status_of(inst.slave.deSerializeFMUstate, bytes(blob)) == "error"
    assert inst.errors(), "no reason logged"
    assert np.array_equal(inst.get(QM), before)
    inst.close()


CLOSED_LOOP = {f"robot.{name}": value for name, value in ALL_ON.items()
               if not name.startswith(("effectiveness", "fault"))}


@pytest.mark.slow
def test_closed_loop_twins_are_bit_equal_with_every_sensor_effect_on(models):
    """Noise, quantization, a 3-step delay and saturation at 6 V: the
    all-native and all-pythonfmu runs give every column bit for bit; the
    controller sees the reports, the plant's q stays the true state."""
    runs = {f: study.run(models, "paper", stop_time=1.5, step=H, start_values=CLOSED_LOOP,
                         fmus=f) for f in ("native", "python")}
    a, b = runs["native"].data, runs["python"].data
    assert runs["native"].error is None and runs["python"].error is None
    assert a.dtype.names == b.dtype.names
    for name in a.dtype.names:
        assert np.array_equal(a[name], b[name]), name
    for i in (1, 2, 3):
        assert np.array_equal(a[f"controller.q[{i}]"], a[f"robot.qm[{i}]"])
        assert np.array_equal(a[f"controller.dq[{i}]"], a[f"robot.dqm[{i}]"])
        assert not np.array_equal(a[f"robot.qm[{i}]"], a[f"robot.q[{i}]"])
    applied = np.stack([a[f"robot.{n}"] for n in APPLIED])
    assert np.max(np.abs(applied)) == 6.0


@pytest.mark.slow
def test_saturation_bounds_the_applied_voltages_of_a_hard_closed_loop(models):
    """k1 = 100 from q(0) = (0, -3, -3): the controller asks for more than
    12 V, the motors get at most 12 V (nu_applied), and the robot still
    reaches the reference."""
    values = {"controller.k1": 100.0, "robot.q0[2]": -3.0, "robot.q0[3]": -3.0,
              "robot.nu_max": 12.0}
    run = study.run(models, "paper", stop_time=10.0, step=H, start_values=values, fmus="native")
    assert run.error is None
    data = run.data
    asked = np.stack([data[f"controller.nu[{j}]"] for j in range(1, 5)])
    applied = np.stack([data[f"robot.nu_applied[{j}]"] for j in range(1, 5)])
    assert np.max(np.abs(asked)) > 12.0
    assert np.max(np.abs(applied)) == 12.0
    assert np.array_equal(applied[:, 1:], np.clip(asked[:, :-1], -12.0, 12.0))
    err = np.abs(data["robot.q[1]"][-1] - data["reference.qd[1]"][-1])
    assert err < 1e-2
