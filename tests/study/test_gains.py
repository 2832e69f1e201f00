"""The gains of `mgsta-cosim design robot --json` as controller start
values; designs without gains, of the academic example, and JSON that is no
design are refused with one line naming the file."""
import copy
import json
import math

import pytest

from designs import robot_design
from mgsta_cosim.design.examples import robot_controller
from mgsta_cosim.equations.mgsta import ControllerParameters
from mgsta_cosim.study import SCENARIOS
from mgsta_cosim.study.gains import (SCENARIO_NOMINALS, GainsError, design_gains, design_nominal,
                                     load_gains, nominal_warning)

ROBOT_DESIGN = robot_design()


def test_the_designed_gains_become_k1_and_k2():
    assert design_gains(ROBOT_DESIGN) == {"controller.k1": 40.0, "controller.k2": 12.5}


def test_a_file_with_nan_fields_as_the_design_writes_them(tmp_path):
    """`design --json` writes NaN for the unused fields (json.dumps' default)."""
    design = robot_design(alpha0=math.nan)
    path = tmp_path / "d.json"
    path.write_text(json.dumps(design, indent=2))
    assert "NaN" in path.read_text()
    assert load_gains(path) == {"controller.k1": 40.0, "controller.k2": 12.5}


INFEASIBLE = robot_design(feasible=False, message="Algorithm 1 step 2 infeasible", k1=math.nan,
                     k2=math.nan)
ACADEMIC = {**copy.deepcopy(ROBOT_DESIGN), "model": "academic gbar=0.2"}


@pytest.mark.parametrize("data,message", [
    (INFEASIBLE, "the design found no gains: Algorithm 1 step 2 infeasible"),
    (ACADEMIC, "a design of the 'academic gbar=0.2' example, not of the robot"),
    ({"runs": 3}, "not a gain design"),
    ([1, 2], "not a gain design"),
    ({"model": "robot", "algorithm1": [40, 13]}, "not a gain design"),
    (robot_design(k1=-1.0), "the design's k1 is -1.0, not a positive number"),
    (robot_design(k2="13"), "the design's k2 is '13', not a positive number"),
    (robot_design(k2=True), "the design's k2 is True, not a positive number"),
    (robot_design(k1=math.inf), "the design's k1 is inf"),
])
def test_unusable_designs_are_one_line(data, message):
    with pytest.raises(GainsError) as info:
        design_gains(data, "d.json")
    text = str(info.value)
    assert text.startswith("d.json: ") and message in text and "\n" not in text


@pytest.mark.parametrize("content,message", [
    (None, "cannot read the gains file (No such file or directory)"),
    ("k1 = 40\n", "not a JSON file (Expecting value: line 1 column 1"),
    (b"\xff\xfe{", "not a JSON file (not UTF-8 text)"),
])
def test_files_that_are_no_json_are_one_line(tmp_path, content, message):
    path = tmp_path / "d.json"
    if isinstance(content, str):
        path.write_text(content)
    elif content is not None:
        path.write_bytes(content)
    with pytest.raises(GainsError) as info:
        load_gains(path)
    assert str(info.value) == f"{path}: {message}" or str(info.value).startswith(f"{path}: {message}")


def test_each_scenario_runs_the_nominal_it_is_said_to():
    """SCENARIO_NOMINALS against the scenarios' own start values: the
    controller's Mn and ren are those of robot_controller(nominal)."""
    assert set(SCENARIO_NOMINALS) == set(SCENARIOS)
    default = ControllerParameters()
    for scenario, nominal in SCENARIO_NOMINALS.items():
        expected = robot_controller(nominal)
        values = SCENARIOS[scenario]
        mn = [values.get(f"controller.Mn[{i}]", default.Mn[i - 1]) for i in (1, 2, 3)]
        assert mn == pytest.approx(list(expected.Mn), rel=1e-12), scenario
        assert values.get("controller.ren", default.ren) == pytest.approx(expected.ren), scenario


def test_the_nominal_of_a_design_and_the_warning(tmp_path):
    path = tmp_path / "d.json"
    path.write_text(json.dumps({**ROBOT_DESIGN, "nominal": "matched"}))
    assert design_nominal(path) == "matched"
    path.write_text(json.dumps(ROBOT_DESIGN))          # a design that does not say
    assert design_nominal(path) is None
    assert nominal_warning(None, "paper", "d.json") is None
    assert nominal_warning("matched", "matched-disturbed", "d.json") is None
    assert nominal_warning("paper", "disturbed", "d.json") is None
    line = nominal_warning("table", "paper", "d.json")
    assert "'table'" in line and "'paper' one" in line and "scenarios with" not in line
    assert "matched, matched-disturbed" in nominal_warning("matched", "paper", "d.json")


def test_a_design_s_values_are_set_with_its_gains():
    """A tuned design (`mgsta-cosim tune`) adds further controller start values."""
    values = {"controller.p": 0.3, "controller.Theta[2]": 1.5, "controller.discretization": 3}
    assert design_gains({**ROBOT_DESIGN, "values": values}) == {
        "controller.k1": 40.0, "controller.k2": 12.5, **values}


@pytest.mark.parametrize("values,message", [
    ([1, 2], "the design's values are [1, 2], not a table"),
    ({"robot.m1": 3.0}, "'robot.m1' is not a controller variable"),
    ({"controller.k1": 50.0}, "'controller.k1' belongs in algorithm1"),
    ({"controller.p": "0.3"}, "'controller.p': value '0.3' is not a number"),
    ({"controller.p": math.inf, "controller.b": True},
     "'controller.p': value inf is not finite; 'controller.b': value True is not a number"),
    ({"p": 0.3}, "p"),
])
def test_bad_values_of_a_design_are_one_line_naming_each(values, message):
    with pytest.raises(GainsError) as info:
        design_gains({**ROBOT_DESIGN, "values": values}, "d.json")
    text = str(info.value)
    assert text.startswith("d.json: ") and message in text and "\n" not in text
