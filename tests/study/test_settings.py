"""One settings schema (study.settings): a run file, a campaign spec and the
command line refuse the same bad value with the same problem, share the
defaults and the instance.variable rule; a campaign takes gains and [set]
like a run file, and its runs are the runs of those values."""
import json

import pytest

from mgsta_cosim import study
from mgsta_cosim.campaign import Spec, SpecError, campaign, parse_spec
from mgsta_cosim.cli import parser
from mgsta_cosim.cosim import names
from mgsta_cosim.study import metrics, settings
from mgsta_cosim.study.run_config import ConfigError, parse_config, resolve

BAD = [
    ("scenario", "nope"), ("scenario", 3), ("stop_time", -1.0), ("stop_time", 0), ("step", "x"),
    ("step", float("inf")), ("stop_time", True), ("fmus", "fortran"), ("controller", "c"),
    ("plant", 1), ("name", "a/b"), ("name", ".."), ("name", 3), ("gains", 3), ("gains", ""),
]
"""Settings and values every reader refuses."""
OPTIONS = {"scenario": None, "stop_time": "--stop-time", "step": "--step", "name": "--name"}
"""Setting -> the `run` option whose type the schema checks (scenario: argparse choices)."""


def design(path, k1, k2):
    """A minimal robot design JSON with gains k1, k2 at `path`."""
    path.write_text(json.dumps({"model": "robot", "algorithm1": {
        "feasible": True, "message": "gains found", "k1": k1, "k2": k2}}))
    return path


@pytest.mark.parametrize("key, value", BAD, ids=[f"{k}={v!r}" for k, v in BAD])
def test_a_run_file_and_a_campaign_spec_give_the_same_problem(tmp_path, key, value):
    problem = settings.problem(key, value)
    assert problem  # the schema refuses it
    with pytest.raises(ConfigError) as run_file:
        parse_config({key: value}, tmp_path / "run.toml")
    with pytest.raises(SpecError) as spec:
        parse_spec({key: value}, str(tmp_path / "spec.toml"))
    assert str(run_file.value) == f"{tmp_path / 'run.toml'}: {key}: {problem}"
    assert str(spec.value) == f"{tmp_path / 'spec.toml'}: {key}: {problem}"


@pytest.mark.parametrize("key, text", [("stop_time", "-1"), ("step", "abc"), ("step", "0"),
                                        ("name", "a/b"), ("name", "..")])
def test_the_command_line_gives_the_same_problem_as_the_files(capsys, key, text):
    value = float(text) if key in ("stop_time", "step") and text[-1].isdigit() else text
    with pytest.raises(SystemExit):
        parser().parse_args(["run", OPTIONS[key], text])
    err = capsys.readouterr().err.splitlines()[0]
    assert err == f"mgsta-cosim run: error: argument {OPTIONS[key]}: {settings.problem(key, value)}"


def test_the_defaults_are_the_same_everywhere():
    expected = {"scenario": "paper", "stop_time": 10.0, "step": 1e-3}   # the paper's Section V
    assert {k: settings.DEFAULTS[k] for k in expected} == expected
    run = resolve(dict.fromkeys(settings.SETTINGS), [], None)
    spec = Spec()
    options = parser().parse_args(["run"])
    for key in settings.SETTINGS:
        want = settings.DEFAULTS[key]
        if key not in ("name", "gains"):   # a run's name is the scenario, its gains overrides
            assert getattr(run, key) == want, key
        if key != "gains":
            assert getattr(spec, key) == want, key
    assert run.name == "paper" and spec.start_values == {}
    assert (options.scenario, options.stop_time, options.step) == (None, None, None)  # not given
    p = parser()._subparsers._group_actions[0].choices["run"]
    assert {key: p.get_default(key) for key in ("fmus", "controller", "plant", "name", "gains")} \
        == dict.fromkeys(("fmus", "controller", "plant", "name", "gains"))


@pytest.mark.parametrize("name", ["k1", "controller.", ".k1"])
def test_one_instance_variable_rule_in_files_options_and_the_engine(tmp_path, capsys, name):
    with pytest.raises(names.NameProblem) as engine:
        names.split_name(name)
    message = f"'{name}' is not of the form instance.variable"
    assert str(engine.value) == message
    assert settings.start_value_problem(name, 1) == message
    with pytest.raises(ConfigError, match=message):
        parse_config({"set": {name: 1}}, tmp_path / "r.toml")
    with pytest.raises(SpecError, match=message):
        parse_spec({"set": {name: 1}}, "spec.toml")
    with pytest.raises(SystemExit):
        parser().parse_args(["run", "--set", f"{name}=1"])
    assert capsys.readouterr().err.splitlines()[0].endswith(message)


def test_the_rule_splits_at_the_first_dot():
    assert names.split_name("robot.q[1]") == ("robot", "q[1]")
    assert names.split_name("a.b.c") == ("a", "b.c")
    with pytest.raises(names.NameProblem):
        names.split_name("controller. ")
    assert settings.split_name("controller.k1") == ("controller", "k1")
    with pytest.raises(names.NameProblem, match="instance must be one of robot, controller"):
        settings.split_name("plant.k1")


def test_a_spec_takes_gains_and_set_like_a_run_file(tmp_path):
    gains = design(tmp_path / "d.json", 60.0, 20.0)
    data = {"gains": "d.json", "set": {"controller.k2": 15, "robot.q0[1]": 0.1}, "name": "c60"}
    spec = parse_spec(data, str(tmp_path / "spec.toml"))
    run = resolve(dict.fromkeys(settings.SETTINGS), [], parse_config(data, tmp_path / "r.toml"))
    # gains first, [set] over them: the same start values as the run file's
    assert spec.start_values == run.start_values() == {
        "controller.k1": 60.0, "controller.k2": 15, "robot.q0[1]": 0.1}
    assert spec.name == "c60" and gains.is_file()


def test_a_variable_is_sampled_or_fixed_not_both(tmp_path):
    design(tmp_path / "d.json", 60.0, 20.0)
    for data in ({"set": {"robot.m1": 3.0}, "parameters": {"robot.m1": {"percent": 5}}},
                 {"gains": "d.json", "parameters": {"controller.k1": {"uniform": [40, 50]}}}):
        with pytest.raises(SpecError, match="also fixed .* sample it or fix it, not both"):
            parse_spec(data, str(tmp_path / "spec.toml"))


@pytest.mark.slow
def test_a_campaign_runs_its_fixed_values_under_the_sampled_ones(models, tmp_path):
    """Each row is study.run of the spec's [set] and gains plus its sampled values."""
    design(tmp_path / "d.json", 60.0, 20.0)
    spec = parse_spec({"scenario": "disturbed", "stop_time": 0.3, "runs": 2, "seed": 3,
                       "gains": "d.json", "set": {"robot.q0[1]": 0.05},
                       "parameters": {"robot.m1": {"percent": 10}}}, str(tmp_path / "s.toml"))
    rows = campaign(spec, workers=1, models=models)
    assert spec.fmus is None   # the run's default: native, since models holds the twins
    for row in rows:
        values = {"controller.k1": 60.0, "controller.k2": 20.0, "robot.q0[1]": 0.05,
                  "robot.m1": row["robot.m1"]}
        again = study.run(models, "disturbed", 0.3, 1e-3, values, fmus="native")
        assert again.data["robot.q[1]"][0] == 0.05
        assert row["steady_s"] == metrics.summary(again.data, 1.0)["steady sup ||s||"]
        assert row["max_nu"] == metrics.summary(again.data, 1.0)["max |nu| (V)"]
