"""The native controller computes what the Python controller computes.

Open loop: both FMUs are fed the controller inputs recorded in the paper
scenario's closed loop (run with the Python controller) and compared at
every step, per output vector: ||y_native - y_python||inf / ||y_python||inf
<= 1e-12. (Per component the ratio is meaningless where a component
crosses zero, e.g. v, a running sum: both differ by rounding only, since
NumPy's pow and BLAS round differently from libm's by an ulp now and then.)

Closed loop: the paper scenario with the native controller reproduces the
run with the Python controller to 1e-9 on every recorded signal (relative
to the signal's peak where that exceeds 1).
"""
import numpy as np
import pytest

from hosts.fmu_driver import INPUTS, OUTPUTS, drive, vector_relative_error
from mgsta_cosim import study

H = 1e-3


@pytest.fixture(scope="module")
def python_run(models):
    run = study.run(models, "paper", stop_time=10.0, step=H, controller="python")
    assert run.error is None
    return run.data


def test_open_loop_outputs_agree_at_every_step(models, python_run):
    inputs = np.stack([python_run[f"controller.{n}"] for n in INPUTS], axis=1)
    python = drive(models / "MGSTAController.fmu", inputs, H)
    native = drive(models / "MGSTAControllerNative.fmu", inputs, H)
    recorded = np.stack([python_run[f"controller.{n}"] for n in OUTPUTS], axis=1)
    assert np.array_equal(python, recorded)  # the driver replays the recorded run
    errors = vector_relative_error(native, python)
    assert max(errors.values()) <= 1e-12, errors
    assert errors["s"] == 0.0  # s = Theta (q - qd) + (dq - dqd): same operations, same bits


def test_closed_loop_reproduces_python_run(models, python_run):
    native = study.run(models, "paper", stop_time=10.0, step=H, controller="native")
    assert native.error is None
    assert np.array_equal(native.data["time"], python_run["time"])
    worst = {}
    for name in python_run.dtype.names[1:]:
        scale = max(1.0, float(np.max(np.abs(python_run[name]))))
        worst[name] = float(np.max(np.abs(native.data[name] - python_run[name]))) / scale
    assert max(worst.values()) <= 1e-9, sorted(worst.items(), key=lambda kv: -kv[1])[:3]
