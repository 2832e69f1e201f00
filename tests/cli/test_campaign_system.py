"""`mgsta-cosim campaign SPEC.toml` over any SSP system (#23 item 6): end to
end on an SSP of the engine tests' C FMUs (system_specs.plant_ssp), its
results folder checked against the closed form of each row; a bad spec
or a refused column is one line, exit 2, before any run."""
import csv
import math
from pathlib import Path

import pytest

from system_specs import plant_ssp

SPEC = """\
# the ramp ramp.x = x0 + k t over 1 s (drive.u = 1 in the base variant)
system = "models/Plant.ssp"
stop_time = 1.0
step = 0.01
runs = 6
seed = 2
[parameters]
"ramp.x0" = {uniform = [0, 0.5]}
"drive.k" = {uniform = [1, 2]}
[metrics]
final_x = "final(ramp.x)"
reach = "cross_time(ramp.x, 1.0)"
[criteria]
final_x = {min = 1.5}
"""


@pytest.fixture
def spec(tmp_path):
    (tmp_path / "models").mkdir()
    plant_ssp(tmp_path / "models")
    path = tmp_path / "specs" / "ramp.toml"
    path.parent.mkdir()
    path.write_text(SPEC.replace('"models/', '"../models/'))
    return path


def test_a_campaign_over_a_system_runs_end_to_end(cli, spec, tmp_path):
    done = cli("campaign", spec, "--workers", 1)
    assert done.returncode == 0, done.stderr
    out = tmp_path / "ramp"                       # the spec's file name
    with open(out / "runs.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 6
    for row in rows:
        x0, k = float(row["ramp.x0"]), float(row["drive.k"])
        assert float(row["final_x"]) == pytest.approx(x0 + k * 1.0, rel=1e-12)
        assert float(row["reach"]) == pytest.approx((1 - x0) / k, rel=1e-9)
        assert row["pass"] == ("1" if x0 + k >= 1.5 else "0") and row["status"] == "completed"
    passed = sum(row["pass"] == "1" for row in rows)
    assert 0 < passed < 6
    assert done.stdout.startswith(f"wrote ramp/runs.csv (6 runs, {passed} passed, 0 failed), "
                                  f"summary.txt and histograms.png\nruns: 6 (completed 6, failed 0)\n")
    assert done.stdout.endswith((out / "summary.txt").read_text())
    assert (out / "histograms.png").is_file() and done.stderr == ""


def test_a_bad_metric_is_one_line_and_exit_2(cli, spec, tmp_path):
    spec.write_text('pass = "reach < 1 and __class__"\n'
                    + spec.read_text().replace('"cross_time(ramp.x, 1.0)"', '"ramp.x > 1"'))
    done = cli("campaign", spec)
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "Traceback" not in done.stderr
    assert done.stderr.startswith(f"error: {spec}: metrics.reach: 'ramp.x > 1': a comparison is "
                                  f"not a metric")
    assert "pass: 'reach < 1 and __class__': unknown metric '__class__'" in done.stderr
    assert not (tmp_path / "ramp").exists()


def test_a_column_the_system_lacks_is_exit_2_before_any_run(cli, spec, tmp_path):
    spec.write_text(spec.read_text().replace("final(ramp.x)", "final(ramp.y) + max(decay.q)"))
    done = cli("campaign", spec, "--out", "o")
    assert done.returncode == 2 and done.stderr.count("\n") == 1
    assert "metrics.final_x: 'final(ramp.y) + max(decay.q)': no column 'ramp.y' in the system" \
        in done.stderr
    assert "no column 'decay.q'" in done.stderr
    assert not (tmp_path / "o" / "runs.csv").exists()


def test_a_missing_system_file_is_exit_2(cli, spec):
    spec.write_text(spec.read_text().replace("Plant.ssp", "Nothing.ssp"))
    done = cli("campaign", spec)
    assert done.returncode == 2 and "system file not found" in done.stderr
    assert done.stderr.count("\n") == 1


def test_certify_is_exit_2_for_a_system(cli, spec):
    done = cli("campaign", spec, "--certify")
    assert done.returncode == 2 and "--certify is for the closed loop's campaigns" in done.stderr


def test_design_certify_refuses_a_campaign_over_a_system(cli, spec):
    done = cli("design", "certify", spec)
    assert done.returncode == 2 and done.stderr.count("\n") == 1
    assert "design certify takes a campaign of the closed loop (a scenario), not one over a " \
        "system" in done.stderr


def test_a_failing_run_is_a_failed_row_of_the_cli_table(cli, spec, tmp_path):
    plant_ssp(tmp_path / "models", faulty=True)
    spec.write_text(spec.read_text().replace('"drive.k" = {uniform = [1, 2]}',
                                             '"faulty.fail_at" = {choices = [0.5, 2.0]}'))
    done = cli("campaign", spec, "--workers", 1, "--out", "f")
    assert done.returncode == 0, done.stderr
    with open(tmp_path / "f" / "runs.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    for row in rows:
        if row["faulty.fail_at"] == "0.5":
            assert row["status"] == "failed" and "fmi2Error" in row["message"]
            assert math.isnan(float(row["final_x"])) and row["pass"] == "0"
        else:
            assert row["status"] == "completed"
            assert float(row["final_x"]) == pytest.approx(float(row["ramp.x0"]) + 1.0, rel=1e-12)
    failed = sum(row["status"] == "failed" for row in rows)
    assert 0 < failed < 6 and f"{failed} failed)" in done.stdout


@pytest.mark.slow
def test_the_shipped_example_builds_the_models_it_needs(cli, tmp_path):
    """campaigns/closed_loop_metrics.toml from a folder without models/: the
    system is in --models, which the campaign builds first (a fresh clone)."""
    (tmp_path / "campaigns").mkdir()
    shipped = Path(__file__).resolve().parents[2] / "campaigns" / "closed_loop_metrics.toml"
    (tmp_path / "campaigns" / "closed_loop_metrics.toml").write_text(shipped.read_text())
    done = cli("campaign", "campaigns/closed_loop_metrics.toml", "--runs", 2, "--workers", 1)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "models" / "ClosedLoopNative.ssp").is_file()
    with open(tmp_path / "closed_loop_metrics" / "runs.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [row["status"] for row in rows] == ["completed", "completed"]
    for row in rows:   # the error starts at the sampled offset (the reference starts at 0)
        assert float(row["max_x_error"]) >= abs(float(row["robot.q0[1]"]))
