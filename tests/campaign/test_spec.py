"""The campaign spec (issue #11, item 2): the shipped spec loads; every
bad entry is one line naming it; `percent` is around the nominal."""
import math
from pathlib import Path

import pytest

from mgsta_cosim.campaign import Spec, SpecError, load_spec, parse_spec, sampled_values

ROOT = Path(__file__).resolve().parents[2]

HOSTILE = [
    ("colour = 1", "unknown key 'colour'"),
    ('scenario = "windy"', "unknown scenario 'windy'"),
    ("stop_time = -1.0", "stop_time: must be a positive"),
    ("step = 0", "step: must be a positive"),
    ('step = "fast"', "step: must be a positive"),
    ("stop_time = inf", "stop_time: must be a positive"),
    ("runs = 0", "runs: must be a positive whole number"),
    ("runs = true", "runs: must be a positive whole number"),
    ("runs = 2.5", "runs: must be a positive whole number"),
    ('method = "sobol"', "unknown method 'sobol'"),
    ("seed = -3", "seed: must be a whole number"),
    ('fmus = "fortran"', "fmus: unknown implementation 'fortran' (choose from native, python)"),
    ('[parameters]\nm1 = {uniform = [1, 2]}', "parameters.m1: must be named instance.variable"),
    ('[parameters]\n"robot.m1" = {uniform = [2, 1]}', "low <= high"),
    ('[parameters]\n"robot.m1" = {uniform = [1, nan]}', "low <= high"),
    ('[parameters]\n"robot.m1" = {uniform = [1]}', "uniform = [low, high]"),
    ('[parameters]\n"robot.m1" = {percent = -5}', "percent must be a finite number >= 0"),
    ('[parameters]\n"robot.m1" = {normal = [1, 0]}', "sd > 0"),
    ('[parameters]\n"robot.m1" = {choices = []}', "choices must be a non-empty list"),
    ('[parameters]\n"robot.m1" = {choices = ["a"]}', "choices must be a non-empty list"),
    ('[parameters]\n"robot.m1" = {uniform = [1, 2], clip = [0, 3]}', "clip"),
    ('[parameters]\n"robot.m1" = {normal = [1, 1], clip = [3, 0]}', "clip"),
    ('[parameters]\n"robot.m1" = {uniform = [1, 2], percent = 3}', "exactly one of"),
    ('[parameters]\n"robot.m1" = {uniform = [1, 2], levels = 0}', "levels must be"),
    ('[parameters]\n"robot.m1" = 3', "must be a table"),
    ("parameters = 3", "parameters: must be a table"),
    ('[criteria]\nspeed = {max = 1}', "criteria.speed: unknown metric"),
    ('[criteria]\nsteady_s = {below = 1}', "criteria.steady_s: must be a table"),
    ('[criteria]\nsteady_s = 0.05', "criteria.steady_s: must be a table"),
]


@pytest.mark.parametrize("text, problem", HOSTILE, ids=[h[1] for h in HOSTILE])
def test_a_bad_entry_is_one_line_naming_it(tmp_path, text, problem):
    path = tmp_path / "bad.toml"
    path.write_text(text + "\n")
    with pytest.raises(SpecError) as info:
        load_spec(path)
    message = str(info.value)
    assert problem in message and len(message.splitlines()) == 1
    assert message.startswith(str(path))


def test_every_problem_is_named_on_one_line(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text('runs = 0\nstep = -1\n[parameters]\n"robot.m1" = {uniform = [2, 1]}\n')
    with pytest.raises(SpecError) as info:
        load_spec(path)
    message = str(info.value)
    assert len(message.splitlines()) == 1 and message.startswith(f"{path}: ")
    problems = message.removeprefix(f"{path}: ").split("; ")
    assert [p.split(":")[0] for p in problems] == ["step", "runs", "parameters.robot.m1"]


@pytest.mark.parametrize("content", [b"runs = = 3\n", b"\xff\xfe\x00binary", b"[parameters\n"])
def test_not_toml_is_one_line(tmp_path, content):
    path = tmp_path / "bad.toml"
    path.write_bytes(content)
    with pytest.raises(SpecError) as info:
        load_spec(path)
    assert "not a TOML file" in str(info.value) and len(str(info.value).splitlines()) == 1


def test_missing_file_is_one_line(tmp_path):
    with pytest.raises(SpecError, match="cannot read the campaign spec"):
        load_spec(tmp_path / "none.toml")


def test_the_shipped_spec_loads():
    spec = load_spec(ROOT / "campaigns" / "robustness.toml")
    assert (spec.scenario, spec.stop_time, spec.step, spec.fmus) == ("disturbed", 10.0, 1e-3, "native")
    assert spec.runs == 1000 and spec.method == "lhs"
    for name in ("robot.payload_mass", "robot.payload_inertia", "robot.payload_time",
                 "robot.effectiveness[1]", "robot.fault_time", "robot.m1", "robot.w_amp[1]"):
        assert name in spec.parameters
    assert spec.parameters["robot.payload_mass"]["uniform"] == [0.0, 0.5 * 2.8]
    assert spec.parameters["robot.effectiveness[1]"]["uniform"] == [0.5, 1.0]


def test_the_shipped_initial_states_spec_loads_and_fits_the_loop(models):
    from mgsta_cosim import study
    from mgsta_cosim.campaign.spec import check_against

    spec = load_spec(ROOT / "campaigns" / "initial_states.toml")
    assert (spec.scenario, spec.stop_time, spec.fmus, spec.runs) == ("paper", 20.0, "native", 500)
    assert spec.parameters["robot.q0[1]"]["uniform"] == [-5.0, 5.0]
    assert spec.parameters["robot.q0[3]"]["uniform"] == [-math.pi, math.pi]
    assert {f"robot.dq0[{i}]" for i in (1, 2, 3)} <= set(spec.parameters)
    check_against(spec, study.system(models, fmus="native"))      # every name is the loop's


def test_percent_is_around_the_nominal_and_needs_one():
    spec = parse_spec({"runs": 64, "parameters": {"robot.m1": {"percent": 20},
                                                  "robot.fv[2]": {"percent": 50}}})
    rows = sampled_values(spec, {"robot.m1": 2.8, "robot.fv[2]": 1e-4})
    m1 = [r["robot.m1"] for r in rows]
    fv = [r["robot.fv[2]"] for r in rows]
    assert 2.8 * 0.8 <= min(m1) < 2.8 * 0.81 and 2.8 * 1.19 < max(m1) <= 2.8 * 1.2
    assert 0.5e-4 <= min(fv) and max(fv) <= 1.5e-4
    with pytest.raises(SpecError, match="robot.m1: no numeric nominal value in scenario 'paper'"):
        sampled_values(spec, {"robot.fv[2]": 1e-4})


def test_defaults():
    assert parse_spec({}) == Spec()
