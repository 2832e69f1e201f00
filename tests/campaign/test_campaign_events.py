"""Timed events in campaigns (#23 item 2): [[event]] tables whose time,
ramp and values are sampled like parameters, and a fixed events file,
over an SSP of the engine tests' C FMUs; each row against the closed form
of its sampled values; resume; the spec's and the system's refusals, one
line naming the spec before any run."""
import csv
import math
from pathlib import Path

import pytest

from c_fmus import built_fmus
from mgsta_cosim import study
from mgsta_cosim.campaign import SpecError, campaign, parse_spec
from mgsta_cosim.cosim import Component, Connection, System, write_ssp
from mgsta_cosim.cosim.events import Event, Events
from mgsta_cosim.study import metrics

T, H = 2.0, 0.1


@pytest.fixture
def folder(tmp_path):
    """Steps.ssp: `int` (Integrator, x' = u, u unconnected), `g` (GainTunable,
    k tunable, u unconnected) feeding `acc` (Integrator: acc.u connected);
    `logic` (Logic: an Integer input k)."""
    fmus = built_fmus()
    comps = [Component("int", fmus["Integrator"]), Component("g", fmus["GainTunable"]),
             Component("acc", fmus["Integrator"]), Component("logic", fmus["Logic"])]
    write_ssp(System("Steps", comps, [Connection("g.y", "acc.u")], {}), tmp_path / "Steps.ssp")
    return tmp_path


def spec_table(**extra):
    """int.u stepped at a sampled time to a sampled value; g.k set to a sampled
    value at 0.5 s (g.u = 1 fixed)."""
    table = {"system": "Steps.ssp", "stop_time": T, "step": H, "runs": 8, "method": "random",
             "seed": 3, "set": {"g.u": 1.0},
             "event": [{"time": {"uniform": [0.0, 1.9]}, "set": {"int.u": {"uniform": [-2, 2]}}},
                       {"time": 0.5, "set": {"g.k": {"choices": [2.0, 3.0, 5.0]}}}],
             "metrics": {"final_x": "final(int.x)", "final_y": "final(g.y)"}}
    return {**table, **extra}


def step_index(t):
    """The first k with k H >= t (by counting, not by the engine's formula)."""
    k = 0
    while k * H < t - 1e-9 * H:
        k += 1
    return k


def test_each_row_has_the_closed_form_of_its_sampled_event(folder):
    spec = parse_spec(spec_table(), str(folder / "spec.toml"))
    rows = campaign(spec, workers=1, out=folder / "out")
    assert len({r["event1.time"] for r in rows}) == 8
    for row in rows:
        t_e, v = row["event1.time"], row["event1.int.u"]
        assert 0 <= t_e <= 1.9 and -2 <= v <= 2 and row["status"] == "completed"
        # x' = v from the first grid point at or after t_e: Euler is exact on a constant
        assert row["final_x"] == pytest.approx(v * (T - step_index(t_e) * H), abs=1e-12)
        assert row["final_y"] == pytest.approx(row["event2.g.k"] * 1.0, abs=1e-12)
    assert {r["event2.g.k"] for r in rows} <= {2.0, 3.0, 5.0}
    with open(folder / "out" / "runs.csv", newline="") as f:
        header = next(csv.reader(f))
    assert header == ["id", "seed", "event1.time", "event1.int.u", "event2.g.k", "final_x",
                      "final_y", "pass", "status", "message"]


def test_a_sampled_ramp_is_a_column_and_a_linear_change(folder):
    table = spec_table(runs=4, event=[{"time": 0.3, "ramp": {"uniform": [0.2, 1.0]},
                                       "set": {"int.u": 1.0}}])
    rows = campaign(parse_spec(table, str(folder / "spec.toml")), workers=1)
    assert [k for k in rows[0] if k.startswith("event")] == ["event1.ramp"]
    for row in rows:
        r = row["event1.ramp"]
        # u_n = min(1, (n - 3) H / r) from t_3 on; x(T) = H * sum of u_n, n < N (a loop by hand)
        x = sum(H * min(1.0, (n - 3) * H / r) for n in range(3, round(T / H)))
        assert row["final_x"] == pytest.approx(x, abs=1e-12)


def test_an_events_file_is_every_run_s_relative_to_the_spec(folder):
    (folder / "specs").mkdir()
    (folder / "specs" / "steps.toml").write_text(
        '[[event]]\ntime = 1.0\nset = { "int.u" = 0.5 }\n')
    table = spec_table(system="../Steps.ssp", events="steps.toml", runs=3,
                       parameters={"int.x0": {"uniform": [0, 1]}})
    table.pop("event")
    table["metrics"] = {"final_x": "final(int.x)"}
    rows = campaign(parse_spec(table, str(folder / "specs" / "spec.toml")), workers=1)
    for row in rows:     # u = 0.5 from t = 1 s: x(2) = x0 + 0.5
        assert row["final_x"] == pytest.approx(row["int.x0"] + 0.5, abs=1e-12)
    assert list(rows[0])[2:4] == ["int.x0", "final_x"]   # a fixed event has no column


@pytest.mark.slow
def test_a_dask_cluster_gives_the_same_table(folder):
    spec = parse_spec(spec_table(runs=4), str(folder / "spec.toml"))
    local = campaign(spec, workers=1)
    dask = campaign(spec, workers=2, scheduler="local-dask")
    assert list(map(repr, dask)) == list(map(repr, local))


def test_resume_checks_the_sampled_event_values(folder):
    spec = parse_spec(spec_table(runs=5), str(folder / "spec.toml"))
    full = campaign(spec, workers=1, out=folder / "a")
    runs = folder / "a" / "runs.csv"
    lines = runs.read_text().splitlines(keepends=True)
    runs.write_text("".join(lines[:3]))            # the header and runs 0, 1
    counted = []
    again = campaign(spec, workers=1, out=folder / "a", resume=True,
                     progress=lambda done, failed, total: counted.append(done))
    assert list(map(repr, again)) == list(map(repr, full)) and counted == [3, 4, 5]
    assert runs.read_text() == "".join(lines)
    other = parse_spec(spec_table(runs=5, seed=4), str(folder / "spec.toml"))
    with pytest.raises(Exception, match=r"run 0 has event1\.time = .*this spec samples"):
        campaign(other, workers=1, out=folder / "a", resume=True)


@pytest.mark.parametrize("event, problem", [
    ({"set": {"int.u": 1.0}}, "event 1: no time"),
    ({"time": "soon", "set": {"int.u": 1.0}}, "event 1: time: must be a number or a distribution table, not 'soon'"),
    ({"time": 1.0, "set": {}}, 'event 1: set must be a table of "instance.variable" = value'),
    ({"time": 1.0, "set": {"u": 1.0}}, "event 1: 'u' is not of the form instance.variable"),
    ({"time": 1.0, "when": 2, "set": {"int.u": 1.0}}, "event 1: unknown key 'when' (keys: time, ramp, set)"),
    ({"time": {"percent": 10}, "set": {"int.u": 1.0}}, "event 1: time: percent needs a nominal value"),
    ({"time": {"uniform": [2, 1]}, "set": {"int.u": 1.0}}, "event 1: time: uniform = [low, high] with finite low <= high"),
    ({"time": 1.0, "ramp": -1.0, "set": {"int.u": 1.0}}, "event 1: ramp: must be >= 0, not -1.0"),
    ({"time": 1.0, "ramp": {"normal": [1, 1]}, "set": {"int.u": 1.0}}, "event 1: ramp: every value it takes must be >= 0"),
    ({"time": 1.0, "ramp": 0.5, "set": {"int.u": True}}, "event 1: set.int.u is a boolean, it cannot ramp"),
    ({"time": 1.0, "set": {"int.u": "high"}}, "event 1: set.int.u: must be a number, a boolean or a distribution table"),
    ({"time": {"choices": [1.0, True]}, "set": {"int.u": 1.0}}, "event 1: time: its choices must be numbers, not booleans"),
    ({"time": 1.0, "set": {"int.u": {"choices": 3}}}, "event 1: set.int.u: choices must be a non-empty list"),
    ({"time": 1.0, "set": {"int.u": {"uniform": [0, 1], "normal": [0, 1]}}}, "event 1: set.int.u: needs exactly one of"),
])
def test_a_bad_event_is_one_line_naming_the_spec(event, problem):
    with pytest.raises(SpecError) as caught:
        parse_spec(spec_table(event=[event]), "dir/spec.toml")
    message = str(caught.value)
    assert message.startswith("dir/spec.toml: ") and problem in message and "\n" not in message


def test_a_bad_events_file_is_one_line_naming_the_spec(folder):
    (folder / "bad.toml").write_text("[[event]]\ntime = 1.0\n")
    for name, problem in (("bad.toml", "bad.toml: event 1: set must be a table"),
                          ("none.toml", "cannot read the events file")):
        with pytest.raises(SpecError) as caught:
            parse_spec(spec_table(events=name), str(folder / "spec.toml"))
        message = str(caught.value)
        assert message.startswith(f"{folder / 'spec.toml'}: events: ") and problem in message


def test_an_event_column_may_not_be_a_parameter_s_name():
    table = spec_table(parameters={"event1.time": {"uniform": [0, 1]}})
    with pytest.raises(SpecError, match="parameters.event1.time: named like a column of an event"):
        parse_spec(table, "s.toml")


@pytest.mark.parametrize("event, problem", [
    ({"time": 1.0, "set": {"acc.u": 1.0}}, "event 1: acc.u is connected to g.y: an event cannot set it"),
    ({"time": 1.0, "set": {"int.x": {"uniform": [0, 1]}}}, "event 1: int.x is an output: an event sets only inputs"),
    ({"time": 1.0, "set": {"int.x0": 1.0}}, "event 1: int.x0 is a fixed parameter, not tunable"),
    ({"time": 1.0, "set": {"pump.u": 1.0}}, "event 1: pump.u: no such instance in the system"),
    ({"time": 1.0, "set": {"int.v": 1.0}}, "event 1: int.v: no variable 'v' in int"),
    ({"time": 1.0, "set": {"logic.k": {"uniform": [0, 3]}}}, "event 1: logic.k is Integer: sample it with choices"),
    ({"time": 1.0, "set": {"logic.k": {"choices": [1, 2.5]}}}, "event 1: logic.k is Integer, cannot be set to 2.5"),
    ({"time": 1.0, "ramp": 0.5, "set": {"logic.k": 2}}, "event 1: logic.k is Integer: only a Real can ramp"),
])
def test_what_the_system_refuses_is_one_line_before_any_run(folder, event, problem):
    spec = parse_spec(spec_table(event=[spec_table()["event"][0], {**event}]),
                      str(folder / "spec.toml"))
    problem = problem.replace("event 1", "event 2")
    with pytest.raises(SpecError) as caught:
        campaign(spec, workers=1, out=folder / "out")
    message = str(caught.value)
    assert message.startswith(f"{folder / 'spec.toml'}: ") and problem in message
    assert "\n" not in message and not (folder / "out" / "runs.csv").exists()


def test_an_events_file_the_system_refuses_is_one_line_before_any_run(folder):
    (folder / "e.toml").write_text('[[event]]\ntime = 1.0\nset = { "acc.u" = 1.0 }\n')
    table = spec_table(events="e.toml")
    table.pop("event")
    with pytest.raises(SpecError, match=r"events: .*e\.toml: event at t = 1 s: acc\.u is "
                                        r"connected to g\.y"):
        campaign(parse_spec(table, str(folder / "spec.toml")), workers=1, out=folder / "out")
    assert not (folder / "out").exists() or not (folder / "out" / "runs.csv").exists()


def test_the_grid_and_lhs_sample_the_event_fields_too(folder):
    table = spec_table(method="grid", event=[{"time": {"uniform": [0, 1], "levels": 2},
                                              "set": {"int.u": {"choices": [1.0, -1.0]}}}])
    table["metrics"] = {"final_x": "final(int.x)"}
    rows = campaign(parse_spec(table, str(folder / "spec.toml")), workers=1)
    assert [(r["event1.time"], r["event1.int.u"]) for r in rows] == \
        [(0.25, 1.0), (0.25, -1.0), (0.75, 1.0), (0.75, -1.0)]
    for row in rows:
        assert row["final_x"] == pytest.approx(row["event1.int.u"] * (T - step_index(row["event1.time"]) * H))
    assert not math.isnan(rows[0]["final_x"])


ROBOT = {"scenario": "disturbed", "stop_time": 0.5, "step": 1e-3, "fmus": "native", "runs": 3,
         "method": "lhs", "seed": 5, "parameters": {"robot.m1": {"percent": 20}}}


@pytest.mark.slow
def test_a_robot_campaign_without_events_is_as_before_and_a_null_event_changes_nothing(
        models, tmp_path):
    """No events: no event column; an event at t = 0 setting the disturbance
    input robot.w[1] to its start value 0 gives the same runs.csv, byte for byte."""
    plain = campaign(parse_spec(ROBOT), workers=1, out=tmp_path / "a", models=models)
    null = {**ROBOT, "event": [{"time": 0.0, "set": {"robot.w[1]": 0.0}}]}
    again = campaign(parse_spec(null), workers=1, out=tmp_path / "b", models=models)
    assert list(plain[0])[:3] == ["id", "seed", "robot.m1"] and "event" not in "".join(plain[0])
    assert (tmp_path / "a" / "runs.csv").read_bytes() == (tmp_path / "b" / "runs.csv").read_bytes()
    assert list(map(repr, again)) == list(map(repr, plain))


@pytest.mark.slow
def test_a_robot_row_is_the_run_of_its_sampled_disturbance_step(models):
    """Each row's metrics are study.run's with the row's values and an
    Events written here from its columns."""
    table = {**ROBOT, "event": [{"time": {"uniform": [0.1, 0.4]},
                                 "set": {"robot.w[1]": {"uniform": [20.0, 40.0]}}}]}
    rows = campaign(parse_spec(table), workers=1, models=models)
    for row in rows:
        events = Events([Event(row["event1.time"], {"robot.w[1]": row["event1.robot.w[1]"]})])
        again = study.run(models, "disturbed", 0.5, 1e-3, {"robot.m1": row["robot.m1"]},
                          fmus="native", events=events)
        summary = metrics.summary(again.data, 1.0)
        assert row["steady_s"] == summary["steady sup ||s||"]
        assert row["max_nu"] == summary["max |nu| (V)"]
        # the floor is measured from SETTLE after the step, as after a plant event: past the end
        after = metrics.summary(again.data, 1.0, [row["event1.time"]])["floor sup ||s||"]
        assert math.isnan(row["floor_s"]) and math.isnan(after)
        assert not math.isnan(summary["floor sup ||s||"])
        k = round(row["event1.time"] / 1e-3 + 0.5 - 1e-9)     # the first point at or after
        w = again.data["robot.w[1]"]
        assert w[k - 1] == 0.0 and w[k] == row["event1.robot.w[1]"]
    plain = campaign(parse_spec(ROBOT), workers=1, models=models)
    assert all(a["steady_s"] != b["steady_s"] for a, b in zip(rows, plain))  # the step matters


def test_certify_is_refused_with_events(models):
    table = {**ROBOT, "event": [{"time": 0.2, "set": {"robot.w[1]": 1.0}}]}
    with pytest.raises(SpecError, match="--certify: the certificate .* does not cover timed events"):
        campaign(parse_spec(table), workers=1, models=models, certify=True)


def test_the_robot_refuses_an_event_on_a_connected_input(models):
    table = {**ROBOT, "event": [{"time": 0.2, "set": {"robot.nu[1]": 1.0}}]}
    with pytest.raises(SpecError, match=r"^spec: event 1: robot\.nu\[1\] is connected to "
                                        r"controller\.nu\[1\]"):
        campaign(parse_spec(table), workers=1, models=models)


def test_the_docs_show_the_shipped_example():
    """The spec of docs/campaigns.md's section is campaigns/events.toml, and it loads."""
    tomllib = pytest.importorskip("tomllib")    # Python 3.11+
    root = Path(__file__).resolve().parents[2]
    text = (root / "docs" / "campaigns.md").read_text()
    section = text[text.index("## Timed events"):]
    block = section[section.index("```toml\n") + 8:section.index("```\n", section.index("```toml"))]
    shipped = root / "campaigns" / "events.toml"
    assert tomllib.loads(block) == tomllib.loads(shipped.read_text())
    spec = parse_spec(tomllib.loads(shipped.read_text()), str(shipped))
    assert list(spec.sampled) == ["robot.m1", "event1.time", "event1.robot.w[1]", "event2.time",
                                  "event2.ramp", "event2.robot.w[3]"]
