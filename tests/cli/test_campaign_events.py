"""`mgsta-cosim campaign` with timed events (#23 item 2): the shipped
campaigns/events.toml (disturbance steps of the robot at sampled times and
sizes) on a fresh folder; a bad event or one the closed loop refuses is
one line naming the spec, exit 2, before any run."""
import csv
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "campaigns" / "events.toml"


@pytest.mark.slow
def test_the_shipped_example_runs_with_its_event_columns(cli, models, tmp_path):
    done = cli("campaign", EXAMPLE, "--runs", 2, "--workers", 1, "--models", models,
               "--out", "ev")
    assert done.returncode == 0, done.stderr
    with open(tmp_path / "ev" / "runs.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0])[2:8] == ["robot.m1", "event1.time", "event1.robot.w[1]", "event2.time",
                                  "event2.ramp", "event2.robot.w[3]"]
    for row in rows:
        assert 2.0 <= float(row["event1.time"]) <= 6.0 and abs(float(row["event1.robot.w[1]"])) <= 20
        assert 1.0 <= float(row["event2.time"]) <= 5.0 and 0.5 <= float(row["event2.ramp"]) <= 2
        assert row["status"] in ("converged", "not converged", "diverged")
    worst = tmp_path / "ev" / "worst" / "worst.csv"   # the worst run re-run with its events
    with open(worst, newline="") as f:
        last = list(csv.DictReader(f))[-1]
    chosen = max(rows, key=lambda r: float(r["steady_s"]))
    assert float(last["robot.w[1]"]) == float(chosen["event1.robot.w[1]"])
    assert float(last["robot.w[3]"]) == float(chosen["event2.robot.w[3]"])


@pytest.mark.parametrize("event, problem", [
    ('time = {uniform = [5, 1]}\nset = {"robot.w[1]" = 1.0}',
     "event 1: time: uniform = [low, high] with finite low <= high"),
    ('time = 1.0\nset = {"robot.m1" = 3.0}', "event 1: robot.m1 is a fixed parameter, not tunable"),
    ('time = 1.0\nset = {"controller.q[1]" = 0.1}',
     "event 1: controller.q[1] is connected to robot.qm[1]: an event cannot set it"),
])
def test_a_bad_event_is_exit_2_naming_the_spec_before_any_run(cli, models, tmp_path, event, problem):
    spec = tmp_path / "bad.toml"
    spec.write_text(f'scenario = "paper"\nstop_time = 1.0\nruns = 2\n[[event]]\n{event}\n')
    done = cli("campaign", spec, "--models", models, "--out", "o")
    assert done.returncode == 2 and done.stderr.count("\n") == 1 and "Traceback" not in done.stderr
    assert done.stderr.startswith(f"error: {spec}: ") and problem in done.stderr
    assert not (tmp_path / "o" / "runs.csv").exists()


def test_design_certify_refuses_a_spec_with_events(cli, tmp_path):
    spec = tmp_path / "ev.toml"
    spec.write_text('scenario = "paper"\n[[event]]\ntime = 1.0\nset = {"robot.w[1]" = 1.0}\n')
    done = cli("design", "certify", spec)
    assert done.returncode == 2 and done.stderr.count("\n") == 1
    assert "design certify: the certificate (Theorem 1) is of the plant's fixed values, it " \
        "does not cover timed events" in done.stderr
