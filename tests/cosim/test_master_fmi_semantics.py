"""FMI semantics at the edges (issue #9, items 1-3): an FMU that asks to
stop ends the run normally; discrete inputs from a table are held; rows
are recorded after the inputs at t_k were set (FMPy records before)."""
import warnings

import fmpy
import numpy as np
import pytest

from c_fmus import built_fmus
from mgsta_cosim.cosim import (Component, Connection, InputTable, StoppedEarly, read_csv,
                               simulate)

H = 0.1


@pytest.fixture(scope="module")
def fmus():
    return built_fmus()


def stopper_loop(fmus, **stopper):
    """stopper.y (= t) -> g.u, g.y (= 2 t) -> stopper.u: the stopper's input
    is set at every step, so a set after it asked to stop would fail."""
    comps = [Component("stopper", fmus["Stopper"], stopper), Component("g", fmus["Gain"], {"k": 2.0})]
    return comps, [Connection("stopper.y", "g.u"), Connection("g.y", "stopper.u")]


def run_catching_warnings(*args, **kwargs):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        data = simulate(*args, **kwargs)
    return data, [str(w.message) for w in caught]


@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
def test_an_fmu_that_asks_to_stop_ends_the_run_normally(fmus, tmp_path, algorithm):
    """end_at = 0.5: the doStep from 0.4 completes to 0.5 and asks to stop:
    the row at 0.5 is kept, no error, a line names the FMU and the time."""
    comps, links = stopper_loop(fmus, end_at=0.5)
    out = tmp_path / "run.csv"
    data, lines = run_catching_warnings(comps, links, 1.0, H, algorithm=algorithm, output_file=out)
    t = np.arange(6) * H
    assert np.allclose(data["time"], t, rtol=0, atol=1e-15)
    assert np.allclose(data["stopper.y"], t, rtol=0, atol=1e-15)  # y = t, the row at 0.5 too
    if algorithm == "gauss-seidel":
        assert np.allclose(data["g.y"], 2 * t, rtol=0, atol=1e-15)
    assert any(line.startswith("stopper asked to stop at t = 0.5 s (fmi2Terminated)")
               for line in lines), lines
    assert np.array_equal(read_csv(out), data)
    last = out.read_text().splitlines()[-1]
    assert last.startswith("# ended: stopper asked to stop at t = 0.5 s") and "stopped" not in last


def test_a_stop_within_a_step_keeps_the_rows_before_it(fmus):
    """end_at = 0.45: the step from 0.4 ends at 0.45, not a communication
    point: the rows are those up to 0.4 and the line says 0.45."""
    comps, links = stopper_loop(fmus, end_at=0.45)
    data, lines = run_catching_warnings(comps, links, 1.0, H)
    assert np.allclose(data["time"], np.arange(5) * H, rtol=0, atol=1e-15)
    assert any("stopper asked to stop at t = 0.45 s" in line and "last row at t = 0.4 s" in line
               for line in lines), lines


def test_a_discard_without_terminated_stays_an_early_stop(fmus):
    """An FMU that does not answer fmi2GetBooleanStatus (fmi2Discard to it,
    as the native controller) is not terminated: StoppedEarly as before."""
    comps, links = stopper_loop(fmus, end_at=0.5, answers=0)
    with pytest.raises(StoppedEarly) as info:
        simulate(comps, links, 1.0, H)
    assert "stopper: fmi2DoStep at t = 0.4 s returned fmi2Discard" in str(info.value)
    assert len(info.value.result) == 5


def test_discrete_inputs_from_a_table_are_held(fmus):
    """One table drives a continuous u (interpolated: 10 t) and a discrete
    Real u (held: the last row at or before t, 0 until t = 1)."""
    table = InputTable(np.array([(0.0, 0.0, 0.0), (1.0, 10.0, 10.0), (2.0, 20.0, 20.0)],
                                dtype=[("time", "f8"), ("c.u", "f8"), ("d.u", "f8")]))
    comps = [Component("c", fmus["Gain"]), Component("d", fmus["GainDiscrete"])]
    data = simulate(comps, [], 2.0, 0.25, inputs=table)
    t = data["time"]
    assert np.allclose(data["c.y"], 10 * t, rtol=0, atol=1e-12)
    assert np.array_equal(data["d.y"], 10 * np.floor(t + 1e-12))
    assert np.array_equal(data["d.u"], data["d.y"])


def test_rows_are_recorded_after_the_inputs_at_t_k_unlike_fmpy(fmus):
    """y = 2 u with u(t) = 1 + 3 t from a table: our row k holds y(t_k) =
    2 u(t_k); FMPy's simulate_fmu reads y right after doStep, before the
    input of t_k is set, so its row k holds 2 u(t_k-1): one row later."""
    table = np.array([(0.0, 1.0), (1.0, 4.0)], dtype=[("time", "f8"), ("u", "f8")])
    ours = simulate([Component("g", fmus["Gain"], {"k": 2.0})], [], 1.0, 0.25,
                    inputs=InputTable(table.copy().view([("time", "f8"), ("g.u", "f8")])))
    theirs = fmpy.simulate_fmu(str(fmus["Gain"]), stop_time=1.0, output_interval=0.25,
                               start_values={"k": 2.0}, input=table, output=["y"])
    t = np.arange(5) * 0.25
    assert np.allclose(ours["g.y"], 2 * (1 + 3 * t), rtol=0, atol=1e-12)
    assert np.allclose(theirs["y"][1:], 2 * (1 + 3 * t[:-1]), rtol=0, atol=1e-12)
    assert np.allclose(theirs["y"][1:], ours["g.y"][:-1], rtol=0, atol=1e-12)
