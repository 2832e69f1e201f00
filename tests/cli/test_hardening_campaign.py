"""`mgsta-cosim campaign` hardening (issue 18): a folder in use, links,
bad places, specs that cannot run and sizes out of bounds are refused
with one line and exit 2 before any run; signals end the workers too."""
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from mgsta_cosim.cli import main

SPEC = """stop_time = {stop}
step = 1e-3
fmus = "native"
runs = {runs}
method = "random"
seed = 3
[parameters]
"controller.k2" = {{uniform = [8.0, 12.0]}}
"""


def write_spec(tmp_path, stop=0.2, runs=2, text=None):
    path = tmp_path / "spec.toml"
    path.write_text(text if text is not None else SPEC.format(stop=stop, runs=runs))
    return path


def one_line(capsys, code, *args):
    """Run the campaign in-process; assert exit `code` and one error line; return it."""
    assert main(["campaign", *map(str, args)]) == code
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and err.startswith("error: ") and "Traceback" not in err, err
    return err


def start(spec, out, models, *more):
    """A campaign in a process (a session of its own) of its own."""
    return subprocess.Popen([sys.executable, "-m", "mgsta_cosim.cli", "campaign", str(spec),
                             "--out", str(out), "--models", str(models), *map(str, more)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)


def wait_for(condition, seconds):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if condition():
            return True
        time.sleep(0.05)
    return False


def children(pid):
    """The pids of the child processes of `pid` (from /proc)."""
    found = []
    for task in Path(f"/proc/{pid}/task").glob("*"):
        try:
            found += map(int, (task / "children").read_text().split())
        except OSError:
            pass
    return found


def running(pid):
    """Whether `pid` is a live process (not a zombie)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rpartition(")")[2].split()[0] != "Z"
    except OSError:
        return False


# B: the lock

@pytest.mark.slow
def test_a_second_campaign_into_the_same_folder_is_refused(models, tmp_path, capsys):
    spec = write_spec(tmp_path, stop=20.0, runs=2)
    first = start(spec, tmp_path / "c", models, "--workers", "1")
    try:
        assert wait_for(lambda: (tmp_path / "c" / "runs.csv.lock").exists(), 60)
        err = one_line(capsys, 2, spec, "--out", tmp_path / "c", "--models", models)
        assert f"another run (process {first.pid}) is writing this output" in err
        one_line(capsys, 2, spec, "--out", tmp_path / "c", "--models", models, "--resume")
    finally:
        _, err = first.communicate(timeout=300)
    assert first.returncode == 0, err
    ids = [line.split(",")[0] for line in (tmp_path / "c" / "envelope.csv").read_text().splitlines()]
    assert sorted(ids) == ["-1", "0", "1"]
    assert not (tmp_path / "c" / "runs.csv.lock").exists()


# E: symbolic links

@pytest.mark.parametrize("name", ["envelope.csv", "runs.csv", "summary.txt", "worst"])
def test_a_link_in_the_folder_is_never_written_through(models, tmp_path, capsys, name):
    spec = write_spec(tmp_path)
    out = tmp_path / "c"
    out.mkdir()
    elsewhere = tmp_path / "elsewhere"
    if name == "worst":
        elsewhere.mkdir()
    else:
        elsewhere.write_text("keep\n")
    (out / name).symlink_to(elsewhere)
    args = [spec, "--out", out, "--models", models, "--workers", "1"]
    err = one_line(capsys, 2, *args, *(["--resume"] if name == "runs.csv" else []))
    assert f"{out / name} is a symbolic link" in err
    assert list(elsewhere.iterdir()) == [] if name == "worst" else elsewhere.read_text() == "keep\n"


def test_a_link_in_the_worst_folder_is_never_written_through(models, tmp_path, capsys):
    spec = write_spec(tmp_path)
    (tmp_path / "c" / "worst").mkdir(parents=True)
    (tmp_path / "c" / "worst" / "worst.csv").symlink_to(tmp_path / "elsewhere.csv")
    err = one_line(capsys, 2, spec, "--out", tmp_path / "c", "--models", models)
    assert "worst.csv is a symbolic link" in err
    assert not (tmp_path / "elsewhere.csv").exists()


# L: places that cannot take the results

def test_an_out_that_is_a_file_or_dev_full_is_one_line(models, tmp_path, capsys):
    spec = write_spec(tmp_path)
    (tmp_path / "file").write_text("x")
    assert "is a file, not a folder" in one_line(capsys, 2, spec, "--out", tmp_path / "file",
                                                 "--models", models)
    assert "is a file, not a folder" in one_line(capsys, 2, spec, "--out", "/dev/full",
                                                 "--models", models)


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into a read-only folder")
def test_a_read_only_out_is_one_line(models, tmp_path, capsys):
    spec = write_spec(tmp_path)
    (tmp_path / "ro").mkdir(mode=0o500)
    assert "cannot write in" in one_line(capsys, 2, spec, "--out", tmp_path / "ro", "--models", models)


@pytest.mark.slow
def test_a_disk_full_while_writing_is_one_line_and_keeps_the_runs(models, tmp_path, capsys,
                                                                  monkeypatch):
    """ENOSPC at the end (runs.csv rewritten sorted): one line, and --resume completes."""
    from mgsta_cosim.campaign import results

    def full(*_):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(results.Table, "rewrite", full)
    spec = write_spec(tmp_path)
    err = one_line(capsys, 2, spec, "--out", tmp_path / "c", "--models", models, "--workers", "1")
    assert "No space left on device; the finished runs are kept" in err
    monkeypatch.undo()
    assert main(["campaign", str(spec), "--out", str(tmp_path / "c"), "--models", str(models),
                 "--resume", "--workers", "1"]) == 0


# K: the spec checked against the closed loop before any run

@pytest.mark.parametrize("entry, problem", [
    ('"robot.nonsense" = {uniform = [0, 1]}', "parameters.robot.nonsense: no variable 'nonsense' in robot"),
    ('"plant.m1" = {uniform = [0, 1]}', "parameters.plant.m1: no such instance in the closed loop"),
    ('"robot.q[1]" = {uniform = [0, 1]}', "parameters.robot.q[1]: is output, not a parameter"),
    ('"controller.q[1]" = {uniform = [0, 1]}', "parameters.controller.q[1]: is connected to robot.qm[1]"),
    ('"reference.shape" = {uniform = [0, 2]}', "parameters.reference.shape: is Integer: sample it with choices"),
    ('"reference.shape" = {choices = [0, 4294967296]}', "choice 4294967296 is not a whole number in"),
    ('"reference.shape" = {choices = [0, 1.5]}', "choice 1.5 is not a whole number in"),
])
def test_a_parameter_the_loop_cannot_take_is_refused_before_any_run(models, tmp_path, capsys,
                                                                     entry, problem):
    spec = write_spec(tmp_path, text=SPEC.format(stop=0.2, runs=2) + entry + "\n")
    err = one_line(capsys, 2, spec, "--out", tmp_path / "c", "--models", models)
    assert problem in err
    assert not (tmp_path / "c" / "runs.csv").exists()


def test_a_step_longer_than_the_stop_time_is_refused(models, tmp_path, capsys):
    spec = write_spec(tmp_path, text=SPEC.format(stop=0.2, runs=2).replace("step = 1e-3", "step = 0.5"))
    err = one_line(capsys, 2, spec, "--out", tmp_path / "c", "--models", models)
    assert "step: 0.5 s is longer than stop_time 0.2 s" in err


# L: specs that are no campaign spec

@pytest.mark.parametrize("text, problem", [
    ('scenario = ["paper"]\n', "scenario: unknown scenario ['paper']"),
    ('method = ["lhs"]\n', "method: unknown method ['lhs']"),
    ('fmus = {a = 1}\n', "fmus: unknown implementation {'a': 1}"),
    ("x = " + "[" * 5000 + "]" * 5000 + "\n", "nested too deeply"),
    ("runs = " + "9" * 5000 + "\n", "the campaign spec has a value that cannot be read (Exceeds the limit"),
    ("stop_time = " + "9" * 4000 + "\n", "stop_time: must be a positive number of seconds, not an integer of 4000 digits"),
])
def test_a_spec_of_the_wrong_shape_is_one_line(models, tmp_path, capsys, monkeypatch, text, problem):
    monkeypatch.chdir(tmp_path)  # the default --out
    spec = write_spec(tmp_path, text=text)
    assert problem in one_line(capsys, 2, spec, "--models", models)


# N: sizes

@pytest.mark.parametrize("text, problem", [
    (SPEC.format(stop=0.2, runs=10**18), "runs: must be a positive whole number (at most 1e+07)"),
    (SPEC.format(stop=0.2, runs=2).replace('"random"', '"grid"') + "".join(
        f'"robot.fv[{i}]" = {{percent = 5, levels = 1000000}}\n' for i in (1, 2, 3)),
     "the grid has 3000000000000000000 points, more than the most a campaign runs (1e+07)"),
])
def test_too_many_runs_are_refused(models, tmp_path, capsys, text, problem):
    spec = write_spec(tmp_path, text=text)
    assert problem in one_line(capsys, 2, spec, "--out", tmp_path / "c", "--models", models)


@pytest.mark.parametrize("runs", ["1" + "0" * 20, "1e20", "20000000"])
def test_too_many_runs_on_the_command_line_are_a_usage_error(tmp_path, capsys, monkeypatch, runs):
    monkeypatch.chdir(tmp_path)  # the default --out
    with pytest.raises(SystemExit) as exit:
        main(["campaign", str(write_spec(tmp_path)), "--runs", runs])
    assert exit.value.code == 2
    assert f"--runs: '{runs}'" in capsys.readouterr().err


@pytest.mark.slow
def test_no_more_workers_than_runs(models, tmp_path, monkeypatch, capsys):
    from mgsta_cosim.campaign import driver

    asked = []
    real = driver.local_runs
    monkeypatch.setattr(driver, "local_runs", lambda c, jobs, w: asked.append(w) or real(c, jobs, w))
    assert main(["campaign", str(write_spec(tmp_path, runs=2)), "--out", str(tmp_path / "c"),
                 "--models", str(models), "--workers", "64"]) == 0
    assert asked == [3]  # the nominal run and the 2 runs


# H, I: the worker processes end with the campaign

def started_workers(campaign, count):
    """The pids of the `count` workers `campaign` (a Popen) started."""
    assert wait_for(lambda: len(children(campaign.pid)) >= count, 60), campaign.poll()
    return children(campaign.pid)


@pytest.mark.slow
def test_workers_end_when_the_campaign_is_killed(models, tmp_path):
    campaign = start(write_spec(tmp_path, stop=200.0, runs=4), tmp_path / "c", models,
                     "--workers", "2")
    workers = started_workers(campaign, 2)
    time.sleep(1.0)  # the runs are under way
    campaign.kill()
    campaign.communicate(timeout=30)
    try:
        assert wait_for(lambda: not any(map(running, workers)), 10), "workers outlive the campaign"
    finally:
        for pid in filter(running, workers):
            os.kill(pid, signal.SIGKILL)


@pytest.mark.slow
def test_a_second_ctrl_c_ends_the_campaign_at_once(models, tmp_path):
    """SIGINT to the campaign process alone (kill -INT, twice): its workers
    do not see it and run on; the second one ends them."""
    campaign = start(write_spec(tmp_path, stop=200.0, runs=4), tmp_path / "c", models,
                     "--workers", "2")
    workers = started_workers(campaign, 2)
    time.sleep(1.0)
    try:
        campaign.send_signal(signal.SIGINT)
        time.sleep(0.5)
        campaign.send_signal(signal.SIGINT)
        _, err = campaign.communicate(timeout=15)
        # 130, or death by SIGINT when the second one lands after main has
        # returned 130 (while the interpreter exits): a shell shows 130 for both
        assert campaign.returncode in (130, -signal.SIGINT), err
        assert "Traceback" not in err and err.strip().splitlines()[-1] == "error: interrupted (SIGINT)"
        assert wait_for(lambda: not any(map(running, workers)), 10)
    finally:
        if campaign.poll() is None:
            os.killpg(campaign.pid, signal.SIGKILL)
        for pid in filter(running, workers):
            os.kill(pid, signal.SIGKILL)


# Q: Dask addresses

@pytest.fixture
def peer(request):
    """A local server (127.0.0.1) that sends `request.param` bytes to each
    client (None: says nothing), then stays silent; yields its port."""
    server = socket.create_server(("127.0.0.1", 0))
    kept = []

    def serve():
        while True:
            try:
                conn, _ = server.accept()
            except OSError:
                return
            kept.append(conn)
            if request.param is not None:
                conn.sendall(request.param)

    threading.Thread(target=serve, daemon=True).start()
    yield server.getsockname()[1]
    server.close()
    for conn in kept:
        conn.close()


@pytest.mark.parametrize("peer", [
    b"\xff" * 64,
    (1).to_bytes(8, "little") + (2**44).to_bytes(8, "little") + b"x" * 64,  # a 16 TB frame
    None,
], indirect=True, ids=["garbage", "huge-frame", "silent"])
@pytest.mark.slow
def test_a_peer_that_is_no_scheduler_is_one_line(models, tmp_path, capsys, monkeypatch, peer):
    from mgsta_cosim.campaign import runner

    monkeypatch.setattr(runner, "CONNECT_TIMEOUT", "2s")
    began = time.monotonic()
    err = one_line(capsys, 2, write_spec(tmp_path), "--out", tmp_path / "c", "--models", models,
                   "--scheduler", f"tcp://127.0.0.1:{peer}")
    assert f"cannot reach the Dask scheduler tcp://127.0.0.1:{peer}" in err
    assert time.monotonic() - began < 30


@pytest.mark.parametrize("peer", [None], indirect=True)
def test_a_tls_address_without_tls_configuration_is_one_line(models, tmp_path, capsys, peer):
    err = one_line(capsys, 2, write_spec(tmp_path), "--out", tmp_path / "c", "--models", models,
                   "--scheduler", f"tls://127.0.0.1:{peer}")
    assert f"cannot reach the Dask scheduler tls://127.0.0.1:{peer}" in err


def ignores_sigint(pid):
    """Whether process `pid` ignores SIGINT (its SigIgn mask in /proc)."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("SigIgn:"):
            return bool(int(line.split()[1], 16) & 1 << (signal.SIGINT - 1))
    return False


@pytest.mark.slow
def test_ctrl_c_of_a_local_dask_campaign_prints_no_worker_traceback(models, tmp_path):
    """The Dask workers ignore SIGINT (when one caught it while running
    its event loop, it printed a traceback): the campaign closes them."""
    campaign = start(write_spec(tmp_path, stop=5000.0, runs=4), tmp_path / "c", models,
                     "--workers", "2", "--scheduler", "local-dask")

    def workers():
        return [pid for pid in children(campaign.pid)
                if b"multiprocessing.spawn" in Path(f"/proc/{pid}/cmdline").read_bytes()]

    try:
        assert wait_for(lambda: len(workers()) >= 2, 60), campaign.poll()
        assert all(map(ignores_sigint, workers()))
        time.sleep(5.0)  # the client connected, the runs under way
        os.killpg(campaign.pid, signal.SIGINT)
        _, err = campaign.communicate(timeout=60)
    finally:
        if campaign.poll() is None:
            os.killpg(campaign.pid, signal.SIGKILL)
            campaign.communicate()
    assert campaign.returncode == 130, err
    assert "Traceback" not in err and err.strip().splitlines()[-1] == "error: interrupted (SIGINT)"
