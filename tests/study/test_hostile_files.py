"""Run files (TOML) and gain designs (JSON) built to break the reader: arrays
nested 5000 deep, integers of 5000 digits (past Python's 4300-digit limit),
a gain too large for a float. Each is one line naming the file (issue 18 L),
never a RecursionError, ValueError or OverflowError."""
import json

import pytest

from designs import robot_design
from mgsta_cosim.study.gains import GainsError, load_design
from mgsta_cosim.study.run_config import ConfigError, load_config


@pytest.mark.parametrize("name, load, error, text, problem", [
    ("run.toml", load_config, ConfigError, "x = " + "[" * 5000 + "]" * 5000 + "\n",
     "the run file has arrays or tables nested too deeply"),
    ("run.toml", load_config, ConfigError, "stop_time = " + "9" * 5000 + "\n",
     "the run file has a value that cannot be read (Exceeds"),
    ("design.json", load_design, GainsError, "[" * 5000 + "]" * 5000,
     "its JSON is nested too deeply"),
    ("design.json", load_design, GainsError, '{"k1": ' + "9" * 5000 + "}",
     "not a JSON file (Exceeds the limit"),
])
def test_a_file_that_breaks_the_reader_is_one_line(tmp_path, name, load, error, text, problem):
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(error) as info:
        load(path)
    message = str(info.value)
    assert message.startswith(f"{path}: ") and problem in message and "\n" not in message


def test_a_gain_beyond_the_floats_is_no_positive_number(tmp_path):
    """k1 = 10^400 is a finite JSON integer, but no float: refused, and shown
    by its digits (not its 401-character repr)."""
    path = tmp_path / "design.json"
    path.write_text(json.dumps(robot_design(k1=10 ** 400)))
    with pytest.raises(GainsError) as info:
        load_design(path)
    assert str(info.value) == f"{path}: the design's k1 is an integer of 401 digits, not a positive number"
