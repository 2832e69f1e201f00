"""A run from a file (issue 13, item 4): `run --config FILE.toml` gives the
same CSV as the same settings on the command line, byte for byte, and an
option on the command line wins over the file; `run --gains design.json`
gives the same CSV as --set with those gains and names them as overrides;
bad files are one line, exit 2, and write nothing."""
import json
import math
from pathlib import Path

import pytest

from designs import robot_design
from mgsta_cosim.cosim import read_csv

EXAMPLE = Path(__file__).parents[2] / "examples" / "k1_40.toml"
DESIGN = robot_design(k1=40.5, k2=12.25)


@pytest.fixture
def run(cli):
    """`run(models, out, *args)`: `mgsta-cosim run` into folder `out` with
    `args`, in this process; a Done."""
    return lambda models, out, *args: cli("run", "--models", models, "--out", out, *args)


def record(path):
    return json.loads(Path(path).read_text())


@pytest.mark.slow
def test_a_config_run_equals_the_same_options(run, models, tmp_path):
    config = tmp_path / "run.toml"
    config.write_text('scenario = "disturbed"\nstop_time = 0.2\nstep = 1e-3\nfmus = "native"\n'
                      'plant = "python"\nname = "from_file"\n'
                      '[set]\n"controller.k1" = 40\n"robot.q0[1]" = 0.1\n')
    assert run(models, tmp_path, "--config", config).returncode == 0
    assert run(models, tmp_path, "--scenario", "disturbed", "--stop-time", "0.2", "--step", "1e-3",
               "--fmus", "native", "--plant", "python", "--name", "from_options",
               "--set", "controller.k1=40", "--set", "robot.q0[1]=0.1").returncode == 0
    csv = (tmp_path / "from_file.csv").read_bytes()
    assert csv == (tmp_path / "from_options.csv").read_bytes()
    assert len(read_csv(tmp_path / "from_file.csv")) == 201
    a, b = record(tmp_path / "from_file.json"), record(tmp_path / "from_options.json")
    for key in ("scenario", "stop_time", "step", "fmus", "title", "status", "rows"):
        assert a[key] == b[key], key
    assert a["fmus"]["robot"]["implementation"] == "python"
    assert [(o["name"], o["value"], o["source"]) for o in a["overrides"]] == [
        ("controller.k1", 40, f"--config {config}"), ("robot.q0[1]", 0.1, f"--config {config}")]


@pytest.mark.slow
def test_an_option_on_the_command_line_wins_over_the_file(run, models, tmp_path):
    config = tmp_path / "run.toml"
    config.write_text('scenario = "disturbed"\nstop_time = 0.3\n[set]\n"controller.k1" = 40\n')
    assert run(models, tmp_path, "--config", config, "--scenario", "paper", "--stop-time", "0.2",
               "--set", "controller.k1=41", "--name", "mixed").returncode == 0
    assert run(models, tmp_path, "--stop-time", "0.2", "--set", "controller.k1=41").returncode == 0
    assert (tmp_path / "mixed.csv").read_bytes() == (tmp_path / "paper.csv").read_bytes()
    mixed = record(tmp_path / "mixed.json")
    assert mixed["scenario"] == "paper" and mixed["stop_time"] == 0.2 and mixed["rows"] == 201
    assert [(o["value"], o["used"]) for o in mixed["overrides"]] == [(40, False), (41, True)]
    assert mixed["title"] == "scenario 'paper' with controller.k1=41"


@pytest.mark.slow
def test_the_example_file_runs(run, models, tmp_path):
    assert run(models, tmp_path, "--config", EXAMPLE, "--stop-time", "0.2").returncode == 0
    shown = record(tmp_path / "disturbed_k1_40.json")
    assert shown["scenario"] == "disturbed" and shown["stop_time"] == 0.2
    assert {(o["name"], o["value"]) for o in shown["overrides"]} == {("controller.k1", 40),
                                                                       ("controller.k2", 13)}
    assert (tmp_path / "disturbed_k1_40_summary.txt").read_text().startswith(
        "Summary: scenario 'disturbed' with controller.k1=40, controller.k2=13\n")


BAD_FILES = [
    (None, "cannot read the run file (No such file or directory)"),
    ('scenario = "paper"\nstop_time =\n', "not a TOML file (Invalid value (at line 2"),
    ('stop-time = 2\n', "unknown key 'stop-time' (allowed: scenario, stop_time, step, fmus, "
                        "controller, plant, fmi, name, gains, set)"),
    ('stop_time = "2"\n', "stop_time: must be a positive number of seconds, not '2'"),
    ('scenario = "papr"\n', "scenario: unknown scenario 'papr'"),
    ('controller = "C"\n', "controller: unknown implementation 'C' (choose from native, python)"),
    ('[set]\nk1 = 40\n', "set: 'k1' is not of the form instance.variable"),
    ('name = "../elsewhere"\n', "name: the name '../elsewhere' holds a path separator"),
    ('gains = "missing.json"\n', "missing.json: cannot read the gains file"),
]


@pytest.mark.parametrize("content,message", BAD_FILES)
def test_a_bad_file_is_one_line_and_writes_nothing(run, models, tmp_path, content, message):
    config = tmp_path / "run.toml"
    if content is not None:
        config.write_text(content)
    out = tmp_path / "out"
    done = run(models, out, "--config", config)
    assert done.returncode == 2
    lines = done.stderr.splitlines()
    named = tmp_path / "missing.json" if "missing.json" in message else config
    assert len(lines) == 1 and lines[0].startswith(f"error: {named}: ") and message in lines[0], lines
    assert not out.exists()


@pytest.mark.slow
def test_the_gains_of_a_design_equal_set(run, models, tmp_path):
    design = tmp_path / "design.json"
    design.write_text(json.dumps(DESIGN, indent=2))
    gains = run(models, tmp_path, "--stop-time", "0.2", "--gains", design, "--name", "gains")
    assert gains.returncode == 0
    assert run(models, tmp_path, "--stop-time", "0.2", "--set", "controller.k1=40.5",
               "--set", "controller.k2=12.25", "--name", "set").returncode == 0
    assert (tmp_path / "gains.csv").read_bytes() == (tmp_path / "set.csv").read_bytes()
    shown = record(tmp_path / "gains.json")
    assert shown["overrides"] == [
        {"name": "controller.k1", "value": 40.5, "source": f"--gains {design}", "used": True},
        {"name": "controller.k2", "value": 12.25, "source": f"--gains {design}", "used": True}]
    title = "Summary: scenario 'paper' with controller.k1=40.5, controller.k2=12.25"
    assert (tmp_path / "gains_summary.txt").read_text().splitlines()[0] == title
    assert title in gains.stdout


@pytest.mark.slow
def test_a_tuned_design_s_values_equal_set_too(run, models, tmp_path):
    """A design with "values" (`mgsta-cosim tune`'s design.json) sets them
    with its gains, as --set of each would."""
    design = tmp_path / "tuned.json"
    values = {"controller.discretization": 3, "controller.p": 0.3, "controller.Theta[2]": 1.5}
    design.write_text(json.dumps({**DESIGN, "values": values}))
    assert run(models, tmp_path, "--stop-time", "0.2", "--gains", design,
               "--name", "tuned").returncode == 0
    sets = [a for n, v in [("controller.k1", 40.5), ("controller.k2", 12.25), *values.items()]
            for a in ("--set", f"{n}={v}")]
    assert run(models, tmp_path, "--stop-time", "0.2", *sets, "--name", "set").returncode == 0
    assert (tmp_path / "tuned.csv").read_bytes() == (tmp_path / "set.csv").read_bytes()
    used = {o["name"]: o["value"] for o in record(tmp_path / "tuned.json")["overrides"]}
    assert used == {"controller.k1": 40.5, "controller.k2": 12.25, **values}
    unknown = tmp_path / "unknown.json"
    unknown.write_text(json.dumps({**DESIGN, "values": {"controller.nope": 1.0}}))
    done = run(models, tmp_path / "u", "--stop-time", "0.2", "--gains", unknown)
    assert done.returncode == 2 and "no variable 'nope'" in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1, done.stderr


@pytest.mark.slow
def test_gains_from_the_file_and_set_over_them(run, models, tmp_path):
    (tmp_path / "d.json").write_text(json.dumps(DESIGN))
    config = tmp_path / "run.toml"
    config.write_text('gains = "d.json"\nstop_time = 0.2\nname = "f"\n')
    assert run(models, tmp_path, "--config", config, "--set", "controller.k2=13").returncode == 0
    assert run(models, tmp_path, "--stop-time", "0.2", "--set", "controller.k1=40.5",
               "--set", "controller.k2=13").returncode == 0
    assert (tmp_path / "f.csv").read_bytes() == (tmp_path / "paper.csv").read_bytes()
    assert record(tmp_path / "f.json")["title"] == \
        "scenario 'paper' with controller.k1=40.5, controller.k2=13"


def variant(**changes):
    return json.dumps(robot_design(**{"k1": 40.5, "k2": 12.25, **changes}))


@pytest.mark.parametrize("content,message", [
    (variant(feasible=False, message="Algorithm 1 step 2 infeasible for every p2",
             k1=math.nan, k2=math.nan),
     "the design found no gains: Algorithm 1 step 2 infeasible for every p2"),
    (json.dumps({**DESIGN, "model": "academic gbar=0.2"}),
     "a design of the 'academic gbar=0.2' example, not of the robot"),
    (json.dumps({"scenario": "paper", "runs": 10}), "not a gain design"),
    ("controller.k1 = 40\n", "not a JSON file"),
    (None, "cannot read the gains file (No such file or directory)"),
])
def test_a_bad_gains_file_is_one_line_and_writes_nothing(run, models, tmp_path, content, message):
    design = tmp_path / "design.json"
    if content is not None:
        design.write_text(content)
    out = tmp_path / "out"
    done = run(models, out, "--gains", design)
    assert done.returncode == 2
    lines = done.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {design}: ") and message in lines[0]
    assert not out.exists()


@pytest.mark.slow
def test_the_output_of_a_real_design_is_usable(run, cli, models, tmp_path):
    """`design robot --nominal matched --p 0.5 --json` on a reduced sampling
    (the paper's nominal has no gains, p = 0.4 is refused) feeds `run --gains`
    as it is; it names its nominal, and a scenario with another nominal model
    warns once."""
    design = cli("design", "robot", "--nominal", "matched", "--p", "0.5", "--json",
                 "--directions", "2", "--grid", "2")
    assert design.returncode == 0, design.stderr
    path = tmp_path / "design.json"
    path.write_text(design.stdout)
    gains = json.loads(design.stdout)["algorithm1"]
    matched = run(models, tmp_path, "--gains", path, "--stop-time", "0.02", "--scenario", "matched")
    assert matched.returncode == 0
    shown = record(tmp_path / "matched.json")
    assert [(o["name"], o["value"]) for o in shown["overrides"]] == [
        ("controller.k1", gains["k1"]), ("controller.k2", gains["k2"])]
    assert json.loads(design.stdout)["nominal"] == "matched"
    assert "nominal" not in matched.stderr
    paper = run(models, tmp_path, "--gains", path, "--stop-time", "0.02", "--scenario", "paper")
    assert paper.returncode == 3     # the matched gains on the paper's nominal diverge
    warned = [line for line in paper.stderr.splitlines()
              if line.startswith("warning:") and "nominal" in line]   # (and the verdict's)
    assert warned == [f"warning: the gains of {path} were designed for the 'matched' nominal "
                      "model, but scenario 'paper' runs the controller with the 'paper' one; "
                      "scenarios with that nominal: matched, matched-disturbed"]
