"""The native plant and reference compute what the pythonfmu ones compute.

Both plants perform the same IEEE operations in the same order (products
and the 3x3 inverse written out, no BLAS, no fused multiply-add) and call
the same libm for sin, cos and tanh (mgsta_cosim/equations/robot.py), so
they agree bit for bit on every CPU and BLAS. Equations: the native
plant's constants (M, its inverse, E, the gain and the Coriolis factor)
equal robot.constants bit for bit, on Table I and on random parameter
sets; its acceleration equals robot.acceleration bit for bit, and that
equals NumPy's products and solve to a few ulp (the inverse itself:
tests/equations/test_robot_equations.py).

Open loop, the plant: both FMUs are fed the armature voltages recorded in
the paper run, with the disturbed scenario's built-in disturbance, in
Euler and RK4 with and without substeps; q and dq equal bit for bit at
every step. The reference:
line and circle equal bit for bit, and equal their closed forms at the
core's time ((k-1) h + h after the step to t_k).

Closed loop: the all-native paper and disturbed runs reproduce the
all-pythonfmu runs bit for bit on every recorded signal (the controllers
agree bit for bit too: test_native_equivalence.py).
"""
import ctypes
import math

import numpy as np
import pytest

from hosts.c_host import model_library
from hosts.fmu_driver import Driven
from mgsta_cosim import study
from mgsta_cosim.equations import reference, robot
from mgsta_cosim.fmus import REFERENCE_NATIVE, ROBOT_NATIVE

H = 1e-3
Q = [f"{v}[{i}]" for v in ("q", "dq") for i in (1, 2, 3)]
NU = [f"nu[{j}]" for j in range(1, 5)]
REF = [f"{v}[{i}]" for v in ("qd", "dqd") for i in (1, 2, 3)]
TABLE_I = ("m1", "m2", "J1", "J2", "J3", "L", "l1", "l2", "r", "Jm", "ka", "ra", "re")
DISTURBED = {k.split(".", 1)[1]: v for k, v in study.SCENARIOS["disturbed"].items()}


@pytest.fixture(scope="module")
def library(models, tmp_path_factory):
    """The native plant's shared library (its C functions robot_constants
    and robot_acceleration called directly)."""
    return model_library(models / f"{ROBOT_NATIVE}.fmu", tmp_path_factory.mktemp("plant"))


def _c_constants(library, par: robot.RobotParameters) -> dict:
    values = [getattr(par, n) for n in ("m1", "m2", "J1", "J2", "J3", "L", "l1", "l2", "r",
                                        "Jm", "ka", "ra", "re")] + [*par.fv, *par.fd]
    out = (ctypes.c_double * 38)()
    library.robot_constants((ctypes.c_double * 19)(*values), out)
    x = np.array(out[:])
    return {"M": x[0:9].reshape(3, 3), "Minv": x[9:18].reshape(3, 3), "E": x[18:30].reshape(3, 4),
            "gain": x[30], "coriolis": x[31], "fv": x[32:35], "fd": x[35:38], "raw": out}


def _random_parameters(rng) -> robot.RobotParameters:
    base = robot.RobotParameters()
    return robot.RobotParameters(**{n: getattr(base, n) * rng.uniform(0.3, 3.0) for n in TABLE_I},
                                 fv=tuple(rng.uniform(0, 1e-3, 3)), fd=tuple(rng.uniform(0, 1e-3, 3)))


def test_constants_equal_python_bit_for_bit(library):
    """M, M^-1 (robot.inverse3), E, gain and Coriolis factor: Table I and
    300 random parameter sets."""
    rng = np.random.default_rng(10)
    for i in range(301):
        par = robot.RobotParameters() if i == 0 else _random_parameters(rng)
        c, k = _c_constants(library, par), robot.constants(par)
        for name in ("M", "Minv", "E", "fv", "fd"):
            assert c[name].tobytes() == np.asarray(getattr(k, name), float).tobytes(), (i, name)
        assert (c["gain"], c["coriolis"]) == (k.gain, k.coriolis)


def _c_acceleration(library, raw, q, dq, nu, w) -> np.ndarray:
    array = ctypes.c_double * 4
    out = array()
    library.robot_acceleration(raw, array(*q), array(*dq), array(*nu), array(*w), out)
    return np.array(out[:3])


def _numpy_acceleration(q, dq, nu, w, k):
    """(eq:rob) by NumPy's own products and solve, an independent
    computation; and the size of its terms, |M^-1| (gain |R^T| |E| |nu| +
    |C| |q'| + f_v |q'| + f_d + |w|), which bounds the rounding of both."""
    c, s = np.cos(q[2]), np.sin(q[2])
    Rt = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    C = k.coriolis * np.tanh(dq[2]) * np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    force = k.gain * Rt @ (k.E @ nu) - C @ dq - (k.fv * dq + k.fd * np.tanh(dq)) + w
    size = np.abs(np.linalg.inv(k.M)) @ (k.gain * np.abs(Rt) @ (np.abs(k.E) @ np.abs(nu))
                                         + np.abs(C) @ np.abs(dq) + k.fv * np.abs(dq) + k.fd
                                         + np.abs(w))
    return np.linalg.solve(k.M, force), size


def test_acceleration_equals_python_bit_for_bit(library):
    """robot_acceleration (C) against robot.acceleration on 2000 random
    states, tanh included (both call libm's); and robot.acceleration
    against NumPy's products and solve, to 8 ulp of the size of the terms
    (measured 4; the terms cancel, so not of |q''| itself)."""
    rng = np.random.default_rng(11)
    for i in range(4):
        par = robot.RobotParameters() if i == 0 else _random_parameters(rng)
        c, k = _c_constants(library, par), robot.constants(par)
        for _ in range(500):
            q, nu, w = rng.normal(size=3) * 3, rng.normal(size=4) * 12, rng.normal(size=3)
            dq = rng.normal(size=3) * rng.choice([0.0, 1e-3, 1.0, 5.0])
            a = robot.acceleration(q, dq, nu, w, k)
            assert _c_acceleration(library, c["raw"], q, dq, nu, w).tobytes() == a.tobytes()
            expected, size = _numpy_acceleration(q, dq, nu, w, k)
            assert np.all(np.abs(a - expected) <= 8 * np.spacing(size))


@pytest.fixture(scope="module")
def python_runs(models):
    runs = {s: study.run(models, s, stop_time=10.0, step=H, fmus="python") for s in ("paper", "disturbed")}
    assert all(run.error is None for run in runs.values())
    return {s: run.data for s, run in runs.items()}


def drive_plant(fmu, nu: np.ndarray, integrator: int, substeps: int) -> np.ndarray:
    """q, dq at t_0..t_N of the plant `fmu` with the disturbed scenario's
    parameters, fed row k of `nu` over the step from t_k."""
    inst = Driven(fmu, "robot").initialize(**DISTURBED, integrator=integrator, substeps=substeps)
    rows = []
    for k, row in enumerate(nu):
        inst.set(NU, row)
        rows.append(inst.get(Q))
        if k < len(nu) - 1:
            inst.step(k, H)
    inst.close()
    return np.array(rows)


@pytest.mark.parametrize("integrator,substeps,steps", [(1, 1, 10001), (2, 1, 10001), (2, 7, 1501),
                                                       (1, 10, 1501)])
@pytest.mark.slow
def test_plant_open_loop_on_the_recorded_voltages(models, python_runs, integrator, substeps, steps):
    nu = np.stack([python_runs["paper"][f"robot.{n}"] for n in NU], axis=1)[:steps]
    python = drive_plant(models / "OmniRobot.fmu", nu, integrator, substeps)
    native = drive_plant(models / f"{ROBOT_NATIVE}.fmu", nu, integrator, substeps)
    assert np.ptp(python[:, 0]) > 0.5  # the robot moved
    assert native.tobytes() == python.tobytes()


def drive_reference(fmu, parameters: dict, integers: dict, n: int) -> np.ndarray:
    inst = Driven(fmu, "reference").initialize(**parameters, **integers)
    rows = []
    for k in range(n + 1):
        rows.append(inst.get(REF))
        if k < n:
            inst.step(k, H)
    inst.close()
    return np.array(rows)


CIRCLE = {"center[1]": 0.3, "center[2]": -0.2, "radius": 1.5, "omega": 0.8, "start[3]": 0.4}


@pytest.mark.parametrize("shape", ["line", "circle"])
def test_reference_equals_python_and_its_closed_form(models, shape):
    n = 3000
    parameters, integers = ({}, {}) if shape == "line" else (CIRCLE, {"shape": 2})
    python = drive_reference(models / "Reference.fmu", parameters, integers, n)
    native = drive_reference(models / f"{REFERENCE_NATIVE}.fmu", parameters, integers, n)
    assert np.array_equal(native, python)
    times = [0.0] + [(k - 1) * H + H for k in range(1, n + 1)]  # the time after each step
    if shape == "line":
        expected = [np.concatenate(reference.line(t, [0.0, 0.0, math.pi / 4], [0.5, 0.5, 0.0]))
                    for t in times]
    else:
        expected = [np.concatenate(reference.circle(t, [0.3, -0.2], 1.5, 0.8, 0.4)) for t in times]
    assert np.array_equal(native, np.array(expected))
    assert np.allclose(native[:, 0], (np.array([0.3 + 1.5 * math.cos(0.8 * k * H) for k in range(n + 1)])
                                      if shape == "circle" else 0.5 * np.arange(n + 1) * H),
                       rtol=0, atol=1e-14)


@pytest.mark.parametrize("scenario", ["paper", "disturbed"])
@pytest.mark.slow
def test_all_native_closed_loop_reproduces_the_python_run(models, python_runs, scenario):
    native = study.run(models, scenario, stop_time=10.0, step=H, fmus="native")
    assert native.error is None
    python = python_runs[scenario]
    assert native.data.dtype == python.dtype
    differ = [name for name in python.dtype.names
              if native.data[name].tobytes() != python[name].tobytes()]
    assert not differ, differ
