"""The co-simulated closed loop against the monolithic NumPy loop and the
paper's claims (section "Examples": s vanishes in finite time, q tracks q_d)."""
import numpy as np
import pytest

from mgsta_cosim import study
from mgsta_cosim.study import monolithic, vectors

pytestmark = pytest.mark.slow  # every test here needs a full closed-loop run (module fixture)

DISTURBANCE = ((0.5, 0.5, 0.05), (1.0, 1.0, 2.0), (0.0, np.pi / 2, 0.0))


@pytest.fixture(scope="module", params=["paper", "disturbed"])
def runs(request, models):
    cosim = study.run(models, request.param, stop_time=10.0, step=1e-3)
    assert cosim.error is None
    mono = monolithic.simulate_closed_loop(
        10.0, 1e-3, disturbance=DISTURBANCE if request.param == "disturbed" else ((0,) * 3,) * 3)
    return request.param, cosim.data, mono


def test_same_time_grid(runs):
    _, cosim, mono = runs
    assert len(cosim) == len(mono) == 10001
    assert np.array_equal(cosim["time"], np.arange(10001) * 1e-3)


@pytest.mark.parametrize("name,size", [("robot.q", 3), ("controller.s", 3), ("controller.nu", 4)])
def test_cosimulation_equals_monolithic(runs, name, size):
    _, cosim, mono = runs
    diff = np.abs(vectors(cosim, name, size) - vectors(mono, name, size)).max()
    assert diff <= 1e-9


def test_sliding_variable_vanishes_after_4s(runs):
    _, cosim, _ = runs
    t = cosim["time"]
    s = np.linalg.norm(vectors(cosim, "controller.s", 3), axis=1)
    assert s[0] > 1.0  # it starts far from the surface
    assert s[t >= 4.0].max() < 1e-3


def test_tracking_error_after_5s(runs):
    _, cosim, _ = runs
    t = cosim["time"]
    err = np.abs(vectors(cosim, "robot.q", 3) - vectors(cosim, "reference.qd", 3))
    assert err[t >= 5.0].max() < 1e-3


def test_disturbance_reaches_the_plant(models):
    """The disturbed run differs from the paper run (the profile is applied):
    the controller's integrator v must take up the disturbance."""
    paper = study.run(models, "paper", stop_time=3.0).data
    disturbed = study.run(models, "disturbed", stop_time=3.0).data
    dv = np.abs(vectors(paper, "controller.v", 3) - vectors(disturbed, "controller.v", 3)).max()
    assert dv > 1e-2
