"""`mgsta-cosim tune` end to end (issue #26): a tiny real tune (3
candidates, 2 runs of 1 s) writes every file, its design.json runs with
`run --gains` exactly as --set of each tuned value; a bad spec or option
is one line and exit 2."""
import csv
import json

import pytest

from mgsta_cosim import tune as tuning

SPEC = """trials = 3
seed = 4
[campaign]
scenario = "paper"
stop_time = 1.0
step = 1e-3
fmus = "native"
runs = 2
seed = 3
[campaign.parameters]
"robot.m1" = {percent = 20}
[holdout]
seed = 5
runs = 2
[variables]
"controller.k1" = {range = [30.0, 120.0]}
"controller.discretization" = {choices = [1, 3]}
"controller.p" = {range = [0.4, 0.6]}
[objective]
minimize = "reaching_time.p95"
[constraints]
"max_nu.max" = {max = 12.0}
"""

@pytest.fixture
def tune(cli):
    """`tune(*args)`: `mgsta-cosim tune *args` in this process."""
    return lambda *args: cli("tune", *args)


@pytest.mark.slow
def test_a_tiny_tune_writes_every_file_and_its_design_runs(tune, cli, models, tmp_path):
    spec = tmp_path / "tune.toml"
    spec.write_text(SPEC)
    done = tune(spec, "--models", models, "--out", "t", "--workers", "1")
    assert done.returncode == 0, done.stderr
    out = tmp_path / "t"
    for name in ("trials.csv", "best.json", "design.json", "holdout.csv", "summary.txt",
                 "pareto.png", "envelopes.png"):
        assert (out / name).is_file(), name
    with open(out / "trials.csv") as f:
        trials = list(csv.DictReader(f))
    assert len(trials) == 3 and {t["campaign_seed"] for t in trials} == {"3"}
    with open(out / "holdout.csv") as f:
        holdout = list(csv.DictReader(f))
    assert [(r["design"], r["seed"], r["runs"]) for r in holdout] == [("paper", "5", "2"),
                                                                     ("tuned", "5", "2")]
    for design in ("paper", "tuned"):
        with open(out / "holdout" / design / "runs.csv") as f:
            assert len(list(csv.DictReader(f))) == 2
    assert "3 candidate campaigns of 2 runs" in done.stdout
    design = json.loads((out / "design.json").read_text())
    best = json.loads((out / "best.json").read_text())["values"]
    assert design["algorithm1"]["k1"] == best["controller.k1"]
    assert design["values"] == {k: v for k, v in best.items() if k != "controller.k1"}
    gains = cli("run", "--models", models, "--out", "r", "--stop-time", "0.2", "--gains",
                out / "design.json", "--name", "gains")
    assert gains.returncode == 0, gains.stderr
    sets = [a for n, v in [("controller.k1", design["algorithm1"]["k1"]),
                           ("controller.k2", design["algorithm1"]["k2"]),
                           *design["values"].items()] for a in ("--set", f"{n}={v!r}")]
    assert cli("run", "--models", models, "--out", "r", "--stop-time", "0.2", *sets,
               "--name", "set").returncode == 0
    assert (tmp_path / "r" / "gains.csv").read_bytes() == (tmp_path / "r" / "set.csv").read_bytes()
    again = tune(spec, "--models", models, "--out", "t", "--workers", "1")
    assert again.returncode == 2 and "--resume" in again.stderr
    twice = tune(spec, "--models", models, "--out", "t2", "--workers", "2")
    assert twice.returncode == 0
    assert (tmp_path / "t2" / "trials.csv").read_bytes() == (out / "trials.csv").read_bytes()
    assert (tmp_path / "t2" / "holdout.csv").read_bytes() == (out / "holdout.csv").read_bytes()
    resumed = tune(spec, "--models", models, "--out", "t", "--workers", "1", "--resume")
    assert resumed.returncode == 0 and "(3 candidates, 0 run now)" in resumed.stdout
    assert (out / "best.json").read_text() == json.dumps(
        json.loads((out / "best.json").read_text()), indent=2) + "\n"


@pytest.mark.parametrize("args, problem", [
    (["--trials", "0"], "argument --trials"),
    (["--runs", "x"], "argument --runs"),
])
def test_a_bad_option_is_exit_2(tune, tmp_path, args, problem):
    spec = tmp_path / "tune.toml"
    spec.write_text(SPEC)
    done = tune(spec, *args)
    assert done.returncode == 2 and problem in done.stderr


def test_ctrl_c_says_resume_continues(tune, tmp_path, monkeypatch):
    def interrupted(*args):
        raise KeyboardInterrupt
    monkeypatch.setattr(tuning, "tune", interrupted)
    spec = tmp_path / "tune.toml"
    spec.write_text(SPEC)
    done = tune(spec, "--out", "t")
    assert done.returncode == 130
    assert "t/trials.csv: --resume continues the same search" in done.stderr


def test_a_bad_spec_is_one_line_and_exit_2(tune, tmp_path):
    spec = tmp_path / "tune.toml"
    spec.write_text(SPEC.replace("seed = 5", "seed = 3").replace('"controller.p"', '"robot.p"'))
    done = tune(spec, "--out", "t")
    lines = done.stderr.splitlines()
    assert done.returncode == 2 and len(lines) == 1 and lines[0].startswith(f"error: {spec}: ")
    assert "holdout.seed: 3 is the training campaign's seed" in lines[0]
    assert "variables.robot.p: a design variable is a controller's" in lines[0]
    assert not (tmp_path / "t").exists()
