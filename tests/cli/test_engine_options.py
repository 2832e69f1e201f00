"""The engine's options on the command line (issue 23, items 2-4): --events,
--rate, --record-every and --real-time for `simulate` (against the closed
forms of the tests' C FMUs) and `run` (the robot's disturbance input w
stepped by an events file: the rows before the event equal the run
without it, bit for bit, the input's column shows the step at its point,
the record lists it); bad options and files are one line, exit 2."""
import json

import numpy as np
import pytest

from c_fmus import built_fmus
from mgsta_cosim import study
from mgsta_cosim.cosim import Component, Connection, Event, Events, System, read_csv, write_ssp

H = 0.1


@pytest.fixture(scope="module")
def ssp(tmp_path_factory):
    """x' = u: Integrator int, u unconnected; Gain g of x (y = k x)."""
    fmus = built_fmus()
    loop = System("Open", [Component("int", fmus["Integrator"]), Component("g", fmus["Gain"])],
                  [Connection("int.x", "g.u")], {"base": {"g.k": 2.0}}, stop_time=1.0)
    return write_ssp(loop, tmp_path_factory.mktemp("ssp") / "Open.ssp", step=H)


def events_file(folder, text):
    path = folder / "events.toml"
    path.write_text(text)
    return path


def test_simulate_events_step_an_input_at_its_point(cli, ssp, tmp_path):
    path = events_file(tmp_path, '[[event]]\ntime = 0.25\nset = { "int.u" = 3.0 }\n')
    done = cli("simulate", ssp, "--step", H, "--events", path, "--out", "r.csv")
    assert done.returncode == 0, done.stderr
    data = read_csv(tmp_path / "r.csv")
    # applied at t_3 = 0.3 s (0.25 rounded up): x(t_k) = 3 h (k - 3), y = 2 x
    expected = np.array([3 * H * max(k - 3, 0) for k in range(11)])
    assert np.allclose(data["int.x"], expected, rtol=0, atol=1e-12)
    assert np.allclose(data["g.y"], 2 * expected, rtol=0, atol=1e-12)


def test_simulate_rate_and_record_every(cli, ssp, tmp_path):
    path = events_file(tmp_path, '[[event]]\ntime = 0\nset = { "int.u" = 1.0 }\n')
    done = cli("simulate", ssp, "--step", H, "--events", path, "--rate", "g=4",
               "--record-every", "2", "--out", "r.csv")
    assert done.returncode == 0, done.stderr
    data = read_csv(tmp_path / "r.csv")
    assert np.allclose(data["time"], [0, 0.2, 0.4, 0.6, 0.8, 1.0], rtol=0, atol=1e-12)
    assert np.allclose(data["int.x"], data["time"], rtol=0, atol=1e-12)   # x = t
    # g reads x at t_0, t_4, t_8 and t_10 only: y = 2 x held in between
    assert np.allclose(data["g.y"], [0, 0, 0.8, 0.8, 1.6, 2.0], rtol=0, atol=1e-12)


def test_simulate_real_time_reports_how_it_kept_up(cli, ssp, tmp_path):
    done = cli("simulate", ssp, "--step", H, "--real-time", "20", "--out", "r.csv")
    assert done.returncode == 0, done.stderr
    line = next(x for x in done.stdout.splitlines() if x.startswith("real time x20:"))
    assert "10 points in" in line and "late" in line
    assert "lateness at release: p50" in done.stdout


def test_real_time_without_a_factor_is_real_time(cli, ssp, tmp_path):
    done = cli("simulate", ssp, "--step", H, "--stop-time", 0.2, "--real-time", "--out", "r.csv")
    assert done.returncode == 0, done.stderr
    assert "real time x1: 2 points" in done.stdout


@pytest.mark.parametrize("args, says", [
    (["--rate", "g"], "'g' is not INSTANCE=N"),
    (["--rate", "g=0"], "'0' is not a positive whole number (the rate of g)"),
    (["--rate", "g.y=2"], "'g.y=2' is not INSTANCE=N"),
    (["--record-every", "0"], "'0' is not a positive whole number"),
    (["--real-time", "-1"], "'-1' must be a positive number"),
])
def test_bad_engine_options_are_usage_errors(cli, ssp, args, says):
    done = cli("simulate", ssp, *args)
    assert done.returncode == 2
    assert says in done.stderr and len(done.stderr.splitlines()) == 2   # the error and a hint


@pytest.mark.parametrize("text, says", [
    ('[[event]]\ntime = 1\nset = { "int.u" = "x" }\n', "is not a number or a boolean"),
    ('[[event]]\ntime = 0.5\nset = { "g.y" = 1 }\n', "is an output"),
    ('[[event]]\ntime = 0.5\nset = { "g.k" = 1 }\n', "not tunable"),
    ('[[event]]\ntime = 0.5\nset = { "g.u" = 1 }\n', "connected to int.x"),
])
def test_a_bad_events_file_is_one_line_and_nothing_written(cli, ssp, tmp_path, text, says):
    path = events_file(tmp_path, text)
    done = cli("simulate", ssp, "--step", H, "--events", path, "--out", "r.csv")
    assert done.returncode == 2
    assert says in done.stderr and len(done.stderr.splitlines()) == 1
    assert not (tmp_path / "r.csv").exists()


def test_a_rate_of_an_unknown_instance_is_one_line(cli, ssp, tmp_path):
    done = cli("simulate", ssp, "--rate", "nobody=2", "--out", "r.csv")
    assert done.returncode == 2
    assert "rate of unknown instance(s) nobody" in done.stderr
    assert not (tmp_path / "r.csv").exists()


@pytest.mark.slow
def test_run_events_step_the_robots_disturbance_input(cli, models, tmp_path):
    path = events_file(tmp_path, '[[event]]\ntime = 0.5\nset = { "robot.w[1]" = 0.5 }\n')
    common = ("run", "--models", models, "--stop-time", 1.0)
    assert cli(*common, "--out", "plain").returncode == 0
    done = cli(*common, "--out", "stepped", "--events", path)
    assert done.returncode == 0, done.stderr
    plain = read_csv(tmp_path / "plain" / "paper.csv")
    stepped = read_csv(tmp_path / "stepped" / "paper.csv")
    k = 500  # t_500 = 0.5 s
    assert np.array_equal(stepped["robot.w[1]"], np.where(np.arange(len(stepped)) >= k, 0.5, 0.0))
    assert plain[:k].tobytes() == stepped[:k].tobytes()
    assert not np.array_equal(plain["controller.s[1]"][k + 1:], stepped["controller.s[1]"][k + 1:])
    record = json.loads((tmp_path / "stepped" / "paper.json").read_text())
    assert record["events"] == [{"time": 0.5, "set": {"robot.w[1]": 0.5}, "ramp": 0.0,
                                 "applied_at": pytest.approx(0.5)}]


@pytest.mark.slow
def test_run_real_time_and_record_every_reach_the_record_and_summary(cli, models, tmp_path):
    done = cli("run", "--models", models, "--stop-time", 0.5, "--real-time", "50",
               "--record-every", "10", "--rate", "reference=2")
    assert done.returncode == 0, done.stderr
    record = json.loads((tmp_path / "out" / "paper.json").read_text())
    assert record["record_every"] == 10 and record["rates"] == {"reference": 2}
    assert record["real_time"]["points"] == 500 and record["real_time"]["factor"] == 50
    assert record["real_time"]["wall_time_s"] >= 0.5 / 50
    assert len(read_csv(tmp_path / "out" / "paper.csv")) == 51
    assert "real time x50: 500 points" in (tmp_path / "out" / "paper_summary.txt").read_text()


@pytest.mark.slow
def test_run_refuses_a_bad_events_file_before_anything_is_written(cli, models, tmp_path):
    path = events_file(tmp_path, '[[event]]\ntime = 1\n')
    done = cli("run", "--models", models, "--events", path)
    assert done.returncode == 2 and "set must be a table" in done.stderr
    assert done.stdout == "" and not (tmp_path / "out").exists()


@pytest.mark.slow
def test_a_timed_event_is_a_plant_event_for_the_floor(models, tmp_path):
    path = events_file(tmp_path, '[[event]]\ntime = 0.5\nramp = 0.25\nset = { "robot.w[1]" = 1 }\n')
    by_file = study.run(models, stop_time=1.0, fmus="native", events=path)
    given = Events([Event(0.5, {"robot.w[1]": 1.0}, 0.25)])
    assert by_file.events == study.run(models, stop_time=1.0, fmus="native", events=given).events
    assert by_file.events == [0.75]          # the floor is measured from 2 s after it ends
