"""`mgsta-cosim campaign` (issue #11, item 3): a bad spec or option is one
line and exit 2, leaving the results folder as it was; SIGTERM (143) and
Ctrl-C (130) keep every finished row, and --resume completes the table."""
import csv
import os
import signal
import subprocess
import sys
import time

import pytest

CLI = [sys.executable, "-m", "mgsta_cosim.cli", "campaign"]

SPEC = """scenario = "paper"
stop_time = {stop}
step = 1e-3
fmus = "{fmus}"
runs = {runs}
method = "random"
seed = 2
[parameters]
"robot.m1" = {{percent = 20}}
"controller.k2" = {{uniform = [8.0, 12.0]}}
[criteria]
steady_s = {{max = 1.0}}
"""


def write_spec(tmp_path, stop=0.3, fmus="native", runs=3):
    path = tmp_path / "spec.toml"
    path.write_text(SPEC.format(stop=stop, fmus=fmus, runs=runs))
    return path


@pytest.fixture
def campaign(cli):
    """`campaign(*args)`: `mgsta-cosim campaign *args` in this process."""
    return lambda *args: cli("campaign", *args)


def rows(path):
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


@pytest.mark.slow
def test_a_run_writes_the_table_and_says_so(campaign, models, tmp_path):
    spec = write_spec(tmp_path)
    done = campaign(spec, "--out", tmp_path / "c", "--models", models, "--workers", "2")
    assert done.returncode == 0, done.stderr
    assert done.stderr == ""
    table = rows(tmp_path / "c" / "runs.csv")
    assert [r["id"] for r in table] == ["0", "1", "2"]
    # short runs (write_spec's stop time) end before the paper's reaching time of 2.7 s
    assert all(r["status"] == "not converged" and r["pass"] == "0" for r in table)
    assert "pass rate:" in done.stdout and f"{tmp_path / 'c' / 'runs.csv'} (3 runs" in done.stdout


@pytest.mark.slow
def test_certify_adds_two_columns_and_a_line(campaign, models, tmp_path):
    """--certify: short runs (not converged: counterexamples of the paper's
    finite-time claim over 0.3 s) are "falsified"; each certificate is the
    plant's own (eq:FeasibCond) margin, around -540 (m1 within 20 %)."""
    done = campaign(write_spec(tmp_path), "--out", tmp_path / "c", "--models", models, "--certify")
    assert done.returncode == 0, done.stderr
    table = rows(tmp_path / "c" / "runs.csv")
    assert all(r["verdict"] == "falsified" for r in table)
    assert all(-700 < float(r["certificate"]) < -400 for r in table)
    assert "Theorem 1 (columns certificate, verdict): 0 certified, 0 not certified, 3 falsified" \
        in done.stdout


@pytest.mark.parametrize("args, problem", [
    (["--runs", "0"], "--runs: '0' is not a positive whole number"),
    (["--runs", "1.5"], "--runs: '1.5' is not a positive whole number"),
    (["--workers", "-2"], "--workers: '-2' is not a positive whole number"),
    (["--scheduler", "somewhere"], "'somewhere' is neither local-dask nor an address"),
])
def test_a_bad_option_is_exit_2(campaign, models, tmp_path, args, problem):
    done = campaign(write_spec(tmp_path), "--out", tmp_path / "c", "--models", models, *args)
    assert done.returncode == 2 and problem in done.stderr
    assert "Traceback" not in done.stderr and not (tmp_path / "c").exists()


@pytest.mark.parametrize("text, problem", [
    ("runs = -1\n", "runs: must be a positive whole number"),
    ("[parameters\n", "not a TOML file"),
    ('[parameters]\n"robot.nothing" = {percent = 5}\n', "robot.nothing: no numeric nominal"),
])
def test_a_bad_spec_is_one_line_and_exit_2(campaign, models, tmp_path, text, problem):
    spec = tmp_path / "bad.toml"
    spec.write_text(text)
    done = campaign(spec, "--out", tmp_path / "c", "--models", models)
    assert done.returncode == 2
    assert done.stderr.startswith("error: ") and problem in done.stderr
    assert len(done.stderr.splitlines()) == 1 and "Traceback" not in done.stderr
    assert not (tmp_path / "c" / "runs.csv").exists()


def test_existing_results_are_kept_without_resume(campaign, models, tmp_path):
    spec = write_spec(tmp_path)
    (tmp_path / "c").mkdir()
    (tmp_path / "c" / "runs.csv").write_text("precious\n")
    done = campaign(spec, "--out", tmp_path / "c", "--models", models)
    assert done.returncode == 2 and "use --resume" in done.stderr
    assert (tmp_path / "c" / "runs.csv").read_text() == "precious\n"


@pytest.mark.parametrize("signum, code", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
@pytest.mark.slow
def test_a_signal_keeps_the_finished_rows_and_resume_completes(campaign, models, tmp_path, signum,
                                                                 code):
    """pythonfmu FMUs (about 0.2 s a run): stopped after two rows (a process
    of its own, for the signal), then resumed."""
    spec = write_spec(tmp_path, stop=0.8, fmus="python", runs=10)
    out = tmp_path / "c"
    proc = subprocess.Popen([*CLI, str(spec), "--out", str(out), "--models", str(models),
                             "--workers", "1"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not (
            (out / "runs.csv").is_file() and len(rows(out / "runs.csv")) >= 2):
        time.sleep(0.05)
    os.killpg(proc.pid, signum) if signum == signal.SIGINT else proc.send_signal(signum)
    _, stderr = proc.communicate(timeout=120)
    assert proc.returncode == code, stderr
    assert "Traceback" not in stderr and f"interrupted ({signal.Signals(signum).name})" in stderr
    assert f"the finished runs are in {out / 'runs.csv'}: the same command with --resume " \
           f"continues it" in stderr
    kept = rows(out / "runs.csv")
    assert 2 <= len(kept) < 10 and all(r["status"] == "not converged" for r in kept)  # 0.8 s < 2.7 s
    done = campaign(spec, "--out", out, "--models", models, "--resume", "--workers", "2")
    assert done.returncode == 0, done.stderr
    final = rows(out / "runs.csv")
    assert [int(r["id"]) for r in final] == list(range(10))
    by_id = {r["id"]: r for r in final}
    assert all(by_id[r["id"]] == r for r in kept)  # the kept rows, unchanged
