"""The plant's substeps as a system option (issue 23, item 4): the paper's
closed loop of native FMUs at h = 0.1 ms with the controller and the
reference at rate 10 (every 1 ms, their outputs held) against the same loop
at h = 1 ms with the robot's `substeps` = 10, Gauss-Seidel and Jacobi.

Why they agree: the robot's Euler substeps are hs = h / n = 0.1 ms either
way (1e-3 / 10 == 1e-4 in binary), from the same state, with nu held over
the 1 ms; its substep times enter only through the disturbance, the payload
and the fault time (none at the paper's values: w = 0, both switch at t = 0),
so its states follow bit for bit. The controller steps from the same q, dq
at the same 1 ms points over 10 x 1e-4 == 1e-3 s, and ignores the time. What
differs is the time itself: t_10m = 10m x 1e-4 and t_m = m x 1e-3 round
apart by up to an ulp, and the reference is q_d(t) = [0.5t, 0.5t, pi/4].
Hence: a reference that does not move (a set point) gives the same rows
bit for bit (both step loops, and from an SSP file holding the rates); the paper's ramp differs by what the
sliding-mode control makes of 1e-16 in q_d (measured over 10 s: q 1.5e-14,
u 3.5e-9 absolute, every variable within 4e-11 of its peak).

Jacobi too, for the robot and the reference: a component of rate n is not
read a second time, so its held outputs are those read after its step
(before it saw the point's inputs), the nu the robot with substeps keeps
over the whole 1 ms, and the robot's rows are equal bit for bit. (Held
from the second read instead, the robot got the nu of the new q from its
second substep on: q 1e-3 apart over 2 s.) The controller's own columns
differ by design: its row shows what it gave the robot (the first read),
where the substeps run's row shows Jacobi's second read."""
from dataclasses import replace

import numpy as np
import pytest

from mgsta_cosim.cosim import simulate_system, write_ssp
from mgsta_cosim.study import closed_loop

H, N = 1e-3, 10
SET_POINT = {"reference.velocity[1]": 0.0, "reference.velocity[2]": 0.0,
             "reference.start[1]": 0.3, "reference.start[2]": -0.2}
STATES = ("robot.q", "robot.dq", "controller.s", "controller.v")


@pytest.fixture(scope="module")
def system(models):
    return closed_loop.system(models, fmus="native")


def runs(system, stop_time, start_values, loop, rated=None, algorithm="gauss-seidel"):
    """(multi-rate run, every N-th of its rows; substeps run of `system`);
    the multi-rate run of `rated` as it is if given, else of `system` with
    the controller and the reference at rate N."""
    fast = simulate_system(system if rated is None else rated, stop_time, H / N,
                           parameter_set="paper", start_values=start_values, loop=loop,
                           algorithm=algorithm,
                           rates=None if rated is not None else {"controller": N,
                                                                 "reference": N})
    sub = simulate_system(system, stop_time, H, parameter_set="paper", loop=loop,
                          algorithm=algorithm, start_values={**start_values, "robot.substeps": N})
    return fast, fast[::N], sub


def check_times(points, sub):
    """The 1 ms points of both grids are t0 + k h, each within an ulp of the other."""
    assert len(points) == len(sub)
    assert np.all(np.abs(points["time"] - sub["time"]) <= np.spacing(sub["time"]))


@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
@pytest.mark.parametrize("loop", ["compiled", pytest.param("python", marks=pytest.mark.slow)])
def test_a_set_point_gives_the_substeps_rows_bit_for_bit(system, loop, algorithm):
    fast, points, sub = runs(system, 2.0, SET_POINT, loop, algorithm=algorithm)
    check_times(points, sub)
    assert np.abs(sub["robot.q[1]"] - 0.3).min() < 0.01 < np.abs(sub["robot.q[1]"]).max()
    for name in sub.dtype.names[1:]:
        if algorithm == "jacobi" and name.startswith("controller."):
            continue   # recorded at another read: the first (held) against the second
        assert np.array_equal(points[name], sub[name]), name
    nu = fast["controller.nu[1]"][:-1].reshape(-1, N)
    assert np.all(nu == nu[:, :1])  # held between its points
    assert len(np.unique(nu[:, 0])) > 100


def test_an_ssp_file_holding_the_rates_runs_as_the_substeps(system, tmp_path):
    rated = replace(system, components=[replace(c, rate=N if c.name != "robot" else 1)
                                        for c in system.components])
    path = write_ssp(rated, tmp_path / "ClosedLoopMultiRate.ssp", step=H / N)
    _, points, sub = runs(system, 1.0, SET_POINT, "compiled", rated=path)
    check_times(points, sub)
    for name in sub.dtype.names[1:]:
        assert np.array_equal(points[name], sub[name]), name


@pytest.mark.slow
def test_the_paper_ramp_agrees_within_what_the_time_rounding_makes(system):
    fast, points, sub = runs(system, 10.0, {}, "compiled")
    check_times(points, sub)
    ramp = np.abs(points["reference.qd[1]"] - sub["reference.qd[1]"])
    assert np.all(ramp <= 0.5 * np.abs(points["time"] - sub["time"])
                  + np.spacing(sub["reference.qd[1]"]))
    assert ramp.max() > 0  # the time rounding is there
    for name in sub.dtype.names[1:]:
        difference = np.abs(points[name] - sub[name]).max()
        assert difference <= 1e-9 * max(np.abs(sub[name]).max(), 1e-300), name
        if name.startswith(STATES):
            assert difference <= 1e-10, name
