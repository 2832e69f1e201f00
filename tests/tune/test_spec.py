"""The tuning spec (mgsta_cosim.tune.spec): the shipped one loads, a bad
one is one line naming the file and every problem."""
from pathlib import Path

import pytest

from mgsta_cosim.tune.spec import TuneSpecError, load_tune_spec

ROOT = Path(__file__).resolve().parents[2]

GOOD = """trials = 3
seed = 1
[objective]
minimize = "reaching_time.p95"
[constraints]
converged = {min = 1.0}
[variables]
"controller.k1" = {range = [10.0, 400.0], log = true}
"controller.discretization" = {choices = [1, 3]}
[holdout]
seed = 8
runs = 5
[campaign]
scenario = "paper"
stop_time = 1.0
runs = 4
seed = 7
[campaign.parameters]
"robot.m1" = {percent = 20}
"""


def write(tmp_path, text):
    path = tmp_path / "tune.toml"
    path.write_text(text)
    return path


def test_the_shipped_spec_holds_out_other_plants():
    spec = load_tune_spec(ROOT / "campaigns" / "tune_robot.toml")
    assert spec.holdout_seed != spec.campaign.seed
    assert spec.holdout().seed == spec.holdout_seed
    assert spec.holdout().parameters == spec.campaign.parameters
    names = [v.name for v in spec.variables]
    assert {"controller.k1", "controller.k2", "controller.discretization"} <= set(names)
    assert spec.campaign.start_values["robot.nu_max"] == 12.0
    assert spec.campaign.parameters["robot.q0[1]"] == {"uniform": [-3.0, 3.0]}


def test_a_good_spec(tmp_path):
    spec = load_tune_spec(write(tmp_path, GOOD))
    assert (spec.trials, spec.seed, spec.holdout_runs, spec.campaign.runs) == (3, 1, 5, 4)
    k1, disc = spec.variables
    assert (k1.low, k1.high, k1.log) == (10.0, 400.0, True)
    assert disc.choices == (1, 3)


@pytest.mark.parametrize("old, new, problems", [
    ("seed = 8", "seed = 7", ["holdout.seed: 7 is the training campaign's seed"]),
    ('minimize = "reaching_time.p95"', 'minimize = "speed.p95"',
     ["objective.minimize: unknown statistic"]),
    ("converged = {min = 1.0}", 'converged = {min = 1.0}\n"floor_s.p99" = {max = 1}',
     ["constraints.floor_s.p99: unknown statistic"]),
    ("{range = [10.0, 400.0], log = true}", "{range = [-1.0, 400.0], log = true}",
     ["variables.controller.k1: range = [low, high]"]),
    ('"controller.discretization"', '"robot.m2"',
     ["variables.robot.m2: a design variable is a controller's"]),
    ("trials = 3", "trials = 0\ncolour = 1",
     ["unknown key 'colour'", "trials: must be a whole number"]),
    ('"robot.m1" = {percent = 20}', '"robot.m1" = {percent = 20}\n"controller.k1" = {uniform = [1, 2]}',
     ["variables.controller.k1: also fixed or sampled by the campaign"]),
    ('runs = 4', 'runs = -4', ["campaign: runs: must be a positive whole number"]),
])
def test_a_bad_spec_is_one_line_with_every_problem(tmp_path, old, new, problems):
    path = write(tmp_path, GOOD.replace(old, new))
    with pytest.raises(TuneSpecError) as caught:
        load_tune_spec(path)
    message = str(caught.value)
    assert "\n" not in message and message.startswith(str(path))
    for problem in problems:
        assert problem in message


def test_missing_tables_are_named(tmp_path):
    with pytest.raises(TuneSpecError) as caught:
        load_tune_spec(write(tmp_path, "trials = 2\n"))
    for table in ("campaign:", "holdout:", "variables:", "objective:"):
        assert table in str(caught.value)
