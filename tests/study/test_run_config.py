"""A run from a TOML file: the format, its checks (one line naming the file
and every problem), and the precedence command line > file > defaults, with
start values gains < [set] < --gains < --set."""
import json
from pathlib import Path

import pytest

from mgsta_cosim.study.run_config import (KEYS, ConfigError, Override, RunConfig, load_config,
                                          parse_config, resolve)

NOTHING = dict.fromkeys(["scenario", "stop_time", "step", "fmus", "controller", "plant", "name",
                         "gains"])
EXAMPLE = Path(__file__).parents[2] / "examples" / "k1_40.toml"


def design(path, k1, k2):
    """A minimal robot design JSON with gains k1, k2 at `path`."""
    path.write_text(json.dumps({"model": "robot", "algorithm1": {
        "feasible": True, "message": "gains found", "k1": k1, "k2": k2}}))
    return path


def write(tmp_path, text, name="run.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def test_every_key_is_read(tmp_path):
    path = write(tmp_path, 'scenario = "disturbed"\nstop_time = 2\nstep = 5e-4\nfmus = "python"\n'
                           'controller = "native"\nplant = "native"\nname = "d2"\n'
                           'gains = "sub/d.json"\n[set]\n"controller.k1" = 40\n"robot.q0[1]" = 0.3\n')
    config = load_config(path)
    assert config.settings == {"scenario": "disturbed", "stop_time": 2.0, "step": 5e-4,
                               "fmus": "python", "controller": "native", "plant": "native",
                               "name": "d2", "gains": tmp_path / "sub" / "d.json"}
    assert isinstance(config.settings["stop_time"], float)   # as --stop-time 2 gives
    assert config.start_values == {"controller.k1": 40, "robot.q0[1]": 0.3}


def test_the_example_file_is_valid():
    config = load_config(EXAMPLE)
    assert config.settings["scenario"] == "disturbed" and config.settings["name"] == "disturbed_k1_40"
    assert config.start_values == {"controller.k1": 40, "controller.k2": 13}


@pytest.mark.parametrize("text,problems", [
    ('scenarioo = "paper"\n', [f"unknown key 'scenarioo' (allowed: {', '.join(KEYS)})"]),
    ('stop_time = "ten"\n', ["stop_time: must be a positive number of seconds, not 'ten'"]),
    ('step = -1e-3\n', ["step: must be a positive number of seconds, not -0.001"]),
    ('step = inf\n', ["step: must be a positive number of seconds, not inf"]),
    ('stop_time = true\n', ["stop_time: must be a positive number of seconds, not True"]),
    ('scenario = "nope"\n', ["scenario: unknown scenario 'nope' (choose from paper, disturbed, "
                             "matched, matched-disturbed)"]),
    ('fmus = "c"\n', ["fmus: unknown implementation 'c' (choose from native, python)"]),
    ('plant = 1\n', ["plant: unknown implementation 1 (choose from native, python)"]),
    ('name = "a/b"\n', ["name: the name 'a/b' holds a path separator"]),
    ('name = ".."\n', ["name: the name '..' is not a file name"]),
    ('name = 3\n', ["name: must be a string, not 3"]),
    ('gains = 3\n', ["gains: must be the path of a design JSON file, not 3"]),
    ('set = 3\n', ['set: must be a table of "instance.variable" = number']),
    ('[set]\nk1 = 3\n', ["set: 'k1' is not of the form instance.variable"]),
    ('[set]\n"controller." = 3\n', ["set: 'controller.' is not of the form instance.variable"]),
    ('[set]\n"plant.k1" = 3\n', ["set: 'plant.k1': instance must be one of robot, controller, "
                                 "reference"]),
    ('[set]\n"controller.k1" = "40"\n', ["set: 'controller.k1': value '40' is not a number"]),
    ('fmus = "c"\nstep = 0\n', ["step: must be a positive number of seconds, not 0",
                                "fmus: unknown implementation 'c'"]),
])
def test_bad_entries_are_one_line_naming_the_file_and_each_problem(tmp_path, text, problems):
    path = write(tmp_path, text)
    with pytest.raises(ConfigError) as info:
        load_config(path)
    line = str(info.value)
    assert "\n" not in line and line.startswith(f"{path}: ")
    for problem in problems:
        assert problem in line


@pytest.mark.parametrize("content,message", [
    (None, "cannot read the run file (No such file or directory)"),
    ('scenario = "paper"\nstop_time = \n', "not a TOML file (Invalid value (at line 2, column 13))"),
    ("[set\n", "not a TOML file ("),
    (b"\xff\xfe", "not a TOML file (not UTF-8 text)"),
])
def test_files_that_are_no_toml_are_one_line_with_the_line(tmp_path, content, message):
    path = tmp_path / "run.toml"
    if isinstance(content, str):
        path.write_text(content)
    elif content is not None:
        path.write_bytes(content)
    with pytest.raises(ConfigError) as info:
        load_config(path)
    assert str(info.value).startswith(f"{path}: {message}") and "\n" not in str(info.value)


def test_without_file_or_options_the_defaults():
    settings = resolve(NOTHING, [], None)
    assert (settings.scenario, settings.stop_time, settings.step) == ("paper", 10.0, 1e-3)
    assert (settings.fmus, settings.controller, settings.plant) == (None, None, None)
    assert settings.name == "paper" and settings.overrides == () and settings.start_values() == {}


def test_the_command_line_wins_over_the_file_and_the_file_over_the_defaults(tmp_path):
    config = RunConfig(tmp_path / "r.toml", {"scenario": "disturbed", "stop_time": 2.0,
                                             "fmus": "python", "name": "f"})
    settings = resolve({**NOTHING, "stop_time": 0.5, "plant": "native"}, [], config)
    assert (settings.scenario, settings.stop_time, settings.step) == ("disturbed", 0.5, 1e-3)
    assert (settings.fmus, settings.controller, settings.plant) == ("python", None, "native")
    assert settings.name == "f"
    assert resolve({**NOTHING, "name": "c"}, [], config).name == "c"
    # the name defaults to the scenario, wherever that came from
    assert resolve(NOTHING, [], RunConfig(Path("r.toml"), {"scenario": "matched"})).name == "matched"


def test_start_values_gains_then_set_then_command_line_gains_then_set(tmp_path):
    file_gains = design(tmp_path / "file.json", 30.0, 10.0)
    cli_gains = design(tmp_path / "cli.json", 50.0, 20.0)
    config = RunConfig(tmp_path / "r.toml", {"gains": file_gains},
                       {"controller.k1": 40, "robot.q0[1]": 0.3})
    settings = resolve(NOTHING, [("controller.k2", 13)], config)
    assert settings.overrides == (
        Override("controller.k1", 30.0, f"gains {file_gains} of --config {config.path}"),
        Override("controller.k2", 10.0, f"gains {file_gains} of --config {config.path}"),
        Override("controller.k1", 40, f"--config {config.path}"),
        Override("robot.q0[1]", 0.3, f"--config {config.path}"),
        Override("controller.k2", 13, "--set"))
    assert settings.start_values() == {"controller.k1": 40, "controller.k2": 13, "robot.q0[1]": 0.3}
    # the winner of each variable, in the order the variables first appear
    assert settings.used() == [Override("controller.k1", 40, f"--config {config.path}"),
                               Override("controller.k2", 13, "--set"),
                               Override("robot.q0[1]", 0.3, f"--config {config.path}")]
    # --gains on the command line replaces the file's gains file and beats its [set]
    settings = resolve({**NOTHING, "gains": cli_gains}, [], config)
    assert settings.start_values() == {"controller.k1": 50.0, "controller.k2": 20.0,
                                       "robot.q0[1]": 0.3}
    assert all("file.json" not in o.source for o in settings.overrides)


def test_the_last_set_of_a_variable_wins():
    settings = resolve(NOTHING, [("controller.k1", 40), ("controller.k1", 41)], None)
    assert settings.start_values() == {"controller.k1": 41}
    assert settings.used() == [Override("controller.k1", 41, "--set")]


def test_parse_config_takes_a_relative_gains_file_from_the_file_folder(tmp_path):
    config = parse_config({"gains": "../d.json"}, tmp_path / "runs" / "r.toml")
    assert config.settings["gains"] == tmp_path / "runs" / ".." / "d.json"
