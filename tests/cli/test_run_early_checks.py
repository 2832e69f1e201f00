"""`run` refuses what it can know is wrong before it builds or loads
anything (issue 27): a --step the implicit discretizations cannot take
(step x controller.sample_steps must be controller.h, the FMUs' own rule,
equations.mgsta.off_period), and prints its header only once the run has
taken its start values, so that a bad --set is its error line alone."""
import pytest

from mgsta_cosim.study.runner import sampling_problem


@pytest.mark.parametrize("sets,step", [
    (["controller.discretization=2"], "2e-3"),
    (["controller.discretization=3", "controller.sample_steps=2"], "1e-3"),
    (["controller.discretization=2", "controller.h=0.002"], "1e-3"),
])
def test_an_implicit_mode_s_step_is_refused_before_anything_is_built(cli, tmp_path, sets, step):
    empty = tmp_path / "models"
    args = [a for s in sets for a in ("--set", s)]
    done = cli("run", "--models", empty, "--out", tmp_path / "out", "--step", step, *args)
    assert done.returncode == 2 and done.stdout == ""
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "(implicit)" in lines[0] and "controller.h" in lines[0], lines
    assert not empty.exists()


def test_the_rule_is_the_fmus_one():
    """N h_c = h within 1e-9 h in the implicit modes; the explicit one warns instead."""
    assert sampling_problem("paper", {"controller.discretization": 2}, 1e-3) is None
    assert sampling_problem("paper", {"controller.discretization": 2,
                                      "controller.sample_steps": 4}, 2.5e-4) is None
    assert sampling_problem("paper", {"controller.discretization": 3,
                                      "controller.h": 1e-3 * (1 + 1e-12)}, 1e-3) is None
    assert sampling_problem("paper", {"controller.discretization": 3,
                                      "controller.h": 1e-3 * (1 + 1e-8)}, 1e-3)
    assert sampling_problem("paper", {}, 5e-3) is None   # explicit: the FMU warns, runs
    text = sampling_problem("matched", {"controller.discretization": 2}, 2e-3)
    assert text == ("--step 0.002 s with controller.discretization = 2 (implicit): the implicit "
                    "modes need the step times controller.sample_steps (1) to be controller.h "
                    "(0.001 s); use --step 0.001 or --set controller.h=0.002")


@pytest.mark.slow
def test_an_accepted_implicit_step_runs(cli, models, tmp_path):
    done = cli("run", "--models", models, "--out", tmp_path, "--stop-time", "0.02", "--step",
               "2e-3", "--set", "controller.discretization=2", "--set", "controller.h=0.002")
    assert done.returncode == 0, done.stderr


def test_a_bad_set_is_its_error_alone(cli, models, tmp_path):
    done = cli("run", "--models", models, "--out", tmp_path / "out", "--stop-time", "0.02",
               "--set", "controller.nope=2")
    assert done.returncode == 2
    assert "run:" not in done.stdout and "controller: native" not in done.stdout, done.stdout
    assert done.stderr.strip() == "error: controller: no variable 'nope' in MGSTAControllerNative"


def test_a_good_run_still_prints_its_header_first(cli, models, tmp_path):
    done = cli("run", "--models", models, "--out", tmp_path, "--stop-time", "0.02")
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0] == "run: scenario 'paper'" and lines[1].startswith("robot: native (")
    assert lines[4].startswith("wrote ")
