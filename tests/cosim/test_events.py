"""Timed events (issue 23, item 2): an events file changes inputs and tunable
parameters at communication points, in both step loops, against closed forms
of the tests' own C FMUs; bad files and bad targets are one line each."""
import math

import numpy as np
import pytest

from c_fmus import built_fmus
from mgsta_cosim.cosim import Component, Connection, CoSimulationError, InputTable, simulate
from mgsta_cosim.cosim.events import Event, Events, event_step, read_events

H = 0.1


@pytest.fixture(scope="module")
def fmus():
    return built_fmus()


def integrator(fmus):
    """x' = u by explicit Euler, u an unconnected input (start 0)."""
    return [Component("int", fmus["Integrator"])]


def table(name, times, values):
    """An input table of one column."""
    data = np.zeros(len(times), dtype=[("time", "f8"), (name, "f8")])
    data["time"], data[name] = times, values
    return InputTable(data, "inline table")


def events(*items):
    return Events([Event(t, values, ramp) for t, values, ramp in items], "test events")


@pytest.mark.parametrize("loop", ["python", "compiled"])
def test_a_step_event_sets_an_input_at_its_point(fmus, loop):
    data = simulate(integrator(fmus), [], 1.0, H, loop=loop,
                    events=events((0.3, {"int.u": 2.0}, 0.0)))
    t = data["time"]
    # u = 2 from t_3 on, so the Euler sum: x(t_k) = 2 h (k - 3) for k >= 3
    expected_u = np.where(np.arange(len(t)) >= 3, 2.0, 0.0)
    assert np.array_equal(data["int.u"], expected_u)
    expected_x = np.array([2.0 * H * max(k - 3, 0) for k in range(len(t))])
    assert np.allclose(data["int.x"], expected_x, rtol=0, atol=1e-12)
    assert data["int.x"][-1] == pytest.approx(1.4, abs=1e-12)


@pytest.mark.parametrize("loop", ["python", "compiled"])
def test_a_ramp_goes_linearly_from_the_value_it_finds(fmus, loop):
    data = simulate(integrator(fmus), [], 1.5, H, loop=loop,
                    events=events((0.2, {"int.u": 1.0}, 0.5), (1.0, {"int.u": -1.0}, 0.0)))
    u = [0.0] * 16  # by hand: 0 before t_2, (k - 2) h / 0.5 up to 1, -1 from t_10
    for k in range(2, 16):
        u[k] = min(1.0, (k - 2) * H / 0.5)
    for k in range(10, 16):
        u[k] = -1.0
    assert np.allclose(data["int.u"], u, rtol=0, atol=1e-15)
    x = np.concatenate([[0.0], np.cumsum(np.array(u[:-1]) * H)])
    assert np.allclose(data["int.x"], x, rtol=0, atol=1e-12)


def test_an_event_overlapping_a_ramp_takes_over_from_the_value_reached(fmus):
    data = simulate(integrator(fmus), [], 1.0, H,
                    events=events((0.0, {"int.u": 1.0}, 1.0), (0.5, {"int.u": 0.0}, 0.2)))
    # ramp 0 -> 1 over 1 s reaches 0.5 at t_5; then 0.5 -> 0 over 0.2 s (t_5 ... t_7)
    expected = [k * H for k in range(6)] + [0.5 - 0.5 * (k - 5) * H / 0.2 for k in (6, 7)]
    expected += [0.0] * 3
    assert np.allclose(data["int.u"], expected, rtol=0, atol=1e-15)


@pytest.mark.parametrize("loop", ["python", "compiled"])
@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
def test_a_tunable_parameter_changes_a_feedthrough_output_at_the_point(fmus, loop, algorithm):
    comps = [Component("g", fmus["GainTunable"], {"u": 1.0})]
    data = simulate(comps, [], 1.0, H, loop=loop, algorithm=algorithm, record=["g.y"],
                    events=events((0.45, {"g.k": 3.0}, 0.0)))
    # u = 1: y = k; the event at 0.45 s applies at t_5 = 0.5 s, whose row shows it
    assert np.array_equal(data["g.y"], np.where(np.arange(11) >= 5, 3.0, 1.0))


def test_both_loops_give_the_same_rows_with_events_and_a_table(fmus):
    comps = [Component("int", fmus["Integrator"]), Component("g", fmus["GainTunable"])]
    links = [Connection("g.y", "int.u")]
    given = events((0.3, {"g.k": -2.0}, 0.4), (1.2, {"g.k": 5.0}, 0.0))
    driven = table("g.u", [0.0, 2.0], [0.0, 4.0])
    rows = [simulate(comps, links, 2.0, 1e-2, loop=loop, inputs=driven, events=given)
            for loop in ("python", "compiled")]
    assert rows[0].tobytes() == rows[1].tobytes()


def test_event_points_round_up_to_the_grid():
    assert event_step(0.3, 0.0, 0.1) == 3           # 0.3 / 0.1 = 2.9999999999999996
    assert event_step(0.7, 0.0, 0.1) == 7
    assert event_step(0.25, 0.0, 0.1) == 3          # between points: the next one
    assert event_step(-1.0, 0.0, 0.1) == 0          # before the start: t_0
    assert event_step(1.0, 0.5, 0.25) == 2
    assert event_step(0.3 + 1e-12, 0.0, 0.1) == 3   # within 1e-9 h of t_3


def test_the_record_lists_where_each_event_applied():
    given = events((0.25, {"a.u": 1}, 0.0), (5.0, {"a.u": 2}, 0.0))
    listed = given.record(0.0, 0.1, 10)
    assert listed[0]["applied_at"] == pytest.approx(0.3)
    assert listed[1]["applied_at"] is None          # after the stop time: never


def test_an_event_at_the_start_applies_in_initialization(fmus):
    data = simulate(integrator(fmus), [], 0.5, H, events=events((0.0, {"int.u": 1.0}, 0.0)))
    assert data["int.u"][0] == 1.0
    assert data["int.x"][-1] == pytest.approx(0.5, abs=1e-12)


def write(tmp_path, text):
    path = tmp_path / "events.toml"
    path.write_text(text)
    return path


def test_an_events_file_reads_as_its_tables(tmp_path):
    path = write(tmp_path, '[[event]]\ntime = 2.0\nset = { "robot.w" = 0.5, "c.on" = true }\n'
                           '[[event]]\ntime = 3\nramp = 0.5\nset = { "robot.w" = 0 }\n')
    got = read_events(path)
    assert got.events == [Event(2.0, {"robot.w": 0.5, "c.on": True}, 0.0),
                          Event(3.0, {"robot.w": 0}, 0.5)]
    assert got.names == ["robot.w", "c.on"]


@pytest.mark.parametrize("text, says", [
    ("[[event]]\nset = { \"a.u\" = 1 }\n", "event 1: no time"),
    ("[[event]]\ntime = 'soon'\nset = { \"a.u\" = 1 }\n", "time must be a finite number"),
    ("[[event]]\ntime = 1\n", "set must be a table"),
    ("[[event]]\ntime = 1\nset = { \"a.u\" = 'x' }\n", "is not a number or a boolean"),
    ("[[event]]\ntime = 1\nramp = -1\nset = { \"a.u\" = 1 }\n", "ramp must be a non-negative"),
    ("[[event]]\ntime = 1\nwhen = 2\nset = { \"a.u\" = 1 }\n", "unknown key 'when'"),
    ("[[event]]\ntime = 1\nset = { \"u\" = 1 }\n", "instance.variable"),
    ("[[event]]\ntime = 1\nramp = 1\nset = { \"a.b\" = true }\n", "cannot ramp"),
    ("title = 'x'\n", "unknown key 'title'"),
    ("", "no [[event]] table"),
    ("[[event]\n", "not a valid TOML file"),
])
def test_a_bad_events_file_is_one_line_naming_it(tmp_path, text, says):
    path = write(tmp_path, text)
    with pytest.raises(CoSimulationError) as err:
        read_events(path)
    assert says in str(err.value) and str(path) in str(err.value)
    assert "\n" not in str(err.value)


@pytest.mark.parametrize("target, value, ramp, says", [
    ("g.k", 2.0, 0.0, "fixed parameter, not tunable"),
    ("g.y", 2.0, 0.0, "is an output: an event sets only inputs and tunable parameters"),
    ("int.u", 2.0, 0.0, "is connected to g.y"),
    ("int.nothing", 2.0, 0.0, "no variable 'nothing' in int"),
    ("l.k", 1.5, 0.0, "is Integer, cannot be set to 1.5"),
    ("l.k", 2, 1.0, "only a Real can ramp"),
])
def test_an_event_on_what_it_cannot_set_is_refused_before_the_run(fmus, target, value, ramp,
                                                                     says):
    comps = [Component("int", fmus["Integrator"]), Component("g", fmus["Gain"]),
             Component("l", fmus["Logic"])]
    with pytest.raises(CoSimulationError) as err:
        simulate(comps, [Connection("g.y", "int.u")], 1.0, H,
                 events=events((0.5, {target: value}, ramp)))
    assert says in str(err.value)


def test_an_event_on_a_table_driven_input_is_refused(fmus):
    with pytest.raises(CoSimulationError, match="driven by the input table"):
        simulate(integrator(fmus), [], 1.0, H, inputs=table("int.u", [0.0, 1.0], [0.0, 1.0]),
                 events=events((0.5, {"int.u": 1.0}, 0.0)))


def test_an_events_path_is_read_by_the_run(fmus, tmp_path):
    path = write(tmp_path, '[[event]]\ntime = 0.5\nset = { "int.u" = 4 }\n')
    data = simulate(integrator(fmus), [], 1.0, H, events=path)
    assert data["int.x"][-1] == pytest.approx(4 * 0.5, abs=1e-12)
    assert math.isclose(data["int.u"][5], 4.0)
