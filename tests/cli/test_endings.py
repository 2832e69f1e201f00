"""How `mgsta-cosim run` and `simulate` end (issue #9, items 1, 12, 17, 18):
an FMU that asks to stop is exit 0 with a line; a write that fails
mid-run keeps every complete row and exits 1; SIGTERM is exit 143 and
Ctrl-C 130 for both commands, with complete rows and a `# stopped` note;
the CSV is flushed at least every second; a diverging run says so."""
import os
import resource
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from c_fmus import built_fmus
from mgsta_cosim.cosim import Component, Connection, System, read_csv, write_ssp
from mgsta_cosim.study.outputs import staging_folder

CLI = [sys.executable, "-m", "mgsta_cosim.cli"]


@pytest.fixture(scope="module")
def fmus():
    return built_fmus()


def limited(*args, limit):
    """The CLI in a process of its own (the limit applies to a whole
    process) that may write files of `limit` bytes at most (RLIMIT_FSIZE)."""
    def restrict():
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return subprocess.run([*CLI, *map(str, args)], capture_output=True, text=True, timeout=300,
                          preexec_fn=restrict)


def loop_ssp(fmus, tmp_path, columns=1):
    """x' = -0.5 x, x(0) = 1 (Integrator and Gain), plus `columns` - 1 more
    Gains on x (y = -0.5 x each) to make the rows longer."""
    comps = [Component("int", fmus["Integrator"]), Component("g", fmus["Gain"])]
    links = [Connection("int.x", "g.u"), Connection("g.y", "int.u")]
    values = {"int.x0": 1.0, "g.k": -0.5}
    for i in range(1, columns):
        comps.append(Component(f"g{i}", fmus["Gain"]))
        links.append(Connection("int.x", f"g{i}.u"))
        values[f"g{i}.k"] = -0.5
    return write_ssp(System("Loop", comps, links, {"base": values}), tmp_path / "Loop.ssp")


def check_rows(lines, n_columns):
    """Every data line is a complete row on the closed form x_k = (1 - h/2)^k."""
    rows = np.array([[float(v) for v in line.split(",")] for line in lines])
    assert rows.shape[1] == n_columns
    k = np.arange(len(rows))
    assert np.allclose(rows[:, 0], k * 1e-3, rtol=1e-15, atol=0)
    return rows


@pytest.mark.slow
def test_an_fmu_that_asks_to_stop_is_exit_0_with_a_line(cli, fmus, tmp_path):
    comps = [Component("stopper", fmus["Stopper"]), Component("g", fmus["Gain"])]
    system = System("Stop", comps, [Connection("stopper.y", "g.u"), Connection("g.y", "stopper.u")],
                    {"base": {"stopper.end_at": 0.5, "g.k": 2.0}})
    out = tmp_path / "run.csv"
    done = cli("simulate", write_ssp(system, tmp_path / "Stop.ssp"), "--stop-time", 1,
               "--step", 0.1, "--out", out)
    assert done.returncode == 0, done.stderr
    assert "warning: stopper asked to stop at t = 0.5 s (fmi2Terminated)" in done.stderr
    assert "Traceback" not in done.stderr and "error" not in done.stderr
    assert f"wrote {out} (6 rows)" in done.stdout
    data = read_csv(out)
    assert np.allclose(data["g.y"], 2 * np.arange(6) * 0.1, rtol=0, atol=1e-15)


@pytest.mark.parametrize("room", ["for the note", "for no note"])
@pytest.mark.slow
def test_a_write_that_fails_mid_run_keeps_every_complete_row(cli, fmus, tmp_path, room):
    """The file may grow to a size that ends inside a row (RLIMIT_FSIZE, as
    a full disk): the CSV keeps the rows before it, whole, then the
    `# stopped` note if it fits in what is left; exit 1, one error line."""
    ssp = loop_ssp(fmus, tmp_path, columns=4)
    full = tmp_path / "full.csv"
    assert cli("simulate", ssp, "--stop-time", 5, "--out", full).returncode == 0
    lines = full.read_bytes().splitlines(keepends=True)
    kept = 2345  # data rows that fit whole
    size = sum(map(len, lines[:kept + 1]))
    limit = size + (len(lines[kept + 1]) - 1 if room == "for the note" else 10)
    out = tmp_path / "run.csv"
    done = limited("simulate", ssp, "--stop-time", 5, "--out", out, limit=limit)
    assert done.returncode == 1, done.stderr
    errors = [line for line in done.stderr.splitlines() if line.startswith("error:")]
    assert len(errors) == 1 and errors[0].startswith(f"error: cannot write {out}: File too large at t = ")
    assert "Traceback" not in done.stderr
    text = out.read_bytes()
    assert len(text) <= limit and text.endswith(b"\n")
    got = text.decode().splitlines()
    note = f"# stopped after t = {(kept - 1) * 1e-3:.9g} s: writing the file failed: File too large"
    if room == "for the note":
        assert got[-1] == note
        got = got[:-1]
    else:
        assert not got[-1].startswith("#")
    assert text.startswith(b"".join(lines[:kept + 1]))
    rows = check_rows(got[1:], 11)
    assert len(rows) == kept
    assert np.allclose(rows[:, 2], (1 - 0.5e-3) ** np.arange(kept), rtol=1e-9, atol=0)


def staged(csv: Path) -> Path:
    """Where a run writes `csv` while it goes (moved into place at the end)."""
    return staging_folder(csv) / csv.name


def signal_when(cmd, path, rows_before, signum):
    """Start `cmd` (a process of its own, for the signal), send `signum`
    once `path` holds more than `rows_before` lines; returns the finished
    process and its stderr."""
    proc = subprocess.Popen([*CLI, *map(str, cmd)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and proc.poll() is None:
        if path.is_file() and path.read_text().count("\n") > rows_before:
            break
        time.sleep(0.05)
    proc.send_signal(signum)
    _, stderr = proc.communicate(timeout=60)
    return proc, stderr


@pytest.mark.parametrize("signum,code,reason", [(signal.SIGTERM, 143, "interrupted by SIGTERM")])
def test_sigterm_stops_simulate_like_ctrl_c(fmus, tmp_path, signum, code, reason):
    out = tmp_path / "run.csv"
    proc, stderr = signal_when(["simulate", loop_ssp(fmus, tmp_path), "--stop-time", 1e4,
                                "--out", out], staged(out), 3000, signum)
    assert proc.returncode == code, stderr
    assert "Traceback" not in stderr and f"error: {reason} at t = " in stderr
    lines = out.read_text().splitlines()
    assert lines[-1].startswith("# stopped after t = ") and lines[-1].endswith(f": {reason}")
    rows = check_rows(lines[1:-1], 5)
    assert len(rows) > 3000
    assert np.allclose(rows[:, 2], (1 - 0.5e-3) ** np.arange(len(rows)), rtol=1e-9, atol=0)


@pytest.mark.parametrize("signum,code,reason", [(signal.SIGINT, 130, "interrupted"),
                                                (signal.SIGTERM, 143, "interrupted by SIGTERM")])
@pytest.mark.slow
def test_run_exits_130_on_ctrl_c_and_143_on_sigterm(models, tmp_path, signum, code, reason):
    out = tmp_path / "paper.csv"
    proc, stderr = signal_when(["run", "--models", models, "--out", tmp_path, "--controller",
                                "python"], staged(out), 1500, signum)
    assert proc.returncode == code, stderr
    assert "Traceback" not in stderr and "fmi2" not in stderr
    assert out.read_text().splitlines()[-1].endswith(f": {reason}")
    data = read_csv(out)
    assert 1500 <= len(data) < 10001
    assert np.allclose(data["time"], np.arange(len(data)) * 1e-3, rtol=1e-15, atol=0)


@pytest.mark.slow
def test_the_csv_is_flushed_every_second_so_kill_9_loses_at_most_that(fmus, tmp_path):
    """5 ms a step: 1000 rows take 5 s, yet rows reach the file within
    about a second; after kill -9 (of a process of its own) every line in
    it is complete."""
    system = System("Slow", [Component("slow", fmus["Slow"])], [], {"base": {"slow.delay": 0.005}})
    out = tmp_path / "run.csv"
    unpacked = tmp_path / "tmp"  # what kill -9 leaves unpacked stays in tmp_path
    unpacked.mkdir()
    proc = subprocess.Popen([*CLI, "simulate", str(write_ssp(system, tmp_path / "Slow.ssp")),
                             "--stop-time", "100", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "TMPDIR": str(unpacked)})
    growing = staged(out)  # after kill -9 the rows stay where the run wrote them
    try:
        deadline = time.monotonic() + 60
        while not growing.is_file() and time.monotonic() < deadline:
            time.sleep(0.01)
        header_seen = time.monotonic()
        while growing.read_text().count("\n") < 2 and time.monotonic() < header_seen + 10:
            time.sleep(0.01)
        waited = time.monotonic() - header_seen
        proc.send_signal(signal.SIGKILL)
        proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    lines = growing.read_text().splitlines()
    assert waited < 3.0, f"first rows reached the file after {waited:.2f} s"
    assert 1 <= len(lines) - 1 < 1000
    assert growing.read_text().endswith("\n")
    rows = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
    assert np.allclose(rows[:, 0], np.arange(len(rows)) * 1e-3, rtol=1e-15, atol=0)
    assert np.allclose(rows[:, 1], rows[:, 0], rtol=0, atol=1e-15)


@pytest.mark.slow
def test_a_diverging_run_says_so(cli, models, tmp_path):
    """At h = 1 s the explicit-Euler loop blows up (||s|| ~ 1e18)."""
    done = cli("run", "--models", models, "--out", tmp_path, "--step", 1)
    assert done.returncode == 3, done.stderr     # diverged, every file written
    warning = [line for line in done.stderr.splitlines() if line.startswith("warning:")]
    assert len(warning) == 1
    assert warning[0].startswith("warning: the run's verdict is diverged: ||s|| is growing")
    summary = (tmp_path / "paper_summary.txt").read_text()
    assert "reaching time (s)" in summary and "not reached" in summary
    assert "nan" not in summary and "not reached" in done.stdout


@pytest.mark.parametrize("command", ["run", "simulate"])
def test_a_step_too_small_to_count_is_one_line(cli, fmus, tmp_path, command):
    """--step 1e-320 over 10 s is 1e321 steps (today an OverflowError)."""
    target = ["--models", tmp_path / "models"] if command == "run" else [loop_ssp(fmus, tmp_path)]
    done = cli(command, *target, "--stop-time", 10, "--step", 1e-320,
               "--out", tmp_path / ("out" if command == "run" else "run.csv"))
    assert done.returncode == 2
    assert done.stderr.startswith("error: step ") and "is too small for the span 10 s" in done.stderr
    assert len(done.stderr.splitlines()) == 1
    assert not (tmp_path / "models").exists()  # refused before building anything
