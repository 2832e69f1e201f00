"""The native controller computes what the Python controller computes.

Both perform the same IEEE operations in the same order (norms and
matrix-vector products written out, no BLAS, no fused multiply-add) and
call the same libm for pow, sqrt, cos and sin (mgsta_cosim/equations/
mgsta.py), so they agree bit for bit on every CPU and BLAS.

Open loop: both FMUs are fed the controller inputs recorded in the paper
scenario's closed loop (run with the Python controller); every output
equals bit for bit at every step.

Closed loop: the paper scenario with the native controller reproduces the
run with the Python controller bit for bit on every recorded signal.
"""
import numpy as np
import pytest

from hosts.fmu_driver import INPUTS, OUTPUTS, drive
from mgsta_cosim import study

pytestmark = pytest.mark.slow  # every test here needs a full closed-loop run (module fixture)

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
    assert native.tobytes() == python.tobytes()


def test_closed_loop_reproduces_python_run(models, python_run):
    native = study.run(models, "paper", stop_time=10.0, step=H, controller="native")
    assert native.error is None
    assert native.data.dtype == python_run.dtype
    differ = [name for name in python_run.dtype.names
              if native.data[name].tobytes() != python_run[name].tobytes()]
    assert not differ, differ
